//! `standing`: each checkpoint against playing opponents, exactly (fatigue off): its exploitability and its match-win against each style.

use super::{parse_style, usage_error};
use anyhow::Context;
use std::path::PathBuf;
use tennis_evaluator::figures::{style_map_figure, write_figures};
use tennis_evaluator::standing::{
    reference_standings, standing_table, style_map_cells, StandingRow,
};
use tennis_process::{parse_best_of, parse_skill};
use tennis_sim::{BestOf, Opponent};

#[derive(clap::Args)]
pub struct StandingArgs {
    /// Trained networks (checkpoint directories or their online.safetensors).
    #[arg(long, num_args = 0..)]
    checkpoint: Vec<PathBuf>,
    /// Opponent skills, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.7], value_parser = parse_skill)]
    skills: Vec<f64>,
    /// The fatigue the networks are shown (both players), in [0, 1].
    #[arg(long, default_value_t = 0.0, value_parser = parse_skill)]
    fatigue: f64,
    /// Sets per match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// Print one JSON line per policy and skill instead of the table.
    #[arg(long)]
    json: bool,
    /// Also draw the one checkpoint's strategy map against this style, exactly, at the first
    /// skill (SVG and PNG in --out).
    #[arg(long, value_parser = parse_style)]
    map: Option<Opponent>,
    /// The directory the strategy map is written to (with --map).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: StandingArgs) -> anyhow::Result<()> {
    let networks: Vec<(String, tennis_dqn::QNetwork)> = args
        .checkpoint
        .iter()
        .map(|path| {
            let network = tennis_dqn::checkpoint::load_playing_network(path)
                .with_context(|| format!("loading {}", path.display()))?;
            Ok((format!("dqn:{}", path.display()), network))
        })
        .collect::<anyhow::Result<_>>()
        .unwrap_or_else(|e| usage_error(e));
    if let Some(style) = args.map {
        let [(name, network)] = networks.as_slice() else {
            usage_error(anyhow::anyhow!("--map draws one checkpoint's map: give one --checkpoint"))
        };
        let Some(out) = &args.out else {
            usage_error(anyhow::anyhow!("--map writes its figure into --out DIR: give one"))
        };
        let skill = args.skills[0];
        let actions = tennis_dqn::point_game_actions(network, args.fatigue as f32);
        let cells = style_map_cells(&actions, style, skill);
        for path in write_figures(&[style_map_figure(name, style, skill, &cells)?], out)? {
            eprintln!("{}", path.display());
        }
    }
    let tables: Vec<_> = (networks.iter())
        .map(|(_, network)| tennis_dqn::playing_table(network, args.fatigue as f32, args.best_of))
        .collect();
    let mut rows = Vec::new();
    for &skill in &args.skills {
        rows.extend(reference_standings(skill, args.best_of));
        for ((name, _), table) in networks.iter().zip(&tables) {
            rows.push(StandingRow { policy: name.clone(), standing: table.standing(skill) });
        }
    }
    if args.json {
        for row in &rows {
            let line = serde_json::json!({"policy": row.policy, "standing": row.standing});
            println!("{line}");
        }
    } else {
        println!(
            "Exact standings against playing opponents (fatigue off, best of {}; match-win %):\n\n{}",
            if args.best_of == BestOf::One { 1 } else { 3 },
            standing_table(&rows)
        );
    }
    Ok(())
}
