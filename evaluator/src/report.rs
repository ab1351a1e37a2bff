//! Markdown tables of sweep results, laid out like the paper's: outcomes, action usage by phase,
//! and simulated rates beside the exact fatigue-free values.

use crate::sweep::{PolicyExact, SkillResult};
use std::fmt::Write;
use tennis_sim::{DecisionKind, Phase, PointTally};
use tennis_solve::sample_bound::{expected_regret, pooled, DecisionBound};

fn percent(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

/// Win rates sit close to 100% at low skills, so they get a second decimal.
fn win_percent(x: f64) -> String {
    format!("{:.2}", 100.0 * x)
}

/// Outcomes per policy and skill.
pub fn outcome_table(results: &[SkillResult]) -> String {
    let mut out = String::from(
        "| policy | skill | matches | win % (95% CI) | return mean ± sd | steps | serve % | return % | truncated |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let s = &r.summary;
        let _ = writeln!(
            out,
            "| {} | {:.2} | {} | {} ({}–{}) | {:.2} ± {:.2} | {:.1} | {} | {} | {} |",
            r.policy,
            r.skill,
            s.matches,
            win_percent(s.win_rate),
            win_percent(s.win_ci95.0),
            win_percent(s.win_ci95.1),
            s.return_mean,
            s.return_sd,
            s.steps_mean,
            percent(s.serve_win),
            percent(s.return_win),
            s.truncated
        );
    }
    out
}

/// Share of each action within its phase, in percent.
pub fn action_usage_table(results: &[SkillResult]) -> String {
    let mut header = String::from("| policy | skill |");
    let mut rule = String::from("|---|---|");
    for phase in Phase::ALL {
        for action in phase.actions() {
            let _ = write!(header, " {} |", action.name());
            rule.push_str("---|");
        }
    }
    let mut out = format!("{header}\n{rule}\n");
    for r in results {
        let _ = write!(out, "| {} | {:.2} |", r.policy, r.skill);
        for phase in Phase::ALL {
            let usage = &r.summary.action_usage[phase.name()];
            for action in phase.actions() {
                let _ = write!(out, " {} |", percent(usage[action.name()]));
            }
        }
        out.push('\n');
    }
    out
}

fn versus(tally: &PointTally, exact: f64) -> String {
    let rate = tally.rate();
    format!("{:.2} / {:.2} ({:+.2})", 100.0 * rate, 100.0 * exact, 100.0 * (rate - exact))
}

/// Simulated against exact: match win and point-win rates on serve and on return, normal and
/// pressure points apart, as "simulated / exact (difference)" in percent.
pub fn exact_table(results: &[SkillResult]) -> String {
    let mut out = String::from(
        "| policy | skill | fatigue | match win % sim / exact | exact in 95% CI | serve, normal | serve, pressure | return, normal | return, pressure |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let Some(exact) = &r.exact else { continue };
        let s = &r.summary;
        let _ = writeln!(
            out,
            "| {} | {:.2} | {} | {} / {} | {} | {} | {} | {} | {} |",
            r.policy,
            r.skill,
            if r.config.fatigue { "on" } else { "off" },
            win_percent(s.win_rate),
            win_percent(exact.scoring.match_win),
            if (s.win_ci95.0..=s.win_ci95.1).contains(&exact.scoring.match_win) {
                "yes"
            } else {
                "no"
            },
            versus(&s.serve_points.normal, exact.points.serve[0]),
            versus(&s.serve_points.pressure, exact.points.serve[1]),
            versus(&s.return_points.normal, exact.points.ret[0]),
            versus(&s.return_points.pressure, exact.points.ret[1]),
        );
    }
    out
}

/// The exact match-win of each deterministic policy's choices over every state of the
/// fatigue-free model, beside the optimum's, with the gap; and how much it moves with the
/// fatigue the policy is shown (the headline shows both players at 1).
pub fn policy_exact_table(results: &[SkillResult]) -> String {
    let mut out = String::from(
        "| policy | skill | exact match win % | the optimum's | gap pp | shown fatigue 0.9 / 0 |\n\
         |---|---|---|---|---|---|\n",
    );
    for r in results {
        let Some(exact) = &r.policy_exact else { continue };
        let others: Vec<String> = exact
            .readings
            .iter()
            .filter(|v| v.fatigue != PolicyExact::READING)
            .map(|v| format!("{:.2}", 100.0 * v.match_win))
            .collect();
        let _ = writeln!(
            out,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
            r.policy,
            r.skill,
            100.0 * exact.headline().match_win,
            100.0 * exact.optimum_match_win,
            // A gap within float rounding of zero is the optimum's own.
            if exact.gap().abs() < 1e-9 { 0.0 } else { 100.0 * exact.gap() },
            if others.is_empty() { "–".to_string() } else { others.join(" / ") },
        );
    }
    out
}

/// Each deterministic policy's match-win in the game as played read by the game's values
/// (`sweep --read`), with its 95% interval, beside the same matches' wins counted and the most the
/// reading's dropped continuations can move it.
pub fn game_read_table(results: &[SkillResult]) -> String {
    let mut out = String::from(
        "| policy | skill | matches | read % (95%) | counted % (95%) | dropped, at most (points) |\n\
         |---|---|---|---|---|---|\n",
    );
    for r in results {
        let Some(read) = &r.game_read else { continue };
        let _ = writeln!(
            out,
            "| {} | {:.2} | {} | {:.3} ± {:.3} | {:.2} ± {:.2} | {:.4} |",
            r.policy,
            r.skill,
            read.matches,
            100.0 * read.value.mean,
            100.0 * read.value.half_width,
            100.0 * read.sampled.mean,
            100.0 * read.sampled.half_width,
            100.0 * read.dropped,
        );
    }
    out
}

/// Each priced policy's regret by the game's action values (`--price`): per match, by phase and
/// in all (points of match-win), and the share of decisions priced at zero (a best action at both
/// grid rows around the state).
pub fn game_regret_table(results: &[SkillResult]) -> String {
    let mut out = String::from(
        "| policy | skill | matches | serve | return | rally | total (95%) | priced at zero: serve / return / rally % |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let Some(regret) = r.game_read.as_ref().and_then(|read| read.regret.as_ref()) else {
            continue;
        };
        let [serve, ret, rally] = regret.per_match.map(|m| 100.0 * m.mean);
        let [zero_serve, zero_return, zero_rally] = regret.at_zero_share;
        let _ = writeln!(
            out,
            "| {} | {:.2} | {} | {serve:.3} | {ret:.3} | {rally:.3} | {:.3} ± {:.3} | {} / {} / {} |",
            r.policy,
            r.skill,
            regret.matches,
            100.0 * regret.total.mean,
            100.0 * regret.total.half_width,
            percent(zero_serve),
            percent(zero_return),
            percent(zero_rally),
        );
    }
    out
}

