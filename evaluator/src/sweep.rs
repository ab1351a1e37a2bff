//! The offline sweep: many matches per opponent skill, played in parallel across cores with
//! seeds derived from (sweep seed, skill, match index) so results do not depend on scheduling.

use crate::metrics::{Aggregate, Summary};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tennis_sim::{
    derive_seed, play_out, Action, BestOf, Match, MatchConfig, Opponent, Policy, RandomPolicy,
    RewardMode,
};
use tennis_solve::{read_policy, GameValue, GameValues, OptimumPolicy};
use tennis_solve::{
    OraclePolicy, PointModel, PointObjective, PointWinProbabilities, PolicyTable, PolicyValue,
    ScoringProbabilities,
};

/// The paper's sweep (0.35 to 0.55) and beyond it, where policies actually differ.
/// The evaluation seed of the sweeps (`sweep --seed`'s default): unlike every training seed, so
/// that a policy is measured on matches it was not trained on.
pub const EVALUATION_SEED: u64 = 9001;

pub const DEFAULT_SKILLS: [f64; 9] = [0.35, 0.40, 0.45, 0.50, 0.55, 0.70, 0.80, 0.90, 1.00];

/// The baseline policies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Baseline {
    /// Uniform over the valid actions.
    Random,
    /// The point optimum: the exact win-maximising policy of the fatigue-free point model at the
    /// skill played (`oracle`, its old name, still works).
    #[value(name = "point-optimum", alias = "oracle")]
    #[serde(alias = "oracle")]
    PointOptimum,
    /// The game's optimum: the best play of the game as played (fatigue on), solved once by
    /// `tennis-solve player` into the per-user cache.
    Optimum,
}

impl Baseline {
    pub fn name(self) -> &'static str {
        match self {
            Baseline::Random => "random",
            Baseline::PointOptimum => "point-optimum",
            Baseline::Optimum => "optimum",
        }
    }

    /// Whether a result's policy name is this baseline's (results written before the point
    /// optimum's rename call it `oracle`).
    pub fn names(self, policy: &str) -> bool {
        policy == self.name() || (self == Baseline::PointOptimum && policy == "oracle")
    }

    /// Reads the baseline's row in the game as played (`read_in_game`); random play, which is
    /// not deterministic, is counted only.
    pub fn read_in_game(self, row: &mut SkillResult, reading: GameReading) -> anyhow::Result<()> {
        match self {
            Baseline::Random => anyhow::bail!(
                "random play chooses at random: it is counted, not read (the reading needs a \
                 deterministic policy)"
            ),
            Baseline::PointOptimum => {
                let oracle = OraclePolicy::new(row.skill);
                read_in_game(row, reading, || {
                    let mut player = oracle.clone();
                    move |states: &[&Match]| {
                        states.iter().map(|m| player.select_action(m)).collect()
                    }
                })
            }
            Baseline::Optimum => {
                let optimum = OptimumPolicy::cached(row.skill, row.config.best_of)
                    .map_err(anyhow::Error::msg)?;
                read_in_game(row, reading, || {
                    |states: &[&Match]| states.iter().map(|m| optimum.choose(m)).collect()
                })
            }
        }
    }

    /// The policy's exact point and match probabilities with fatigue off; `None` for the game's
    /// optimum, whose value is its solve's (with fatigue), not the point model's.
    pub fn exact(self, skill: f64, best_of: BestOf) -> Option<Exact> {
        let objective = match self {
            Baseline::Random => PointObjective::UniformRandom,
            Baseline::PointOptimum => PointObjective::WinMaximising,
            Baseline::Optimum => return None,
        };
        let points = PointModel::solve(skill, objective).point_win_probabilities();
        Some(Exact { points, scoring: ScoringProbabilities::compute(&points, best_of) })
    }
}

/// A policy's exact probabilities in the fatigue-free model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exact {
    pub points: PointWinProbabilities,
    pub scoring: ScoringProbabilities,
}

/// A deterministic policy's exact match-win in the fatigue-free model (`tennis_solve::PolicyTable`),
/// beside the optimum's, for each fatigue the policy was shown (both players alike).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyExact {
    /// Oldest reading first; the one at `PolicyExact::READING` is the headline.
    pub readings: Vec<PolicyValue>,
    pub optimum_match_win: f64,
}

