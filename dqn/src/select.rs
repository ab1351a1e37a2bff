//! Action selection over the phase's valid actions only: greedy, or epsilon-greedy with a seeded
//! generator, for one state or a batch (one forward pass for the whole batch).

use crate::kernels::q_values;
use crate::network::QNetwork;
use rand::Rng;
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

/// Epsilon-greedy actions for a batch of observations (rows of 18 floats) and their masks, each
/// row with its own generator: it draws its exploration coin, and a random valid action if it
/// explores. The network runs once for the batch, and
/// only if some row exploits.
pub fn epsilon_greedy_rows<R: Rng>(
    network: &QNetwork,
    observations: &[f32],
    masks: &[ActionMask],
    epsilon: f64,
    rngs: &mut [R],
) -> Vec<Action> {
    assert!(rngs.len() >= masks.len(), "a generator per row");
    let explore: Vec<bool> =
        rngs.iter_mut().take(masks.len()).map(|rng| rng.random::<f64>() < epsilon).collect();
    let q = if explore.iter().all(|&e| e) { Vec::new() } else { q_values(network, observations) };
    masks
        .iter()
        .zip(explore)
        .zip(rngs)
        .enumerate()
        .map(|(row, ((mask, explore), rng))| {
            if explore {
                random_action(mask, rng)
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
        let greedy = epsilon_greedy_rows(&net, &observations, &masks, 0.0, &mut rngs);
        for (row, action) in greedy.iter().enumerate() {
            assert_eq!(*action, greedy_action(&q[row * 10..row * 10 + 10], &masks[row]));
        }
        // With epsilon 1 every action is valid for its row and the choices vary.
        let random = epsilon_greedy_rows(&net, &observations, &masks, 1.0, &mut rngs);
        assert!(random.iter().zip(&masks).all(|(a, m)| m[a.id()]));
        assert_ne!(random, greedy);
    }
}
