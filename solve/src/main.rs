//! tennis-solve: the command line of the game's solver. `bracket` solves the paper's game with
//! fatigue at each skill and grid under each rounding (or values the point optimum's play in it),
//! and appends one JSON line per solve (the match-win, the time, the bounds' premise checked) to
//! a results file as it goes; `player` and `values` keep a solve's player and values in the
//! per-user cache; `sample` and `read` measure players in the simulator (counted, or read by the
//! game's values); `map` and `price` show what a solve's optimum does and what fatigue costs;
//! `priced` values the learner's priced objective, solved exactly, in the game as played.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use tennis_process::{exit_bad_input, parse_best_of, parse_skill};
use tennis_sim::{Action, BestOf, Match, MatchConfig, Phase, Player, Policy as _};
use tennis_solve::priced::{priced_action_values, priced_policy};
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::OraclePolicy;
use tennis_solve::{
    cache_path, decisions, evaluate, fatigue_price, paired, point_optimum, read_policy, solve,
    values_path, Agent, Breach, FatiguePolicy, GameSpec, GameValue, GameValues, OptimumPolicy,
    Probe, Rounding, Sampled, PLAYER_SPACING, VALUES_SPACING,
};

#[derive(Parser)]
#[command(about = "The optimum of the game as played (fatigue on), as a bracket")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve at each skill and grid spacing, each rounding in turn (down: the lower bound; up:
    /// the upper; interpolate: the estimate).
    Bracket(BracketArgs),
    /// The game's optimum's shot at one state of a point, by both fatigues (a map, rows the
    /// agent's fatigue, columns the opponent's at the point's start), beside the point optimum's.
    Map(MapArgs),
    /// The game's optimum as a player: solved (the estimate's grid; read from the cache where
    /// `player` put it), then played in the simulator beside the point optimum on the same match
    /// seeds, at each skill.
    Sample(SampleArgs),
    /// Solve the game's optimum at each skill and keep it as a player in the per-user cache, where
    /// `--policy optimum` reads it (the evaluator's sweep, predict and demo).
    Player(CachedArgs),
    /// The price of fatigue the game's values imply at a point's start, by the score and both
    /// fatigues: what a unit of each player's fatigue is worth in the points reward's units.
    Price(PriceArgs),
    /// What pricing fatigue can reach: the best play of each point for its result plus a price on
    /// the fatigues it leaves (the learner's `--fatigue-price` with the point as the horizon),
    /// solved exactly at each price and valued in the game as played beside the game's optimum
    /// and the point optimum.
    Priced(PricedArgs),
    /// Solve the game's values at every point's start at each skill and keep them in the per-user
    /// cache, where the reading of a policy in the game as played (`read`, the evaluator's
    /// `judge`) takes them as its control variate.
    Values(CachedArgs),
    /// The game's optimum's player or the point optimum read in the game as played: its match-win
    /// from sampled matches, the game's values as a control variate (and by counting wins).
    Read(ReadArgs),
}

#[derive(clap::Args)]
struct ReadArgs {
    /// The opponent's skill, in [0, 1].
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    skill: f64,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// Who plays: `optimum` (the cache's player of the game's optimum) or `point-optimum`.
    #[arg(long, default_value = "optimum", value_parser = parse_policy)]
    policy: Policy,
    /// The control variate's grid: the cache's values where it is theirs, else solved.
    #[arg(long, default_value_t = VALUES_SPACING, value_parser = parse_spacing)]
    spacing: f64,
    /// Matches read.
    #[arg(long, default_value_t = 4000, value_parser = clap::value_parser!(u64).range(2..))]
    matches: u64,
    /// The seed of the match seeds.
    #[arg(long, default_value_t = 39_001)]
    seed: u64,
}

/// The game a map or a price is read from: one skill and match length, the estimate's rounding.
#[derive(clap::Args)]
struct GameArgs {
    /// The opponent's skill, in [0, 1].
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    skill: f64,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "1", value_parser = parse_best_of)]
    best_of: BestOf,
    /// The opponent's grid spacing (the estimate's, interpolated).
    #[arg(long, default_value_t = 0.025, value_parser = parse_spacing)]
    spacing: f64,
}

