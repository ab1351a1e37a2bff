//! A run's tabular learner read at a decision: each action's value and samples in the cell of the
//! match's first rally shot (the agent serving, 0-0, at the baseline; `rally=N`: its N-th) or its
//! serve, at given fatigues.
//!
//!   cargo run --release -p tennis-dqn --example tabular_cells -- TABLE rally|rally=N|serve A,O ...

use std::path::Path;
use tennis_dqn::TabularQ;
use tennis_sim::{Match, MatchConfig, Situation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [table, decision, fatigues @ ..] = args.as_slice() else {
        return Err("usage: tabular_cells TABLE rally|rally=N|serve AGENT,OPPONENT ...".into());
    };
    let table = TabularQ::load(Path::new(table))?;
    let rally_length = match decision.as_str() {
        "rally" => 1,
        "serve" => 0,
        other => other
            .strip_prefix("rally=")
            .and_then(|n| n.parse().ok())
            .ok_or(format!("{other:?}: rally, rally=N or serve"))?,
    };
    println!("| fatigues (agent, opponent) | action | value | samples |\n|---|---|---|---|");
    for pair in fatigues {
        let (agent, opponent) = pair.split_once(',').ok_or("fatigues as AGENT,OPPONENT")?;
        let situation = Situation {
            rally_length,
            fatigue: [agent.parse()?, opponent.parse()?],
            ..Situation::default()
        };
        let state = Match::at(MatchConfig::evaluation(0.9), &situation, 1)?;
        let Some((values, samples)) = table.cell(&state.observation()) else {
            println!("| {pair} | (no sample reached this cell) | | |");
            continue;
        };
        for action in state.valid_actions() {
            let id = action.id();
            println!("| {pair} | {} | {:+.4} | {} |", action.name(), values[id], samples[id]);
        }
    }
    Ok(())
}
