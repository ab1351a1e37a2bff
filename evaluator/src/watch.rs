//! `tennis-evaluator watch`: follows a run's weight snapshots over Zenoh and sweeps the newest one
//! every N updates or T seconds, never falling behind (snapshots that arrive during a sweep are
//! skipped for the newest). It writes the dashboard logs under `runs/<run-id>/`: `eval.jsonl` (one
//! line per snapshot and skill; for a run against playing opponents with the snapshot's exact
//! standing: exploitability, match-win against each style), TensorBoard scalars under
//! `eval-tensorboard/`, a table in its log
//! per sweep, and after every sweep `eval-report.md` and `report.html` (`run_report`): the newest
//! snapshot beside the random baseline and the exact optimum, the figures, the history; after the
//! last, whether the run degraded at its end (`end_of_run`), in the log too.

use crate::end_of_run::EndOfRun;
use crate::eval_log::{EvalRecord, Snapshot};
use crate::figures::TrainingRun;
use crate::report::outcome_table;
use crate::run_report::RunEvaluation;
use crate::sweep::{baselines_read, GameReading, PolicyExact, SkillResult, SweepConfig};
use crate::trained::{Trained, TrainedPolicy};
use anyhow::Context;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tennis_dqn::{network_from_snapshot, playing_table};
use tennis_process::Shutdown;
use tennis_protocol::WeightSnapshot;
use tennis_runlog::{EventWriter, JsonLines, RunDirectory};
use tennis_sim::{DecisionKind, Opponent, Phase};
use tennis_solve::point_game::Standing;
use tennis_transport::WeightClient;
use zenoh::Session;

/// An idle evaluator asks for the newest weights this often (in case a publication was missed).
const QUERY_EVERY: Duration = Duration::from_secs(5);
const IDLE_POLL: Duration = Duration::from_millis(50);
/// The skill of the report's action distribution and strategy map.
const REPORT_MAP_SKILL: f64 = 0.9;

#[derive(Clone, Debug)]
pub struct WatchOptions {
    pub run_id: String,
    /// The run's directory, `runs/<run-id>`.
    pub directory: RunDirectory,
    pub skills: Vec<f64>,
    pub matches: u64,
    pub seed: u64,
    /// What each snapshot's sweep reads in the game as played (`sweep --read`, `--price`), if any.
    pub read: Option<GameReading>,
    /// A sweep once the newest snapshot is this many updates past the last one swept...
    pub every_updates: u64,
    /// ...or this long after the last sweep, if a newer snapshot has arrived.
    pub every: Duration,
}

pub struct Watcher<'a> {
    session: &'a Session,
    options: WatchOptions,
    log: JsonLines,
    events: EventWriter,
    history: Vec<Snapshot>,
    /// The baselines under the run's sweep, swept once with the first snapshot.
    baselines: Option<Vec<SkillResult>>,
    report: Option<PathBuf>,
    started: Instant,
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

