//! A network as a player of the playing mode: the opponent's shots in a match (greedy over its
//! phase's actions, shown the match from its own seat: a network trained in the agent's seat
//! plays the other one), and its greedy choice in each of the agent's states of the exact point
//! game, against which a best response, a style's exact value and its exploitability follow.

use crate::host_update::q_values;
use crate::network::QNetwork;
use tennis_sim::point_game::{equilibrium_match_win, table_match_win};
use tennis_sim::tennis_match::OpponentPolicy;
use tennis_sim::{greedy_action, Action, BestOf, Match, Opponent, PointNode};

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

/// The network's greedy action in each node of `PointNode::agent_nodes()`, shown each node at
/// both fatigues `fatigue` (`PointNode::observation`), in one batched forward pass.
pub fn point_game_actions(network: &QNetwork, fatigue: f32) -> Vec<Action> {
    let nodes = PointNode::agent_nodes();
    let observations: Vec<f32> = nodes.iter().flat_map(|n| n.observation(fatigue)).collect();
    let q = q_values(network, &observations);
    nodes
        .iter()
        .zip(q.chunks_exact(tennis_sim::ACTION_COUNT))
        .map(|(node, values)| greedy_action(values, &node.phase().mask()))
        .collect()
}

/// A network's exact standing in the playing mode at a skill (fatigue off): its match-win against
/// its own best response and against each style, beside the equilibrium's.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactStanding {
    pub equilibrium: f64,
    pub against_best_response: f64,
    /// (style, match-win) for each of `Opponent::STYLES`.
    pub against_styles: Vec<(Opponent, f64)>,
}

impl ExactStanding {
    pub fn of(network: &QNetwork, skill: f64, fatigue: f32, best_of: BestOf) -> ExactStanding {
        let actions = point_game_actions(network, fatigue);
        let value = |against| {
            table_match_win(skill, &actions, against, best_of).expect("a table of valid actions")
        };
        ExactStanding {
            equilibrium: equilibrium_match_win(skill, best_of),
            against_best_response: value(None),
            against_styles: Opponent::STYLES.iter().map(|&s| (s, value(Some(s)))).collect(),
        }
    }

    /// What the best response against the network gains over the equilibrium's value.
    pub fn exploitability(&self) -> f64 {
        self.equilibrium - self.against_best_response
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Architecture;
    use tennis_sim::point_game::table_side;
    use tennis_sim::{MatchConfig, PointGame, RewardMode, Side};

    #[test]
    fn a_network_plays_the_opponents_seat_with_valid_shots_and_has_an_exact_standing() {
        let network = QNetwork::new(Architecture::Dueling, 3, tch::Device::Cpu);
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
        let standing = ExactStanding::of(&network, 0.5, 0.0, BestOf::Three);
        assert!(standing.exploitability() > 0.0, "an untrained network is exploitable");
        // Its table, solved directly, gives the same value.
        let actions = point_game_actions(&network, 0.0);
        let side = table_side(&actions).unwrap();
        let direct = PointGame::solve(0.5, Side::Fixed(&side), Side::Optimise);
        assert_eq!(standing.against_best_response, direct.match_win(BestOf::Three));
        assert_eq!(standing.against_styles.len(), Opponent::STYLES.len());
    }
}