impl PolicyExact {
    /// The fatigue the headline value shows the policy: both players sit at the cap for most of a
    /// match.
    pub const READING: f32 = 1.0;
    /// The readings taken: where the policy sits for most of a match, near it, and fresh.
    pub const READINGS: [f32; 3] = [1.0, 0.9, 0.0];

    /// The policy's values at `skill` from its tables (one per reading).
    pub fn of(tables: &[PolicyTable], skill: f64) -> PolicyExact {
        let points =
            PointModel::solve(skill, PointObjective::WinMaximising).point_win_probabilities();
        let optimum_match_win =
            ScoringProbabilities::compute(&points, tables[0].best_of()).match_win;
        PolicyExact { readings: tables.iter().map(|t| t.value(skill)).collect(), optimum_match_win }
    }

    /// The headline reading.
    pub fn headline(&self) -> &PolicyValue {
        self.readings.iter().find(|r| r.fatigue == Self::READING).unwrap_or(&self.readings[0])
    }

    /// What the policy gives up against the optimum (probability, not percent).
    pub fn gap(&self) -> f64 {
        self.optimum_match_win - self.headline().match_win
    }
}

/// What every match of a sweep shares besides the skill.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepConfig {
    pub matches: u64,
    pub seed: u64,
    pub best_of: BestOf,
    pub reward_mode: RewardMode,
    pub fatigue: bool,
    /// The paper's opponent (the default), or a playing style: then the exact regret and values,
    /// which are the paper opponent's, are left out (`standing` has a playing opponent's).
    #[serde(default)]
    pub opponent: Opponent,
}

impl SweepConfig {
    pub fn match_config(&self, skill: f64) -> MatchConfig {
        MatchConfig {
            best_of: self.best_of,
            reward_mode: self.reward_mode,
            fatigue: self.fatigue,
            opponent: self.opponent,
            ..MatchConfig::evaluation(skill)
        }
    }

    /// Against the paper's opponent, where the oracle's point model applies.
    pub fn against_paper(&self) -> bool {
        !self.opponent.is_playing()
    }
}

/// One line of the sweep's JSON output.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkillResult {
    pub policy: String,
    pub skill: f64,
    pub config: SweepConfig,
    #[serde(flatten)]
    pub summary: Summary,
    /// The policy's exact values in the fatigue-free model, where the policy has them.
    pub exact: Option<Exact>,
    /// A deterministic policy's exact match-win over every score and rally state.
    #[serde(default)]
    pub policy_exact: Option<PolicyExact>,
    /// Its match-win in the game as played (fatigue on), read by the game's values as a control
    /// variate (`read_in_game`), where it was asked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub game_read: Option<GameValue>,
}

/// What reading a policy in the game as played asks (`sweep --read N --price M`): the matches
/// read by the game's values, and how many of the first of them have every decision priced by
/// the game's action values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GameReading {
    pub matches: u64,
    pub priced: u64,
}

impl GameReading {
    /// `read` matches read, the first `price` of them priced; a one-line error where `price` asks
    /// for more than is read, or for pricing without reading.
    pub fn of(read: Option<u64>, price: Option<u64>) -> anyhow::Result<Option<GameReading>> {
        match (read, price) {
            (None, None) => Ok(None),
            (None, Some(_)) => {
                anyhow::bail!("--price: the priced matches are read ones: add --read")
            }
            (Some(matches), price) => {
                let priced = price.unwrap_or(0);
                anyhow::ensure!(
                    priced <= matches,
                    "--price {priced}: at most the {matches} matches --read reads"
                );
                Ok(Some(GameReading { matches, priced }))
            }
        }
    }
}

