//! The actor's only job, as in Acme: select actions, observe, take new orders. `Lockstep` runs V
//! matches side by side with one batched epsilon-greedy forward pass per step through the network
//! it is given, appends every transition it sends to the batch being filled, and starts a new
//! match in a finished one's place at the next step, at the skill of the newest schedule. Match `i` of an
//! actor has its own random streams, derived from (seed, i), for the match and for exploration, so play
//! does not depend on V, and a run that starts again at match `i` plays as it would have.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::rc::Rc;
use tennis_dqn::{epsilon_greedy_rows, ExploringOpponent, QNetwork};
use tennis_protocol::{FinishedMatch, PlaySchedule, TransitionBatch};
use tennis_sim::{
    Action, ActionMask, Match, MatchConfig, Observation, Opponent, StepOutcome, Stream,
    OBSERVATION_SIZE,
};

/// The most matches an actor plays side by side (each in a lockstep slot of its own).
pub const MAX_LOCKSTEP: usize = 256;

/// Who plays a match's opponent.
enum Rival {
    /// The match rules' opponent (the paper's, or a style's table).
    Rules,
    /// The network the actor plays with (self-play while the league is empty).
    Current,
    /// A league member: a past snapshot.
    Member(Rc<QNetwork>),
}

struct Slot {
    index: u64,
    state: Match,
    observation: Observation,
    rival: Rival,
}

/// One shot of `state` by `action`, against `rival` (`network`: the actor's own), a network
/// rival exploring with `epsilon` from `rng`.
fn play_shot(
    state: &mut Match,
    action: Action,
    rival: &Rival,
    network: &QNetwork,
    (epsilon, rng): (f64, &mut Xoshiro256PlusPlus),
) -> anyhow::Result<StepOutcome> {
    let network = match rival {
        Rival::Rules => return Ok(state.step(action)?),
        Rival::Current => network,
        Rival::Member(member) => member,
    };
    Ok(state.step_against(action, &mut ExploringOpponent { network, epsilon, rng })?)
}

pub struct Lockstep {
    /// What to play (a weight snapshot's), and the version of the weights it came with.
    schedule: PlaySchedule,
    version: u64,
    seed: u64,
    slots: Vec<Option<Slot>>,
    /// Each slot's exploration stream (its match's).
    explore: Vec<Xoshiro256PlusPlus>,
    /// Each slot's stream for the coin that keeps a decision (its match's).
    keep: Vec<Xoshiro256PlusPlus>,
    /// Each slot's stream for its network rival's exploration (its match's).
    rival_explore: Vec<Xoshiro256PlusPlus>,
    next_match: u64,
    steps: u64,
    observations: Vec<f32>,
    masks: Vec<ActionMask>,
    /// The league's members, oldest first (at most the sparring's `league_size`).
    league: Vec<Rc<QNetwork>>,
}

impl Lockstep {
    /// `matches` side by side, the first of them match number `first_match`, as `schedule`
    /// says, with the weights of `version`.
    pub fn new(
        version: u64,
        schedule: PlaySchedule,
        matches: usize,
        seed: u64,
        first_match: u64,
    ) -> anyhow::Result<Lockstep> {
        anyhow::ensure!(
            (1..=MAX_LOCKSTEP).contains(&matches),
            "an actor plays 1 to {MAX_LOCKSTEP} matches at a time, not {matches}"
        );
        schedule.match_config.validate()?;
        Ok(Lockstep {
            schedule,
            version,
            seed,
            slots: (0..matches).map(|_| None).collect(),
            explore: (0..matches).map(|_| Xoshiro256PlusPlus::seed_from_u64(0)).collect(),
            keep: (0..matches).map(|_| Xoshiro256PlusPlus::seed_from_u64(0)).collect(),
            rival_explore: (0..matches).map(|_| Xoshiro256PlusPlus::seed_from_u64(0)).collect(),
            next_match: first_match,
            steps: 0,
            observations: Vec::with_capacity(matches * OBSERVATION_SIZE),
            masks: Vec::with_capacity(matches),
            league: Vec::new(),
        })
    }