impl GameArgs {
    fn spec(&self) -> GameSpec {
        GameSpec::paper(self.skill, self.best_of, self.spacing)
    }
}

#[derive(clap::Args)]
struct PriceArgs {
    #[command(flatten)]
    game: GameArgs,
    /// The scores, as the points won in a row from the start.
    #[arg(long, value_delimiter = ',', default_value = "0,4,8,12,20")]
    points_won: Vec<usize>,
}

#[derive(clap::Args)]
struct PricedArgs {
    #[command(flatten)]
    game: GameArgs,
    /// The prices (`--fatigue-price`), each at least 0.
    #[arg(long, value_delimiter = ',', default_value = "0,1,2,3,4,5", value_parser = parse_price)]
    prices: Vec<f64>,
    /// Also value each priced play with the neutral rally shot wherever it lobs (what the lob
    /// adds over the neutral rally).
    #[arg(long)]
    lob_as_neutral: bool,
}

fn parse_price(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(price) if price.is_finite() && price >= 0.0 => Ok(price),
        _ => Err(format!("{text:?} is not a price (a number at least 0)")),
    }
}

/// What `player` and `values` keep in the per-user cache.
#[derive(clap::Args)]
struct CachedArgs {
    /// The opponent skills, each in [0, 1].
    #[arg(long, value_delimiter = ',', required = true, value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// Solve again where the cache already holds a solve that loads.
    #[arg(long)]
    force: bool,
}

#[derive(clap::Args)]
struct SampleArgs {
    /// The opponent skills, each in [0, 1].
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.9,1.0", value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "1", value_parser = parse_best_of)]
    best_of: BestOf,
    /// The opponent's grid spacing of the solve the player reads.
    #[arg(long, default_value_t = 0.005, value_parser = parse_spacing)]
    spacing: f64,
    /// Matches per skill for each of the two players.
    #[arg(long, default_value_t = 2_000_000)]
    matches: u64,
    /// The seed of the match seeds (the same for both players).
    #[arg(long, default_value_t = 39_001)]
    seed: u64,
    /// The JSON-lines file each skill's result is appended to.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
struct MapArgs {
    #[command(flatten)]
    game: GameArgs,
    /// The score, as the points from the start: W for one the agent won, L for one it lost
    /// (`WWWW`: the second game, the opponent serving; `WWWLLL`: deuce in the first).
    #[arg(long, default_value = "")]
    after: String,
    /// The agent's shots so far in the point (0: the serve or the return).
    #[arg(long, default_value_t = 1)]
    rally: u16,
    /// The agent at the net (from the third shot on).
    #[arg(long)]
    net: bool,
}

#[derive(clap::Args)]
struct BracketArgs {
    /// The opponent skills, each in [0, 1].
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.9,1.0", value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// The opponent's grid spacings, coarse to fine; each must divide 1.
    #[arg(long, value_delimiter = ',', default_value = "0.05", value_parser = parse_spacing)]
    spacings: Vec<f64>,
    /// The roundings of the opponent's fatigue at a point's end, each a solve.
    #[arg(long, value_delimiter = ',', default_value = "down,up,interpolate", value_parser = parse_rounding)]
    roundings: Vec<Rounding>,
    /// Whose play is valued: `optimum` (the game's best play) or `point-optimum` (the point
    /// model's best policy, played whatever the score and the fatigues).
    #[arg(long, default_value = "optimum", value_parser = parse_policy)]
    policy: Policy,
    /// The JSON-lines file each solve is appended to.
    #[arg(long)]
    out: PathBuf,
}

fn parse_spacing(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(h) if h > 0.0 && h <= 1.0 && ((1.0 / h).round() * h - 1.0).abs() < 1e-9 => Ok(h),
        _ => Err(format!("{text:?} is not a grid spacing: use a number in (0, 1] that divides 1")),
    }
}

