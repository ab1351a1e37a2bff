//! `predict`: what a policy plays in one situation, with its values, regret and reasons; each
//! action priced by the game's values too where `tennis-solve values` solved them.

use super::{parse_opponent, usage_error};
use anyhow::Context;
use tennis_evaluator::advisor::{advisor_from_args, AdvisorArgs};
use tennis_sim::{BestOf, Opponent};
use tennis_solve::predictor::{
    predict as predict_situation, prediction_text, situation_state, SituationSpec,
};
use tennis_solve::GameValues;

#[derive(clap::Args)]
pub struct PredictArgs {
    #[command(flatten)]
    advisor: AdvisorArgs,
    #[command(flatten)]
    situation: SituationSpec,
    /// Read situations as JSON lines from stdin (the flags' names as keys) instead of the flags.
    #[arg(long)]
    stdin: bool,
    /// The opponent: paper (the default) or a style with a table (baseliner, net-rusher,
    /// counterpuncher, big-server): the exact values and the optimum are then the best response
    /// to it.
    #[arg(long, default_value = "paper", value_parser = parse_opponent)]
    opponent: Opponent,
    /// Print one JSON line per situation.
    #[arg(long)]
    json: bool,
}

pub fn run(args: PredictArgs) -> anyhow::Result<()> {
    let specs: Vec<SituationSpec> = if args.stdin {
        std::io::stdin()
            .lines()
            .enumerate()
            .filter(|(_, line)| line.as_ref().map_or(true, |l| !l.trim().is_empty()))
            .map(|(i, line)| {
                serde_json::from_str(&line?).with_context(|| format!("situation on line {}", i + 1))
            })
            .collect::<anyhow::Result<_>>()
            .unwrap_or_else(|e| usage_error(e))
    } else {
        vec![args.situation]
    };
    // Every situation is checked before any answer is printed.
    let situations: Vec<_> = specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            spec.situation().with_context(|| {
                if args.stdin {
                    format!("situation {}", i + 1)
                } else {
                    "situation".to_string()
                }
            })
        })
        .collect::<anyhow::Result<_>>()
        .unwrap_or_else(|e| usage_error(e));
    let skills: Vec<f64> = situations.iter().map(|(_, skill)| *skill).collect();
    let mut advisor =
        advisor_from_args(&args.advisor, 0, &skills).unwrap_or_else(|e| usage_error(e));
    // The game's values where they are solved (the paper's opponent, best of three), once a skill.
    let mut values: Vec<(f64, Option<GameValues>)> = Vec::new();
    for (i, (situation, skill)) in situations.iter().enumerate() {
        let mut prediction = predict_situation(advisor.as_mut(), situation, *skill, args.opponent)
            .with_context(|| format!("situation {}", i + 1))
            .unwrap_or_else(|e| usage_error(e));
        if args.opponent == Opponent::Paper {
            if !values.iter().any(|(s, _)| s == skill) {
                values.push((*skill, GameValues::cached(*skill, BestOf::Three).ok()));
            }
            let state = situation_state(situation, *skill, args.opponent)?;
            let priced = values.iter().find(|(s, _)| s == skill).and_then(|(_, v)| v.as_ref());
            if let Some(q) = priced.and_then(|v| v.action_values(&state)) {
                prediction.price_by_the_game(&q);
            }
        }
        if args.json {
            println!("{}", serde_json::to_string(&prediction)?);
        } else {
            println!("{}", prediction_text(&prediction));
        }
    }
    Ok(())
}
