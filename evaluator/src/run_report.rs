//! A run's reports: `eval-report.md` (the newest snapshot's tables beside the random policy and
//! the optimum, the history of snapshots, and whether the run degraded at its end) and `report.html`, the same page with every figure
//! inline and the configuration, self-contained (no network). `watch` rewrites both after every
//! sweep; `tennis-evaluator report RUN_DIR` makes them for any run, local or distributed.

use crate::end_of_run::EndOfRun;
use crate::eval_log::{read_eval_log, Snapshot};
use crate::figures::{
    history_figure, standings_figure, sweep_figures, training_figure, Figure, TrainingRun,
};
use crate::report::{
    action_usage_table, exact_table, game_read_table, game_regret_table, outcome_table,
    policy_exact_table, regret_table,
};
use crate::standing::AgainstStyles;
use crate::sweep::{baselines_read, GameReading, SkillResult, SweepConfig};
use crate::trained::{Trained, TrainedPolicy};
use anyhow::Context;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tennis_dqn::checkpoint::{read_sidecar, Sidecar};
use tennis_runlog::{CheckpointProgress, MatchRules, RunDirectory};
use tennis_sim::Opponent;
use tennis_solve::point_game::Standing;

/// Everything a run's reports show.
#[derive(Clone, Debug)]
pub struct RunEvaluation {
    pub run_id: String,
    pub config: SweepConfig,
    /// Oldest first; the last is the one the tables show.
    pub history: Vec<Snapshot>,
    /// The random policy and the optimum under the same sweep.
    pub baselines: Vec<SkillResult>,
    /// The training configuration (`config.json`), if the run has one.
    pub training_config: Option<String>,
    pub training: Option<TrainingRun>,
    /// For a run against playing opponents: its newest checkpoint against each style.
    pub against_styles: Option<AgainstStyles>,
}

/// What the report of a run against playing opponents adds: its newest checkpoint against each
/// style at `skill`, and its strategy map against `map_style`.
#[derive(Clone, Copy, Debug)]
pub struct StyleOptions {
    pub skill: f64,
    pub map_style: Opponent,
}

/// Whether a run's configuration (`config.json`) trains against playing opponents.
fn trains_against_players(training_config: Option<&str>) -> bool {
    let Some(config) =
        training_config.and_then(|t| serde_json::from_str::<serde_json::Value>(t).ok())
    else {
        return false;
    };
    let paper = config.get("opponent").and_then(|o| o.as_str()).is_none_or(|o| o == "paper");
    !paper || config.get("sparring").is_some_and(|s| !s.is_null())
}

impl RunEvaluation {
    /// Reads a run directory. Its snapshots come from `eval.jsonl`; a run without one (a local
    /// run) has its newest checkpoint swept now, `matches` per skill at `skills` (and, where
    /// `read` asks, read and priced in the game as played, the optima beside it).
    pub fn from_run_directory(
        directory: &Path,
        skills: &[f64],
        matches: u64,
        seed: u64,
        read: Option<GameReading>,
        styles: StyleOptions,
    ) -> anyhow::Result<RunEvaluation> {
        anyhow::ensure!(directory.is_dir(), "{} is not a run directory", directory.display());
        let run = RunDirectory::new(directory);
        let training_config = std::fs::read_to_string(run.config()).ok();
        let train_log = run.train_log();
        let training = if train_log.exists() { Some(TrainingRun::read(&train_log)?) } else { None };
        let (config, history) = if run.eval_log().exists() {
            let history = read_eval_log(&run.eval_log())?;
            let config = history[0].results[0].config;
            (config, history)
        } else {
            let rules: MatchRules = training_config
                .as_deref()
                .context("the run has neither eval.jsonl nor config.json")
                .and_then(|text| Ok(serde_json::from_str(text)?))
                .with_context(|| format!("reading {}", run.config().display()))?;
            let config = SweepConfig {
                matches,
                seed,
                best_of: rules.best_of,
                reward_mode: rules.reward_mode,
                fatigue: rules.fatigue,
                opponent: Opponent::Paper,
            };
            let checkpoint = run
                .latest_checkpoint()
                .with_context(|| format!("no checkpoint in {}", run.checkpoints().display()))?;
            let trained = TrainedPolicy::load(&checkpoint)
                .with_context(|| format!("loading {}", checkpoint.display()))?;
            let progress: Sidecar<CheckpointProgress> = read_sidecar(&checkpoint)?;
            let mut results = trained.sweep(skills, &config)?;
            if let Some(reading) = read {
                for row in &mut results {
                    trained.read_in_game(row, reading)?;
                }
            }
            let snapshot = Snapshot {
                version: progress.record.updates,
                matches_trained: progress.record.matches,
                training_over: true,
                results,
                standings: Vec::new(),
            };
            (config, vec![snapshot])
        };
        let skills: Vec<f64> = history[0].results.iter().map(|r| r.skill).collect();
        let against_styles = match run.latest_checkpoint() {
            Some(checkpoint) if trains_against_players(training_config.as_deref()) => {
                Some(AgainstStyles::evaluate(
                    &checkpoint,
                    styles.skill,
                    config.matches,
                    seed,
                    config.best_of,
                    styles.map_style,
                )?)
            }
            _ => None,
        };
        Ok(RunEvaluation {
            against_styles,
            baselines: baselines_read(&skills, &config, read)?,
            run_id: run.name(),
            config,
            history,
            training_config,
            training,
        })
    }

