//! `demo`: one match, shot by shot.

use super::usage_error;
use anyhow::Context;
use tennis_evaluator::advisor::{advisor_from_args, AdvisorArgs};
use tennis_evaluator::demo::{demo_text, play_demo, DemoOpponent};
use tennis_evaluator::sweep::Baseline;
use tennis_process::parse_skill;
use tennis_sim::{Opponent, Stream};

#[derive(clap::Args)]
pub struct DemoArgs {
    #[command(flatten)]
    advisor: AdvisorArgs,
    /// Opponent skill in [0, 1].
    #[arg(long, default_value_t = 0.5, value_parser = parse_skill)]
    skill: f64,
    /// The match's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop after this many points.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    points: Option<u32>,
    /// The opponent: paper (the default), a playing style (baseliner, net-rusher, counterpuncher,
    /// big-server, adaptive), or a checkpoint played greedily from the opponent's seat.
    #[arg(long, default_value = "paper")]
    opponent: String,
    /// Print the transcript as one JSON document.
    #[arg(long)]
    json: bool,
}

pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let opponent = demo_opponent(&args.opponent).unwrap_or_else(|e| usage_error(e));
    let optimum = matches!(args.advisor.policy, Some(Baseline::PointOptimum | Baseline::Optimum));
    if !matches!(opponent, DemoOpponent::Paper) && optimum {
        usage_error(anyhow::anyhow!(
            "--opponent {}: the optima are the paper opponent's (give --checkpoint or \
             --policy random)",
            args.opponent
        ));
    }
    let seed = Stream::Exploration.seed(args.seed, &[]);
    let mut advisor =
        advisor_from_args(&args.advisor, seed, &[args.skill]).unwrap_or_else(|e| usage_error(e));
    let demo = play_demo(advisor.as_mut(), &opponent, args.skill, args.seed, args.points)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&demo)?);
    } else {
        print!("{}", demo_text(&demo));
    }
    Ok(())
}

/// `--opponent`: a name (paper or a style), or else a checkpoint's path.
fn demo_opponent(text: &str) -> anyhow::Result<DemoOpponent> {
    if let Ok(opponent) = text.parse::<Opponent>() {
        return Ok(match opponent {
            Opponent::Paper => DemoOpponent::Paper,
            style => DemoOpponent::Style(style),
        });
    }
    let path = std::path::Path::new(text);
    let network = tennis_dqn::checkpoint::load_playing_network(path)
        .with_context(|| format!("--opponent {text:?}: neither a style nor a checkpoint"))?;
    Ok(DemoOpponent::Network { name: format!("dqn:{}", path.display()), network })
}