/// The play a bracket values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
enum Policy {
    Optimum,
    PointOptimum,
}

fn parse_policy(text: &str) -> Result<Policy, String> {
    match text {
        "optimum" => Ok(Policy::Optimum),
        "point-optimum" => Ok(Policy::PointOptimum),
        other => Err(format!("policy {other:?}: use optimum or point-optimum")),
    }
}

fn parse_rounding(text: &str) -> Result<Rounding, String> {
    match text {
        "down" => Ok(Rounding::Down),
        "up" => Ok(Rounding::Up),
        "interpolate" => Ok(Rounding::Interpolate),
        other => Err(format!("rounding {other:?}: use down, up or interpolate")),
    }
}

/// One solve as the results file records it.
#[derive(serde::Serialize)]
struct Solved {
    policy: Policy,
    best_of: BestOf,
    skill: f64,
    spacing: f64,
    rounding: Rounding,
    match_win: f64,
    seconds: f64,
    threads: usize,
    point_solves: usize,
    monotone_breach: Breach,
}

fn sample(args: &SampleArgs) -> Result<(), String> {
    let mut out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&args.out)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    for &skill in &args.skills {
        let start = Instant::now();
        // The cache's player where it is this grid's and there; solved otherwise.
        let cached = (args.spacing == PLAYER_SPACING)
            .then(|| OptimumPolicy::cached(skill, args.best_of).ok())
            .flatten();
        let player = match cached {
            Some(player) => player,
            None => OptimumPolicy::new(&solve(
                &GameSpec::paper(skill, args.best_of, args.spacing),
                Rounding::Interpolate,
                |_| true,
            )),
        };
        let solve_seconds = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let paired = paired(&player, args.matches, args.seed);
        let sampled = Sampled {
            best_of: args.best_of,
            skill,
            spacing: args.spacing,
            seed: args.seed,
            estimate: player.estimate(),
            runs: player.runs(),
            solve_seconds,
            play_seconds: start.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads(),
            paired,
        };
        let line = serde_json::to_string(&sampled).expect("a sample serializes");
        println!("{line}");
        writeln!(out, "{line}").map_err(|e| format!("{}: {e}", args.out.display()))?;
    }
    Ok(())
}

fn player(args: &CachedArgs) -> Result<(), String> {
    for &skill in &args.skills {
        let path = cache_path(skill, args.best_of, PLAYER_SPACING);
        if !args.force && OptimumPolicy::cached(skill, args.best_of).is_ok() {
            println!("{}: kept (--force solves it again)", path.display());
            continue;
        }
        let start = Instant::now();
        let spec = GameSpec::paper(skill, args.best_of, PLAYER_SPACING);
        let solution = solve(&spec, Rounding::Interpolate, |_| true);
        let player = OptimumPolicy::new(&solution);
        drop(solution);
        player.save(&path)?;
        let bytes = std::fs::metadata(&path).map_err(|e| format!("{}: {e}", path.display()))?.len();
        println!(
            "{}: {:.0} MB, solved in {:.0} s on {} threads",
            path.display(),
            bytes as f64 / 1e6,
            start.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        );
    }
    Ok(())
}

fn bracket(args: &BracketArgs) -> std::io::Result<()> {
    let mut out = std::fs::OpenOptions::new().create(true).append(true).open(&args.out)?;
    for &spacing in &args.spacings {
        for &skill in &args.skills {
            for &rounding in &args.roundings {
                let spec = GameSpec::paper(skill, args.best_of, spacing);
                let start = Instant::now();
                let solution = match args.policy {
                    Policy::Optimum => solve(&spec, rounding, |_| false),
                    Policy::PointOptimum => {
                        let played = point_optimum(skill);
                        evaluate(&spec, rounding, Agent::PointPolicy(&played), |_| false)
                    }
                };
                let solved = Solved {
                    policy: args.policy,
                    best_of: args.best_of,
                    skill,
                    spacing,
                    rounding,
                    match_win: solution.match_win(),
                    seconds: start.elapsed().as_secs_f64(),
                    threads: rayon::current_num_threads(),
                    point_solves: solution.point_solves,
                    monotone_breach: solution.monotone_breach,
                };
                let line = serde_json::to_string(&solved).expect("a solve serializes");
                println!("{line}");
                writeln!(out, "{line}")?;
            }
        }
    }
    Ok(())
}

