//! The paper's strategy predictor: for a situation (given as a person writes it, by flag or JSON
//! key), the valid actions with a policy's values, the paper's confidence (a softmax of the values
//! at temperature 2), the recommended action, the optimum's action, each action's exact regret and
//! the shot odds behind the recommendation, against the paper's opponent or a playing style (whose
//! exact answers are the best response to it). The policy is anything that is an `Advice` (the
//! evaluator's networks and baselines, the Python package's NumPy networks), so the answer is the
//! same wherever it is asked. A `SituationSpec` is also a set of clap flags.

use crate::oracle::{PointModel, PointObjective};
use crate::point_game::{style_side, PointGame, PointNode, Side};
use serde::{Deserialize, Serialize};
use tennis_sim::rules::{
    DEEP_BALL_LOSE_FACTOR, DEEP_BALL_WIN_FACTOR, LONG_RALLY, LONG_RALLY_LOSE_FACTOR,
    LONG_RALLY_WIN_FACTOR, NET_APPROACH_WIN_FACTOR, NET_RALLY_WIN_FACTOR,
    OPPONENT_NET_AGGRESSIVE_FACTOR, PRESSURE_LOSE_FACTOR, PRESSURE_WIN_FACTOR, VERY_LONG_RALLY,
    VERY_LONG_RALLY_LOSE_FACTOR, VERY_LONG_RALLY_WIN_FACTOR,
};
use tennis_sim::{
    game_points, greedy_action, Action, BallDepth, Match, MatchConfig, Opponent, Phase, Policy,
    RandomPolicy, ShotContext, Situation, SituationError, ACTION_COUNT,
};
use thiserror::Error;

/// A situation or a question about one that cannot be answered, in one line.
#[derive(Debug, Error, PartialEq)]
#[error("{0}")]
pub struct PredictError(pub String);

impl From<SituationError> for PredictError {
    fn from(error: SituationError) -> PredictError {
        PredictError(error.to_string())
    }
}

fn ensure(condition: bool, message: impl FnOnce() -> String) -> Result<(), PredictError> {
    if condition {
        Ok(())
    } else {
        Err(PredictError(message()))
    }
}

/// The exact answers (fatigue-free) a decision is measured against: the optimum against the
/// paper's opponent (its point model), or the best response to a playing style (the point game
/// against that style's table).
pub enum Exact {
    Paper(Box<PointModel>),
    Style(Opponent, PointGame),
}

impl Exact {
    /// The exact answers at `skill` against `opponent`; none against the adaptive opponent, whose
    /// play follows the agent's.
    pub fn solve(skill: f64, opponent: Opponent) -> Result<Exact, PredictError> {
        if opponent == Opponent::Paper {
            return Ok(Exact::Paper(Box::new(PointModel::solve(
                skill,
                PointObjective::WinMaximising,
            ))));
        }
        ensure(opponent.table().is_some(), || {
            let styles = Opponent::STYLES.map(Opponent::name).join(", ");
            format!("{opponent} has no exact best response (its play follows the agent's): give paper or a style ({styles})")
        })?;
        let side = style_side(opponent);
        Ok(Exact::Style(opponent, PointGame::solve(skill, Side::Optimise, Side::Fixed(&side))))
    }

    /// Who the optimum is: the paper's, or the best response to a style.
    pub fn optimum_name(&self) -> String {
        match self {
            Exact::Paper(_) => "the optimum".to_string(),
            Exact::Style(style, _) => format!("the best response to {style}"),
        }
    }

    /// The point-win probability of playing `action` now and the optimum afterwards.
    pub fn action_value(&self, state: &Match, action: Action) -> f64 {
        match self {
            Exact::Paper(model) => model.action_value(state.decision_state(), action),
            Exact::Style(_, game) => game.action_value(&PointNode::of_match(state), action),
        }
    }

    pub fn best_action(&self, state: &Match) -> Action {
        match self {
            Exact::Paper(model) => {
                let d = state.decision_state();
                model.best_action(state.phase(), d.pressure, d.rally_length, d.agent_at_net)
            }
            Exact::Style(_, game) => {
                game.best_action(&PointNode::of_match(state)).expect("the agent optimises")
            }
        }
    }

    /// The point-win probability `action` gives up against the optimum's action.
    pub fn regret(&self, state: &Match, action: Action) -> f64 {
        match self {
            Exact::Paper(model) => model.regret(state.decision_state(), action),
            Exact::Style(..) => (self.action_value(state, self.best_action(state))
                - self.action_value(state, action))
            .max(0.0),
        }
    }
}

