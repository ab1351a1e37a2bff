//! `tennis-evaluator demo`: one match, play by play. Every shot with the score, the server, the
//! rally, the players' positions, the action and its outcome; the running score at each point's
//! end; the match's serve and return efficiency and action usage at the end. Deterministic for a
//! seed.

use crate::metrics::{Aggregate, Summary};
use serde::Serialize;
use std::fmt::Write;
use tennis_sim::predictor::Advice;
use tennis_sim::{
    Action, Match, MatchConfig, Player, PointModel, PointObjective, Position, Score, Stream,
};

/// One shot of the transcript.
#[derive(Clone, Debug, Serialize)]
pub struct Shot {
    pub shot: u32,
    /// Point number in the match, from 1.
    pub point: u32,
    /// The score before the shot, as shown: sets, games, points.
    pub score: String,
    pub server: Player,
    pub rally_length: u16,
    pub agent_position: Position,
    pub opponent_position: Position,
    pub action: Action,
    /// "agent wins the point", "opponent wins the point" or "rally goes on".
    pub outcome: &'static str,
    /// After a point: the score it left.
    pub score_after: Option<String>,
}

/// The transcript and its summary.
#[derive(Clone, Debug, Serialize)]
pub struct Demo {
    pub policy: String,
    pub skill: f64,
    pub seed: u64,
    pub shots: Vec<Shot>,
    pub points_played: u32,
    pub finished: bool,
    pub winner: Option<Player>,
    pub summary: Summary,
}

/// The score as shown: "sets 1-0, games 3-2, 40-15" (points raw in a tiebreak).
pub fn score_text(score: &Score) -> String {
    let shown = |p: u16| match p {
        0 => "0".to_string(),
        1 => "15".to_string(),
        2 => "30".to_string(),
        3 => "40".to_string(),
        _ => "AD".to_string(),
    };
    let [a, o] = score.display_points();
    let points = if score.in_tiebreak() {
        format!("tiebreak {a}-{o}")
    } else {
        format!("{}-{}", shown(a), shown(o))
    };
    format!(
        "sets {}-{}, games {}-{}, {points}",
        score.sets(Player::Agent),
        score.sets(Player::Opponent),
        score.games(Player::Agent),
        score.games(Player::Opponent)
    )
}

/// Plays one match at `skill` with the match seed `seed`, stopping after `points` points if given.
pub fn play_demo(
    advisor: &mut dyn Advice,
    skill: f64,
    seed: u64,
    points: Option<u32>,
) -> anyhow::Result<Demo> {
    let mut state = Match::new(MatchConfig::evaluation(skill), Stream::Match.seed(seed, &[]))?;
    let model = PointModel::solve(skill, PointObjective::WinMaximising);
    let mut shots = Vec::new();
    let mut point = 1;
    while !state.is_over() && points.is_none_or(|limit| point <= limit) {
        let before = score_text(state.score());
        let server = state.score().server();
        let (rally_length, agent_position, opponent_position) =
            (state.rally_length(), state.agent_position(), state.opponent_position());
        let action = advisor.choose(&state, &model);
        let outcome = state.step(action)?;
        let (outcome_text, score_after) = match outcome.point_winner {
            Some(Player::Agent) => ("agent wins the point", Some(score_text(state.score()))),
            Some(Player::Opponent) => ("opponent wins the point", Some(score_text(state.score()))),
            None => ("rally goes on", None),
        };
        shots.push(Shot {
            shot: state.stats().steps,
            point,
            score: before,
            server,
            rally_length,
            agent_position,
            opponent_position,
            action,
            outcome: outcome_text,
            score_after,
        });
        if outcome.point_winner.is_some() {
            point += 1;
        }
    }
    Ok(Demo {
        policy: advisor.name().to_string(),
        skill,
        seed,
        shots,
        points_played: point - 1,
        finished: state.is_over(),
        winner: state.score().winner(),
        summary: Aggregate::of_match(&state).summary(&model),
    })
}

fn position(p: Position) -> &'static str {
    match p {
        Position::Baseline => "baseline",
        Position::Midcourt => "midcourt",
        Position::Net => "net",
    }
}

/// The transcript as text.
pub fn demo_text(demo: &Demo) -> String {
    let mut out = format!(
        "{} against an opponent of skill {:.2}, match seed {}\n\n",
        demo.policy, demo.skill, demo.seed
    );
    for shot in &demo.shots {
        let server = match shot.server {
            Player::Agent => "agent serves",
            Player::Opponent => "opponent serves",
        };
        let _ = writeln!(
            out,
            "{:>4}  point {:>3}  {} ({server})  rally {:>2}  agent {} / opponent {}  {:<18} -> {}",
            shot.shot,
            shot.point,
            shot.score,
            shot.rally_length,
            position(shot.agent_position),
            position(shot.opponent_position),
            shot.action.name(),
            shot.outcome
        );
        if let Some(after) = &shot.score_after {
            let _ = writeln!(out, "      => {after}");
        }
    }
    let s = &demo.summary;
    let _ = writeln!(
        out,
        "\n{} points{}. Serve points won {:.1}% ({} of {}), return points won {:.1}% ({} of {}).",
        demo.points_played,
        match (demo.finished, demo.winner) {
            (true, Some(Player::Agent)) => ", the agent won the match".to_string(),
            (true, Some(Player::Opponent)) => ", the opponent won the match".to_string(),
            _ => " (stopped before the end)".to_string(),
        },
        100.0 * s.serve_win,
        s.serve_points.total().won,
        s.serve_points.total().played,
        100.0 * s.return_win,
        s.return_points.total().won,
        s.return_points.total().played,
    );
    out.push_str("Action usage within each phase:");
    for (phase, shares) in &s.action_usage {
        let _ = write!(out, "\n  {phase}:");
        for (action, share) in shares {
            if share.is_finite() {
                let _ = write!(out, " {action} {:.0}%", 100.0 * share);
            }
        }
    }
    out.push('\n');
    out
}
