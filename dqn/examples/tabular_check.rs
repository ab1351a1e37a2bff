//! The tabular learner checked against the point model: transitions of random play in the
//! fatigue-free game (points reward, the point as the horizon), drawn uniformly as a replay buffer
//! draws them (DRAWS a transition on average, in batches of 512) and learned; the learned values
//! beside the exact action values (`2 p - 1`, `p` the point-win probability) at the serve and the
//! rally shots of a served point, and beside the ideal learner's (each first rally shot's targets
//! bootstrapped from the exact values of the next state: what the same transitions give without
//! the table's own bootstrapping).
//!
//!   cargo run --release -p tennis-dqn --example tabular_check -- MATCHES DRAWS

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_dqn::{CpuBatch, TabularQ};
use tennis_sim::{
    decision_of, Action, Match, MatchConfig, Observation, Policy, RandomPolicy, RewardMode,
    Situation, ACTION_COUNT,
};
use tennis_solve::{PointModel, PointObjective};

struct Row {
    observation: Observation,
    action: usize,
    reward: f32,
    next: Observation,
    mask: [bool; ACTION_COUNT],
    discount: f32,
}

const BATCH: usize = 512;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<u64> = std::env::args().skip(1).map(|a| a.parse()).collect::<Result<_, _>>()?;
    let [matches, draws] = args[..] else {
        return Err("usage: tabular_check MATCHES DRAWS".into());
    };
    let config = MatchConfig {
        fatigue: false,
        reward_mode: RewardMode::Points,
        ..MatchConfig::evaluation(0.9)
    };
    let mut rows = Vec::new();
    let mut policy = RandomPolicy::new(1);
    for seed in 0..matches {
        let mut state = Match::new(config, seed)?;
        while !state.is_over() {
            let observation = state.observation();
            let action = policy.select_action(&state);
            let outcome = state.step(action)?;
            let ends = outcome.point_winner.is_some() || state.is_over();
            rows.push(Row {
                observation,
                action: action.id(),
                reward: outcome.reward as f32,
                next: state.observation(),
                mask: state.action_mask(),
                discount: if ends { 0.0 } else { 1.0 },
            });
        }
    }
    let mut table = TabularQ::new(1)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut batch = CpuBatch::with_capacity(BATCH);
    for _ in 0..(rows.len() as u64 * draws).div_ceil(BATCH as u64) {
        batch.clear();
        for _ in 0..BATCH {
            let r = &rows[rng.random_range(0..rows.len())];
            batch.push(&r.observation, r.action, r.reward, &r.next, &r.mask, r.discount);
        }
        table.learn(&batch);
    }
    let model = PointModel::solve(0.9, PointObjective::WinMaximising);
    let exact = |o: &Observation, action: usize| -> Result<f64, Box<dyn std::error::Error>> {
        let (_, decision) = decision_of(o)?;
        Ok(2.0 * model.action_value(decision, Action::from_id(action).ok_or("an action id")?) - 1.0)
    };
    let first_rally_shot =
        Match::at(config, &Situation { rally_length: 1, ..Situation::default() }, 1)?;
    let mut ideal = [(0.0, 0u64); ACTION_COUNT];
    for r in rows
        .iter()
        .filter(|r| table.key_of(&r.observation) == table.key_of(&first_rally_shot.observation()))
    {
        let next = if r.discount == 0.0 {
            0.0
        } else {
            let valid = (0..ACTION_COUNT).filter(|&i| r.mask[i]);
            valid
                .map(|i| exact(&r.next, i))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .fold(f64::NEG_INFINITY, f64::max)
        };
        ideal[r.action].0 += f64::from(r.reward) + next;
        ideal[r.action].1 += 1;
    }
    println!("{} transitions, {} cells, {draws} draws a transition\n", rows.len(), table.cells());
    println!("| decision | action | tabular | samples | ideal learner | exact |\n|---|---|---|---|---|---|");
    for rally_length in [0, 1, 2, 4] {
        let situation = Situation { rally_length, ..Situation::default() };
        let state = Match::at(config, &situation, 1)?;
        let observation = state.observation();
        let (values, samples) = table.cell(&observation).ok_or("no sample reached the cell")?;
        for action in state.valid_actions() {
            let id = action.id();
            let ideal = match (rally_length, ideal[id]) {
                (1, (sum, n)) if n > 0 => format!("{:+.4}", sum / n as f64),
                _ => "-".to_string(),
            };
            println!(
                "| rally {rally_length} | {} | {:+.4} | {} | {ideal} | {:+.4} |",
                action.name(),
                values[id],
                samples[id],
                exact(&observation, id)?
            );
        }
    }
    Ok(())
}
