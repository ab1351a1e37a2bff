//! The replay buffer: a ring of transitions, each held as one row (`Stored`: the state, action,
//! reward, next state and its valid actions, the flags, and how many shots it spans; a k-step
//! transition's reward is the discounted sum of k rewards), so that a draw reads three or four
//! cache lines a transition where columns cost eleven; sampled uniformly into a reused CPU batch
//! without per-sample allocation, each row with its discount (gamma^k, or 0 where it ends the
//! horizon); saved into checkpoints as the wire's columns (`TransitionBatch`), oldest first.

use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use tch::{Kind, Tensor};
use tennis_dqn::CpuBatch;
use tennis_protocol::TransitionBatch;
use tennis_sim::{Feature, ACTION_COUNT, OBSERVATION_SIZE};

/// Which transitions end the return that the target bootstraps from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Horizon {
    /// The match: only its end by the rules stops bootstrapping (the paper).
    Match,
    /// The point: every point's end does, so each point is its own episode.
    Point,
}

/// A checkpoint's replay buffer that cannot be restored: a missing or malformed column.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("checkpoint replay buffer: {0}")]
pub struct InvalidReplay(pub String);

impl From<String> for InvalidReplay {
    fn from(message: String) -> InvalidReplay {
        InvalidReplay(message)
    }
}

impl From<&str> for InvalidReplay {
    fn from(message: &str) -> InvalidReplay {
        InvalidReplay(message.to_string())
    }
}

/// One transition as the buffer holds it (164 bytes).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stored {
    observation: [f32; OBSERVATION_SIZE],
    next_observation: [f32; OBSERVATION_SIZE],
    reward: f32,
    next_mask: [bool; ACTION_COUNT],
    action: u8,
    /// Shots the transition spans (1 for one-step transitions).
    steps: u8,
    terminated: bool,
    point_over: bool,
}

const _: () = assert!(std::mem::size_of::<Stored>() == 164);

/// Cloned (one pass over its memory) for a checkpoint written while training goes on.
#[derive(Clone, Debug)]
pub struct ReplayBuffer {
    capacity: usize,
    horizon: Horizon,
    /// The discount a transition that ends a point carries on top of gamma's, with the match as
    /// the horizon (1: none; `Horizon::Point` is its 0).
    point_discount: f32,
    /// The price of fatigue added to each transition's reward (0: none; `fatigue_priced`).
    fatigue_price: f32,
    /// gamma^k for k = 0..=255.
    discount_by_steps: Vec<f32>,
    /// Filled up to the capacity (allocated whole at the start, its pages touched as it fills),
    /// then overwritten oldest first.
    slots: Vec<Stored>,
    next: usize,
}

/// How many rows ahead of the copy `sample_into` asks for a row's memory.
const PREFETCH_ROWS: usize = 8;

/// What the fatigues are worth to the agent, in units of the price
/// (`tennis_solve::priced::fatigue_potential`: a unit of fatigue costs `1 - f^2` of the price at
/// fatigue `f`, the shape of the game's values, `docs/results/pacing-protocol.md`, "The price of
/// fatigue").
fn fatigue_potential(observation: &[f32]) -> f32 {
    let of = |feature: Feature| f64::from(feature.of(observation));
    tennis_solve::priced::fatigue_potential(of(Feature::AgentFatigue), of(Feature::OpponentFatigue))
        as f32
}

fn rows<T>(column: &[T], width: usize, i: usize) -> &[T] {
    &column[i * width..(i + 1) * width]
}

impl ReplayBuffer {
    pub fn new(capacity: usize, horizon: Horizon, gamma: f64) -> ReplayBuffer {
        assert!(capacity > 0, "a replay buffer holds at least one transition");
        ReplayBuffer {
            capacity,
            horizon,
            point_discount: 1.0,
            fatigue_price: 0.0,
            discount_by_steps: (0..=u8::MAX).map(|k| gamma.powi(i32::from(k)) as f32).collect(),
            slots: Vec::with_capacity(capacity),
            next: 0,
        }
    }

    /// The same buffer discounting each point's end by `discount` (a horizon of about
    /// 1 / (1 - discount) points, each point's own shots undiscounted by it).
    pub fn point_discounted(mut self, discount: f64) -> ReplayBuffer {
        self.point_discount = discount as f32;
        self
    }

