//! Action selection over the phase's valid actions only: greedy, or epsilon-greedy with a seeded
//! generator, for one state or a batch (one forward pass for the whole batch).

use crate::kernels::q_values;
use crate::network::QNetwork;
use rand::Rng;
use tennis_protocol::ExplorationWeights;
use tennis_sim::{
    greedy_action, Action, ActionMask, Match, StepError, ACTION_COUNT, OBSERVATION_SIZE,
};

/// A uniformly random valid action.
pub fn random_action(mask: &ActionMask, rng: &mut impl Rng) -> Action {
    let valid = mask.iter().filter(|&&v| v).count();
    let pick = rng.random_range(0..valid);
    let id = mask.iter().enumerate().filter(|(_, &v)| v).nth(pick).map(|(id, _)| id);
    Action::from_id(id.expect("pick < valid")).expect("ten action ids")
}

/// A random valid action drawn by the weights' odds (uniform weights draw as `random_action`).
pub fn explore_action(
    mask: &ActionMask,
    weights: &ExplorationWeights,
    rng: &mut impl Rng,
) -> Action {
    if weights.is_uniform() {
        return random_action(mask, rng);
    }
    let valid = || Action::ALL.into_iter().filter(|a| mask[a.id()]);
    let total: f64 = valid().map(|a| weights.0[a.id()]).sum();
    let mut draw = rng.random::<f64>() * total;
    let mut last = None;
    for action in valid() {
        draw -= weights.0[action.id()];
        if draw < 0.0 {
            return action;
        }
        last = Some(action);
    }
    last.expect("a valid action")
}

/// The rungs of the exploration ladder: match `i` explores at rung `i % EPSILON_RUNGS`.
pub const EPSILON_RUNGS: u64 = 8;

/// Match `match_index`'s exploration rate on a ladder of rates below the schedule's `epsilon`, as
/// Ape-X spreads its actors' rates: `epsilon^(1 + ladder * rung / (EPSILON_RUNGS - 1))`, so the
/// first rung explores at `epsilon` and the last at `epsilon^(1 + ladder)`. Ladder 0: every match
/// at `epsilon`. By the match's index, not its actor or slot, so every actor and lockstep width
/// plays the same spread.
pub fn laddered_epsilon(epsilon: f64, ladder: f64, match_index: u64) -> f64 {
    if ladder == 0.0 {
        return epsilon;
    }
    let rung = (match_index % EPSILON_RUNGS) as f64 / (EPSILON_RUNGS - 1) as f64;
    epsilon.powf(1.0 + ladder * rung)
}

/// Epsilon-greedy actions for a batch of observations (rows of 18 floats) and their masks, each
/// row with its own exploration rate and generator: it draws its exploration coin, and a random
/// valid action by the weights' odds if it explores. The network runs once for the batch, and
/// only if some row exploits.
pub fn epsilon_greedy_rows<R: Rng>(
    network: &QNetwork,
    observations: &[f32],
    masks: &[ActionMask],
    (epsilons, weights): (&[f64], &ExplorationWeights),
    rngs: &mut [R],
) -> Vec<Action> {
    assert!(
        rngs.len() >= masks.len() && epsilons.len() >= masks.len(),
        "a rate and generator per row"
    );
    let explore: Vec<bool> = rngs
        .iter_mut()
        .zip(epsilons)
        .take(masks.len())
        .map(|(rng, &epsilon)| rng.random::<f64>() < epsilon)
        .collect();
    let q = if explore.iter().all(|&e| e) { Vec::new() } else { q_values(network, observations) };
    masks
        .iter()
        .zip(explore)
        .zip(rngs)
        .enumerate()
        .map(|(row, ((mask, explore), rng))| {
            if explore {
                explore_action(mask, weights, rng)
            } else {
                greedy_action(&q[row * ACTION_COUNT..(row + 1) * ACTION_COUNT], mask)
            }
        })
        .collect()
}

