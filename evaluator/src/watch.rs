//! `tennis-evaluator watch`: follows a run's weight snapshots over Zenoh and sweeps the newest one
//! every N updates or T seconds, never falling behind (snapshots that arrive during a sweep are
//! skipped for the newest). It writes the dashboard logs under `runs/<run-id>/`: `eval.jsonl` (one
//! line per snapshot and skill), TensorBoard scalars under `eval-tensorboard/`, a table in its log
//! per sweep, and at the end `eval-report.md`: the last snapshot's tables beside the random
//! baseline and the exact optimum, and the history of win rates by skill.

use crate::report::{action_usage_table, exact_table, outcome_table, regret_table};
use crate::sweep::{sweep_baseline, Baseline, SkillResult, SweepConfig};
use crate::trained::TrainedPolicy;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tennis_actor::{network_from_snapshot, WeightClient};
use tennis_protocol::{Shutdown, WeightSnapshot};
use tennis_runlog::{EventWriter, JsonLines};
use tennis_sim::{DecisionKind, Phase};
use zenoh::Session;

/// An idle evaluator asks for the newest weights this often (in case a publication was missed).
const QUERY_EVERY: Duration = Duration::from_secs(5);
const IDLE_POLL: Duration = Duration::from_millis(50);

#[derive(Clone, Debug)]
pub struct WatchOptions {
    pub run_id: String,
    /// The run's directory, `runs/<run-id>`.
    pub directory: PathBuf,
    pub skills: Vec<f64>,
    pub matches: u64,
    pub seed: u64,
    /// A sweep once the newest snapshot is this many updates past the last one swept...
    pub every_updates: u64,
    /// ...or this long after the last sweep, if a newer snapshot has arrived.
    pub every: Duration,
}

/// One line of `eval.jsonl`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRecord {
    pub version: u64,
    pub matches_trained: u64,
    pub training_over: bool,
    pub wall_seconds: f64,
    #[serde(flatten)]
    pub result: SkillResult,
}

struct Sweep {
    version: u64,
    matches_trained: u64,
    results: Vec<SkillResult>,
}

pub struct Watcher<'a> {
    session: &'a Session,
    options: WatchOptions,
    log: JsonLines,
    events: EventWriter,
    history: Vec<Sweep>,
    last_snapshot: Option<WeightSnapshot>,
    started: Instant,
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