/// Two letters per action, for the map.
fn short(action: Option<Action>) -> &'static str {
    match action {
        Some(Action::ServeFlatWide) => "FW",
        Some(Action::ServeFlatT) => "FT",
        Some(Action::ServeKickBody) => "KB",
        Some(Action::ReturnAggressive) => "RA",
        Some(Action::ReturnNeutral) => "RN",
        Some(Action::ReturnBlock) => "RB",
        Some(Action::RallyAggressive) => "AG",
        Some(Action::RallyNeutral) => "NE",
        Some(Action::ApproachNet) => "AP",
        Some(Action::DefensiveLob) => "LB",
        None => "..",
    }
}

/// The chain's score after the points of `after` (W won, L lost) from the start.
fn score_after(chain: &ScoreChain, after: &str) -> Result<usize, String> {
    after.chars().try_fold(0, |s, point| {
        let [won, lost] =
            chain.successors(s).ok_or(format!("the match is over before {after:?} ends"))?;
        match point {
            'W' => Ok(won),
            'L' => Ok(lost),
            other => Err(format!("--after {after:?}: {other:?} is not W or L")),
        }
    })
}

fn map(args: &MapArgs) -> Result<(), String> {
    if args.net && args.rally < 2 {
        return Err(format!(
            "--net at rally {}: the agent reaches the net from its third shot",
            args.rally
        ));
    }
    let (spec, game) = (args.game.spec(), &args.game);
    let chain = ScoreChain::new(game.best_of);
    let s = score_after(&chain, &args.after)?;
    let [won, lost] = chain.successors(s).ok_or("the match is over there")?;
    let solution = solve(&spec, Rounding::Interpolate, |t| t == won || t == lost);
    let score = chain.score(s);
    let points = score.display_points();
    println!(
        "skill {:.2}, best of {}, after {:?}: points {}-{}, games {}-{}, sets {}-{}, the agent {}{}; \
         shot {} of the point{}",
        game.skill,
        game.best_of.sets_to_win() * 2 - 1,
        args.after,
        points[0],
        points[1],
        score.games(Player::Agent),
        score.games(Player::Opponent),
        score.sets(Player::Agent),
        score.sets(Player::Opponent),
        if score.server() == Player::Agent { "serving" } else { "receiving" },
        if score.is_pressure_point() { ", a pressure point" } else { "" },
        args.rally + 1,
        if args.net { ", the agent at the net" } else { "" },
    );
    let point_optimum = point_optimum(game.skill);
    let phase = Phase::of(args.rally, score.server() == Player::Agent);
    let fatigue_free = point_optimum(phase, score.is_pressure_point(), args.rally, args.net);
    println!("the point optimum (any fatigue): {}", fatigue_free.name());
    println!("the game's optimum, by the agent's fatigue at this shot (rows) and the opponent's at the point's start (columns):");
    let tenth = (0.1 / game.spacing).round() as usize;
    let units = spec.rules.agent_cap / 10;
    let columns: Vec<usize> = (0..spec.grid.count).step_by(tenth.max(1)).collect();
    print!("      ");
    for &j in &columns {
        print!(" {:>4.2}", spec.grid.value(j));
    }
    println!();
    let maps: Vec<_> =
        columns.iter().map(|&j| decisions(&solution, Agent::Optimum, s, j)).collect();
    for row in 0..=10 {
        let i = row * units;
        print!("  {:>4.2}", i as f64 * spec.rules.agent_unit);
        for m in &maps {
            print!("   {}", short(m.action(args.rally, args.net, i)));
        }
        println!();
    }
    println!("FW FT KB: serves (flat wide, flat T, kick body); RA RN RB: returns (aggressive, neutral, block); AG NE AP LB: rally (aggressive, neutral, approach the net, defensive lob); ..: no point reaches it");
    Ok(())
}

