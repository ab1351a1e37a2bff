//! The messages: transition batches and match summaries from actors, weight snapshots and flow
//! signals from the learner, and status reports. Every message carries the protocol version and
//! the run id in its header.

use crate::blocks::{ByteBlock, FloatBlock};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Duration;
use tennis_sim::{
    Action, MatchConfig, MatchStats, Observation, Opponent, Phase, StartFatigue, StepOutcome,
    ACTION_COUNT, OBSERVATION_SIZE, PHASE_COUNT,
};

/// Bumped whenever a message changes meaning; a process rejects other versions.
pub const PROTOCOL_VERSION: u16 = 12;

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    pub protocol_version: u16,
    pub run_id: String,
}

impl Header {
    pub fn new(run_id: &str) -> Header {
        Header { protocol_version: PROTOCOL_VERSION, run_id: run_id.to_string() }
    }
}

/// Consecutive transitions from one actor. Row `i` of each block belongs to transition `i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionBatch {
    pub header: Header,
    pub actor_id: String,
    /// Per actor, counting batches from 0: gaps show lost batches.
    pub sequence: u64,
    /// The weight snapshot version the actions were chosen with.
    pub policy_version: u64,
    /// `n * 18` values.
    pub observations: FloatBlock,
    /// `n` action ids.
    pub actions: ByteBlock,
    /// `n` values.
    pub rewards: FloatBlock,
    /// `n * 18` values.
    pub next_observations: FloatBlock,
    /// `n` valid-action masks of the next states, bit `a` for action `a`, as little-endian u16.
    pub next_masks: ByteBlock,
    /// `n` flags (0 or 1): the match ended by the rules.
    pub terminated: ByteBlock,
    /// `n` flags (0 or 1): the match hit its step limit (bootstrapped, not terminal).
    pub truncated: ByteBlock,
    /// `n` flags (0 or 1): the shot ended a point.
    pub point_over: ByteBlock,
    /// `n` lockstep slots: which of the actor's matches played side by side the transition
    /// belongs to (consecutive transitions of one slot are consecutive shots, until a match ends).
    pub slots: ByteBlock,
}

/// Packs a valid-action mask into 16 bits.
pub fn pack_mask(mask: &[bool; ACTION_COUNT]) -> u16 {
    mask.iter().enumerate().fold(0, |bits, (a, &valid)| bits | (u16::from(valid) << a))
}

pub fn unpack_mask(bits: u16) -> [bool; ACTION_COUNT] {
    std::array::from_fn(|a| bits >> a & 1 == 1)
}

impl TransitionBatch {
    /// An empty batch with room for `capacity` transitions.
    pub fn new(
        run_id: &str,
        actor_id: &str,
        sequence: u64,
        policy_version: u64,
        capacity: usize,
    ) -> TransitionBatch {
        TransitionBatch {
            header: Header::new(run_id),
            actor_id: actor_id.to_string(),
            sequence,
            policy_version,
            observations: FloatBlock(Vec::with_capacity(capacity * OBSERVATION_SIZE)),
            actions: ByteBlock(Vec::with_capacity(capacity)),
            rewards: FloatBlock(Vec::with_capacity(capacity)),
            next_observations: FloatBlock(Vec::with_capacity(capacity * OBSERVATION_SIZE)),
            next_masks: ByteBlock(Vec::with_capacity(2 * capacity)),
            terminated: ByteBlock(Vec::with_capacity(capacity)),
            truncated: ByteBlock(Vec::with_capacity(capacity)),
            point_over: ByteBlock(Vec::with_capacity(capacity)),
            slots: ByteBlock(Vec::with_capacity(capacity)),
        }
    }