impl<'a> Watcher<'a> {
    pub fn new(session: &'a Session, options: WatchOptions) -> anyhow::Result<Watcher<'a>> {
        anyhow::ensure!(!options.skills.is_empty(), "no skills to sweep");
        std::fs::create_dir_all(&options.directory)
            .with_context(|| format!("creating {}", options.directory.display()))?;
        let log = JsonLines::append(&options.directory.join("eval.jsonl"))?;
        let events =
            EventWriter::create(&options.directory.join("eval-tensorboard"), "tennis-evaluator")?;
        Ok(Watcher {
            session,
            options,
            log,
            events,
            history: Vec::new(),
            last_snapshot: None,
            started: Instant::now(),
        })
    }

    fn sweep_config(&self, snapshot: &WeightSnapshot) -> SweepConfig {
        let rules = &snapshot.match_config;
        SweepConfig {
            matches: self.options.matches,
            seed: self.options.seed,
            best_of: rules.best_of,
            reward_mode: rules.reward_mode,
            fatigue: rules.fatigue,
        }
    }

    fn due(&self, snapshot: &WeightSnapshot, last_sweep: Instant) -> bool {
        let Some(last) = self.history.last() else { return true };
        snapshot.training_over
            || snapshot.version >= last.version + self.options.every_updates
            || (snapshot.version != last.version && last_sweep.elapsed() >= self.options.every)
    }

    fn evaluate(&mut self, snapshot: &WeightSnapshot) -> anyhow::Result<()> {
        let network = network_from_snapshot(snapshot).map_err(anyhow::Error::msg)?;
        let name = format!("dqn@{}", snapshot.version);
        let config = self.sweep_config(snapshot);
        let started = Instant::now();
        let results =
            TrainedPolicy::from_network(&name, &network).sweep(&self.options.skills, &config)?;
        let wall_seconds = self.started.elapsed().as_secs_f64();
        for result in &results {
            let record = EvalRecord {
                version: snapshot.version,
                matches_trained: snapshot.matches,
                training_over: snapshot.training_over,
                wall_seconds,
                result: result.clone(),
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
        self.history.push(Sweep {
            version: snapshot.version,
            matches_trained: snapshot.matches,
            results,
        });
        Ok(())
    }

    fn write_scalars(&mut self, step: i64, results: &[SkillResult]) -> anyhow::Result<()> {
        let events = &mut self.events;
        for r in results {
            let skill = format!("{:.2}", r.skill);
            events.scalar(&format!("eval/win_rate/{skill}"), step, r.summary.win_rate)?;
            events.scalar(&format!("eval/serve_win/{skill}"), step, r.summary.serve_win)?;
            events.scalar(&format!("eval/return_win/{skill}"), step, r.summary.return_win)?;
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

    /// The final report: the last sweep beside both baselines, and the history by skill.
    fn report(&self) -> anyhow::Result<Option<PathBuf>> {
        let (Some(last), Some(snapshot)) = (self.history.last(), &self.last_snapshot) else {
            return Ok(None);
        };
        let config = self.sweep_config(snapshot);
        let mut rows = last.results.clone();
        for baseline in [Baseline::Random, Baseline::Oracle] {
            rows.extend(sweep_baseline(baseline, &self.options.skills, &config)?);
        }
        rows.sort_by(|a, b| a.skill.total_cmp(&b.skill));
        let mut text = format!(
            "# Evaluation of run `{}`\n\nSnapshot after {} updates and {} training matches{}; \
             {} matches per skill, greedy, seed {}, fatigue {}.\n\n## Outcomes, beside the baselines\n\n{}\n\
             ## Action usage within each phase (%)\n\n{}\n\
             ## Exact regret per decision (pp of point-win probability) and agreement with the optimum (%)\n\n{}\n\
             ## Simulated against exact (the exact values are for the fatigue-free model; %)\n\n{}\n\
             ## Win rate (%) by snapshot\n\n",
            self.options.run_id,
            last.version,
            last.matches_trained,
            if snapshot.training_over { " (the final weights)" } else { "" },
            config.matches,
            config.seed,
            if config.fatigue { "on" } else { "off" },
            outcome_table(&rows),
            action_usage_table(&rows),
            regret_table(&rows),
            exact_table(&rows),
        );
        let _ = write!(text, "| updates | matches |");
        for skill in &self.options.skills {
            let _ = write!(text, " {skill:.2} |");
        }
        let _ = writeln!(text, "\n|---|---|{}", "---|".repeat(self.options.skills.len()));
        for sweep in &self.history {
            let _ = write!(text, "| {} | {} |", sweep.version, sweep.matches_trained);
            for r in &sweep.results {
                let _ = write!(text, " {:.1} |", 100.0 * r.summary.win_rate);
            }
            text.push('\n');
        }
        let path = self.options.directory.join("eval-report.md");
        std::fs::write(&path, text)?;
        Ok(Some(path))
    }

    /// Sweeps snapshots until the learner's last one has been swept or a shutdown is requested;
    /// then writes the report. Returns its path (none if no snapshot ever arrived).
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
                let over = snapshot.training_over;
                self.last_snapshot = Some(snapshot);
                if over {
                    break;
                }
            }
            if shutdown.requested() {
                break;
            }
            std::thread::sleep(IDLE_POLL);
        }
        let report = self.report()?;
        if let Some(path) = &report {
            tracing::info!(path = %path.display(), "report written");
        }
        Ok(report)
    }
}
