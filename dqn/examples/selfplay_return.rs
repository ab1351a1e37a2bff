//! Where a self-playing checkpoint's return stands (docs/results/selfplay.md, the screens): at
//! skill 0.5, fatigue off, the receiver's first shot of a point at 0-0, the checkpoint's greedy
//! choice beside the exact values of the block and the neutral return against the checkpoint's
//! own play in the other seat (its best response to itself) and against the equilibrium; and how
//! many of the point game's agent states it plays otherwise than the equilibrium.
//!
//!     cargo run --release -p tennis-dqn --example selfplay_return -- CHECKPOINT...

use std::path::Path;
use tennis_dqn::checkpoint::load_playing_network;
use tennis_dqn::point_game_actions;
use tennis_sim::score::Player;
use tennis_sim::{Action, ACTION_COUNT};
use tennis_solve::point_game::Side;
use tennis_solve::{PointGame, PointNode};

fn seat_of_the_other(player: Player) -> Player {
    match player {
        Player::Agent => Player::Opponent,
        Player::Opponent => Player::Agent,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let skill = 0.5;
    let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
    let nodes = PointNode::agent_nodes();
    let the_return =
        PointNode { server: Player::Opponent, ..PointNode::point_start(Player::Agent, false) };
    for path in std::env::args().skip(1) {
        let network = load_playing_network(Path::new(&path))?;
        let actions = point_game_actions(&network, 0.0);
        let choice = |node: &PointNode| {
            actions[nodes.iter().position(|n| n == node).expect("an agent node")]
        };
        // The checkpoint in the opponent's seat: its choice where the seats are swapped.
        let itself = |node: &PointNode| {
            let mirrored = PointNode {
                striker: seat_of_the_other(node.striker),
                server: seat_of_the_other(node.server),
                ..*node
            };
            let mut p = [0.0; ACTION_COUNT];
            p[choice(&mirrored).id()] = 1.0;
            p
        };
        let against_itself = PointGame::solve(skill, Side::Optimise, Side::Fixed(&itself));
        let value = |game: &PointGame, action| game.action_value(&the_return, action);
        let differ = nodes.iter().filter(|n| equilibrium.best_action(n) != Some(choice(n))).count();
        println!(
            "{path}: returns {}; against itself block {:.4}, neutral {:.4}; against the \
             equilibrium block {:.4}, neutral {:.4}; {differ} of {} states unlike the equilibrium",
            choice(&the_return),
            value(&against_itself, Action::ReturnBlock),
            value(&against_itself, Action::ReturnNeutral),
            value(&equilibrium, Action::ReturnBlock),
            value(&equilibrium, Action::ReturnNeutral),
            nodes.len()
        );
    }
    Ok(())
}