    fn newest(&self) -> &Snapshot {
        self.history.last().expect("a run evaluation has a snapshot")
    }

    /// The newest snapshot's results beside the baselines, policies side by side per skill.
    pub fn final_rows(&self) -> Vec<SkillResult> {
        let mut rows = self.newest().results.clone();
        rows.extend(self.baselines.iter().cloned());
        rows.sort_by(|a, b| a.skill.total_cmp(&b.skill));
        rows
    }

    /// `eval-report.md`.
    pub fn markdown(&self) -> String {
        let newest = self.newest();
        let rows = self.final_rows();
        let config = &self.config;
        let mut text = format!(
            "# Evaluation of run `{}`\n\nSnapshot after {} updates and {} training matches{}; \
             {} matches per skill, greedy, seed {}, fatigue {}.\n\n## Outcomes, beside the baselines\n\n{}\n\
             ## Action usage within each phase (%)\n\n{}\n\
             ## Exact regret per decision (pp of point-win probability) and agreement with the optimum (%)\n\n{}\n\
             ## Exact match-win of the policy's choices over every state of the fatigue-free model (shown both fatigues at 1; %)\n\n{}\n\
             ## Simulated against exact (the exact values are for the fatigue-free model; %)\n\n{}\n\
             ## Win rate (%) by snapshot\n\n",
            self.run_id,
            newest.version,
            newest.matches_trained,
            if newest.training_over { " (the final weights)" } else { "" },
            config.matches,
            config.seed,
            if config.fatigue { "on" } else { "off" },
            outcome_table(&rows),
            action_usage_table(&rows),
            regret_table(&rows),
            policy_exact_table(&rows),
            exact_table(&rows),
        );
        let _ = write!(text, "| updates | matches |");
        for r in &newest.results {
            let _ = write!(text, " {:.2} |", r.skill);
        }
        let _ = writeln!(text, "\n|---|---|{}", "---|".repeat(newest.results.len()));
        for snapshot in &self.history {
            let _ = write!(text, "| {} | {} |", snapshot.version, snapshot.matches_trained);
            for r in &snapshot.results {
                let _ = write!(text, " {:.1} |", 100.0 * r.summary.win_rate);
            }
            text.push('\n');
        }
        if let Some(end) = EndOfRun::of(&self.history) {
            text.push_str(&end.markdown());
        }
        if rows.iter().any(|r| r.game_read.is_some()) {
            let _ = write!(
                text,
                "\n## Match-win in the game as played (fatigue on), read by the game's values (%)\n\n{}",
                game_read_table(&rows)
            );
        }
        if rows.iter().any(|r| r.game_read.as_ref().is_some_and(|read| read.regret.is_some())) {
            let _ = write!(
                text,
                "\n## Regret priced by the game's action values: per match, by phase (points of \
                 match-win; the total's mean is the shortfall from the game's optimum), and the \
                 share of decisions priced at zero (%)\n\n{}",
                game_regret_table(&rows)
            );
        }
        text.push_str(&standings_by_snapshot(&self.history));
        if let Some(against) = &self.against_styles {
            text.push_str(&against.markdown());
        }
        text
    }

    /// Every figure of the page: the sweep's, the history of snapshots, the training curve.
    pub fn figures(&self, map_skill: f64) -> anyhow::Result<Vec<Figure>> {
        let mut figures = sweep_figures(&self.final_rows(), map_skill)?;
        if self.history.len() > 1 {
            let history: Vec<(u64, &[SkillResult])> =
                self.history.iter().map(|s| (s.matches_trained, s.results.as_slice())).collect();
            figures.push(history_figure(&history, &self.baselines)?);
        }
        if self.history.iter().any(|s| !s.standings.is_empty()) {
            let standings: Vec<(u64, &[Standing])> = (self.history.iter())
                .map(|s| (s.matches_trained, s.standings.as_slice()))
                .collect();
            figures.push(standings_figure(&standings, self.config.best_of)?);
        }
        if let Some(against) = &self.against_styles {
            figures.push(against.map_figure()?);
        }
        if let Some(training) = &self.training {
            figures.push(training_figure(std::slice::from_ref(training))?);
        }
        Ok(figures)
    }

