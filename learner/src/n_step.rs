//! n-step returns, composed as transitions arrive (as Ape-X and R2D2 use them): each stream of an
//! actor (one of the matches it plays side by side) keeps its last shots; a transition leaves for
//! the replay buffer once n shots follow it, with the discounted sum of their rewards and the
//! n-th shot's next state, or earlier, with fewer shots, when its horizon ends (the match, or the
//! point where each point is its own episode) or the stream breaks (a lost batch, a restarted
//! actor), then bootstrapped from where it stopped. With n = 1 every transition goes in as it is.

use crate::replay::{Horizon, ReplayBuffer};
use std::collections::HashMap;
use tennis_protocol::TransitionBatch;

pub struct NStep {
    steps: usize,
    gamma: f64,
    horizon: Horizon,
    /// Per (actor, stream): the shots not yet sent on, oldest first.
    pending: HashMap<(String, u8), TransitionBatch>,
    /// Per actor: the sequence number of its last batch.
    last_sequence: HashMap<String, u64>,
}

impl NStep {
    pub fn new(steps: usize, gamma: f64, horizon: Horizon) -> NStep {
        assert!((1..=usize::from(u8::MAX)).contains(&steps), "n-step returns of 1 to 255 shots");
        NStep { steps, gamma, horizon, pending: HashMap::new(), last_sequence: HashMap::new() }
    }

    /// Takes in a (validated) batch; returns how many transitions went into `replay`.
    pub fn take(&mut self, batch: &TransitionBatch, replay: &mut ReplayBuffer) -> usize {
        if self.steps == 1 {
            for i in 0..batch.len() {
                replay.push(batch, i);
            }
            return batch.len();
        }
        let mut inserted = 0;
        let actor = batch.actor_id.as_str();
        let previous = self.last_sequence.insert(actor.to_string(), batch.sequence);
        if previous.is_some_and(|last| batch.sequence != last + 1) {
            // A break in the actor's batches: what is pending is bootstrapped from where it is.
            let broken: Vec<_> = self.pending.keys().filter(|(a, _)| a == actor).cloned().collect();
            for key in broken {
                let shots = self.pending.remove(&key).expect("a pending stream");
                inserted += send_all(&shots, self.gamma, replay);
            }
        }
        for i in 0..batch.len() {
            let key = (actor.to_string(), batch.slots.0[i]);
            let shots = self
                .pending
                .entry(key)
                .or_insert_with(|| TransitionBatch::new("", "", 0, 0, self.steps));
            shots.push_row_of(batch, i);
            let last = shots.len() - 1;
            let ends = shots.terminated.0[last] == 1
                || shots.truncated.0[last] == 1
                || (self.horizon == Horizon::Point && shots.point_over.0[last] == 1);
            if ends {
                inserted += send_all(shots, self.gamma, replay);
                shots.clear();
            } else if shots.len() == self.steps {
                send(shots, 0, self.gamma, replay);
                inserted += 1;
                shots.drop_front(1);
            }
        }
        inserted
    }
}

/// Sends every pending shot, each with the return to the last one; returns how many.
fn send_all(shots: &TransitionBatch, gamma: f64, replay: &mut ReplayBuffer) -> usize {
    for first in 0..shots.len() {
        send(shots, first, gamma, replay);
    }
    shots.len()
}