    /// A new league member (a past snapshot): matches drawn to play the league may meet it from
    /// now on; the oldest goes once the league is full.
    pub fn join_league(&mut self, member: QNetwork) {
        let size = self.schedule.sparring.as_ref().map_or(1, |s| s.league_size);
        self.league.push(Rc::new(member));
        let excess = self.league.len().saturating_sub(size);
        self.league.drain(..excess);
    }

    /// Match `index`'s rules and rival: the schedule's, or drawn from its sparring by the
    /// match's own stream (the league with its share, else one of the styles, uniformly).
    fn opponent_of(&self, index: u64) -> (MatchConfig, Rival) {
        let config = self.schedule.match_config;
        let Some(sparring) = &self.schedule.sparring else { return (config, Rival::Rules) };
        let mut draw =
            Xoshiro256PlusPlus::seed_from_u64(Stream::Opponent.seed(self.seed, &[index]));
        if draw.random::<f64>() < sparring.league_share {
            let rival = match self.league.len() {
                0 => Rival::Current,
                n => Rival::Member(Rc::clone(&self.league[draw.random_range(0..n)])),
            };
            return (MatchConfig { opponent: Opponent::External, ..config }, rival);
        }
        let style = sparring.styles[draw.random_range(0..sparring.styles.len())];
        (MatchConfig { opponent: style, ..config }, Rival::Rules)
    }

    /// Takes a new schedule, with the weights of `version`: matches already going keep their
    /// skill; epsilon applies at once.
    pub fn apply(&mut self, version: u64, schedule: PlaySchedule) {
        self.schedule = schedule;
        self.version = version;
    }

