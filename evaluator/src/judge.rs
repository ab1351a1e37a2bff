//! Judging a checkpoint against a protocol's targets. At each target's skill the network, the
//! game's optimum (the solved player, fatigue on: `tennis_solve::OptimumPolicy`) and the point
//! optimum play the same matches (the sweep's match seeds), and the network's shortfall is the
//! paired mean of the optimum's match-win less the network's, with its 95% interval. A protocol
//! reads each match one of two ways (`ReadBy`): by counting wins (on the same seeds the players
//! share their luck, so the difference is resolved better than either rate, to about +-0.2
//! points in 200,000 matches), or by the game's values as a control variate
//! (`tennis_solve::game_value`: every point's outcomes weighed exactly, to a few hundredths of a
//! point in a few thousand matches). A target
//! is met where the shortfall is at most its tolerance; the verdict is met where every one is.
//! `tennis-evaluator judge` prints the rows and the verdict and appends them as a JSON line;
//! `tennis-evaluator judge --table` gathers such lines into a protocol's table, each tally with
//! its Wilson interval.

use crate::metrics::wilson_interval;
use crate::sweep::{MatchPlayer, OneAtATime};
use crate::trained::{TabularPolicy, Trained, TrainedPolicy};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tennis_sim::{derive_seed, BestOf, Match, MatchConfig, Policy, RandomPolicy};
pub use tennis_solve::Mean as Difference;
use tennis_solve::OraclePolicy;
use tennis_solve::{
    cache_root, match_seed, paired_difference, read_policy, GameValue, GameValues, Mean,
    OptimumPolicy, Reading, PLAYER_SPACING, VALUES_SPACING,
};

/// Matches played together by the network (one forward pass per step for all of them).
const GROUP: u64 = 64;

/// The last part of the seed of random play's shots in a group of matches.
const RANDOM_STREAM: u64 = 0x72616e64;

/// One skill's target: the most points of match-win the network may fall short of the game's
/// optimum there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub skill: f64,
    pub tolerance_points: f64,
}

/// A protocol's targets and the evaluation seed its matches are drawn from (one constant, unlike
/// every training seed of the protocol).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Targets {
    pub name: &'static str,
    pub targets: &'static [Target],
    pub evaluation_seed: u64,
    /// Paired matches per skill.
    pub matches: u64,
    /// The most seconds of training a run may take (its main job's on two cores).
    pub max_training_seconds: f64,
    /// How each match is read.
    pub read_by: ReadBy,
}

/// How a protocol reads a player's match-win from its matches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReadBy {
    /// Counting the matches won.
    Count,
    /// The game's values as a control variate (`tennis_solve::read_matches`), read from the
    /// per-user cache (`tennis-solve values`).
    ControlVariate,
}

/// Issue "Pacing a match": within 0.10 points of the game's optimum at 0.90, within 0.15 at 0.70
/// and at 1.00, best of three (`docs/results/pacing-protocol.md`).
pub const PACING: Targets = Targets {
    name: "pacing",
    targets: &[
        Target { skill: 0.7, tolerance_points: 0.15 },
        Target { skill: 0.9, tolerance_points: 0.10 },
        Target { skill: 1.0, tolerance_points: 0.15 },
    ],
    evaluation_seed: 4141,
    matches: 200_000,
    max_training_seconds: 300.0,
    read_by: ReadBy::Count,
};

/// The pacing protocol's targets with each match read by the game's values, on an evaluation
/// seed no run has used (6262): the judging of a second version of the protocol, which
/// `docs/results/pacing-protocol.md` declares before its runs where a recipe earns one, and of the
/// screens from seed 813 on (on their own seed, 801801).
pub const PACING_2: Targets = Targets {
    name: "pacing-2",
    evaluation_seed: 6262,
    matches: 4_000,
    read_by: ReadBy::ControlVariate,
    ..PACING
};

impl Targets {
    pub const ALL: [Targets; 2] = [PACING, PACING_2];