fn price(args: &PriceArgs) -> Result<(), String> {
    let (spec, game) = (args.game.spec(), &args.game);
    let chain = ScoreChain::new(game.best_of);
    let scores: Vec<usize> = args.points_won.iter().map(|&n| chain.after_points_won(n)).collect();
    if let Some(n) =
        args.points_won.iter().zip(&scores).find(|(_, &s)| chain.successors(s).is_none())
    {
        return Err(format!("--points-won {}: the match is over by then", n.0));
    }
    let needed = |t: usize| {
        scores.iter().any(|&s| s == t || chain.successors(s).is_some_and(|n| n.contains(&t)))
    };
    let solution = solve(&spec, Rounding::Interpolate, needed);
    println!(
        "skill {:.2}, best of {}, grid {}: the price of a unit of fatigue in the points reward's units",
        game.skill,
        game.best_of.sets_to_win() * 2 - 1,
        game.spacing
    );
    println!();
    println!("| points won | agent fatigue | opponent fatigue | match-win % | the point's worth (points) | opponent's fatigue, to the agent | the agent's, against it |");
    println!("|---|---|---|---|---|---|---|");
    let pairs = [
        (0.0, 0.0),
        (0.2, 0.2),
        (0.4, 0.4),
        (0.6, 0.6),
        (0.8, 0.8),
        (0.9, 0.9),
        (0.5, 0.8),
        (0.8, 0.5),
    ];
    for (&n, &s) in args.points_won.iter().zip(&scores) {
        for (agent, opponent) in pairs {
            let i = (agent / spec.rules.agent_unit).round() as usize;
            let j = (opponent / spec.grid.spacing).round() as usize;
            let p = fatigue_price(&solution, s, j, i).ok_or("a table was let go")?;
            println!(
                "| {n} | {agent:.1} | {opponent:.1} | {:.3} | {:.3} | {:.2} | {:.2} |",
                100.0 * p.value,
                100.0 * p.point,
                p.opponent(),
                p.agent()
            );
        }
    }
    Ok(())
}

/// The first rally shot of the match's first point over the fatigue plane (0, 0.1, ..., 1 both
/// ways): the share of the cells any point reaches where `choose` approaches, plays neutral and
/// lobs, in percent.
fn first_rally_shares(spec: &GameSpec, choose: impl Fn(usize, usize) -> Option<Action>) -> String {
    let mut counts = [0usize; 3];
    for step in 0..=10 {
        for column in 0..=10 {
            let i = (f64::from(step) / 10.0 / spec.rules.agent_unit).round() as usize;
            let j = (f64::from(column) / 10.0 / spec.grid.spacing).round() as usize;
            let shown = [Action::ApproachNet, Action::RallyNeutral, Action::DefensiveLob];
            if let Some(k) = choose(j, i).and_then(|a| shown.iter().position(|&s| s == a)) {
                counts[k] += 1;
            }
        }
    }
    let total = counts.iter().sum::<usize>().max(1) as f64;
    let share = |k: usize| 100.0 * counts[k] as f64 / total;
    format!("{:.0} / {:.0} / {:.0}", share(0), share(1), share(2))
}