    /// `report.html`: the figures inline, then the tables, then the configuration.
    pub fn html(&self, figures: &[Figure]) -> String {
        let mut body = String::new();
        let newest = self.newest();
        let _ = write!(
            body,
            "<h1>Run <code>{}</code></h1>\n<p class=\"lead\">Snapshot after {} updates and {} training matches{}; {} matches per skill, greedy, evaluation seed {}. The random policy and the exact optimum are swept the same way beside it.</p>\n<nav>",
            escape(&self.run_id),
            newest.version,
            newest.matches_trained,
            if newest.training_over { " (the final weights)" } else { " (training goes on)" },
            self.config.matches,
            self.config.seed,
        );
        for figure in figures {
            let _ = write!(body, "<a href=\"#{}\">{}</a> ", figure.name, escape(&figure.title));
        }
        body.push_str(
            "<a href=\"#tables\">tables</a> <a href=\"#configuration\">configuration</a></nav>\n",
        );
        for figure in figures {
            let _ = write!(
                body,
                "<figure class=\"plot\" id=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
                figure.name,
                strip_xml_declaration(&figure.svg),
                escape(&figure.title)
            );
        }
        body.push_str("<section id=\"tables\">\n");
        let markdown = self.markdown();
        let parser =
            pulldown_cmark::Parser::new_ext(&markdown, pulldown_cmark::Options::ENABLE_TABLES);
        pulldown_cmark::html::push_html(&mut body, parser);
        body.push_str("</section>\n<section id=\"configuration\">\n<h2>Configuration</h2>\n");
        match &self.training_config {
            Some(config) => {
                let _ = writeln!(body, "<pre>{}</pre>", escape(config));
            }
            None => body.push_str("<p>The run directory has no config.json.</p>\n"),
        }
        let _ = write!(
            body,
            "<p>Evaluation: {}</p>\n</section>\n",
            escape(&serde_json::to_string(&self.config).unwrap_or_default())
        );
        format!(
            "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>tennis-rl: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
            escape(&self.run_id)
        )
    }

    /// Writes `eval-report.md` and `report.html` into the run's directory; returns the page's
    /// path.
    pub fn write(&self, run: &RunDirectory, map_skill: f64) -> anyhow::Result<PathBuf> {
        std::fs::write(run.eval_report(), self.markdown())?;
        let page = run.report_page();
        std::fs::write(&page, self.html(&self.figures(map_skill)?))
            .with_context(|| format!("writing {}", page.display()))?;
        Ok(page)
    }
}

/// For a run against playing opponents: each snapshot's exact exploitability and match-win
/// against each style (points and %), skill by skill; nothing for other runs.
fn standings_by_snapshot(history: &[Snapshot]) -> String {
    let Some(first) = history.iter().find(|s| !s.standings.is_empty()) else {
        return String::new();
    };
    let styles: Vec<&String> = first.standings[0].against_styles.keys().collect();
    let mut text = String::from(
        "\n## Against playing opponents, exactly, by snapshot (fatigue off)\n\nExploitability: \
         what the best response against the snapshot's choices gains over the equilibrium's \
         match-win (points); then its match-win against each style (%).\n\n| updates | matches | skill | exploitability |",
    );
    for style in &styles {
        let _ = write!(text, " {style} |");
    }
    let _ = writeln!(text, "\n|---|---|---|---|{}", "---|".repeat(styles.len()));
    for snapshot in history {
        for standing in &snapshot.standings {
            let _ = write!(
                text,
                "| {} | {} | {:.2} | {:.2} |",
                snapshot.version,
                snapshot.matches_trained,
                standing.skill,
                100.0 * standing.exploitability
            );
            for style in &styles {
                let _ = write!(text, " {:.2} |", 100.0 * standing.against_styles[*style]);
            }
            text.push('\n');
        }
    }
    text
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1500px;margin:1.5em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}nav a{margin-right:.8em;font-size:.9em}figure.plot{margin:1.5em 0;overflow-x:auto}\
figure.plot svg{display:block;max-width:100%;height:auto}figcaption{font-size:.9em;color:#555}\
table{border-collapse:collapse;font-size:.8em;margin:1em 0;display:block;overflow-x:auto}\
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}pre{background:#f6f6f6;padding:1em;overflow-x:auto}";

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn strip_xml_declaration(svg: &str) -> &str {
    match svg.strip_prefix("<?xml") {
        Some(rest) => rest.find("?>").map_or(svg, |end| rest[end + 2..].trim_start()),
        None => svg,
    }
}