    pub fn named(name: &str) -> Result<Targets, String> {
        Targets::ALL.into_iter().find(|t| t.name == name).ok_or_else(|| {
            let names: Vec<&str> = Targets::ALL.iter().map(|t| t.name).collect();
            format!("no targets named {name:?}: {}", names.join(", "))
        })
    }
}

/// A rate over matches: wins, the rate and its 95% Wilson interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    pub wins: u64,
    pub rate: f64,
    pub ci95: (f64, f64),
}

impl Rate {
    fn of(wins: u64, matches: u64) -> Rate {
        Rate { wins, rate: wins as f64 / matches as f64, ci95: wilson_interval(wins, matches) }
    }
}

/// One skill judged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Judged {
    pub skill: f64,
    pub matches: u64,
    pub network: Rate,
    pub optimum: Rate,
    pub point_optimum: Rate,
    /// Random play on the same matches (uniform over the valid shots).
    pub random: Rate,
    /// The solve's estimate of the game's optimum's match-win (its grid, interpolated).
    pub optimum_estimate: f64,
    /// The optimum's match-win less the network's, per match (a rate; x100 for points): wins
    /// counted, or read (`read`).
    pub shortfall: Difference,
    /// The point optimum's less the network's.
    pub point_shortfall: Difference,
    pub tolerance_points: f64,
    pub met: bool,
    /// The match-wins read by control variate, where the protocol reads them so (the rates above
    /// are then the same matches' counted wins).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub read: Option<Read>,
}

/// One skill's match-wins read by control variate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Read {
    pub network: Mean,
    pub optimum: Mean,
    pub point_optimum: Mean,
    /// The most the readings' dropped continuations can move the network's (a rate).
    pub dropped: f64,
}

impl Judged {
    /// The network's match-win: read where it was, else counted.
    pub fn network_rate(&self) -> f64 {
        self.read.map_or(self.network.rate, |r| r.network.mean)
    }
}

/// A checkpoint judged at every target of a protocol: what `judge --json` appends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    pub targets: String,
    pub policy: String,
    pub seed: u64,
    pub best_of: BestOf,
    pub rows: Vec<Judged>,
    /// The run's training seconds where given, and whether they are within the protocol's
    /// limit (`None`: not given, not judged).
    pub training_seconds: Option<f64>,
    pub in_time: Option<bool>,
    /// Every target met, and the training in time where its seconds are given.
    pub met: bool,
    /// Free labels the protocol's command adds (the training seed, the recipe, its training
    /// seconds); the judge itself leaves them empty.
    #[serde(default)]
    pub labels: std::collections::BTreeMap<String, String>,
}

/// Which of one skill's matches the references won (the game's optimum, the point optimum, random
/// play), a bit a match in words of 64: the same for every network judged on those matches, so
/// kept in the per-user cache once played (`References::cached`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct References {
    format: u32,
    matches: u64,
    optimum: Vec<u64>,
    point_optimum: Vec<u64>,
    random: Vec<u64>,
}

/// Bumped whenever the references' file changes meaning.
const REFERENCES_FORMAT: u32 = 1;

fn won(bits: &[u64], index: u64) -> bool {
    bits[(index / 64) as usize] >> (index % 64) & 1 == 1
}

fn set_bits(wins: impl Iterator<Item = bool>, bits: &mut Vec<u64>) {
    for (k, won) in wins.enumerate() {
        if k % 64 == 0 {
            bits.push(0);
        }
        *bits.last_mut().expect("a word") |= u64::from(won) << (k % 64);
    }
}

/// The matches of `indices` at `config`, each on its seed from the evaluation seed.
fn fresh_matches(
    config: MatchConfig,
    seed: u64,
    indices: std::ops::Range<u64>,
) -> anyhow::Result<Vec<Match>> {
    Ok(indices
        .map(|index| Match::new(config, match_seed(seed, config.skill, index)))
        .collect::<Result<_, _>>()?)
}

fn outcomes(matches: &[Match]) -> impl Iterator<Item = bool> + '_ {
    matches.iter().map(|m| m.stats().agent_won())
}