impl<'a> Watcher<'a> {
    pub fn new(session: &'a Session, options: WatchOptions) -> anyhow::Result<Watcher<'a>> {
        anyhow::ensure!(!options.skills.is_empty(), "no skills to sweep");
        let directory = &options.directory;
        std::fs::create_dir_all(directory.root())
            .with_context(|| format!("creating {}", directory.root().display()))?;
        let log = JsonLines::append(&directory.eval_log())?;
        let events = EventWriter::create(&directory.eval_tensorboard(), "tennis-evaluator")?;
        Ok(Watcher {
            session,
            options,
            log,
            events,
            history: Vec::new(),
            baselines: None,
            report: None,
            started: Instant::now(),
        })
    }

    fn sweep_config(&self, snapshot: &WeightSnapshot) -> SweepConfig {
        let rules = &snapshot.schedule.match_config;
        SweepConfig {
            matches: self.options.matches,
            seed: self.options.seed,
            best_of: rules.best_of,
            reward_mode: rules.reward_mode,
            fatigue: rules.fatigue,
            // The sweeps and the page are the paper opponent's (its oracle, its regret); a run
            // against playing opponents has its exact standing logged beside them.
            opponent: Opponent::Paper,
        }
    }

    fn due(&self, snapshot: &WeightSnapshot, last_sweep: Instant) -> bool {
        let Some(last) = self.history.last() else { return true };
        snapshot.training_over
            || snapshot.version >= last.version + self.options.every_updates
            || (snapshot.version != last.version && last_sweep.elapsed() >= self.options.every)
    }

    fn evaluate(&mut self, snapshot: &WeightSnapshot) -> anyhow::Result<()> {
        let network = network_from_snapshot(snapshot)?;
        let name = format!("dqn@{}", snapshot.version);
        let config = self.sweep_config(snapshot);
        let started = Instant::now();
        let trained = TrainedPolicy::from_network(&name, &network);
        let mut results = trained.sweep(&self.options.skills, &config)?;
        if let Some(reading) = self.options.read {
            for row in &mut results {
                if let Err(error) = trained.read_in_game(row, reading) {
                    tracing::warn!(%error, skill = row.skill, "not read in the game as played");
                }
            }
        }
        let wall_seconds = self.started.elapsed().as_secs_f64();
        let rules = &snapshot.schedule.match_config;
        let playing = snapshot.schedule.sparring.is_some() || rules.opponent.is_playing();
        let reading = if rules.fatigue { PolicyExact::READING } else { 0.0 };
        let table = playing.then(|| playing_table(&network, reading, rules.best_of));
        let mut standings = Vec::new();
        for result in &results {
            let standing = table.as_ref().map(|table| table.standing(result.skill));
            if let Some(standing) = &standing {
                self.write_standing(snapshot.version as i64, standing)?;
                standings.push(standing.clone());
            }
            let record = EvalRecord {
                version: snapshot.version,
                matches_trained: snapshot.matches,
                training_over: snapshot.training_over,
                wall_seconds,
                result: result.clone(),
                standing,
            };
            self.log.write(&record)?;
        }
        self.write_scalars(snapshot.version as i64, &results)?;
        tracing::info!(
            version = snapshot.version,
            matches_trained = snapshot.matches,
            seconds = started.elapsed().as_secs_f64(),
            "sweep\n{}",
            outcome_table(&results)
        );
        self.history.push(Snapshot {
            version: snapshot.version,
            matches_trained: snapshot.matches,
            training_over: snapshot.training_over,
            results,
            standings,
        });
        match EndOfRun::of(&self.history) {
            Some(end) if end.degraded() => tracing::warn!("the run {}", end.verdict()),
            Some(end) => tracing::info!("the run {}", end.verdict()),
            None => {}
        }
        self.report = Some(self.write_reports(&config)?);
        Ok(())
    }

    /// Rewrites `eval-report.md` and `report.html` with every sweep so far.
    fn write_reports(&mut self, config: &SweepConfig) -> anyhow::Result<PathBuf> {
        if self.baselines.is_none() {
            self.baselines = Some(baselines_read(&self.options.skills, config, self.options.read)?);
        }
        let directory = &self.options.directory;
        // The learner may be writing its log on another machine, or not yet.
        let training = TrainingRun::read(&directory.train_log()).ok();
        let evaluation = RunEvaluation {
            run_id: self.options.run_id.clone(),
            config: *config,
            history: self.history.clone(),
            baselines: self.baselines.clone().unwrap_or_default(),
            training_config: std::fs::read_to_string(directory.config()).ok(),
            training,
            // Sampled against every style on each snapshot would slow the watch: `report`
            // adds it for the run's newest checkpoint.
            against_styles: None,
        };
        evaluation.write(directory, REPORT_MAP_SKILL)
    }

    /// A snapshot's exact standing against playing opponents, as TensorBoard scalars.
    fn write_standing(&mut self, step: i64, standing: &Standing) -> anyhow::Result<()> {
        let skill = format!("{:.2}", standing.skill);
        self.events.scalar(
            &format!("eval/exploitability/{skill}"),
            step,
            standing.exploitability,
        )?;
        for (style, match_win) in &standing.against_styles {
            self.events.scalar(&format!("eval/exact_against/{style}/{skill}"), step, *match_win)?;
        }
        Ok(())
    }

    fn write_scalars(&mut self, step: i64, results: &[SkillResult]) -> anyhow::Result<()> {
        let events = &mut self.events;
        for r in results {
            let skill = format!("{:.2}", r.skill);
            events.scalar(&format!("eval/win_rate/{skill}"), step, r.summary.win_rate)?;
            events.scalar(&format!("eval/serve_win/{skill}"), step, r.summary.serve_win)?;
            events.scalar(&format!("eval/return_win/{skill}"), step, r.summary.return_win)?;
            if let Some(exact) = &r.policy_exact {
                let match_win = exact.headline().match_win;
                events.scalar(&format!("eval/exact_match_win/{skill}"), step, match_win)?;
                events.scalar(&format!("eval/exact_gap/{skill}"), step, exact.gap())?;
            }
            if let Some(read) = &r.game_read {
                events.scalar(&format!("eval/game_match_win/{skill}"), step, read.value.mean)?;
            }
        }
        events.scalar("eval/serve_win", step, mean(results.iter().map(|r| r.summary.serve_win)))?;
        events.scalar(
            "eval/return_win",
            step,
            mean(results.iter().map(|r| r.summary.return_win)),
        )?;
        for kind in DecisionKind::ALL.map(DecisionKind::name).iter().chain(&["all"]) {
            let of_kind = || results.iter().filter_map(|r| r.summary.regret.get(*kind));
            events.scalar(
                &format!("eval/regret/{kind}"),
                step,
                mean(of_kind().map(|d| d.regret)),
            )?;
            let agreement = mean(of_kind().map(|d| d.agreement));
            events.scalar(&format!("eval/agreement/{kind}"), step, agreement)?;
        }
        for phase in Phase::ALL {
            for action in phase.actions() {
                let share = mean(
                    results.iter().map(|r| r.summary.action_usage[phase.name()][action.name()]),
                );
                let tag = format!("eval/action_usage/{}/{}", phase.name(), action.name());
                events.scalar(&tag, step, share)?;
            }
        }
        events.flush()?;
        Ok(())
    }

    /// Sweeps snapshots until the learner's last one has been swept or a shutdown is requested;
    /// the reports are rewritten after every sweep. Returns the page's path (none if no snapshot
    /// ever arrived).
    pub fn watch(mut self, shutdown: &Shutdown) -> anyhow::Result<Option<PathBuf>> {
        let weights = WeightClient::new(self.session, &self.options.run_id)?;
        let mut last_sweep = Instant::now();
        let mut last_query: Option<Instant> = None;
        let mut newest: Option<WeightSnapshot> = None;
        loop {
            newest = weights.try_newest().or(newest);
            if newest.is_none() && last_query.is_none_or(|at| at.elapsed() >= QUERY_EVERY) {
                newest = weights.query()?;
                last_query = Some(Instant::now());
            }
            let ready =
                newest.as_ref().is_some_and(|s| shutdown.requested() || self.due(s, last_sweep));
            if ready {
                let snapshot = newest.take().expect("a ready snapshot");
                if self.history.last().map(|s| s.version) != Some(snapshot.version) {
                    self.evaluate(&snapshot)?;
                }
                last_sweep = Instant::now();
                if snapshot.training_over {
                    break;
                }
            }
            if shutdown.requested() {
                break;
            }
            std::thread::sleep(IDLE_POLL);
        }
        if let Some(path) = &self.report {
            tracing::info!(path = %path.display(), "report written");
        }
        Ok(self.report)
    }
}