fn priced(args: &PricedArgs) -> Result<(), String> {
    let (spec, game) = (args.game.spec(), &args.game);
    let started = Instant::now();
    let keep_first =
        |t: usize| ScoreChain::new(game.best_of).successors(0).is_some_and(|n| n.contains(&t));
    let optimum = solve(&spec, Rounding::Interpolate, keep_first);
    let optimum_seconds = started.elapsed().as_secs_f64();
    let rule = point_optimum(game.skill);
    let point = evaluate(&spec, Rounding::Interpolate, Agent::PointPolicy(&rule), |_| false);
    println!(
        "skill {:.2}, best of {}, grid {} (the estimate's rounding): the priced point optimum in the game as played",
        game.skill,
        game.best_of.sets_to_win() * 2 - 1,
        game.spacing
    );
    println!();
    println!("| play | match-win % | short of the game's optimum (points) | above the point optimum (points) | first rally shot, 0-0: approach / neutral / lob % of the fatigue plane | seconds (2 threads) |");
    println!("|---|---|---|---|---|---|");
    let row = |name: &str, win: f64, shares: String, seconds: f64| {
        println!(
            "| {name} | {:.3} | {:+.3} | {:+.3} | {shares} | {seconds:.0} |",
            100.0 * win,
            100.0 * (optimum.match_win() - win),
            100.0 * (win - point.match_win())
        );
    };
    let first = |j: usize, i: usize| decisions(&optimum, Agent::Optimum, 0, j).action(1, false, i);
    row(
        "the game's optimum",
        optimum.match_win(),
        first_rally_shares(&spec, first),
        optimum_seconds,
    );
    let point_first = |_: usize, _: usize| Some(rule(Phase::Rally, false, 1, false));
    row("the point optimum", point.match_win(), first_rally_shares(&spec, point_first), 0.0);
    let mut margins = Vec::new();
    // A decided policy valued in the game as played, its row timed from `started` (its solve included).
    let played_row = |label: &str, policy: &FatiguePolicy, started: Instant| {
        let played = evaluate(&spec, Rounding::Interpolate, Agent::Decided(policy), |_| false);
        let first = |j: usize, i: usize| policy.decisions[0][1][j].action(1, false, i);
        let shares = first_rally_shares(&spec, first);
        row(label, played.match_win(), shares, started.elapsed().as_secs_f64());
    };
    for &price in &args.prices {
        margins.push(priced_margins(&spec, price));
        let started = Instant::now();
        let policy = priced_policy(&spec, price);
        played_row(&format!("priced at {price}"), &policy, started);
        if args.lob_as_neutral {
            let policy = policy.replaced(Action::DefensiveLob, Action::RallyNeutral);
            played_row(&format!("priced at {price}, neutral for the lob"), &policy, Instant::now());
        }
    }
    println!();
    println!("The priced values a learner must tell apart at the first rally shot of a normal point it serves (the shaped values, `E[±1 + P F(end)] - P F(now)`), less the approach's:");
    println!();
    println!("| price | agent fatigue | opponent fatigue at the point's start | aggressive | neutral | lob | best |");
    println!("|---|---|---|---|---|---|---|");
    for (price, rows) in args.prices.iter().zip(margins) {
        for row in rows {
            println!("| {price} | {row} |");
        }
    }
    Ok(())
}

/// The priced rally shots' values less the approach's at the first rally shot, at a few pairs of
/// fatigues: rows of a table.
fn priced_margins(spec: &GameSpec, price: f64) -> Vec<String> {
    let pairs = [(0.0, 0.0), (0.2, 0.2), (0.5, 0.5), (0.8, 0.8), (0.3, 0.1), (0.1, 0.3)];
    let mut rows = Vec::new();
    for (agent, opponent) in pairs {
        let j = (opponent / spec.grid.spacing).round() as usize;
        // The agent's fatigue at the shot: its serve's cost after the point's start.
        let serve = spec.rules.agent_steps[Action::ServeFlatWide.id()];
        let at_shot = (agent / spec.rules.agent_unit).round() as usize + serve;
        let mut probe = Probe { rally: 1, net: false, agent: at_shot, values: Vec::new() };
        priced_action_values(spec, price, j, &mut probe);
        let value = |a: Action| probe.values.iter().find(|(b, _)| *b == a).map(|(_, v)| *v);
        let Some(approach) = value(Action::ApproachNet) else { continue };
        let margin = |a: Action| value(a).map_or("-".into(), |v| format!("{:+.4}", v - approach));
        let best = (probe.values.iter().copied())
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .map_or("-", |(a, _)| a.name());
        rows.push(format!(
            "{agent:.1} | {opponent:.1} | {} | {} | {} | {best}",
            margin(Action::RallyAggressive),
            margin(Action::RallyNeutral),
            margin(Action::DefensiveLob)
        ));
    }
    rows
}