/// Random play's wins on the matches of `indices`, its shots seeded by `group`.
fn random_wins(
    config: MatchConfig,
    seed: u64,
    group: u64,
    indices: std::ops::Range<u64>,
) -> anyhow::Result<Vec<bool>> {
    let mut matches = fresh_matches(config, seed, indices)?;
    let random_seed = derive_seed(&[seed, config.skill.to_bits(), group, RANDOM_STREAM]);
    OneAtATime(RandomPolicy::new(random_seed)).play(&mut matches)?;
    Ok(outcomes(&matches).collect())
}

impl References {
    /// Plays them: each reference on the match seeds of evaluation seed `seed`, in groups of
    /// `GROUP` (random play's shots seeded by the group).
    fn play(
        optimum: &OptimumPolicy,
        config: MatchConfig,
        matches: u64,
        seed: u64,
    ) -> anyhow::Result<References> {
        let point_optimum = OraclePolicy::new(config.skill);
        let groups = (0..matches.div_ceil(GROUP))
            .into_par_iter()
            .map(|group| -> anyhow::Result<[Vec<bool>; 3]> {
                let indices = group * GROUP..((group + 1) * GROUP).min(matches);
                let fresh = || fresh_matches(config, seed, indices.clone());
                let (mut by_optimum, mut by_point_optimum) = (fresh()?, fresh()?);
                OneAtATime(optimum).play(&mut by_optimum)?;
                OneAtATime(point_optimum.clone()).play(&mut by_point_optimum)?;
                let by_random = random_wins(config, seed, group, indices)?;
                Ok([
                    outcomes(&by_optimum).collect(),
                    outcomes(&by_point_optimum).collect(),
                    by_random,
                ])
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut references = References {
            format: REFERENCES_FORMAT,
            matches,
            optimum: Vec::new(),
            point_optimum: Vec::new(),
            random: Vec::new(),
        };
        let column = |k: usize| groups.iter().flat_map(move |g| g[k].iter().copied());
        set_bits(column(0), &mut references.optimum);
        set_bits(column(1), &mut references.point_optimum);
        set_bits(column(2), &mut references.random);
        Ok(references)
    }
}

/// The references read by control variate on one skill's matches: the game's optimum's and the
/// point optimum's readings, random play's wins counted (a bit a match).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct ReadReferences {
    format: u32,
    matches: u64,
    optimum: Vec<Reading>,
    point_optimum: Vec<Reading>,
    random: Vec<u64>,
}

impl ReadReferences {
    fn play(
        optimum: &OptimumPolicy,
        values: &GameValues,
        config: MatchConfig,
        matches: u64,
        seed: u64,
    ) -> anyhow::Result<ReadReferences> {
        let point_optimum = OraclePolicy::new(config.skill);
        let by_optimum = read_policy(values, config, matches, 0, seed, || {
            |states: &[&Match]| states.iter().map(|m| optimum.choose(m)).collect()
        })
        .map_err(anyhow::Error::msg)?;
        let by_point_optimum = read_policy(values, config, matches, 0, seed, || {
            let mut player = point_optimum.clone();
            move |states: &[&Match]| states.iter().map(|m| player.select_action(m)).collect()
        })
        .map_err(anyhow::Error::msg)?;
        let random = (0..matches.div_ceil(GROUP))
            .into_par_iter()
            .map(|group| {
                random_wins(config, seed, group, group * GROUP..((group + 1) * GROUP).min(matches))
            })
            .collect::<anyhow::Result<Vec<_>>>()?
            .concat();
        let mut references = ReadReferences {
            format: REFERENCES_FORMAT,
            matches,
            optimum: by_optimum,
            point_optimum: by_point_optimum,
            random: Vec::new(),
        };
        set_bits(random.into_iter(), &mut references.random);
        Ok(references)
    }
}

/// A skill's references, kept in the per-user cache once played: the same for every network
/// judged on those matches.
trait Kept: Sized + Serialize + serde::de::DeserializeOwned {
    /// Whether a file read back holds `matches` matches of this format.
    fn fits(&self, matches: u64) -> bool;