    /// The same buffer adding `price` times the fatigues' potential `F` (`fatigue_potential`) to
    /// each reward as `price (c F(next) - F(state))`, `c` the transition's
    /// discount where it bootstraps (a potential: the best policy unchanged, the values left to
    /// learn flatter in the fatigues), 1 where the point ends the horizon (the point's value then
    /// counts the difference it leaves at `price` a unit) and 0 where the match ends.
    pub fn fatigue_priced(mut self, price: f64) -> ReplayBuffer {
        self.fatigue_price = price as f32;
        self
    }

    /// The price from now on (a schedule's: `TrainConfig::fatigue_price_at`).
    pub fn set_fatigue_price(&mut self, price: f64) {
        self.fatigue_price = price as f32;
    }

    /// The memory it holds once full (allocated whole, filled or not).
    pub fn memory_bytes(&self) -> usize {
        self.capacity * std::mem::size_of::<Stored>()
            + std::mem::size_of_val(self.discount_by_steps.as_slice())
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Inserts row `i` of a (validated) batch, overwriting the oldest transition once full.
    pub fn push(&mut self, batch: &TransitionBatch, i: usize) {
        self.push_span(batch, i, i, batch.rewards.0[i], 1);
    }

    /// Inserts the transition from rows `first` to `last` of one stream of `batch`: the first's
    /// state and action, `reward` for the shots between, the last's next state and flags.
    pub fn push_span(
        &mut self,
        batch: &TransitionBatch,
        first: usize,
        last: usize,
        reward: f32,
        steps: u8,
    ) {
        let state = |column: &[f32], i: usize| -> [f32; OBSERVATION_SIZE] {
            rows(column, OBSERVATION_SIZE, i).try_into().expect("a state's floats")
        };
        let stored = Stored {
            observation: state(&batch.observations.0, first),
            next_observation: state(&batch.next_observations.0, last),
            reward,
            next_mask: batch.next_mask(last),
            action: batch.actions.0[first],
            steps,
            terminated: batch.terminated.0[last] == 1,
            point_over: batch.point_over.0[last] == 1,
        };
        self.store(self.next, stored);
        self.next = (self.next + 1) % self.capacity;
    }

    /// Writes `stored` into slot `at`: the next one while the buffer fills, any after.
    fn store(&mut self, at: usize, stored: Stored) {
        if at == self.slots.len() {
            self.slots.push(stored);
        } else {
            self.slots[at] = stored;
        }
    }

    /// Fills `batch` with `count` transitions drawn uniformly with replacement; a transition is
    /// done (not bootstrapped) when it ends the buffer's horizon.
    pub fn sample_into(&self, count: usize, rng: &mut impl Rng, batch: &mut CpuBatch) {
        let len = self.slots.len();
        assert!(len > 0, "sampling an empty replay buffer");
        batch.clear();
        // The slots are drawn first, in the order they are copied, so that each row's memory can
        // be asked for a few rows before it is read: at millions of transitions nearly every row
        // is a cache miss, and these overlap.
        let slots: Vec<usize> = (0..count).map(|_| rng.random_range(0..len)).collect();
        for (k, &i) in slots.iter().enumerate() {
            if let Some(&ahead) = slots.get(k + PREFETCH_ROWS) {
                self.prefetch(ahead);
            }
            let row = &self.slots[i];
            let done = row.terminated || (self.horizon == Horizon::Point && row.point_over);
            let discount = if done {
                0.0
            } else if row.point_over {
                self.point_discount * self.discount_by_steps[usize::from(row.steps)]
            } else {
                self.discount_by_steps[usize::from(row.steps)]
            };
            let carried = if row.terminated {
                0.0
            } else if done {
                1.0
            } else {
                discount
            };
            let reward = row.reward
                + self.fatigue_price
                    * (carried * fatigue_potential(&row.next_observation)
                        - fatigue_potential(&row.observation));
            batch.push(
                &row.observation,
                usize::from(row.action),
                reward,
                &row.next_observation,
                &row.next_mask,
                discount,
            );
        }
    }

    /// Asks the CPU to bring slot `i`'s row into its cache (a hint; nothing on other CPUs).
    fn prefetch(&self, i: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            const LINE: usize = 64;
            let start = std::ptr::from_ref(&self.slots[i]).cast::<i8>();
            let size = std::mem::size_of::<Stored>();
            // Every cache line the row touches: its first byte's, each 64 bytes on, and its last.
            for offset in (0..size).step_by(LINE).chain([size - 1]) {
                // SAFETY: a prefetch reads nothing and cannot fault; the address is in the row.
                unsafe { _mm_prefetch(start.add(offset), _MM_HINT_T0) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = i;
    }

    /// The next states of the newest `count` transitions that have one (not the match's end), with
    /// their valid actions: the states the run's latest play reached, as rows of floats.
    pub fn newest_states(&self, count: usize) -> (Vec<f32>, Vec<[bool; ACTION_COUNT]>) {
        let newest: Vec<usize> = self.age_order().collect();
        let rows = newest.iter().rev().map(|&i| &self.slots[i]).filter(|row| !row.terminated);
        rows.take(count).map(|row| (row.next_observation, row.next_mask)).fold(
            (Vec::new(), Vec::new()),
            |(mut states, mut masks), (state, mask)| {
                states.extend_from_slice(&state);
                masks.push(mask);
                (states, masks)
            },
        )
    }

    /// Slot indices, oldest first.
    fn age_order(&self) -> impl Iterator<Item = usize> + '_ {
        let (len, capacity) = (self.slots.len(), self.capacity);
        let start = if len < capacity { 0 } else { self.next };
        (0..len).map(move |k| (start + k) % capacity)
    }

    /// The contents, oldest first, as named tensors (for checkpoints).
    pub fn to_tensors(&self) -> Vec<(String, Tensor)> {
        let order: Vec<&Stored> = self.age_order().map(|i| &self.slots[i]).collect();
        let n = order.len() as i64;
        let states = |state: fn(&Stored) -> &[f32; OBSERVATION_SIZE]| -> Tensor {
            let values: Vec<f32> = order.iter().flat_map(|row| *state(row)).collect();
            Tensor::from_slice(&values).view([n, OBSERVATION_SIZE as i64])
        };
        let bytes = |byte: fn(&Stored) -> u8| -> Tensor {
            Tensor::from_slice(&order.iter().map(|row| byte(row)).collect::<Vec<_>>())
        };
        let masks: Vec<u8> = order.iter().flat_map(|row| row.next_mask.map(u8::from)).collect();
        let actions: Vec<i64> = order.iter().map(|row| i64::from(row.action)).collect();
        let rewards: Vec<f32> = order.iter().map(|row| row.reward).collect();
        vec![
            ("replay.observations".into(), states(|row| &row.observation)),
            ("replay.actions".into(), Tensor::from_slice(&actions)),
            ("replay.rewards".into(), Tensor::from_slice(&rewards)),
            ("replay.next_observations".into(), states(|row| &row.next_observation)),
            ("replay.next_masks".into(), Tensor::from_slice(&masks).view([n, ACTION_COUNT as i64])),
            ("replay.terminated".into(), bytes(|row| u8::from(row.terminated))),
            ("replay.point_over".into(), bytes(|row| u8::from(row.point_over))),
            ("replay.steps".into(), bytes(|row| row.steps)),
        ]
    }

    /// Refills the buffer from `to_tensors` output.
    pub fn restore(&mut self, tensors: &HashMap<String, Tensor>) -> Result<(), InvalidReplay> {
        let get = |name: &str| tensors.get(name).ok_or_else(|| format!("missing {name}"));
        let floats = |name: &str| -> Result<Vec<f32>, String> {
            Vec::<f32>::try_from(get(name)?.flatten(0, -1)).map_err(|e| format!("{name}: {e}"))
        };
        let bytes = |name: &str| -> Result<Vec<u8>, String> {
            Vec::<u8>::try_from(get(name)?.flatten(0, -1).to_kind(Kind::Uint8))
                .map_err(|e| format!("{name}: {e}"))
        };
        let observations = floats("replay.observations")?;
        let next_observations = floats("replay.next_observations")?;
        let rewards = floats("replay.rewards")?;
        let terminated = bytes("replay.terminated")?;
        let point_over = bytes("replay.point_over")?;
        let steps = bytes("replay.steps")?;
        let masks = bytes("replay.next_masks")?;
        let actions = Vec::<i64>::try_from(get("replay.actions")?).map_err(|e| e.to_string())?;
        let n = actions.len();
        if observations.len() != n * OBSERVATION_SIZE
            || next_observations.len() != n * OBSERVATION_SIZE
            || masks.len() != n * ACTION_COUNT
            || rewards.len() != n
            || terminated.len() != n
            || point_over.len() != n
            || steps.len() != n
        {
            return Err("replay tensors disagree in length".into());
        }
        if actions.iter().any(|&a| !(0..ACTION_COUNT as i64).contains(&a)) {
            return Err("replay action out of range".into());
        }
        if steps.contains(&0) {
            return Err("a replay transition spans no shot".into());
        }
        let kept = n.min(self.capacity);
        let skip = n - kept;
        let state = |column: &[f32], i: usize| -> [f32; OBSERVATION_SIZE] {
            rows(column, OBSERVATION_SIZE, i).try_into().expect("lengths checked")
        };
        self.slots.clear();
        self.slots.extend((skip..n).map(|i| Stored {
            observation: state(&observations, i),
            next_observation: state(&next_observations, i),
            reward: rewards[i],
            next_mask: std::array::from_fn(|a| masks[i * ACTION_COUNT + a] != 0),
            action: actions[i] as u8,
            steps: steps[i],
            terminated: terminated[i] != 0,
            point_over: point_over[i] != 0,
        }));
        self.next = kept % self.capacity;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use tennis_sim::{Action, Phase, Player, StepOutcome};

    /// A batch whose transition `k` is recognisable by its values.
    fn batch(ks: std::ops::Range<u32>) -> TransitionBatch {
        let mut batch = TransitionBatch::new("run", "a", 0, 0, ks.len());
        for k in ks {
            let outcome = StepOutcome {
                reward: 0.0,
                point_winner: k.is_multiple_of(3).then_some(Player::Agent),
                terminated: k.is_multiple_of(7),
                truncated: false,
            };
            batch.push(
                0,
                &[k as f32; OBSERVATION_SIZE],
                Action::ALL[k as usize % ACTION_COUNT],
                k as f32 * 0.5,
                &[k as f32 + 0.25; OBSERVATION_SIZE],
                &Phase::ALL[k as usize % 3].mask(),
                &outcome,
            );
        }
        batch
    }

    fn fill(buffer: &mut ReplayBuffer, ks: std::ops::Range<u32>) {
        let batch = batch(ks);
        for i in 0..batch.len() {
            buffer.push(&batch, i);
        }
    }

    /// The first observation value of every slot, in age order.
    fn held(buffer: &ReplayBuffer) -> Vec<f32> {
        buffer.age_order().map(|i| buffer.slots[i].observation[0]).collect()
    }

    #[test]
    fn a_fatigue_price_is_a_potential_where_values_bootstrap_and_a_last_reward_where_not() {
        // Transition k (reward 10 k) is mid-point, a point's end, the match's end; the agent's
        // fatigue 0.2 -> 0.23, the opponent's 0.3 -> 0.32, each worth g(f) = f - f^3 / 3.
        let mut batch = TransitionBatch::new("run", "a", 0, 0, 3);
        let with_fatigues = |agent: f32, opponent: f32| {
            let mut o = [0.0; OBSERVATION_SIZE];
            o[Feature::AgentFatigue.index()] = agent;
            o[Feature::OpponentFatigue.index()] = opponent;
            o
        };
        let ends = [(None, false), (Some(Player::Agent), false), (Some(Player::Opponent), true)];
        for (k, (point_winner, terminated)) in ends.into_iter().enumerate() {
            let outcome = StepOutcome { reward: 0.0, point_winner, terminated, truncated: false };
            let (here, next) = (with_fatigues(0.2, 0.3), with_fatigues(0.23, 0.32));
            let reward = 10.0 * k as f32;
            batch.push(0, &here, Action::ALL[0], reward, &next, &Phase::Rally.mask(), &outcome);
        }
        let g = |f: f32| f - f.powi(3) / 3.0;
        let (before, after, price) = (g(0.3) - g(0.2), g(0.32) - g(0.23), 2.0f32);
        // gamma 0.5: a bootstrapped transition carries half the difference it leaves.
        for (horizon, priced) in [
            (Horizon::Match, [0.5 * after - before, 0.5 * after - before, -before]),
            (Horizon::Point, [0.5 * after - before, after - before, -before]),
        ] {
            let mut buffer = ReplayBuffer::new(3, horizon, 0.5).fatigue_priced(f64::from(price));
            for i in 0..3 {
                buffer.push(&batch, i);
            }
            let mut sampled = CpuBatch::with_capacity(64);
            buffer.sample_into(64, &mut Xoshiro256PlusPlus::seed_from_u64(3), &mut sampled);
            for row in 0..64 {
                let k = (sampled.rewards[row] / 10.0).round() as usize;
                let expected = 10.0 * k as f32 + price * priced[k];
                assert!(
                    (sampled.rewards[row] - expected).abs() < 1e-6,
                    "{horizon:?}, transition {k}"
                );
            }
        }
    }

    #[test]
    fn ring_overwrites_the_oldest() {
        let mut buffer = ReplayBuffer::new(5, Horizon::Match, 0.99);
        fill(&mut buffer, 0..8);
        assert_eq!(buffer.len(), 5);
        assert_eq!(buffer.slots[0].observation[0], 5.0, "slot 0 was overwritten by transition 5");
        assert_eq!(held(&buffer), vec![3.0, 4.0, 5.0, 6.0, 7.0]);
    }

    #[test]
    fn samples_are_whole_transitions_and_uniform() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        let mut sampled = CpuBatch::with_capacity(128);
        let mut counts = [0u32; 50];
        // The match, the point, and the match discounted by 0.25 at each point's end.
        let horizons = [(Horizon::Match, 1.0), (Horizon::Point, 1.0), (Horizon::Match, 0.25)];
        for (horizon, point_discount) in horizons {
            let mut buffer =
                ReplayBuffer::new(100, horizon, 0.5).point_discounted(f64::from(point_discount));
            fill(&mut buffer, 0..50);
            for _ in 0..100 {
                buffer.sample_into(128, &mut rng, &mut sampled);
                assert_eq!(sampled.len(), 128);
                for row in 0..128 {
                    let k = sampled.observations[row * OBSERVATION_SIZE] as u32;
                    assert_eq!(sampled.actions[row], i64::from(k) % 10);
                    assert_eq!(sampled.rewards[row], k as f32 * 0.5);
                    assert_eq!(sampled.next_observations[row * OBSERVATION_SIZE], k as f32 + 0.25);
                    assert_eq!(
                        &sampled.next_masks[row * 10..row * 10 + 10],
                        &Phase::ALL[k as usize % 3].mask()
                    );
                    let point_over = k.is_multiple_of(3);
                    let done = k.is_multiple_of(7) || (horizon == Horizon::Point && point_over);
                    let discount = match (done, point_over) {
                        (true, _) => 0.0,
                        (false, true) => point_discount * 0.5,
                        (false, false) => 0.5,
                    };
                    assert_eq!(sampled.discounts[row], discount, "transition {k}, {horizon:?}");
                    counts[k as usize] += 1;
                }
            }
        }
        // 38,400 draws over 50 slots: 768 expected each, standard error about 27.4.
        for &c in &counts {
            assert!((c as f64 - 768.0).abs() < 4.5 * 27.4, "{counts:?}");
        }
    }

    #[test]
    fn tensors_round_trip_in_age_order() {
        let mut buffer = ReplayBuffer::new(6, Horizon::Match, 0.99);
        fill(&mut buffer, 0..9);
        let tensors: HashMap<String, Tensor> = buffer.to_tensors().into_iter().collect();
        let mut restored = ReplayBuffer::new(6, Horizon::Match, 0.99);
        restored.restore(&tensors).unwrap();
        assert_eq!(restored.len(), 6);
        assert_eq!(held(&restored), held(&buffer));
        for (a, b) in restored.age_order().zip(buffer.age_order()) {
            assert_eq!(restored.slots[a], buffer.slots[b], "every field of the row");
        }
        fill(&mut restored, 100..101);
        assert_eq!(held(&restored)[5], 100.0, "the newest goes last");
        assert_eq!(held(&restored)[0], 4.0, "the oldest went first");
        let mut smaller = ReplayBuffer::new(4, Horizon::Match, 0.99);
        smaller.restore(&tensors).unwrap();
        assert_eq!(held(&smaller), vec![5.0, 6.0, 7.0, 8.0], "a smaller buffer keeps the newest");
    }
}