/// Plays `matches` to the end greedily (epsilon 0) in lockstep: one batched forward pass per step
/// for every match still going.
pub fn play_greedy_lockstep(network: &QNetwork, matches: &mut [Match]) -> Result<(), StepError> {
    let mut observations = Vec::with_capacity(matches.len() * OBSERVATION_SIZE);
    let mut live = Vec::with_capacity(matches.len());
    loop {
        observations.clear();
        live.clear();
        for (index, state) in matches.iter().enumerate().filter(|(_, m)| !m.is_over()) {
            live.push(index);
            observations.extend_from_slice(&state.observation());
        }
        if live.is_empty() {
            return Ok(());
        }
        let q = q_values(network, &observations);
        for (row, &index) in live.iter().enumerate() {
            let state = &mut matches[index];
            let action = greedy_action(
                &q[row * ACTION_COUNT..(row + 1) * ACTION_COUNT],
                &state.action_mask(),
            );
            state.step(action)?;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Architecture, Shape};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use tennis_sim::Phase;

    #[test]
    fn random_actions_are_uniform_over_the_valid_ones() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut counts = [0u32; ACTION_COUNT];
        let draws = 40_000;
        for _ in 0..draws {
            counts[random_action(&Phase::Rally.mask(), &mut rng).id()] += 1;
        }
        assert_eq!(counts[..6].iter().sum::<u32>(), 0);
        // Each of four has p = 0.25: standard error of a count is sqrt(40000 * 0.1875) = 87.
        for &c in &counts[6..] {
            assert!((c as f64 - 10_000.0).abs() < 4.5 * 87.0, "{counts:?}");
        }
    }

    #[test]
    fn weighted_exploration_draws_each_valid_action_by_its_odds() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let weights: ExplorationWeights = "approach_net=3,serve_flat_t=9".parse().unwrap();
        let mut counts = [0u32; ACTION_COUNT];
        let draws = 60_000;
        for _ in 0..draws {
            counts[explore_action(&Phase::Rally.mask(), &weights, &mut rng).id()] += 1;
        }
        assert_eq!(counts[..6].iter().sum::<u32>(), 0, "a serve weight changes no rally draw");
        // Rally odds 1 : 1 : 3 : 1, so p = 1/6 or 1/2; 4.5 standard errors of the count.
        for (id, p) in [(6, 1.0 / 6.0), (7, 1.0 / 6.0), (8, 0.5), (9, 1.0 / 6.0)] {
            let sd = (draws as f64 * p * (1.0 - p)).sqrt();
            assert!((counts[id] as f64 - draws as f64 * p).abs() < 4.5 * sd, "{counts:?}");
        }
        let (mut a, mut b) = (rng.clone(), rng);
        let uniform = ExplorationWeights::default();
        for _ in 0..100 {
            let mask = Phase::Serve.mask();
            assert_eq!(explore_action(&mask, &uniform, &mut a), random_action(&mask, &mut b));
        }
    }

    /// Lockstep play gives each match the moves it would get alone (Q-values of one row do not
    /// depend on the other rows beyond rounding, and here they agree exactly on the argmax).
    #[test]
    fn lockstep_play_matches_one_at_a_time() {
        use tennis_sim::MatchConfig;
        let net = QNetwork::new(Shape::paper(Architecture::Dueling), 2, tch::Device::Cpu);
        let config = MatchConfig { max_steps: 300, ..MatchConfig::training(0.6) };
        let mut together: Vec<Match> = (0..8).map(|s| Match::new(config, s).unwrap()).collect();
        play_greedy_lockstep(&net, &mut together).unwrap();
        for (seed, state) in together.iter().enumerate() {
            let mut alone = vec![Match::new(config, seed as u64).unwrap()];
            play_greedy_lockstep(&net, &mut alone).unwrap();
            assert!(state.is_over());
            assert_eq!(state.stats().action_counts, alone[0].stats().action_counts, "match {seed}");
        }
    }

    #[test]
    fn epsilon_zero_is_greedy_and_epsilon_one_is_random() {
        let net = QNetwork::new(Shape::paper(Architecture::Dueling), 1, tch::Device::Cpu);
        let mut rngs: Vec<_> = (0..64).map(Xoshiro256PlusPlus::seed_from_u64).collect();
        let observations: Vec<f32> = (0..64 * 18).map(|i| ((i * 7) % 11) as f32 / 3.0).collect();
        let masks: Vec<ActionMask> = (0..64).map(|i| Phase::ALL[i % 3].mask()).collect();
        let q = net.q_values(&observations);
        let uniform = ExplorationWeights::default();
        let greedy =
            epsilon_greedy_rows(&net, &observations, &masks, (&[0.0; 64], &uniform), &mut rngs);
        for (row, action) in greedy.iter().enumerate() {
            assert_eq!(*action, greedy_action(&q[row * 10..row * 10 + 10], &masks[row]));
        }
        // With epsilon 1 every action is valid for its row and the choices vary.
        let random =
            epsilon_greedy_rows(&net, &observations, &masks, (&[1.0; 64], &uniform), &mut rngs);
        assert!(random.iter().zip(&masks).all(|(a, m)| m[a.id()]));
        assert_ne!(random, greedy);
    }

    #[test]
    fn the_ladder_spreads_rates_from_epsilon_down_to_its_last_rung() {
        assert_eq!(laddered_epsilon(0.4, 0.0, 5), 0.4);
        assert_eq!(laddered_epsilon(0.4, 7.0, 0), 0.4);
        assert_eq!(laddered_epsilon(0.4, 7.0, EPSILON_RUNGS), 0.4);
        // Ape-X's last actor: 0.4^8.
        assert!((laddered_epsilon(0.4, 7.0, EPSILON_RUNGS - 1) - 0.4f64.powi(8)).abs() < 1e-15);
        let rates: Vec<f64> = (0..EPSILON_RUNGS).map(|i| laddered_epsilon(0.5, 7.0, i)).collect();
        assert!(rates.windows(2).all(|w| w[1] < w[0]), "{rates:?}");
    }
}
