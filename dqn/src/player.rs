//! A network as a player of the playing mode: the opponent's shots in a match (greedy over its
//! phase's actions, shown the match from its own seat: a network trained in the agent's seat
//! plays the other one), and its greedy choices at every score in each of the agent's states of
//! the exact point game, against which a best response, a style's exact value and its
//! exploitability follow (`tennis_solve::PlayingTable`).

use crate::kernels::q_values;
use crate::network::QNetwork;
use crate::select::random_action;
use rand::Rng;
use tennis_sim::tennis_match::OpponentPolicy;
use tennis_sim::{decision_of, greedy_action, Action, BestOf, Match, Observation, ACTION_COUNT};
use tennis_solve::{ObservationPolicy, PlayingTable, PointNode};

/// A network choosing the playing opponent's shots (`Match::step_against`).
pub struct NetworkOpponent<'a> {
    pub network: &'a QNetwork,
}

impl OpponentPolicy for NetworkOpponent<'_> {
    fn choose(&mut self, state: &Match) -> Action {
        let q = q_values(self.network, &state.opponent_observation());
        greedy_action(&q, &state.opponent_phase().mask())
    }
}

/// A network choosing the playing opponent's shots, exploring: each shot a uniformly random valid
/// one with probability `epsilon` (drawn from `rng`), else its greedy one. A self-playing
/// learner meets the states an opponent's other choices lead to only where its rivals make them.
pub struct ExploringOpponent<'a, R: Rng> {
    pub network: &'a QNetwork,
    pub epsilon: f64,
    pub rng: &'a mut R,
}

impl<R: Rng> OpponentPolicy for ExploringOpponent<'_, R> {
    fn choose(&mut self, state: &Match) -> Action {
        // No coin is drawn where it never explores, so such a rival plays as a greedy one.
        if self.epsilon > 0.0 && self.rng.random::<f64>() < self.epsilon {
            return random_action(&state.opponent_phase().mask(), self.rng);
        }
        NetworkOpponent { network: self.network }.choose(state)
    }
}

/// Observations a network is asked at once where a table of choices is built.
const CHOICE_BATCH: usize = 8192;

/// A network's greedy valid action for each observation, asked in batches: the questions of the
/// exact tables (`PolicyTable`, `PlayingTable`).
pub struct GreedyChoices<'a>(pub &'a QNetwork);

impl ObservationPolicy for GreedyChoices<'_> {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        let mut actions = Vec::with_capacity(observations.len());
        for chunk in observations.chunks(CHOICE_BATCH) {
            let rows: Vec<f32> = chunk.iter().flatten().copied().collect();
            let q = q_values(self.0, &rows);
            for (o, q) in chunk.iter().zip(q.chunks_exact(ACTION_COUNT)) {
                let (phase, _) = decision_of(o).expect("observations the rules make");
                actions.push(greedy_action(q, &phase.mask()));
            }
        }
        actions
    }
}

/// The network's greedy action in each node of `PointNode::agent_nodes()`, shown each node at
/// both fatigues `fatigue` at one score (`PointNode::observation`: the first game at 0-0, or deuce
/// on pressure points), in one batched forward pass: what its strategy map is drawn from.
pub fn point_game_actions(network: &QNetwork, fatigue: f32) -> Vec<Action> {
    let observations: Vec<Observation> =
        PointNode::agent_nodes().iter().map(|n| n.observation(fatigue)).collect();
    GreedyChoices(network).choose(&observations)
}

/// The network's greedy choices at every score of a match in the playing mode, shown both
/// fatigues at `fatigue`: its exact standing at any skill follows (`PlayingTable::standing`).
pub fn playing_table(network: &QNetwork, fatigue: f32, best_of: BestOf) -> PlayingTable {
    PlayingTable::build(&mut GreedyChoices(network), best_of, fatigue)
        .expect("greedy choices are valid actions, one per observation")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{Architecture, Shape};
    use tennis_sim::{MatchConfig, Opponent, RewardMode};

    #[test]
    fn a_network_plays_the_opponents_seat_with_valid_shots_and_has_an_exact_standing() {
        let network = QNetwork::new(Shape::paper(Architecture::Dueling), 3, tch::Device::Cpu);
        let config = MatchConfig {
            opponent: Opponent::External,
            reward_mode: RewardMode::Points,
            ..MatchConfig::evaluation(0.5)
        };
        let mut state = Match::new(config, 1).unwrap();
        let mut opponent = NetworkOpponent { network: &network };
        let mut shots = 0;
        while !state.is_over() && shots < 2000 {
            let action = state.valid_actions()[0];
            state.step_against(action, &mut opponent).expect("the network's shots are valid");
            shots += 1;
        }
        let standing = playing_table(&network, 0.0, BestOf::Three).standing(0.5);
        assert!(standing.exploitability > 0.0, "an untrained network is exploitable");
        assert!(standing.against_best_response < standing.against_styles["baseliner"]);
        assert_eq!(standing.against_styles.len(), tennis_sim::Opponent::STYLES.len());
    }

    #[test]
    fn an_exploring_rival_plays_its_greedy_shot_but_for_epsilon_and_draws_nothing_at_zero() {
        use rand::SeedableRng;
        use rand_xoshiro::Xoshiro256PlusPlus;
        let network = QNetwork::new(Shape::paper(Architecture::Dueling), 5, tch::Device::Cpu);
        let config = MatchConfig { opponent: Opponent::External, ..MatchConfig::evaluation(0.5) };
        let state = Match::new(config, 2).unwrap();
        let greedy = NetworkOpponent { network: &network }.choose(&state);
        let valid = state.opponent_phase().actions();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let untouched = rng.clone();
        let mut rival = ExploringOpponent { network: &network, epsilon: 0.0, rng: &mut rng };
        assert!((0..100).all(|_| rival.choose(&state) == greedy));
        assert_eq!(rng, untouched, "no coin drawn at epsilon 0");
        // At 0.4 each valid shot is random with 0.4 / k, the greedy one 0.6 more: 20,000
        // choices, every share within 4.5 standard deviations.
        let (epsilon, n) = (0.4, 20_000);
        let mut rival = ExploringOpponent { network: &network, epsilon, rng: &mut rng };
        let mut counts = [0usize; ACTION_COUNT];
        (0..n).for_each(|_| counts[rival.choose(&state).id()] += 1);
        for action in valid {
            let p =
                epsilon / valid.len() as f64 + if *action == greedy { 1.0 - epsilon } else { 0.0 };
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            let seen = counts[action.id()] as f64;
            assert!((seen - n as f64 * p).abs() < 4.5 * sd, "{action:?}: {seen} of {n}, p {p}");
        }
        let inside: usize = valid.iter().map(|a| counts[a.id()]).sum();
        assert_eq!(inside, n, "only the phase's valid shots");
    }
}