/// The exact regret (point-win probability given up per decision against the optimum's best
/// action, in percentage points) and the agreement with the optimum's action (%), by kind of
/// decision.
pub fn regret_table(results: &[SkillResult]) -> String {
    let kinds = DecisionKind::ALL.map(DecisionKind::name);
    let mut out = String::from("| policy | skill |");
    for kind in kinds.iter().chain(&["all"]) {
        let _ = write!(out, " {kind}: regret pp / agree % |");
    }
    out.push_str("\n|---|---|---|---|---|---|---|\n");
    for r in results {
        let _ = write!(out, "| {} | {:.2} |", r.policy, r.skill);
        for kind in kinds.iter().chain(&["all"]) {
            match r.summary.regret.get(*kind) {
                Some(d) => {
                    let _ = write!(out, " {:.3} / {} |", 100.0 * d.regret, percent(d.agreement));
                }
                None => out.push_str(" – |"),
            }
        }
        out.push('\n');
    }
    out
}

/// How much data each decision needs (`tennis_solve::sample_bound`): a row per decision state
/// reached at least `min_visits` times a training match, then for each count of training
/// matches the expected regret per decision of the ideal learner that values each state
/// separately, and the pooled bound of each decision kind.
pub fn data_bound_table(bounds: &[DecisionBound], matches: &[u64], min_visits: f64) -> String {
    let shown: Vec<&DecisionBound> =
        bounds.iter().filter(|b| b.visits_per_match >= min_visits).collect();
    let mut out = String::from(
        "| decision | best / runner-up | margin pp | samples per match | sd of a target |",
    );
    for n in matches {
        let _ = write!(out, " z at {n} | P(wrong) at {n} |");
    }
    out.push_str(" matches for P(wrong) 1% |\n|---|---|---|---|---|");
    out.push_str(&"---|---|".repeat(matches.len()));
    out.push_str("---|\n");
    for b in &shown {
        let s = &b.state;
        let place = match b.phase {
            Phase::Rally => format!(
                "rally {} {}",
                s.rally_length,
                if s.agent_at_net { "net" } else { "baseline" }
            ),
            phase => phase.name().to_string(),
        };
        let samples = format!("{:.1} / {:.1}", b.best.per_match, b.runner_up.per_match);
        let spread = format!("{:.3} / {:.3}", b.best.spread, b.runner_up.spread);
        let _ = write!(
            out,
            "| {place}{} | {} / {} | {:.4} | {samples} | {spread} |",
            if s.pressure { ", pressure" } else { "" },
            b.best.action.name(),
            b.runner_up.action.name(),
            100.0 * b.margin(),
        );
        for &n in matches {
            let _ =
                write!(out, " {:.2} | {} |", b.z(n as f64), percent(b.error_probability(n as f64)));
        }
        let _ = writeln!(out, " {:.0} |", b.matches_for(Z_ONE_PERCENT));
    }
    let _ = writeln!(
        out,
        "\n{} decision states of {} reached at least {min_visits} times a match ({:.0}% of the \
         decisions). Each state valued from its own samples, the expected regret per decision:",
        shown.len(),
        bounds.len(),
        100.0 * shown.iter().map(|b| b.visits_per_match).sum::<f64>()
            / bounds.iter().map(|b| b.visits_per_match).sum::<f64>()
    );
    for &n in matches {
        let _ = writeln!(
            out,
            "- after {n} matches: {:.4} pp",
            100.0 * expected_regret(bounds, n as f64)
        );
    }
    out.push_str("\nEvery state of a kind pooled (z / P(wrong) %):\n\n| decision |");
    for n in matches {
        let _ = write!(out, " after {n} |");
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(matches.len()));
    out.push('\n');
    for kind in DecisionKind::ALL {
        let _ = write!(out, "| {} |", kind.name());
        for &n in matches {
            match pooled(bounds, kind, n as f64) {
                Some((z, wrong)) => {
                    let _ = write!(out, " {z:.2} / {} |", percent(wrong));
                }
                None => out.push_str(" – |"),
            }
        }
        out.push('\n');
    }
    out
}

/// The normal quantile of 0.99.
const Z_ONE_PERCENT: f64 = 2.326_347_874;