    /// Read from `file` where an earlier judging left it, else made by `make` and left there
    /// (nothing is kept where `file` is `None` or cannot be written).
    fn cached(
        file: Option<std::path::PathBuf>,
        matches: u64,
        make: impl FnOnce() -> anyhow::Result<Self>,
    ) -> anyhow::Result<Self> {
        let kept = file.as_ref().and_then(|f| std::fs::read(f).ok()).and_then(|bytes| {
            serde_json::from_slice::<Self>(&bytes).ok().filter(|r| r.fits(matches))
        });
        if let Some(references) = kept {
            return Ok(references);
        }
        let references = make()?;
        if let Some(file) = file {
            let staging = file.with_extension("partial");
            let written =
                file.parent().map(std::fs::create_dir_all).transpose().ok().and_then(|_| {
                    std::fs::write(&staging, serde_json::to_vec(&references).ok()?).ok()?;
                    std::fs::rename(&staging, &file).ok()
                });
            if written.is_none() {
                tracing::warn!(file = %file.display(), "the references could not be kept");
            }
        }
        Ok(references)
    }
}

impl Kept for References {
    fn fits(&self, matches: u64) -> bool {
        self.format == REFERENCES_FORMAT
            && self.matches == matches
            && self.optimum.len() as u64 == matches.div_ceil(64)
    }
}

impl Kept for ReadReferences {
    fn fits(&self, matches: u64) -> bool {
        self.format == REFERENCES_FORMAT
            && self.matches == matches
            && self.optimum.len() as u64 == matches
            && self.point_optimum.len() as u64 == matches
    }
}

/// The references' file for one skill's matches in the cache directory `cache`.
fn references_file(
    cache: Option<&Path>,
    config: MatchConfig,
    matches: u64,
    seed: u64,
    read_by: ReadBy,
) -> Option<std::path::PathBuf> {
    let sets = config.best_of.sets_to_win() * 2 - 1;
    let read = match read_by {
        ReadBy::Count => String::new(),
        ReadBy::ControlVariate => format!("-read-values-{VALUES_SPACING}"),
    };
    cache.map(|dir| {
        dir.join(format!(
            "best-of-{sets}-skill-{:.4}-spacing-{PLAYER_SPACING}{read}-seed-{seed}-matches-{matches}-v{REFERENCES_FORMAT}.json",
            config.skill
        ))
    })
}

fn difference(differences: impl Iterator<Item = i64> + Clone) -> Difference {
    Mean::of(differences.map(|d| d as f64))
}

/// What one skill is judged against: the game's optimum's player and, where the protocol reads
/// by control variate, the game's values.
pub struct Yardstick {
    pub optimum: OptimumPolicy,
    pub values: Option<GameValues>,
}

/// Plays `matches` matches at `target.skill` with the network and sets them beside the
/// references' (the game's optimum, the point optimum, random play), each on the match seeds of
/// evaluation seed `seed`; the references are read from `cache` where they were played before.
fn judge_skill(
    network: &dyn Trained,
    yardstick: &Yardstick,
    target: Target,
    matches: u64,
    seed: u64,
    cache: Option<&Path>,
) -> anyhow::Result<Judged> {
    let optimum = &yardstick.optimum;
    let config =
        MatchConfig { best_of: optimum.best_of(), ..MatchConfig::evaluation(target.skill) };
    let count = |wins: &mut dyn Iterator<Item = bool>| {
        Rate::of(wins.filter(|&w| w).count() as u64, matches)
    };
    let bits =
        |bits: &[u64]| Rate::of((0..matches).filter(|&i| won(bits, i)).count() as u64, matches);
    let mut judged = match &yardstick.values {
        None => {
            let file = references_file(cache, config, matches, seed, ReadBy::Count);
            let references = References::cached(file, matches, || {
                References::play(optimum, config, matches, seed)
            })?;
            let by_network: Vec<bool> = (0..matches.div_ceil(GROUP))
                .into_par_iter()
                .map(|group| -> anyhow::Result<Vec<bool>> {
                    let indices = group * GROUP..((group + 1) * GROUP).min(matches);
                    let mut played = fresh_matches(config, seed, indices)?;
                    network.player().play(&mut played)?;
                    Ok(outcomes(&played).collect())
                })
                .collect::<anyhow::Result<Vec<_>>>()?
                .concat();
            let against = |bits: &[u64]| -> Difference {
                difference(
                    (0..matches)
                        .map(|i| i64::from(won(bits, i)) - i64::from(by_network[i as usize])),
                )
            };
            Judged {
                skill: target.skill,
                matches,
                network: count(&mut by_network.iter().copied()),
                optimum: bits(&references.optimum),
                point_optimum: bits(&references.point_optimum),
                random: bits(&references.random),
                optimum_estimate: optimum.estimate(),
                shortfall: against(&references.optimum),
                point_shortfall: against(&references.point_optimum),
                tolerance_points: target.tolerance_points,
                met: false,
                read: None,
            }
        }
        Some(values) => {
            let file = references_file(cache, config, matches, seed, ReadBy::ControlVariate);
            let references = ReadReferences::cached(file, matches, || {
                ReadReferences::play(optimum, values, config, matches, seed)
            })?;
            let by_network = read_policy(values, config, matches, 0, seed, || network.chooser())
                .map_err(anyhow::Error::msg)?;
            let value = |r: &[Reading]| GameValue::of(r).value;
            Judged {
                skill: target.skill,
                matches,
                network: count(&mut by_network.iter().map(|r| r.won)),
                optimum: count(&mut references.optimum.iter().map(|r| r.won)),
                point_optimum: count(&mut references.point_optimum.iter().map(|r| r.won)),
                random: bits(&references.random),
                optimum_estimate: optimum.estimate(),
                shortfall: paired_difference(&references.optimum, &by_network),
                point_shortfall: paired_difference(&references.point_optimum, &by_network),
                tolerance_points: target.tolerance_points,
                met: false,
                read: Some(Read {
                    network: value(&by_network),
                    optimum: value(&references.optimum),
                    point_optimum: value(&references.point_optimum),
                    dropped: GameValue::of(&by_network).dropped,
                }),
            }
        }
    };
    judged.met = 100.0 * judged.shortfall.mean <= target.tolerance_points;
    Ok(judged)
}

/// Which of a run's learners a checkpoint is judged by.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Learner {
    /// The network it plays with.
    #[default]
    Network,
    /// The tabular learner trained beside it on the same batches (`--tabular-bins`).
    Tabular,
}

