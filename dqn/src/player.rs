//! A network as a player of the playing mode: the opponent's shots in a match (greedy over its
//! phase's actions, shown the match from its own seat: a network trained in the agent's seat
//! plays the other one), and its greedy choice in each of the agent's states of the exact point
//! game, against which a best response, a style's exact value and its exploitability follow
//! (`tennis_sim::point_game::Standing`).

use crate::host_update::q_values;
use crate::network::QNetwork;
use tennis_sim::point_game::{table_side, Standing};
use tennis_sim::tennis_match::OpponentPolicy;
use tennis_sim::{greedy_action, Action, BestOf, Match, PointNode};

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

/// The network's exact standing in the playing mode at a skill (fatigue off), its greedy choices
/// read at both fatigues `fatigue`.
pub fn standing(network: &QNetwork, skill: f64, fatigue: f32, best_of: BestOf) -> Standing {
    let side = table_side(&point_game_actions(network, fatigue)).expect("valid actions per node");
    Standing::of(&side, skill, best_of)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Architecture;
    use tennis_sim::{MatchConfig, Opponent, PointGame, RewardMode, Side};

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
        let standing = standing(&network, 0.5, 0.0, BestOf::Three);
        assert!(standing.exploitability > 0.0, "an untrained network is exploitable");
        // Its table, solved directly, gives the same value.
        let actions = point_game_actions(&network, 0.0);
        let side = table_side(&actions).unwrap();
        let direct = PointGame::solve(0.5, Side::Fixed(&side), Side::Optimise);
        assert_eq!(standing.against_best_response, direct.match_win(BestOf::Three));
        assert_eq!(standing.against_styles.len(), tennis_sim::Opponent::STYLES.len());
    }
}