/// Reads `row`'s policy in the game as played, `reading.matches` matches of the sweep's seed read
/// by the game's values at its skill (the per-user cache's: `tennis-solve values`), the decisions
/// of the first `reading.priced` of them priced by the game's action values, each worker thread
/// choosing with a chooser of its own (`chooser`). A one-line error where the values are not
/// solved or the sweep's game is not theirs (a style, fatigue off).
pub fn read_in_game<C: FnMut(&[&Match]) -> Vec<Action>>(
    row: &mut SkillResult,
    reading: GameReading,
    chooser: impl Fn() -> C + Sync,
) -> anyhow::Result<()> {
    let config = row.config;
    anyhow::ensure!(
        config.against_paper() && config.fatigue,
        "reading in the game as played: the game's values are solved against the paper's opponent \
         with fatigue on"
    );
    let values = GameValues::cached(row.skill, config.best_of).map_err(anyhow::Error::msg)?;
    let GameReading { matches, priced } = reading;
    let readings =
        read_policy(&values, config.match_config(row.skill), matches, priced, config.seed, chooser)
            .map_err(anyhow::Error::msg)?;
    row.game_read = Some(GameValue::of(&readings));
    Ok(())
}

/// Reads sweep results written as JSON lines (`sweep --json`, or `eval.jsonl`, whose lines carry
/// a result and more).
pub fn read_sweep(path: &std::path::Path) -> anyhow::Result<Vec<SkillResult>> {
    let results: Vec<SkillResult> = tennis_runlog::read_json_lines(path)?;
    anyhow::ensure!(!results.is_empty(), "{} holds no sweep results", path.display());
    Ok(results)
}

/// Plays a group of matches to the end.
pub trait MatchPlayer {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()>;
}

/// A policy per match, each match played on its own.
pub struct OneAtATime<P>(pub P);

impl<P: Policy> MatchPlayer for OneAtATime<P> {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()> {
        for state in matches {
            play_out(state, &mut self.0)?;
        }
        Ok(())
    }
}

