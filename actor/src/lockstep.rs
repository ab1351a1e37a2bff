//! The actor's only job, as in Acme: select actions, observe, take new orders. `Lockstep` runs V
//! matches side by side with one batched epsilon-greedy forward pass per step through the network
//! it is given, appends every transition to the batch being filled, and starts a new match in a
//! finished one's place at the next step, at the skill of the newest schedule. Match `i` of an
//! actor has its own random streams, derived from (seed, i), for the match and for exploration, so play
//! does not depend on V, and a run that starts again at match `i` plays as it would have.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_dqn::{epsilon_greedy_rows, laddered_epsilon, QNetwork};
use tennis_protocol::TransitionBatch;
use tennis_sim::{
    ActionMask, Match, MatchConfig, MatchStats, Observation, Stream, OBSERVATION_SIZE,
};

/// The most matches an actor plays side by side (each in a lockstep slot of its own).
pub const MAX_LOCKSTEP: usize = 256;

/// What to play next: the matches to start (the curriculum's skill and the run's rules), the
/// exploration rate and its ladder over matches (`tennis_dqn::laddered_epsilon`), and the version
/// of the weights it came with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaySchedule {
    pub version: u64,
    pub match_config: MatchConfig,
    pub epsilon: f64,
    pub epsilon_ladder: f64,
}

impl PlaySchedule {
    /// The exploration rate of match `index`.
    fn epsilon_of(&self, index: u64) -> f64 {
        laddered_epsilon(self.epsilon, self.epsilon_ladder, index)
    }
}

/// A finished match, with the skill, epsilon and weights version it ended with.
#[derive(Clone, Debug)]
pub struct FinishedMatch {
    /// Counting this actor's matches from its first.
    pub index: u64,
    pub stats: MatchStats,
    pub skill: f64,
    pub epsilon: f64,
    pub policy_version: u64,
}

struct Slot {
    index: u64,
    state: Match,
    observation: Observation,
}

pub struct Lockstep {
    schedule: PlaySchedule,
    seed: u64,
    slots: Vec<Option<Slot>>,
    /// Each slot's exploration stream (its match's).
    explore: Vec<Xoshiro256PlusPlus>,
    next_match: u64,
    steps: u64,
    observations: Vec<f32>,
    masks: Vec<ActionMask>,
    epsilons: Vec<f64>,
}

impl Lockstep {
    /// `matches` side by side, the first of them match number `first_match`.
    pub fn new(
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
            seed,
            slots: (0..matches).map(|_| None).collect(),
            explore: (0..matches).map(|_| Xoshiro256PlusPlus::seed_from_u64(0)).collect(),
            next_match: first_match,
            steps: 0,
            observations: Vec::with_capacity(matches * OBSERVATION_SIZE),
            masks: Vec::with_capacity(matches),
            epsilons: Vec::with_capacity(matches),
        })
    }

    /// Takes a new schedule: matches already going keep their skill; epsilon applies at once.
    pub fn apply(&mut self, schedule: PlaySchedule) {
        self.schedule = schedule;
    }

    pub fn policy_version(&self) -> u64 {
        self.schedule.version
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    fn start_matches(&mut self) -> anyhow::Result<()> {
        for (slot, explore) in self.slots.iter_mut().zip(&mut self.explore) {
            if slot.is_none() {
                let index = self.next_match;
                self.next_match += 1;
                let state = Match::new(
                    self.schedule.match_config,
                    Stream::Match.seed(self.seed, &[index]),
                )?;
                *explore = Xoshiro256PlusPlus::seed_from_u64(
                    Stream::Exploration.seed(self.seed, &[index]),
                );
                *slot = Some(Slot { index, observation: state.observation(), state });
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
        self.epsilons.clear();
        for slot in self.slots.iter().flatten() {
            self.observations.extend_from_slice(&slot.observation);
            self.masks.push(slot.state.action_mask());
            self.epsilons.push(self.schedule.epsilon_of(slot.index));
        }
        let actions = epsilon_greedy_rows(
            network,
            &self.observations,
            &self.masks,
            &self.epsilons,
            &mut self.explore,
        );
        for (index, ((place, action), &epsilon)) in
            self.slots.iter_mut().zip(actions).zip(&self.epsilons).enumerate()
        {
            let slot = place.as_mut().expect("every slot holds a match");
            let outcome = slot.state.step(action)?;
            let next_observation = slot.state.observation();
            let next_mask = slot.state.action_mask();
            let reward = outcome.reward as f32;
            let index = u8::try_from(index).expect("at most MAX_LOCKSTEP matches");
            batch.push(
                index,
                &slot.observation,
                action,
                reward,
                &next_observation,
                &next_mask,
                &outcome,
            );
            slot.observation = next_observation;
            self.steps += 1;
            if slot.state.is_over() {
                let done = place.take().expect("a match");
                finished.push(FinishedMatch {
                    index: done.index,
                    skill: done.state.config().skill,
                    stats: done.state.into_stats(),
                    epsilon,
                    policy_version: self.schedule.version,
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
    use tennis_dqn::Architecture;
    use tennis_protocol::{validate, Message};

    fn schedule(skill: f64, epsilon: f64) -> PlaySchedule {
        PlaySchedule {
            version: 3,
            match_config: MatchConfig::training(skill),
            epsilon,
            epsilon_ladder: 0.0,
        }
    }

    fn network() -> QNetwork {
        QNetwork::new(Architecture::Dueling, 7, Device::Cpu)
    }

    #[test]
    fn lockstep_play_yields_valid_transitions_and_whole_matches() {
        let network = network();
        let mut actor = Lockstep::new(schedule(0.5, 0.3), 4, 11, 0).unwrap();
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

    #[test]
    fn each_match_explores_at_its_rung_of_the_ladder() {
        let network = network();
        let laddered = PlaySchedule { epsilon_ladder: 7.0, ..schedule(0.5, 0.6) };
        let mut actor = Lockstep::new(laddered, 4, 11, 0).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 1 << 16);
        let mut finished = Vec::new();
        while finished.len() < 10 {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        for done in &finished {
            assert_eq!(done.epsilon, laddered_epsilon(0.6, 7.0, done.index));
        }
        let rates: std::collections::BTreeSet<u64> =
            finished.iter().map(|m| m.epsilon.to_bits()).collect();
        assert!(rates.len() >= 4, "matches spread over the rungs: {rates:?}");
    }

    /// Every match's (index, steps, return) over a run of `lockstep` side by side.
    fn play(lockstep: usize, first_match: u64, matches: usize) -> Vec<(u64, u32, u64)> {
        let network = network();
        let laddered = PlaySchedule { epsilon_ladder: 7.0, ..schedule(0.4, 0.5) };
        let mut actor = Lockstep::new(laddered, lockstep, 5, first_match).unwrap();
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
        let mut actor = Lockstep::new(schedule(0.4, 1.0), 2, 5, 0).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
        let mut finished = Vec::new();
        while finished.is_empty() {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        actor.apply(schedule(0.9, 1.0));
        while finished.len() < 4 {
            actor.step(&network, &mut batch, &mut finished).unwrap();
        }
        assert_eq!(finished[0].skill, 0.4);
        assert_eq!(finished.last().unwrap().skill, 0.9, "a match started after the schedule");
    }
}