impl Learner {
    /// This learner of the checkpoint at `checkpoint` (a directory, or one of its files).
    pub fn load(self, checkpoint: &Path) -> anyhow::Result<Box<dyn Trained>> {
        Ok(match self {
            Learner::Network => Box::new(TrainedPolicy::load(checkpoint)?),
            Learner::Tabular => Box::new(TabularPolicy::load(checkpoint)?),
        })
    }
}

/// Judges a checkpoint's learner (`Learner::load`) against `targets`, those of the protocol `name`, read
/// as `read_by` says (the game's optimum and its values read from the per-user cache, where
/// `tennis-solve player` and `tennis-solve values` keep them).
pub fn judge(
    policy: &dyn Trained,
    name: &str,
    targets: &[Target],
    best_of: BestOf,
    read_by: ReadBy,
    matches: u64,
    seed: u64,
) -> anyhow::Result<Verdict> {
    let yardsticks = (targets.iter())
        .map(|t| -> Result<Yardstick, String> {
            Ok(Yardstick {
                optimum: OptimumPolicy::cached(t.skill, best_of)?,
                values: match read_by {
                    ReadBy::Count => None,
                    ReadBy::ControlVariate => Some(GameValues::cached(t.skill, best_of)?),
                },
            })
        })
        .collect::<Result<Vec<_>, String>>()
        .map_err(anyhow::Error::msg)?;
    let references = cache_root().join("judge");
    judge_policy(policy, &yardsticks, name, targets, matches, seed, Some(&references))
}