    /// Appends one transition of lockstep slot `slot`.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        slot: u8,
        observation: &Observation,
        action: Action,
        reward: f32,
        next_observation: &Observation,
        next_mask: &[bool; ACTION_COUNT],
        outcome: &StepOutcome,
    ) {
        self.observations.0.extend_from_slice(observation);
        self.actions.0.push(action.id() as u8);
        self.rewards.0.push(reward);
        self.next_observations.0.extend_from_slice(next_observation);
        self.next_masks.0.extend_from_slice(&pack_mask(next_mask).to_le_bytes());
        self.terminated.0.push(u8::from(outcome.terminated));
        self.truncated.0.push(u8::from(outcome.truncated));
        self.point_over.0.push(u8::from(outcome.point_winner.is_some()));
        self.slots.0.push(slot);
    }

    /// A real batch for tests and benchmarks (feature `fixtures`): the first serve of `n` matches
    /// (seeds 0 to n - 1) at skill 0.50, each served flat and wide.
    #[cfg(feature = "fixtures")]
    pub fn first_serves(run_id: &str, actor_id: &str, n: usize) -> TransitionBatch {
        use tennis_sim::Match;
        let mut batch = TransitionBatch::new(run_id, actor_id, 0, 0, n);
        for seed in 0..n as u64 {
            let mut state = Match::new(MatchConfig::training(0.5), seed).expect("a valid skill");
            let observation = state.observation();
            let outcome = state.step(Action::ServeFlatWide).expect("a serve is valid");
            let reward = outcome.reward as f32;
            let next = state.observation();
            batch.push(
                (seed % 256) as u8,
                &observation,
                Action::ServeFlatWide,
                reward,
                &next,
                &state.action_mask(),
                &outcome,
            );
        }
        batch
    }

    /// Empties the batch, keeping its allocations (an in-process actor reuses one).
    pub fn clear(&mut self) {
        for block in [&mut self.observations, &mut self.rewards, &mut self.next_observations] {
            block.0.clear();
        }
        for block in [
            &mut self.actions,
            &mut self.next_masks,
            &mut self.terminated,
            &mut self.truncated,
            &mut self.point_over,
            &mut self.slots,
        ] {
            block.0.clear();
        }
    }

    /// Appends a copy of transition `i` of `other`.
    pub fn push_row_of(&mut self, other: &TransitionBatch, i: usize) {
        let rows = i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE;
        self.observations.0.extend_from_slice(&other.observations.0[rows.clone()]);
        self.next_observations.0.extend_from_slice(&other.next_observations.0[rows]);
        self.rewards.0.push(other.rewards.0[i]);
        self.next_masks.0.extend_from_slice(&other.next_masks.0[2 * i..2 * i + 2]);
        for (mine, theirs) in [
            (&mut self.actions, &other.actions),
            (&mut self.terminated, &other.terminated),
            (&mut self.truncated, &other.truncated),
            (&mut self.point_over, &other.point_over),
            (&mut self.slots, &other.slots),
        ] {
            mine.0.push(theirs.0[i]);
        }
    }

    /// Drops the first `count` transitions.
    pub fn drop_front(&mut self, count: usize) {
        let count = count.min(self.len());
        self.observations.0.drain(..count * OBSERVATION_SIZE);
        self.next_observations.0.drain(..count * OBSERVATION_SIZE);
        self.rewards.0.drain(..count);
        self.next_masks.0.drain(..2 * count);
        for block in [
            &mut self.actions,
            &mut self.terminated,
            &mut self.truncated,
            &mut self.point_over,
            &mut self.slots,
        ] {
            block.0.drain(..count);
        }
    }

    pub fn len(&self) -> usize {
        self.actions.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actions.0.is_empty()
    }

    /// The next-state mask of transition `i`.
    pub fn next_mask(&self, i: usize) -> [bool; ACTION_COUNT] {
        unpack_mask(u16::from_le_bytes([self.next_masks.0[2 * i], self.next_masks.0[2 * i + 1]]))
    }
}

/// A match an actor finished, with the skill, epsilon and weights version it ended with: the one
/// record of it from the actor's lockstep (`tennis_actor::Lockstep::step`) to the learner's
/// schedules and `train.jsonl` (`Learner::finish_match`), over the wire in a `MatchSummary`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FinishedMatch {
    /// Counting the actor's matches from its first.
    pub index: u64,
    pub policy_version: u64,
    pub skill: f64,
    pub epsilon: f64,
    pub stats: MatchStats,
}

/// One finished match, for the learner's schedules and the training curve: the actor's `sequence`
/// of its summaries (what the learner acknowledges) and the match.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchSummary {
    pub header: Header,
    pub actor_id: String,
    pub sequence: u64,
    pub finished: FinishedMatch,
}