fn values(args: &CachedArgs) -> Result<(), String> {
    for &skill in &args.skills {
        let path = values_path(skill, args.best_of, VALUES_SPACING);
        if !args.force && GameValues::cached(skill, args.best_of).is_ok() {
            println!("{}: kept (--force solves them again)", path.display());
            continue;
        }
        let start = Instant::now();
        GameValues::solved(skill, args.best_of, VALUES_SPACING).save(&path)?;
        let bytes = std::fs::metadata(&path).map_err(|e| format!("{}: {e}", path.display()))?.len();
        println!(
            "{}: {:.0} MB, solved in {:.0} s on {} threads",
            path.display(),
            bytes as f64 / 1e6,
            start.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        );
    }
    Ok(())
}

/// One reading as `read` prints it.
#[derive(serde::Serialize)]
struct Read {
    policy: Policy,
    best_of: BestOf,
    skill: f64,
    spacing: f64,
    seed: u64,
    /// The values' match-win from the start.
    values_start: f64,
    read: GameValue,
    values_seconds: f64,
    read_seconds: f64,
    threads: usize,
}

fn read(args: &ReadArgs) -> Result<(), String> {
    let start = Instant::now();
    let values = if args.spacing == VALUES_SPACING {
        GameValues::cached(args.skill, args.best_of)?
    } else {
        GameValues::solved(args.skill, args.best_of, args.spacing)
    };
    let values_seconds = start.elapsed().as_secs_f64();
    let optimum = match args.policy {
        Policy::Optimum => Some(OptimumPolicy::cached(args.skill, args.best_of)?),
        Policy::PointOptimum => None,
    };
    let point_optimum = OraclePolicy::new(args.skill);
    let config = MatchConfig { best_of: args.best_of, ..MatchConfig::evaluation(args.skill) };
    let start = Instant::now();
    let optimum = optimum.as_ref();
    let readings = read_policy(&values, config, args.matches, 0, args.seed, || {
        let mut player = point_optimum.clone();
        move |states: &[&Match]| -> Vec<Action> {
            match optimum {
                Some(o) => states.iter().map(|m| o.choose(m)).collect(),
                None => states.iter().map(|m| player.select_action(m)).collect(),
            }
        }
    })?;
    let read = Read {
        policy: args.policy,
        best_of: args.best_of,
        skill: args.skill,
        spacing: args.spacing,
        seed: args.seed,
        values_start: values.start(),
        read: GameValue::of(&readings),
        values_seconds,
        read_seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    };
    println!("{}", serde_json::to_string(&read).expect("a reading serializes"));
    Ok(())
}

fn main() {
    match Cli::parse().command {
        Command::Bracket(args) => {
            if let Err(error) = bracket(&args) {
                exit_bad_input(format!("{}: {error}", args.out.display()));
            }
        }
        Command::Sample(args) => {
            if let Err(error) = sample(&args) {
                exit_bad_input(error);
            }
        }
        Command::Player(args) => {
            if let Err(error) = player(&args) {
                exit_bad_input(error);
            }
        }
        Command::Map(args) => {
            if let Err(error) = map(&args) {
                exit_bad_input(error);
            }
        }
        Command::Price(args) => {
            if let Err(error) = price(&args) {
                exit_bad_input(error);
            }
        }
        Command::Priced(args) => {
            if let Err(error) = priced(&args) {
                exit_bad_input(error);
            }
        }
        Command::Values(args) => {
            if let Err(error) = values(&args) {
                exit_bad_input(error);
            }
        }
        Command::Read(args) => {
            if let Err(error) = read(&args) {
                exit_bad_input(error);
            }
        }
    }
}