/// `network` judged against `targets`, one yardstick per target (of one match length; read by
/// control variate where it holds the game's values); the references' readings kept in and read
/// from `references` where given (the per-user cache's `judge/` for the cached players: they
/// must be the players the files were played by).
pub fn judge_policy(
    network: &dyn Trained,
    yardsticks: &[Yardstick],
    name: &str,
    targets: &[Target],
    matches: u64,
    seed: u64,
    references: Option<&Path>,
) -> anyhow::Result<Verdict> {
    anyhow::ensure!(yardsticks.len() == targets.len(), "one yardstick per target");
    let best_of = yardsticks.first().map_or(BestOf::Three, |y| y.optimum.best_of());
    for (yardstick, target) in yardsticks.iter().zip(targets) {
        let optimum = &yardstick.optimum;
        anyhow::ensure!(
            optimum.skill() == target.skill && optimum.best_of() == best_of,
            "the game's optimum at skill {:.2} for the target at {:.2}",
            optimum.skill(),
            target.skill
        );
        if let Some(values) = &yardstick.values {
            anyhow::ensure!(
                values.skill() == target.skill && values.best_of() == best_of,
                "the game's values at skill {:.2} for the target at {:.2}",
                values.skill(),
                target.skill
            );
        }
    }
    tch::set_num_threads(1);
    let rows = (targets.iter().zip(yardsticks))
        .map(|(&target, yardstick)| {
            judge_skill(network, yardstick, target, matches, seed, references)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Verdict {
        targets: name.to_string(),
        policy: network.name().to_string(),
        seed,
        best_of,
        met: rows.iter().all(|r| r.met),
        rows,
        training_seconds: None,
        in_time: None,
        labels: Default::default(),
    })
}

impl Verdict {
    /// The verdict with the run's training time judged too.
    pub fn timed(mut self, seconds: f64, limit: f64) -> Verdict {
        let in_time = seconds <= limit;
        (self.training_seconds, self.in_time) = (Some(seconds), Some(in_time));
        self.met &= in_time;
        self
    }
}

fn points(x: f64) -> String {
    format!("{:+.3}", 100.0 * x)
}

fn percent(rate: &Rate) -> String {
    format!("{:.3} ({:.3}–{:.3})", 100.0 * rate.rate, 100.0 * rate.ci95.0, 100.0 * rate.ci95.1)
}

/// A player's match-win: read (with the wins counted on the same matches beside it) or counted.
fn match_win(rate: &Rate, read: Option<Mean>) -> String {
    match read {
        Some(m) => format!(
            "{:.3} ± {:.3} read ({:.2} won)",
            100.0 * m.mean,
            100.0 * m.half_width,
            100.0 * rate.rate
        ),
        None => percent(rate),
    }
}

impl Verdict {
    /// The rows as a markdown table and the verdict under it.
    pub fn markdown(&self) -> String {
        let mut text = format!(
            "| {} | skill | matches | network % (95% CI) | game's optimum, sampled % | its estimate % \
             | point optimum, sampled % | random play % | short of the game's optimum (points, 95%) | short of \
             the point optimum (points, 95%) | tolerance | met |\n|---|---|---|---|---|---|---|---\
             |---|---|---|---|\n",
            self.policy
        );
        for r in &self.rows {
            text.push_str(&format!(
                "| | {:.2} | {} | {} | {} | {:.3} | {} | {} | {} ± {:.3} | {} ± {:.3} | {:.2} | {} |\n",
                r.skill,
                r.matches,
                match_win(&r.network, r.read.map(|x| x.network)),
                match_win(&r.optimum, r.read.map(|x| x.optimum)),
                100.0 * r.optimum_estimate,
                match_win(&r.point_optimum, r.read.map(|x| x.point_optimum)),
                percent(&r.random),
                points(r.shortfall.mean),
                100.0 * r.shortfall.half_width,
                points(r.point_shortfall.mean),
                100.0 * r.point_shortfall.half_width,
                r.tolerance_points,
                if r.met { "yes" } else { "no" }
            ));
        }
        let time = match (self.training_seconds, self.in_time) {
            (Some(s), Some(ok)) => {
                format!(", trained in {s:.0} s ({})", if ok { "in time" } else { "too long" })
            }
            _ => String::new(),
        };
        text.push_str(&format!(
            "\nverdict ({} targets, evaluation seed {}, best of {}{time}): {}\n",
            self.targets,
            self.seed,
            2 * self.best_of.sets_to_win() - 1,
            if self.met { "met" } else { "missed" }
        ));
        text
    }
}

/// A protocol's table from its verdicts (JSON lines, one per run): per run its labels, the
/// shortfall at each skill and its verdict; then, per recipe, how many runs met the targets,
/// with its 95% Wilson interval.
pub fn protocol_table(verdicts: &[Verdict]) -> String {
    let skills: Vec<f64> =
        verdicts.first().map(|v| v.rows.iter().map(|r| r.skill).collect()).unwrap_or_default();
    let label_keys: Vec<String> = {
        let mut keys: Vec<String> =
            verdicts.iter().flat_map(|v| v.labels.keys().cloned()).collect();
        keys.sort();
        keys.dedup();
        keys
    };
    let mut text = format!(
        "| {} | {} | training s | verdict |\n|{}{}---|---|\n",
        label_keys.join(" | "),
        skills
            .iter()
            .map(|s| format!(
                "{s:.2}: network % / short of the game's optimum / of the point optimum (points)"
            ))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(label_keys.len()),
        "---|".repeat(skills.len())
    );
    for v in verdicts {
        let labels: Vec<&str> =
            label_keys.iter().map(|k| v.labels.get(k).map_or("-", |s| s.as_str())).collect();
        let cells: Vec<String> = (v.rows.iter())
            .map(|r| {
                format!(
                    "{:.2} / {} ± {:.2} / {} ± {:.2}{}",
                    100.0 * r.network_rate(),
                    points(r.shortfall.mean),
                    100.0 * r.shortfall.half_width,
                    points(r.point_shortfall.mean),
                    100.0 * r.point_shortfall.half_width,
                    if r.met { "" } else { " (missed)" }
                )
            })
            .collect();
        let time = match (v.training_seconds, v.in_time) {
            (Some(s), Some(true)) => format!("{s:.0}"),
            (Some(s), _) => format!("{s:.0} (too long)"),
            (None, _) => "-".to_string(),
        };
        text.push_str(&format!(
            "| {} | {} | {time} | {} |\n",
            labels.join(" | "),
            cells.join(" | "),
            if v.met { "met" } else { "missed" }
        ));
    }
    let mut recipes: Vec<&str> =
        verdicts.iter().map(|v| v.labels.get("recipe").map_or("-", |s| s.as_str())).collect();
    recipes.sort();
    recipes.dedup();
    text.push_str("\n| recipe | runs | met | share met (95% Wilson) |\n|---|---|---|---|\n");
    for recipe in recipes {
        let runs: Vec<&Verdict> = (verdicts.iter())
            .filter(|v| v.labels.get("recipe").map_or("-", |s| s.as_str()) == recipe)
            .collect();
        let met = runs.iter().filter(|v| v.met).count() as u64;
        let (low, high) = wilson_interval(met, runs.len() as u64);
        text.push_str(&format!(
            "| {recipe} | {} | {met} | {:.0}% ({:.0}–{:.0}%) |\n",
            runs.len(),
            100.0 * met as f64 / runs.len() as f64,
            100.0 * low,
            100.0 * high
        ));
    }
    text
}

/// `tennis-evaluator judge`: a checkpoint against a protocol's targets, or (`--table`) the
/// protocol's table from the verdicts judged so far.
#[derive(clap::Args)]
pub struct JudgeArgs {
    /// The checkpoint judged: a checkpoint directory (the network it plays with) or one of its
    /// network files.
    #[arg(long, required_unless_present = "table", conflicts_with = "table")]
    pub checkpoint: Option<std::path::PathBuf>,
    /// The checkpoint's learner judged: its network, or the tabular learner the run trained
    /// beside it on the same batches (the checkpoint's `tabular.msgpack`, `--tabular-bins`).
    #[arg(long, value_enum, default_value_t)]
    pub learner: Learner,
    /// The protocol whose targets it is judged by.
    #[arg(long, default_value = "pacing", value_parser = Targets::named)]
    pub targets: Targets,
    /// Sets per match: 1 or 3 (the game's optimum solved at this length: `tennis-solve player`).
    #[arg(long, default_value = "3", value_parser = tennis_process::parse_best_of)]
    pub best_of: BestOf,
    /// Paired matches per skill (default: the protocol's).
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..))]
    pub matches: Option<u64>,
    /// The evaluation seed (default: the protocol's own).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Judge at these of the protocol's skills only, comma separated (a screen; default: all).
    #[arg(long, value_delimiter = ',', value_parser = tennis_process::parse_skill)]
    pub skills: Vec<f64>,
    /// The run's training seconds (its main job's), judged against the protocol's limit.
    #[arg(long, value_parser = parse_seconds)]
    pub training_seconds: Option<f64>,
    /// Labels kept in the verdict's JSON line and shown in the table (`recipe=pacing`).
    #[arg(long = "label", value_parser = parse_label)]
    pub labels: Vec<(String, String)>,
    /// Append the verdict as one JSON line to this file.
    #[arg(long)]
    pub json: Option<std::path::PathBuf>,
    /// Print the protocol's table from the verdicts in this file (`--json`'s lines) instead.
    #[arg(long)]
    pub table: Option<std::path::PathBuf>,
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s >= 0.0 && s.is_finite() => Ok(s),
        _ => Err(format!("{text:?} is not a number of seconds")),
    }
}