    pub fn policy_version(&self) -> u64 {
        self.version
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    fn start_matches(&mut self) -> anyhow::Result<()> {
        for place in 0..self.slots.len() {
            if self.slots[place].is_none() {
                let index = self.next_match;
                self.next_match += 1;
                let (config, rival) = self.opponent_of(index);
                let mut start = Xoshiro256PlusPlus::seed_from_u64(
                    Stream::StartFatigue.seed(self.seed, &[index]),
                );
                let state = Match::new(config, Stream::Match.seed(self.seed, &[index]))?
                    .starting_with_fatigue(self.schedule.start_fatigue.draw(&mut start));
                self.explore[place] = Xoshiro256PlusPlus::seed_from_u64(
                    Stream::Exploration.seed(self.seed, &[index]),
                );
                self.keep[place] =
                    Xoshiro256PlusPlus::seed_from_u64(Stream::Keep.seed(self.seed, &[index]));
                self.rival_explore[place] = Xoshiro256PlusPlus::seed_from_u64(
                    Stream::RivalExploration.seed(self.seed, &[index]),
                );
                self.slots[place] =
                    Some(Slot { index, observation: state.observation(), state, rival });
            }
        }
        Ok(())
    }

    /// One step of every match, choosing with `network`: transitions go into `batch`, finished
    /// matches into `finished`.
    pub fn step(
        &mut self,
        network: &QNetwork,
        batch: &mut TransitionBatch,
        finished: &mut Vec<FinishedMatch>,
    ) -> anyhow::Result<()> {
        self.start_matches()?;
        self.observations.clear();
        self.masks.clear();
        for slot in self.slots.iter().flatten() {
            self.observations.extend_from_slice(&slot.observation);
            self.masks.push(slot.state.action_mask());
        }
        let actions = epsilon_greedy_rows(
            network,
            &self.observations,
            &self.masks,
            self.schedule.epsilon,
            &mut self.explore,
        );
        let epsilon = self.schedule.epsilon;
        let rival_epsilon = self.schedule.sparring.as_ref().map_or(0.0, |s| s.league_epsilon);
        for (index, (((place, action), keep), rival_rng)) in (self.slots.iter_mut())
            .zip(actions)
            .zip(&mut self.keep)
            .zip(&mut self.rival_explore)
            .enumerate()
        {
            let slot = place.as_mut().expect("every slot holds a match");
            let index = u8::try_from(index).expect("at most MAX_LOCKSTEP matches");
            let phase = slot.state.phase();
            let share = self.schedule.phase_shares.of(phase);
            // No coin is drawn where everything is sent, so such a run plays as before.
            let sent = share >= 1.0 || keep.random::<f64>() < share;
            let rival = (rival_epsilon, rival_rng);
            let outcome = play_shot(&mut slot.state, action, &slot.rival, network, rival)?;
            let next_observation = slot.state.observation();
            let next_mask = slot.state.action_mask();
            if sent {
                batch.push(
                    index,
                    &slot.observation,
                    action,
                    outcome.reward as f32,
                    &next_observation,
                    &next_mask,
                    &outcome,
                );
            }
            slot.observation = next_observation;
            self.steps += 1;
            if slot.state.is_over() {
                let done = place.take().expect("a match");
                finished.push(FinishedMatch {
                    index: done.index,
                    skill: done.state.config().skill,
                    stats: done.state.into_stats(),
                    epsilon,
                    policy_version: self.version,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::Device;
    use tennis_dqn::{Architecture, Shape};
    use tennis_protocol::{validate, Message, PhaseShares, Sparring};
    use tennis_sim::{Feature, Phase, StartFatigue};

    /// The weights' version every test's schedule comes with.
    const VERSION: u64 = 3;

    fn schedule(skill: f64, epsilon: f64) -> PlaySchedule {
        PlaySchedule {
            match_config: MatchConfig::training(skill),
            epsilon,
            phase_shares: PhaseShares::default(),
            sparring: None,
            start_fatigue: StartFatigue::Fresh,
        }
    }

    fn network() -> QNetwork {
        QNetwork::new(Shape::paper(Architecture::Dueling), 7, Device::Cpu)
    }

    #[test]
    fn phase_shares_send_that_share_of_a_phase_and_leave_play_as_it_was() {
        let network = network();
        let play = |phase_shares: PhaseShares| {
            let mut actor = Lockstep::new(
                VERSION,
                PlaySchedule { phase_shares, ..schedule(0.5, 0.5) },
                4,
                5,
                0,
            )
            .unwrap();
            let mut batch = TransitionBatch::new("run", "a", 0, 3, 1 << 16);
            let mut finished = Vec::new();
            while finished.len() < 8 {
                actor.step(&network, &mut batch, &mut finished).unwrap();
            }
            let mut per_phase = [0u64; 3];
            for &id in &batch.actions.0 {
                per_phase[Action::ALL[usize::from(id)].phase().index()] += 1;
            }
            let played: Vec<_> =
                finished.iter().map(|m| (m.index, m.stats.action_counts)).collect();
            (per_phase, played, actor.steps())
        };
        let (all, played_all, steps_all) = play(PhaseShares::default());
        let (some, played_some, steps_some) = play("rally=0.25".parse().unwrap());
        assert_eq!(
            (played_some, steps_some),
            (played_all, steps_all),
            "the coin does not touch play"
        );
        assert_eq!(all.iter().sum::<u64>(), steps_all, "everything is sent by default");
        let (serve, ret, rally) =
            (Phase::Serve.index(), Phase::Return.index(), Phase::Rally.index());
        assert_eq!(
            (some[serve], some[ret]),
            (all[serve], all[ret]),
            "the first shots are all sent"
        );
        // Each rally shot kept with probability 0.25: within 4.5 standard errors of a binomial.
        let n = all[rally] as f64;
        let sd = (0.25 * 0.75 / n).sqrt();
        let share = some[rally] as f64 / n;
        assert!(n > 2000.0 && (share - 0.25).abs() < 4.5 * sd, "{share} of {n} rally shots sent");
    }

    #[test]
    fn exploring_starts_draw_each_match_its_fatigues_by_its_index_alone() {
        let network = network();
        // One shot a match: every transition is a match's first, its observation the start.
        let starts = |start_fatigue: StartFatigue, width: usize| {
            let schedule = PlaySchedule {
                match_config: MatchConfig { max_steps: 1, ..MatchConfig::training(0.5) },
                start_fatigue,
                ..schedule(0.5, 0.5)
            };
            let mut actor = Lockstep::new(VERSION, schedule, width, 5, 0).unwrap();
            let mut batch = TransitionBatch::new("run", "a", 0, 3, 1 << 16);
            let mut finished = Vec::new();
            while finished.len() < 400 {
                actor.step(&network, &mut batch, &mut finished).unwrap();
            }
            let mut by_match: Vec<(u64, [f32; 2])> = (0..batch.len())
                .map(|row| {
                    let o = &batch.observations.0[row * OBSERVATION_SIZE..][..OBSERVATION_SIZE];
                    let fatigue = |f: Feature| o[f.index()];
                    (
                        finished[row].index,
                        [Feature::AgentFatigue, Feature::OpponentFatigue].map(fatigue),
                    )
                })
                .collect();
            by_match.sort_by_key(|&(index, _)| index);
            by_match.truncate(400);
            by_match
        };
        let fresh = starts(StartFatigue::Fresh, 4);
        assert!(fresh.iter().all(|(_, f)| *f == [0.0; 2]));
        let drawn = starts(StartFatigue::Uniform, 4);
        assert_eq!(drawn, starts(StartFatigue::Uniform, 1), "a match's start is its own");
        // 800 uniform draws: mean 0.5 with sd 0.0102; within 4.5 of them.
        let values: Vec<f64> = drawn.iter().flat_map(|(_, f)| f.map(f64::from)).collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        assert!((mean - 0.5).abs() < 4.5 * 0.0102, "mean start fatigue {mean}");
        assert!(values.iter().all(|f| (0.0..=1.0).contains(f)));
    }

    #[test]
    fn lockstep_play_yields_valid_transitions_and_whole_matches() {
        let network = network();
        let mut actor = Lockstep::new(VERSION, schedule(0.5, 0.3), 4, 11, 0).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
        let mut finished = Vec::new();
        while finished.len() < 6 {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        assert_eq!(batch.len() as u64, actor.steps());
        assert_eq!(actor.steps() % 4, 0, "every match steps together");
        validate(&Message::Transitions(batch.clone()), "run").unwrap();
        let ended = batch.terminated.0.iter().chain(&batch.truncated.0).filter(|&&f| f == 1);
        assert_eq!(ended.count(), finished.len());
        for done in &finished {
            assert!(done.stats.winner.is_some() || done.stats.truncated);
            assert_eq!((done.skill, done.epsilon, done.policy_version), (0.5, 0.3, 3));
        }
    }

    /// Every match's (index, steps, return) over a run of `lockstep` side by side.
    fn play(lockstep: usize, first_match: u64, matches: usize) -> Vec<(u64, u32, u64)> {
        let network = network();
        let mut actor =
            Lockstep::new(VERSION, schedule(0.4, 0.5), lockstep, 5, first_match).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
        let mut finished = Vec::new();
        while finished.len() < matches {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        let mut played: Vec<_> = finished
            .iter()
            .map(|m| (m.index, m.stats.steps, m.stats.episode_return.to_bits()))
            .collect();
        played.sort();
        played
    }

    #[test]
    fn a_match_plays_the_same_whatever_runs_beside_it_and_wherever_a_run_starts() {
        let alone = play(1, 0, 6);
        assert_eq!(alone.iter().map(|m| m.0).collect::<Vec<_>>(), (0..6).collect::<Vec<_>>());
        let beside = play(3, 0, 8);
        for m in &alone[..3] {
            assert!(beside.contains(m), "match {} played differently beside others", m.0);
        }
        assert_eq!(play(1, 3, 3), alone[3..6].to_vec(), "a run that starts at match 3");
    }

    #[test]
    fn new_matches_take_the_newest_schedule() {
        let network = network();
        let mut actor = Lockstep::new(VERSION, schedule(0.4, 1.0), 2, 5, 0).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
        let mut finished = Vec::new();
        while finished.is_empty() {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        actor.apply(VERSION, schedule(0.9, 1.0));
        while finished.len() < 4 {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        assert_eq!(finished[0].skill, 0.4);
        assert_eq!(finished.last().unwrap().skill, 0.9, "a match started after the schedule");
    }

    /// Points matches at skill 0.5 against `sparring`, greedily.
    fn sparring_schedule(sparring: Sparring) -> PlaySchedule {
        PlaySchedule {
            sparring: Some(sparring),
            match_config: MatchConfig {
                reward_mode: tennis_sim::RewardMode::Points,
                ..MatchConfig::evaluation(0.5)
            },
            ..schedule(0.5, 0.0)
        }
    }

    #[test]
    fn matches_draw_their_opponents_from_the_sparring_and_the_league_keeps_its_newest() {
        let sparring = Sparring {
            styles: vec![Opponent::Baseliner, Opponent::NetRusher],
            league_share: 0.5,
            league_every: 10,
            league_size: 2,
            league_epsilon: 0.0,
        };
        let mut actor = Lockstep::new(VERSION, sparring_schedule(sparring), 1, 5, 0).unwrap();
        let mut counts = std::collections::HashMap::new();
        let draws = 4000;
        for index in 0..draws {
            let (config, rival) = actor.opponent_of(index);
            let kind = match rival {
                Rival::Rules => config.opponent.name(),
                Rival::Current => "current",
                Rival::Member(_) => "member",
            };
            *counts.entry(kind).or_insert(0u32) += 1;
            if !matches!(actor.opponent_of(index).1, Rival::Rules) {
                assert_eq!(config.opponent, Opponent::External);
            }
        }
        // Half against the league (the current network while it is empty), a quarter each style:
        // within 4.5 binomial standard errors.
        for (kind, share) in [("current", 0.5), ("baseliner", 0.25), ("net-rusher", 0.25)] {
            let expected = share * draws as f64;
            let sd = (expected * (1.0 - share)).sqrt();
            let count = f64::from(counts[kind]);
            assert!((count - expected).abs() < 4.5 * sd, "{kind}: {counts:?}");
        }
        for seed in 0..3 {
            actor.join_league(QNetwork::new(
                Shape::paper(Architecture::Dueling),
                seed,
                Device::Cpu,
            ));
        }
        assert_eq!(actor.league.len(), 2, "the oldest went");
        assert!(matches!(actor.opponent_of(1).1, Rival::Member(_) | Rival::Rules));
        // A match against the league plays whole, with the league member's shots.
        let mut batch = TransitionBatch::new("run", "a", 0, 0, 64);
        let mut finished = Vec::new();
        let network = network();
        while finished.len() < 4 {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
    }

    #[test]
    fn a_league_member_explores_only_where_the_sparring_says() {
        let play = |league_epsilon: f64| {
            let sparring = Sparring {
                styles: vec![],
                league_share: 1.0,
                league_every: 10,
                league_size: 1,
                league_epsilon,
            };
            let mut actor = Lockstep::new(VERSION, sparring_schedule(sparring), 2, 5, 0).unwrap();
            actor.join_league(QNetwork::new(Shape::paper(Architecture::Dueling), 1, Device::Cpu));
            let mut batch = TransitionBatch::new("run", "a", 0, 0, 64);
            let mut finished = Vec::new();
            let network = network();
            while finished.len() < 2 {
                actor.step(&network, &mut batch, &mut finished).unwrap();
            }
            format!("{:?}", finished.iter().map(|f| &f.stats).collect::<Vec<_>>())
        };
        assert_eq!(play(0.0), play(0.0), "a greedy member plays the same matches");
        assert_ne!(play(0.0), play(1.0), "a member that always explores plays other shots");
    }
}