/// Plays `config.matches` matches at `skill` in groups of `group_size`, groups in parallel; each
/// group gets its player from `make_player(seed of the group's first match)`. Match seeds depend
/// only on (sweep seed, skill, match index), never on the grouping or the threads.
pub fn evaluate_skill<M: MatchPlayer>(
    skill: f64,
    config: &SweepConfig,
    progress: &ProgressBar,
    group_size: u64,
    make_player: impl Fn(u64) -> M + Sync,
) -> anyhow::Result<Aggregate> {
    let match_config = config.match_config(skill);
    match_config.validate()?;
    let skill_key = skill.to_bits();
    let groups = config.matches.div_ceil(group_size.max(1));
    let aggregate = (0..groups)
        .into_par_iter()
        .map(|group| -> anyhow::Result<Aggregate> {
            let indices = group * group_size..((group + 1) * group_size).min(config.matches);
            let mut matches = indices
                .map(|index| {
                    Match::new(match_config, derive_seed(&[config.seed, skill_key, index]))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let first_seed = derive_seed(&[config.seed, skill_key, group * group_size]);
            make_player(derive_seed(&[first_seed, 1])).play(&mut matches)?;
            progress.inc(matches.len() as u64);
            Ok(matches
                .iter()
                .fold(Aggregate::default(), |total, m| total.merge(Aggregate::of_match(m))))
        })
        .try_reduce(Aggregate::default, |a, b| Ok(a.merge(b)))?;
    Ok(aggregate)
}

pub fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} matches ({per_sec}, eta {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

/// Runs a player over every skill in groups of `group_size` matches; `make_player(skill, seed)`
/// gives each group its player.
pub fn sweep_policy<M: MatchPlayer>(
    name: &str,
    skills: &[f64],
    config: &SweepConfig,
    group_size: u64,
    make_player: impl Fn(f64, u64) -> M + Sync,
    exact: impl Fn(f64) -> Option<Exact>,
) -> anyhow::Result<Vec<SkillResult>> {
    let progress = progress_bar(config.matches * skills.len() as u64);
    let mut results = Vec::with_capacity(skills.len());
    for &skill in skills {
        progress.set_message(format!("{name} @ {skill:.2}"));
        let aggregate =
            evaluate_skill(skill, config, &progress, group_size, |seed| make_player(skill, seed))?;
        let mut summary =
            aggregate.summary(&PointModel::solve(skill, PointObjective::WinMaximising));
        if !config.against_paper() {
            summary.regret.clear();
            summary.strategy.clear();
        }
        results.push(SkillResult {
            policy: name.to_string(),
            skill,
            config: *config,
            summary,
            exact: exact(skill).filter(|_| config.against_paper()),
            policy_exact: None,
            game_read: None,
        });
    }
    progress.finish_and_clear();
    Ok(results)
}

/// The random policy and the optimum under the sweep `config` at `skills`: what every agent is
/// shown beside.
pub fn baselines(skills: &[f64], config: &SweepConfig) -> anyhow::Result<Vec<SkillResult>> {
    let mut rows = sweep_baseline(Baseline::Random, skills, config)?;
    rows.extend(sweep_baseline(Baseline::PointOptimum, skills, config)?);
    Ok(rows)
}

/// The baselines (`baselines`) and, where `read` asks, the game's optimum beside them, every
/// deterministic one read in the game as played (`read_in_game`). Where the game's optimum or its
/// values are not solved, the rows go unread and the log says so once.
pub fn baselines_read(
    skills: &[f64],
    config: &SweepConfig,
    read: Option<GameReading>,
) -> anyhow::Result<Vec<SkillResult>> {
    let mut rows = baselines(skills, config)?;
    let Some(reading) = read else { return Ok(rows) };
    let read_all = |rows: &mut Vec<SkillResult>, baseline: Baseline| -> anyhow::Result<()> {
        for row in rows.iter_mut().filter(|r| baseline.names(&r.policy)) {
            baseline.read_in_game(row, reading)?;
        }
        Ok(())
    };
    let optimum = sweep_baseline(Baseline::Optimum, skills, config).and_then(|mut optimum| {
        read_all(&mut optimum, Baseline::Optimum)?;
        read_all(&mut rows, Baseline::PointOptimum)?;
        Ok(optimum)
    });
    match optimum {
        Ok(optimum) => rows.extend(optimum),
        Err(error) => tracing::warn!(%error, "the baselines are not read in the game as played"),
    }
    Ok(rows)
}

/// Runs a baseline over every skill, with its exact values beside.
pub fn sweep_baseline(
    baseline: Baseline,
    skills: &[f64],
    config: &SweepConfig,
) -> anyhow::Result<Vec<SkillResult>> {
    let exact = |skill| baseline.exact(skill, config.best_of);
    match baseline {
        Baseline::Random => {
            let player = |_, seed| OneAtATime(RandomPolicy::new(seed));
            sweep_policy(baseline.name(), skills, config, 1, player, exact)
        }
        Baseline::PointOptimum => {
            // The oracle solves its point model once per skill, not once per match.
            let oracles: Vec<OraclePolicy> = skills.iter().map(|&s| OraclePolicy::new(s)).collect();
            let oracle_for = |skill: f64| {
                let index = skills.iter().position(|&s| s == skill).expect("a skill of this sweep");
                oracles[index].clone()
            };
            let mut rows = sweep_policy(
                baseline.name(),
                skills,
                config,
                1,
                |skill, _| OneAtATime(oracle_for(skill)),
                exact,
            )?;
            // The optimum evaluated as any deterministic policy is: a zero gap.
            for (row, oracle) in rows.iter_mut().zip(&oracles) {
                let table =
                    PolicyTable::build(&mut oracle.clone(), config.best_of, PolicyExact::READING)?;
                row.policy_exact = Some(PolicyExact::of(&[table], row.skill));
            }
            Ok(rows)
        }
        Baseline::Optimum => {
            anyhow::ensure!(
                config.against_paper() && config.fatigue,
                "--policy optimum: the game's optimum is solved against the paper's opponent with \
                 fatigue on"
            );
            let players = (skills.iter())
                .map(|&skill| {
                    OptimumPolicy::cached(skill, config.best_of).map_err(anyhow::Error::msg)
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let player_for = |skill: f64| {
                let index = skills.iter().position(|&s| s == skill).expect("a skill of this sweep");
                OneAtATime(&players[index])
            };
            sweep_policy(baseline.name(), skills, config, 1, |skill, _| player_for(skill), exact)
        }
    }
}