/// The transition from shot `first` to the last of `shots`.
fn send(shots: &TransitionBatch, first: usize, gamma: f64, replay: &mut ReplayBuffer) {
    let last = shots.len() - 1;
    let mut reward = 0.0f64;
    let mut factor = 1.0;
    for &r in &shots.rewards.0[first..=last] {
        reward += factor * f64::from(r);
        factor *= gamma;
    }
    let steps = u8::try_from(last - first + 1).expect("at most 255 shots");
    replay.push_span(shots, first, last, reward as f32, steps);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use tennis_dqn::CpuBatch;
    use tennis_sim::{Action, Phase, Player, StepOutcome};

    /// A stream of shots with reward k for shot k; a point ends at every `point_every`-th shot,
    /// the match at the last.
    fn shots(
        batch: &mut TransitionBatch,
        stream: u8,
        ks: std::ops::Range<u32>,
        point_every: u32,
        last: u32,
    ) {
        for k in ks {
            let point_over = (k + 1) % point_every == 0 || k == last;
            let outcome = StepOutcome {
                reward: 0.0,
                point_winner: point_over.then_some(Player::Agent),
                terminated: k == last,
                truncated: false,
            };
            batch.push(
                stream,
                &[k as f32; 18],
                Action::RallyNeutral,
                k as f32,
                &[k as f32 + 0.5; 18],
                &Phase::Rally.mask(),
                &outcome,
            );
        }
    }

    /// Every transition in the buffer as (first shot, reward, discount).
    fn contents(replay: &mut ReplayBuffer, len: usize) -> Vec<(u32, f32, f32)> {
        let mut sampled = CpuBatch::with_capacity(1);
        let mut seen: Vec<(u32, f32, f32)> = Vec::new();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        // Sampling with replacement long enough sees every row.
        for _ in 0..200 * len {
            replay.sample_into(1, &mut rng, &mut sampled);
            let row = (sampled.observations[0] as u32, sampled.rewards[0], sampled.discounts[0]);
            if !seen.contains(&row) {
                seen.push(row);
            }
        }
        seen.sort_by_key(|row| row.0);
        seen
    }

    #[test]
    fn three_step_returns_stop_at_each_point_and_the_match() {
        let mut replay = ReplayBuffer::new(64, Horizon::Point, 0.5);
        let mut composer = NStep::new(3, 0.5, Horizon::Point);
        let mut batch = TransitionBatch::new("r", "a", 0, 0, 16);
        // Two interleaved lockstep slots: slot 1's shots must not mix with slot 0's.
        shots(&mut batch, 0, 0..4, 5, 9);
        shots(&mut batch, 1, 100..103, 1000, 1000);
        let mut count = composer.take(&batch, &mut replay);
        assert_eq!(
            count, 3,
            "shots 0 and 1 of stream 0 and shot 100 of stream 1 have 3 after them"
        );
        let mut batch = TransitionBatch::new("r", "a", 1, 0, 16);
        shots(&mut batch, 0, 4..10, 5, 9);
        count += composer.take(&batch, &mut replay);
        // Stream 0: shots 0-9, points end after shots 4 and 9 (the match): all ten are in.
        assert_eq!(count, 11);
        let rows = contents(&mut replay, 11);
        let expect = |k: u32, to: u32| {
            let reward: f32 =
                (k..=to).enumerate().map(|(j, r)| 0.5f32.powi(j as i32) * r as f32).sum();
            reward
        };
        // Shot 0: 0 + 0.5 * 1 + 0.25 * 2, bootstrapped with 0.5^3.
        assert_eq!(rows[0], (0, expect(0, 2), 0.125));
        assert_eq!(rows[1], (1, expect(1, 3), 0.125));
        // Shots 2, 3 and 4 end with the point at shot 4: not bootstrapped.
        assert_eq!(rows[2], (2, expect(2, 4), 0.0));
        assert_eq!(rows[4], (4, 4.0, 0.0));
        assert_eq!(rows[5], (5, expect(5, 7), 0.125));
        assert_eq!(rows[9], (9, 9.0, 0.0));
        assert_eq!(rows[10], (100, expect(100, 102), 0.125));
    }

    #[test]
    fn a_lost_batch_sends_what_is_pending_bootstrapped_and_one_step_is_the_identity() {
        let mut replay = ReplayBuffer::new(64, Horizon::Match, 0.5);
        let mut composer = NStep::new(4, 0.5, Horizon::Match);
        let mut batch = TransitionBatch::new("r", "a", 0, 0, 16);
        shots(&mut batch, 0, 0..2, 1000, 1000);
        assert_eq!(composer.take(&batch, &mut replay), 0);
        let mut later = TransitionBatch::new("r", "a", 2, 0, 16);
        shots(&mut later, 0, 50..51, 1000, 1000);
        assert_eq!(
            composer.take(&later, &mut replay),
            2,
            "sequence 1 was lost: shots 0 and 1 go in, bootstrapped"
        );
        let rows = contents(&mut replay, 2);
        assert_eq!(rows, vec![(0, 0.5, 0.25), (1, 1.0, 0.5)]);

        let mut single = ReplayBuffer::new(64, Horizon::Match, 0.5);
        let mut one = NStep::new(1, 0.5, Horizon::Match);
        assert_eq!(one.take(&batch, &mut single), 2);
        assert_eq!(contents(&mut single, 2), vec![(0, 0.0, 0.5), (1, 1.0, 0.5)]);
    }
}
