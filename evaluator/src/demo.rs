//! `tennis-evaluator demo`: one match, play by play. Every shot with the score, the server, the
//! rally, the players' positions, the action and its outcome (and, against a playing opponent, the
//! opponent's shots in between); the running score at each point's end; the match's serve and
//! return efficiency and action usage at the end. Deterministic for a seed.

use crate::metrics::{Aggregate, Summary};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;
use std::fmt::Write;
use tennis_dqn::{NetworkOpponent, QNetwork};
use tennis_sim::opponent::adaptive_table;
use tennis_sim::tennis_match::OpponentPolicy;
use tennis_sim::{Action, Match, MatchConfig, Opponent, Player, Position, Score, Stream};
use tennis_solve::predictor::{Advice, Exact};
use tennis_solve::{PointModel, PointObjective};

/// Who plays the other side of the demo: the paper's opponent, a style (its table drawn with a
/// generator of its own), or a trained network in the opponent's seat.
pub enum DemoOpponent {
    Paper,
    Style(Opponent),
    Network { name: String, network: QNetwork },
}

impl DemoOpponent {
    pub fn name(&self) -> &str {
        match self {
            DemoOpponent::Paper => "the paper's opponent",
            DemoOpponent::Style(style) => style.name(),
            DemoOpponent::Network { name, .. } => name,
        }
    }
}

/// Plays the opponent's shots for the demo and keeps them, in order.
struct Recording<'a> {
    opponent: &'a DemoOpponent,
    draws: Xoshiro256PlusPlus,
    shots: Vec<Action>,
}

impl OpponentPolicy for Recording<'_> {
    fn choose(&mut self, state: &Match) -> Action {
        let action = match self.opponent {
            DemoOpponent::Network { network, .. } => NetworkOpponent { network }.choose(state),
            DemoOpponent::Style(style) => {
                let table = style
                    .table()
                    .copied()
                    .unwrap_or_else(|| adaptive_table(&state.stats().action_counts));
                let at_net = state.opponent_position() == Position::Net;
                let receiver_at_net = state.agent_position() == Position::Net;
                table.pick(state.opponent_phase(), at_net, receiver_at_net, self.draws.random())
            }
            DemoOpponent::Paper => unreachable!("the paper's opponent does not strike"),
        };
        self.shots.push(action);
        action
    }
}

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
    /// A playing opponent's shots after the agent's, in order (its reply, and its serves of the
    /// next points until the agent strikes again).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub opponent_shots: Vec<Action>,
    /// "agent wins the point", "opponent wins the point" or "rally goes on".
    pub outcome: &'static str,
    /// After a point: the score it left.
    pub score_after: Option<String>,
}

/// The transcript and its summary.
#[derive(Clone, Debug, Serialize)]
pub struct Demo {
    pub policy: String,
    pub opponent: String,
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

/// Plays one match at `skill` against `opponent` with the match seed `seed`, stopping after
/// `points` points if given.
pub fn play_demo(
    advisor: &mut dyn Advice,
    opponent: &DemoOpponent,
    skill: f64,
    seed: u64,
    points: Option<u32>,
) -> anyhow::Result<Demo> {
    let rules = match opponent {
        DemoOpponent::Paper => MatchConfig::evaluation(skill),
        _ => MatchConfig { opponent: Opponent::External, ..MatchConfig::evaluation(skill) },
    };
    let mut state = Match::new(rules, Stream::Match.seed(seed, &[]))?;
    let mut recording = Recording {
        opponent,
        draws: Xoshiro256PlusPlus::seed_from_u64(Stream::Opponent.seed(seed, &[])),
        shots: Vec::new(),
    };
    let model = PointModel::solve(skill, PointObjective::WinMaximising);
    // The oracle plays the best response to a style with a table; otherwise the paper's optimum.
    let exact = match opponent {
        DemoOpponent::Style(style) if style.table().is_some() => Exact::solve(skill, *style)?,
        _ => Exact::Paper(Box::new(model.clone())),
    };
    let mut shots = Vec::new();
    let mut point = 1;
    while !state.is_over() && points.is_none_or(|limit| point <= limit) {
        let before = score_text(state.score());
        let server = state.score().server();
        let (rally_length, agent_position, opponent_position) =
            (state.rally_length(), state.agent_position(), state.opponent_position());
        let action = advisor.choose(&state, &exact);
        let outcome = match opponent {
            DemoOpponent::Paper => state.step(action)?,
            _ => state.step_against(action, &mut recording)?,
        };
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
            opponent_shots: std::mem::take(&mut recording.shots),
            outcome: outcome_text,
            score_after,
        });
        if outcome.point_winner.is_some() {
            point += 1;
        }
    }
    Ok(Demo {
        policy: advisor.name().to_string(),
        opponent: opponent.name().to_string(),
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
        "{} against {} of skill {:.2}, match seed {}\n\n",
        demo.policy, demo.opponent, demo.skill, demo.seed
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
        if !shot.opponent_shots.is_empty() {
            let names: Vec<&str> = shot.opponent_shots.iter().map(|a| a.name()).collect();
            let _ = writeln!(out, "      opponent plays {}", names.join(", "));
        }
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