fn parse_label(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((key, value)) if !key.is_empty() && !key.contains('|') && !value.contains('|') => {
            Ok((key.to_string(), value.to_string()))
        }
        _ => Err(format!("{text:?} is not a label: use key=value (no `|`)")),
    }
}

/// Runs `judge` as its arguments say; a bad checkpoint, an unsolved optimum or an unreadable
/// table is the user's error (`Err` at once, before any match is played).
pub fn run(args: JudgeArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.table {
        let verdicts: Vec<Verdict> = tennis_runlog::read_json_lines(path)?;
        anyhow::ensure!(!verdicts.is_empty(), "{} holds no verdicts", path.display());
        print!("{}", protocol_table(&verdicts));
        return Ok(());
    }
    let checkpoint = args.checkpoint.expect("clap requires --checkpoint without --table");
    let policy = args.learner.load(&checkpoint)?;
    let matches = args.matches.unwrap_or(args.targets.matches);
    let seed = args.seed.unwrap_or(args.targets.evaluation_seed);
    let protocol = args.targets;
    let targets: Vec<Target> = (protocol.targets.iter())
        .filter(|t| args.skills.is_empty() || args.skills.contains(&t.skill))
        .copied()
        .collect();
    anyhow::ensure!(
        args.skills.is_empty() || targets.len() == args.skills.len(),
        "--skills: the {} targets are at {}",
        protocol.name,
        (protocol.targets.iter()).map(|t| format!("{:.2}", t.skill)).collect::<Vec<_>>().join(", ")
    );
    let mut verdict =
        judge(&*policy, protocol.name, &targets, args.best_of, protocol.read_by, matches, seed)?;
    if let Some(seconds) = args.training_seconds {
        verdict = verdict.timed(seconds, protocol.max_training_seconds);
    }
    verdict.labels = args.labels.into_iter().collect();
    print!("{}", verdict.markdown());
    if let Some(path) = &args.json {
        tennis_runlog::JsonLines::append(path)?.write(&verdict)?;
    }
    Ok(())
}
