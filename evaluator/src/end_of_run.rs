//! Whether a run degraded at its end: its final weights beside the best snapshot of the run's
//! second half, by the exact match-win of each one's own choices (`PolicyExact`'s headline: the
//! fatigue-free model, both fatigues shown at 1) at every swept skill. The readings are exact, so
//! a drop is the policy's and not sampling noise. `watch` logs the verdict when the last snapshot
//! is swept, and the run's report shows it.

use crate::eval_log::Snapshot;
use std::fmt::Write as _;

/// A drop of more than this (match-win probability: 0.1 points) below the best snapshot of the
/// second half is a degradation: the protocol's tolerance at 0.90.
pub const DEGRADED_BY: f64 = 0.001;

/// One skill: the final weights' exact match-win and the second half's best.
#[derive(Clone, Debug, PartialEq)]
pub struct EndAtSkill {
    pub skill: f64,
    pub final_win: f64,
    pub best_win: f64,
    /// The training matches of the best snapshot (the earliest, among equals).
    pub best_matches: u64,
}

impl EndAtSkill {
    /// How far the final weights play below the best (probability).
    pub fn drop(&self) -> f64 {
        self.best_win - self.final_win
    }

    pub fn degraded(&self) -> bool {
        self.drop() > DEGRADED_BY
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct EndOfRun {
    pub final_matches: u64,
    pub skills: Vec<EndAtSkill>,
}

impl EndOfRun {
    /// From a run's history, oldest first: `None` unless its last snapshot is the final weights
    /// and at least one other snapshot of the second half (trained at least half the final's
    /// matches) has exact readings at the same skills.
    pub fn of(history: &[Snapshot]) -> Option<EndOfRun> {
        let last = history.last().filter(|s| s.training_over)?;
        let second_half: Vec<&Snapshot> =
            history.iter().filter(|s| 2 * s.matches_trained >= last.matches_trained).collect();
        if second_half.len() < 2 {
            return None;
        }
        let exact_win = |snapshot: &Snapshot, skill: f64| {
            let result = snapshot.results.iter().find(|r| r.skill == skill)?;
            Some(result.policy_exact.as_ref()?.headline().match_win)
        };
        let mut skills = Vec::new();
        for result in &last.results {
            let Some(final_win) = exact_win(last, result.skill) else { continue };
            let (mut best_win, mut best_matches) = (final_win, last.matches_trained);
            for snapshot in &second_half {
                if let Some(win) = exact_win(snapshot, result.skill) {
                    if win > best_win
                        || (win == best_win && snapshot.matches_trained < best_matches)
                    {
                        (best_win, best_matches) = (win, snapshot.matches_trained);
                    }
                }
            }
            skills.push(EndAtSkill { skill: result.skill, final_win, best_win, best_matches });
        }
        (!skills.is_empty()).then_some(EndOfRun { final_matches: last.matches_trained, skills })
    }

    pub fn degraded(&self) -> bool {
        self.skills.iter().any(EndAtSkill::degraded)
    }

    /// The largest drop over the skills, with its skill.
    pub fn worst(&self) -> &EndAtSkill {
        (self.skills.iter().max_by(|a, b| a.drop().total_cmp(&b.drop())))
            .expect("an end of run has a skill")
    }

    /// One sentence: degraded or not, and by how much where it did.
    pub fn verdict(&self) -> String {
        let worst = self.worst();
        if self.degraded() {
            format!(
                "degraded at its end: the final weights (after {} matches) play {:.2} points of \
                 exact match-win below the snapshot after {} matches at skill {:.2}",
                self.final_matches,
                100.0 * worst.drop(),
                worst.best_matches,
                worst.skill
            )
        } else {
            format!(
                "not degraded at its end: the final weights within {:.1} points of exact match-win \
                 of the second half's best snapshot at every skill",
                100.0 * DEGRADED_BY
            )
        }
    }

    /// The report's section.
    pub fn markdown(&self) -> String {
        let mut text = format!(
            "\n## The end of the run\n\nThe final weights beside the best snapshot of the run's \
             second half, by the exact match-win of their choices (fatigue-free model, shown both \
             fatigues at 1; %). The run **{}**.\n\n| skill | final | second half's best | after \
             matches | drop (points) |\n|---|---|---|---|---|\n",
            self.verdict()
        );
        for s in &self.skills {
            let _ = writeln!(
                text,
                "| {:.2} | {:.2} | {:.2} | {} | {:.2} |",
                s.skill,
                100.0 * s.final_win,
                100.0 * s.best_win,
                s.best_matches,
                100.0 * s.drop()
            );
        }
        text
    }
}