/// The policy asked: its name, its own value of each action (none for a policy without values)
/// and the action it plays.
pub trait Advice {
    fn name(&self) -> &str;
    /// `exact` is the optimum at the match's skill against its opponent.
    fn values(&self, state: &Match, exact: &Exact) -> Option<[f32; ACTION_COUNT]>;
    fn choose(&mut self, state: &Match, exact: &Exact) -> Action;
    /// Why a policy without values plays `chosen` (none: it draws at random).
    fn reason(&self, _state: &Match, _chosen: Action, _exact: &Exact) -> Option<String> {
        None
    }
}

/// The exact optimum: the win-maximising action of the fatigue-free point model at the
/// opponent's skill (against a style, the best response to it), valued by its exact point-win
/// probabilities (the invalid actions: minus infinity).
pub struct OracleAdvice;

impl Advice for OracleAdvice {
    fn name(&self) -> &str {
        "point-optimum"
    }

    fn values(&self, state: &Match, exact: &Exact) -> Option<[f32; ACTION_COUNT]> {
        let mask = state.action_mask();
        Some(std::array::from_fn(|id| {
            let action = Action::from_id(id).expect("an action id");
            if mask[id] {
                exact.action_value(state, action) as f32
            } else {
                f32::NEG_INFINITY
            }
        }))
    }

    fn choose(&mut self, state: &Match, exact: &Exact) -> Action {
        exact.best_action(state)
    }
}

/// The random policy: uniform over the valid actions, from its own seeded generator; no values.
impl Advice for RandomPolicy {
    fn name(&self) -> &str {
        "random"
    }

    fn values(&self, _: &Match, _: &Exact) -> Option<[f32; ACTION_COUNT]> {
        None
    }

    fn choose(&mut self, state: &Match, _: &Exact) -> Action {
        self.select_action(state)
    }
}

/// A policy known by its values alone, greedy over them among the valid actions (a network
/// asked elsewhere, such as the Python package's).
pub struct ValuesAdvice {
    pub name: String,
    pub values: [f32; ACTION_COUNT],
}

impl Advice for ValuesAdvice {
    fn name(&self) -> &str {
        &self.name
    }

    fn values(&self, _: &Match, _: &Exact) -> Option<[f32; ACTION_COUNT]> {
        Some(self.values)
    }

    fn choose(&mut self, state: &Match, _: &Exact) -> Action {
        greedy_action(&self.values, &state.action_mask())
    }
}

/// The paper's temperature for turning Q-values into a confidence per action.
pub const CONFIDENCE_TEMPERATURE: f64 = 2.0;

/// A situation as a person writes it: the same names as flags (`--score 40-30`) and as JSON keys
/// (`{"score": "40-30"}`).
#[derive(clap::Args, Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SituationSpec {
    /// The agent serves this point (the default).
    #[arg(long, conflicts_with = "returning")]
    #[serde(default)]
    pub serving: bool,
    /// The opponent serves this point.
    #[arg(long)]
    #[serde(default)]
    pub returning: bool,
    /// The game score as shown, agent first: 0, 15, 30, 40 or AD (such as 40-30).
    #[arg(long, conflicts_with = "points")]
    pub score: Option<String>,
    /// Points of the game or tiebreak as counted, agent first (such as 5-4; for tiebreaks).
    #[arg(long)]
    pub points: Option<String>,
    /// Games of the current set, agent first (6-6 is a tiebreak).
    #[arg(long)]
    pub games: Option<String>,
    /// Sets, agent first.
    #[arg(long)]
    pub sets: Option<String>,
    /// Agent shots of this point that kept the rally going (0: the serve or the return).
    #[arg(long, default_value_t = 0)]
    #[serde(default)]
    pub rally: u16,
    /// The agent stands at the net.
    #[arg(long)]
    #[serde(default)]
    pub at_net: bool,
    /// The opponent stands at the net (a playing opponent only).
    #[arg(long)]
    #[serde(default)]
    pub opponent_at_net: bool,
    /// The depth of the ball: neutral or deep.
    #[arg(long, value_parser = parse_depth)]
    #[serde(default, deserialize_with = "depth_from_name")]
    pub depth: Option<BallDepth>,
    /// Agent fatigue in [0, 1].
    #[arg(long, default_value_t = 0.0)]
    #[serde(default)]
    pub fatigue: f64,
    /// Opponent fatigue in [0, 1].
    #[arg(long, default_value_t = 0.0)]
    #[serde(default)]
    pub opponent_fatigue: f64,
    /// Opponent skill in [0, 1].
    #[arg(long, default_value_t = DEFAULT_SKILL)]
    #[serde(default = "default_skill")]
    pub skill: f64,
}

