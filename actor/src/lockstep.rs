//! The actor's only job, as in Acme: select actions, observe, take new weights. `Lockstep` runs V
//! matches side by side with one batched epsilon-greedy forward pass per step, appends every
//! transition to the batch being filled, and replaces each finished match with a new one at the
//! skill of the newest snapshot.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_dqn::{epsilon_greedy_batch, ActionMask, QNetwork};
use tennis_protocol::TransitionBatch;
use tennis_sim::{derive_seed, Match, MatchConfig, MatchStats, Observation, OBSERVATION_SIZE};

const MATCH_STREAM: u64 = 1;
const EXPLORATION_STREAM: u64 = 2;

/// What the actor plays with: the network of one snapshot and the schedule it came with.
pub struct PolicyState {
    pub network: QNetwork,
    pub version: u64,
    /// The matches to start next (the curriculum's skill and the run's rules).
    pub match_config: MatchConfig,
    pub epsilon: f64,
}

/// A finished match, with the skill and the policy version it was started with.
#[derive(Clone, Debug)]
pub struct FinishedMatch {
    pub stats: MatchStats,
    pub skill: f64,
    pub epsilon: f64,
    pub policy_version: u64,
}

struct Slot {
    state: Match,
    observation: Observation,
}

pub struct Lockstep {
    policy: PolicyState,
    seed: u64,
    slots: Vec<Slot>,
    explore: Xoshiro256PlusPlus,
    matches_started: u64,
    steps: u64,
    observations: Vec<f32>,
    masks: Vec<ActionMask>,
}

impl Lockstep {
    /// `matches` side by side; match `i` of the actor is seeded from (seed, i).
    pub fn new(policy: PolicyState, matches: usize, seed: u64) -> anyhow::Result<Lockstep> {
        anyhow::ensure!(matches > 0, "an actor plays at least one match at a time");
        let mut lockstep = Lockstep {
            policy,
            seed,
            slots: Vec::with_capacity(matches),
            explore: Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[seed, EXPLORATION_STREAM])),
            matches_started: 0,
            steps: 0,
            observations: Vec::with_capacity(matches * OBSERVATION_SIZE),
            masks: Vec::with_capacity(matches),
        };
        for _ in 0..matches {
            let slot = lockstep.new_slot()?;
            lockstep.slots.push(slot);
        }
        Ok(lockstep)
    }

    fn new_slot(&mut self) -> anyhow::Result<Slot> {
        let seed = derive_seed(&[self.seed, MATCH_STREAM, self.matches_started]);
        self.matches_started += 1;
        let state = Match::new(self.policy.match_config, seed)?;
        Ok(Slot { observation: state.observation(), state })
    }

    /// Takes a new snapshot's network and schedule; matches already going keep their skill.
    pub fn apply(&mut self, policy: PolicyState) {
        self.policy = policy;
    }

    pub fn policy_version(&self) -> u64 {
        self.policy.version
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One step of every match: transitions go into `batch`, finished matches into `finished`.
    pub fn step(
        &mut self,
        batch: &mut TransitionBatch,
        finished: &mut Vec<FinishedMatch>,
    ) -> anyhow::Result<()> {
        self.observations.clear();
        self.masks.clear();
        for slot in &self.slots {
            self.observations.extend_from_slice(&slot.observation);
            self.masks.push(slot.state.action_mask());
        }
        let actions = epsilon_greedy_batch(
            &self.policy.network,
            &self.observations,
            &self.masks,
            self.policy.epsilon,
            &mut self.explore,
        );
        for (i, action) in actions.into_iter().enumerate() {
            let slot = &mut self.slots[i];
            let outcome = slot.state.step(action)?;
            let next_observation = slot.state.observation();
            let next_mask = slot.state.action_mask();
            let reward = outcome.reward as f32;
            batch.push(&slot.observation, action, reward, &next_observation, &next_mask, &outcome);
            slot.observation = next_observation;
            self.steps += 1;
            if slot.state.is_over() {
                let replacement = self.new_slot()?;
                let done = std::mem::replace(&mut self.slots[i], replacement);
                finished.push(FinishedMatch {
                    skill: done.state.config().skill,
                    stats: done.state.into_stats(),
                    epsilon: self.policy.epsilon,
                    policy_version: self.policy.version,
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

    fn policy(skill: f64, epsilon: f64) -> PolicyState {
        PolicyState {
            network: QNetwork::new(Architecture::Dueling, 7, Device::Cpu),
            version: 3,
            match_config: MatchConfig::training(skill),
            epsilon,
        }
    }

    #[test]
    fn lockstep_play_yields_valid_transitions_and_whole_matches() {
        let mut actor = Lockstep::new(policy(0.5, 0.3), 4, 11).unwrap();
        let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
        let mut finished = Vec::new();
        while finished.len() < 6 {
            actor.step(&mut batch, &mut finished).unwrap();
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
    fn new_matches_take_the_new_snapshot_skill_and_play_is_seeded() {
        let run = |seed| {
            let mut actor = Lockstep::new(policy(0.4, 1.0), 2, seed).unwrap();
            let mut batch = TransitionBatch::new("run", "a", 0, 3, 4096);
            let mut finished = Vec::new();
            while finished.is_empty() {
                actor.step(&mut batch, &mut finished).unwrap();
            }
            actor.apply(policy(0.9, 1.0));
            while finished.len() < 4 {
                actor.step(&mut batch, &mut finished).unwrap();
            }
            (batch, finished)
        };
        let (batch, finished) = run(5);
        assert_eq!(finished[0].skill, 0.4);
        assert_eq!(finished.last().unwrap().skill, 0.9, "a match started after the snapshot");
        assert_eq!(run(5).0, batch, "same seed, same play");
        assert_ne!(run(6).0, batch);
    }
}