/// `NAME=NUMBER,...` read against `items` (each a `kind`) by their `name`: each pair, in the order
/// written (`form` says what a pair looks like, for the error).
fn named_numbers<T: Copy>(
    text: &str,
    (items, kind, name): (&[T], &str, fn(T) -> &'static str),
    form: &str,
) -> Result<Vec<(T, f64)>, String> {
    text.split(',')
        .map(|pair| {
            let (key, number) =
                pair.split_once('=').ok_or_else(|| format!("'{pair}' is not {form}"))?;
            let item = items
                .iter()
                .copied()
                .find(|&item| name(item) == key.trim())
                .ok_or_else(|| format!("no {kind} is called '{}'", key.trim()))?;
            let value = number
                .trim()
                .parse()
                .map_err(|_| format!("the value of {} is not a number: '{number}'", key.trim()))?;
            Ok((item, value))
        })
        .collect()
}

/// The share of each phase's decisions an actor sends to the learner, each decision kept by a coin
/// of the match's own (`tennis_sim::Stream::Keep`): all 1 (the default) sends everything. Playing
/// more matches while sending a share of the decisions whose data is plentiful spends the
/// learner's intake and updates where the data is scarce (the return's, in the strategy preset).
/// Written `serve=0.25,rally=0.25` (unnamed phases keep 1), or `all`. A share applies to the
/// one-shot transitions of n-step 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseShares(pub [f64; PHASE_COUNT]);

impl Default for PhaseShares {
    fn default() -> PhaseShares {
        PhaseShares([1.0; PHASE_COUNT])
    }
}

impl PhaseShares {
    pub fn is_all(&self) -> bool {
        *self == PhaseShares::default()
    }

    /// The share of `phase`'s decisions sent.
    pub fn of(&self, phase: Phase) -> f64 {
        self.0[phase.index()]
    }

    pub fn validate(&self) -> Result<(), String> {
        match Phase::ALL.into_iter().find(|&p| !(self.of(p) > 0.0 && self.of(p) <= 1.0)) {
            Some(phase) => Err(format!(
                "the share of {} decisions is {}, not in (0, 1]",
                phase.name(),
                self.of(phase)
            )),
            None => Ok(()),
        }
    }
}

impl std::str::FromStr for PhaseShares {
    type Err = String;

    fn from_str(text: &str) -> Result<PhaseShares, String> {
        let mut shares = PhaseShares::default();
        if text.trim() == "all" {
            return Ok(shares);
        }
        for (phase, share) in named_numbers(
            text,
            (&Phase::ALL, "phase", Phase::name),
            "PHASE=SHARE (rally=0.25, say)",
        )? {
            shares.0[phase.index()] = share;
        }
        shares.validate()?;
        Ok(shares)
    }
}

impl std::fmt::Display for PhaseShares {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_all() {
            return f.write_str("all");
        }
        let named: Vec<String> = Phase::ALL
            .into_iter()
            .filter(|&p| self.of(p) != 1.0)
            .map(|p| format!("{}={}", p.name(), self.of(p)))
            .collect();
        f.write_str(&named.join(","))
    }
}

/// The most past snapshots a league holds.
pub const MAX_LEAGUE: usize = 64;

/// Whom a run's matches are played against, drawn for each match from its own stream
/// (`tennis_sim::Stream::Opponent`): with probability `league_share` a member of the league (the
/// learner's past snapshots, published every `league_every` updates, the newest `league_size`
/// kept; while there is none, the actor's current network), otherwise a style of `styles`
/// uniformly (none: the match rules' opponent). Fictitious play: mostly past selves, some styles.
/// A league member plays greedily but for `league_epsilon`, the chance that a shot of its is a
/// random valid one (`tennis_sim::Stream::RivalExploration`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sparring {
    pub styles: Vec<Opponent>,
    pub league_share: f64,
    pub league_every: u64,
    pub league_size: usize,
    #[serde(default)]
    pub league_epsilon: f64,
}

impl Sparring {
    /// A mix of styles only: each match against one of them.
    pub fn styles(styles: Vec<Opponent>) -> Sparring {
        Sparring { styles, league_share: 0.0, league_every: 1, league_size: 1, league_epsilon: 0.0 }
    }

    pub fn validate(&self) -> Result<(), String> {
        if let Some(bad) = self.styles.iter().find(|s| !s.is_playing() || **s == Opponent::External)
        {
            return Err(format!("{bad} is not a playing style to spar with"));
        }
        if !(0.0..=1.0).contains(&self.league_share) {
            return Err(format!("league share {} is outside [0, 1]", self.league_share));
        }
        if !(0.0..=1.0).contains(&self.league_epsilon) {
            return Err(format!("league epsilon {} is outside [0, 1]", self.league_epsilon));
        }
        if self.league_share < 1.0 && self.styles.is_empty() {
            return Err("matches not against the league need styles to play".into());
        }
        if self.league_every == 0 || !(1..=MAX_LEAGUE).contains(&self.league_size) {
            return Err(format!(
                "a league member every {} updates (at least 1), {} kept (1 to {MAX_LEAGUE})",
                self.league_every, self.league_size
            ));
        }
        Ok(())
    }
}

/// One parameter tensor by its PyTorch name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedTensor {
    pub name: String,
    pub shape: Vec<u32>,
    pub values: FloatBlock,
}