const DEFAULT_SKILL: f64 = 0.5;

fn default_skill() -> f64 {
    DEFAULT_SKILL
}

fn parse_depth(name: &str) -> Result<BallDepth, String> {
    match name {
        "neutral" => Ok(BallDepth::Neutral),
        "deep" => Ok(BallDepth::Deep),
        "short" => Ok(BallDepth::Short),
        other => Err(format!("ball depth {other:?}: use neutral or deep")),
    }
}

fn depth_from_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<BallDepth>, D::Error> {
    let name = String::deserialize(d)?;
    parse_depth(&name).map(Some).map_err(serde::de::Error::custom)
}

/// "3-2" as two counts, agent first.
fn pair<T: std::str::FromStr>(what: &str, text: &str) -> Result<[T; 2], PredictError> {
    let parse = |s: &str| s.trim().parse::<T>().ok();
    match text.split_once('-').map(|(a, b)| (parse(a), parse(b))) {
        Some((Some(a), Some(b))) => Ok([a, b]),
        _ => Err(PredictError(format!(
            "{what} {text:?}: give two counts joined by '-' (such as 3-2)"
        ))),
    }
}

impl SituationSpec {
    /// The situation and the opponent skill, checked.
    pub fn situation(&self) -> Result<(Situation, f64), PredictError> {
        ensure((0.0..=1.0).contains(&self.skill), || {
            format!("opponent skill {} is outside [0, 1]", self.skill)
        })?;
        ensure(!(self.serving && self.returning), || "serving and returning at once".to_string())?;
        ensure(self.score.is_none() || self.points.is_none(), || {
            "give the score or the points, not both".to_string()
        })?;
        let games = self.games.as_deref().map(|g| pair("games", g)).transpose()?.unwrap_or([0; 2]);
        let points = match (&self.score, &self.points) {
            (Some(score), _) => {
                ensure(games != [6, 6], || {
                    "a tiebreak is counted in points: give --points instead of --score".to_string()
                })?;
                game_points(score)?
            }
            (None, Some(points)) => pair("points", points)?,
            (None, None) => [0; 2],
        };
        let situation = Situation {
            agent_serving: !self.returning,
            points,
            games,
            sets: self.sets.as_deref().map(|s| pair("sets", s)).transpose()?.unwrap_or([0; 2]),
            rally_length: self.rally,
            agent_at_net: self.at_net,
            opponent_at_net: self.opponent_at_net,
            ball_depth: self.depth.unwrap_or(if self.at_net && self.rally == 2 {
                BallDepth::Deep
            } else {
                BallDepth::Neutral
            }),
            fatigue: [self.fatigue, self.opponent_fatigue],
        };
        Ok((situation, self.skill))
    }
}

/// One valid action as the predictor reports it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionAdvice {
    pub action: Action,
    /// The advisor's value: the network's Q-value or the optimum's point-win probability.
    pub value: Option<f64>,
    /// The paper's confidence: softmax of the values at temperature 2 (uniform without values).
    pub confidence: f64,
    /// The exact point-win probability of playing this action now and the optimum afterwards
    /// (fatigue-free point model).
    pub point_win: f64,
    /// The point-win probability given up against the optimum's action.
    pub regret: f64,
    /// This shot's own odds in this situation (fatigue included): point won now, lost now.
    pub wins_now: f64,
    pub loses_now: f64,
    /// Priced by the game's values (fatigue on, the score and both fatigues; filled by the
    /// evaluator where they are solved: `tennis_solve::GameValues::action_values`): the
    /// match-win of playing this action now and the game's optimum afterwards, and what it gives
    /// up against the best action there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub game: Option<GamePrice>,
}

/// An action priced by the game's values: match-win probabilities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GamePrice {
    pub match_win: f64,
    pub regret: f64,
}

impl Prediction {
    /// Prices every action by the game's values (`values`: each action's match-win, in any
    /// order; an action they leave out keeps no price).
    pub fn price_by_the_game(&mut self, values: &[(Action, f64)]) {
        let best = values.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
        for advice in &mut self.actions {
            advice.game = values
                .iter()
                .find(|v| v.0 == advice.action)
                .map(|&(_, match_win)| GamePrice { match_win, regret: best - match_win });
        }
    }
}

/// The predictor's answer for one situation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub policy: String,
    pub situation: Situation,
    pub skill: f64,
    pub opponent: Opponent,
    pub phase: Phase,
    pub actions: Vec<ActionAdvice>,
    pub recommended: Action,
    pub optimum: Action,
    pub reasons: Vec<String>,
}

/// Softmax of `values / temperature`.
pub fn softmax(values: &[f64], temperature: f64) -> Vec<f64> {
    let top = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = values.iter().map(|v| ((v - top) / temperature).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

/// The match standing in `situation` against `opponent` of `skill`, as the predictor asks about
/// it (evaluation rules: fatigue on, best of three).
pub fn situation_state(
    situation: &Situation,
    skill: f64,
    opponent: Opponent,
) -> Result<Match, PredictError> {
    let config = MatchConfig { opponent, ..MatchConfig::evaluation(skill) };
    Ok(Match::at(config, situation, 0)?)
}

/// Asks `advisor` about one situation against `opponent` (the paper's or a style).
pub fn predict(
    advisor: &mut dyn Advice,
    situation: &Situation,
    skill: f64,
    opponent: Opponent,
) -> Result<Prediction, PredictError> {
    let state = situation_state(situation, skill, opponent)?;
    let exact = Exact::solve(skill, opponent)?;
    let phase = state.phase();
    let valid = state.valid_actions();
    let values = advisor.values(&state, &exact);
    let valued: Option<Vec<f64>> =
        values.map(|v| valid.iter().map(|a| f64::from(v[a.id()])).collect());
    let confidence = match &valued {
        Some(v) => softmax(v, CONFIDENCE_TEMPERATURE),
        None => vec![1.0 / valid.len() as f64; valid.len()],
    };
    let context = state.shot_context();
    let actions: Vec<ActionAdvice> = valid
        .iter()
        .enumerate()
        .map(|(i, &action)| {
            let odds = state.agent_shot_odds(action);
            ActionAdvice {
                action,
                value: valued.as_ref().map(|v| v[i]),
                confidence: confidence[i],
                point_win: exact.action_value(&state, action),
                regret: exact.regret(&state, action),
                wins_now: odds.win,
                loses_now: odds.lose,
                game: None,
            }
        })
        .collect();
    let recommended = advisor.choose(&state, &exact);
    let optimum = exact.best_action(&state);
    let own_reason = advisor.reason(&state, recommended, &exact);
    let reasons = reasons(
        &actions,
        (recommended, optimum, &exact.optimum_name()),
        situation,
        &context,
        (valued.is_some(), own_reason),
    );
    Ok(Prediction {
        policy: advisor.name().to_string(),
        situation: situation.clone(),
        skill,
        opponent,
        phase,
        actions,
        recommended,
        optimum,
        reasons,
    })
}

fn pp(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// Why the recommendation: its odds, the modifiers in force, how it compares with the optimum.
fn reasons(
    actions: &[ActionAdvice],
    (recommended, optimum, optimum_name): (Action, Action, &str),
    situation: &Situation,
    context: &ShotContext,
    (has_values, own_reason): (bool, Option<String>),
) -> Vec<String> {
    let of = |action: Action| actions.iter().find(|a| a.action == action).expect("a valid action");
    let chosen = of(recommended);
    let mut reasons = Vec::new();
    if has_values {
        let runner_up = actions
            .iter()
            .filter(|a| a.action != recommended)
            .max_by(|a, b| a.value.partial_cmp(&b.value).expect("finite values"));
        if let (Some(second), Some(value)) = (runner_up, chosen.value) {
            reasons.push(format!(
                "highest value among the valid actions: {value:.4}, {:.4} above {}",
                value - second.value.unwrap_or(value),
                second.action
            ));
        }
    } else {
        reasons.push(own_reason.unwrap_or_else(|| {
            "the random policy draws uniformly among the valid actions".to_string()
        }));
    }
    reasons.push(format!(
        "{recommended} wins the point now {}, loses it now {}, keeps the rally going {}",
        pp(chosen.wins_now),
        pp(chosen.loses_now),
        pp(1.0 - chosen.wins_now - chosen.loses_now)
    ));
    if context.pressure {
        reasons.push(format!(
            "pressure point (both players on 40 or more): win odds x{PRESSURE_WIN_FACTOR}, loss odds x{PRESSURE_LOSE_FACTOR}"
        ));
    }
    if context.rally_length > VERY_LONG_RALLY {
        reasons.push(format!(
            "very long rally (over {VERY_LONG_RALLY} shots): win odds x{LONG_RALLY_WIN_FACTOR} x{VERY_LONG_RALLY_WIN_FACTOR}, loss odds x{LONG_RALLY_LOSE_FACTOR} x{VERY_LONG_RALLY_LOSE_FACTOR}"
        ));
    } else if context.rally_length > LONG_RALLY {
        reasons.push(format!(
            "long rally (over {LONG_RALLY} shots): win odds x{LONG_RALLY_WIN_FACTOR}, loss odds x{LONG_RALLY_LOSE_FACTOR}"
        ));
    }
    if situation.agent_at_net {
        reasons.push(format!(
            "at the net: an approach wins x{NET_APPROACH_WIN_FACTOR}, a rally shot x{NET_RALLY_WIN_FACTOR}"
        ));
    }
    if context.fatigue_difference != 0.0 {
        let who = if context.fatigue_difference > 0.0 { "the agent" } else { "the opponent" };
        reasons.push(format!(
            "{who} is the more tired by {:.2}: it lowers that player's win odds and raises its loss odds",
            context.fatigue_difference.abs()
        ));
    }
    if situation.opponent_at_net {
        reasons.push(format!(
            "the opponent at the net: an aggressive rally shot wins and loses x{OPPONENT_NET_AGGRESSIVE_FACTOR}"
        ));
    }
    if context.facing_deep {
        reasons.push(format!(
            "a deep ball against a playing opponent: win odds x{DEEP_BALL_WIN_FACTOR}, loss odds x{DEEP_BALL_LOSE_FACTOR}"
        ));
    }
    if recommended == optimum {
        reasons.push(format!(
            "{optimum_name} plays the same: point-win probability {} (fatigue-free point model)",
            pp(chosen.point_win)
        ));
    } else {
        let best = of(optimum);
        reasons.push(format!(
            "{optimum_name} plays {optimum} (point-win {}); {recommended} gives up {:.2} points of point-win probability ({})",
            pp(best.point_win),
            100.0 * chosen.regret,
            pp(chosen.point_win)
        ));
    }
    reasons
}

/// The prediction as a table and its reasons.
pub fn prediction_text(p: &Prediction) -> String {
    use std::fmt::Write;
    let s = &p.situation;
    let mut out = format!(
        "{} | agent {} | points {}-{} games {}-{} sets {}-{} | rally {}{}{} | ball {} | fatigue {:.2} / {:.2} | opponent {}skill {:.2} | {} phase\n\n",
        p.policy,
        if s.agent_serving { "serving" } else { "returning" },
        s.points[0], s.points[1], s.games[0], s.games[1], s.sets[0], s.sets[1],
        s.rally_length,
        if s.agent_at_net { " at the net" } else { " at the baseline" },
        if s.opponent_at_net { ", opponent at the net" } else { "" },
        match s.ball_depth {
            BallDepth::Short => "short",
            BallDepth::Neutral => "neutral",
            BallDepth::Deep => "deep",
        },
        s.fatigue[0], s.fatigue[1],
        if p.opponent == Opponent::Paper { String::new() } else { format!("{} ", p.opponent) },
        p.skill,
        p.phase,
    );
    out.push_str(
        "| action | value | confidence (softmax, T = 2) | point-win % (exact) | regret pp | wins now % | loses now % |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for a in &p.actions {
        let mark = match (a.action == p.recommended, a.action == p.optimum) {
            (true, true) => " (recommended, optimum)",
            (true, false) => " (recommended)",
            (false, true) => " (optimum)",
            (false, false) => "",
        };
        let _ = writeln!(
            out,
            "| {}{mark} | {} | {:.3} | {:.2} | {:.3} | {:.1} | {:.1} |",
            a.action,
            a.value.map_or_else(|| "–".to_string(), |v| format!("{v:.4}")),
            a.confidence,
            100.0 * a.point_win,
            100.0 * a.regret,
            100.0 * a.wins_now,
            100.0 * a.loses_now
        );
    }
    if p.actions.iter().any(|a| a.game.is_some()) {
        out.push_str(
            "\nPriced by the game's values (fatigue on, over the score and both fatigues):\n\n\
             | action | match-win % (this shot, then the game's optimum) | regret (points of match-win) |\n\
             |---|---|---|\n",
        );
        for a in &p.actions {
            if let Some(g) = a.game {
                let _ = writeln!(
                    out,
                    "| {} | {:.3} | {:.3} |",
                    a.action,
                    100.0 * g.match_win,
                    100.0 * g.regret
                );
            }
        }
    }
    let _ = writeln!(out, "\nrecommended: {}; optimum: {}", p.recommended, p.optimum);
    for reason in &p.reasons {
        let _ = writeln!(out, "- {reason}");
    }
    out
}