/// What actors are to play next, as the learner's schedules have it: built once by the learner
/// (`Learner::play_schedule`), carried in each weight snapshot, played by the actors as it came
/// (but the skill, where an actor's is fixed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaySchedule {
    /// The matches to start next: the curriculum's skill and the run's rules.
    pub match_config: MatchConfig,
    /// The exploration rate to act with now.
    pub epsilon: f64,
    /// The share of each phase's decisions sent (the others are played and not sent).
    pub phase_shares: PhaseShares,
    /// Whom matches are played against, where not only the match rules' opponent.
    pub sparring: Option<Sparring>,
    /// Where a match's fatigues start (fresh, as in the game, unless the run explores starts).
    #[serde(default, skip_serializing_if = "StartFatigue::is_fresh")]
    pub start_fatigue: StartFatigue,
}

/// The learner's weights and schedule position; "latest wins".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WeightSnapshot {
    pub header: Header,
    /// The learner's update count when the snapshot was taken.
    pub version: u64,
    /// Matches finished by all actors so far.
    pub matches: u64,
    /// What actors are to play with these weights.
    pub schedule: PlaySchedule,
    /// Set on the learner's last snapshot: training is over and actors may stop.
    pub training_over: bool,
    /// The network's architecture, as the checkpoint sidecar names it.
    pub architecture: String,
    pub tensors: Vec<NamedTensor>,
}

/// The learner repeats its flow signal this often, so a lost one is soon corrected.
pub const FLOW_HEARTBEAT: Duration = Duration::from_millis(500);
/// A flow signal holds an actor back for this long at most (a few heartbeats): if the learner
/// goes quiet, the actor plays on.
pub const FLOW_LEASE: Duration = Duration::from_secs(2);
/// Batches an actor may publish beyond the last one taken in: the learner's default, and what an
/// actor assumes before the first signal arrives.
pub const DEFAULT_WINDOW_BATCHES: u64 = 4;

/// The learner's flow signal, sent on every change and as a heartbeat. An actor publishes while
/// it is not paused and fewer than `window_batches` of its batches are beyond the last one the
/// learner has taken in, so no actor runs far ahead of the rate limiter.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FlowControl {
    pub header: Header,
    /// The rate limiter asks every actor to stop until it is lifted.
    pub paused: bool,
    /// Per actor id: the sequence number of the last transition batch the learner has taken in
    /// (the acknowledgement of every batch up to it: an actor sends again what is not).
    pub received: BTreeMap<String, u64>,
    /// Per actor id: the sequence number of the last match summary taken in.
    pub summaries_received: BTreeMap<String, u64>,
    /// Batches an actor may have published beyond the last one taken in.
    pub window_batches: u64,
}

impl FlowControl {
    /// Whether `actor_id`, about to publish batch `next_sequence`, must wait. An actor this
    /// learner has not taken a batch from (a new actor, or any actor after the learner restarted)
    /// counts its window from `unheard_from`, its first batch since the learner's signals stopped
    /// listing it (0 for a new actor).
    pub fn holds(&self, actor_id: &str, next_sequence: u64, unheard_from: u64) -> bool {
        let taken = self.received.get(actor_id).map_or(unheard_from, |&last| last + 1);
        self.paused || next_sequence.saturating_sub(taken) >= self.window_batches
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnerStatus {
    pub header: Header,
    pub updates: u64,
    pub transitions_received: u64,
    pub buffer_len: u64,
    pub actors_seen: u32,
    pub transitions_per_second: f64,
    pub updates_per_second: f64,
    /// Rejected messages by reason.
    pub rejected: BTreeMap<String, u64>,
}

/// What a receiver does with message `sequence` of one actor's numbered messages (its transition
/// batches, or its match summaries) when the last one it took is `last`: each message is taken once and in
/// order, so a message sent again is dropped, and one that overtook a lost one waits to be sent
/// again. The first message heard from an actor starts its stream (a restarted learner picks up
/// wherever its actors are).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Admission {
    Take,
    /// Already taken: a message sent again.
    Duplicate,
    /// Beyond the next one expected: an earlier one was lost and will be sent again.
    Early,
}

impl Admission {
    pub fn of(last: Option<u64>, sequence: u64) -> Admission {
        match last {
            None => Admission::Take,
            Some(last) if sequence == last + 1 => Admission::Take,
            Some(last) if sequence <= last => Admission::Duplicate,
            Some(_) => Admission::Early,
        }
    }
}

/// Everything that crosses the wire.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Message {
    Transitions(TransitionBatch),
    Summary(MatchSummary),
    Weights(WeightSnapshot),
    Flow(FlowControl),
    LearnerStatus(LearnerStatus),
}

impl Message {
    pub fn header(&self) -> &Header {
        match self {
            Message::Transitions(m) => &m.header,
            Message::Summary(m) => &m.header,
            Message::Weights(m) => &m.header,
            Message::Flow(m) => &m.header,
            Message::LearnerStatus(m) => &m.header,
        }
    }
}
