//! One match as an RL episode: configuration, state, the 18-float observation, phase masks and
//! `Match::step`, which plays one agent shot with the match's own seeded generator (and, against
//! a playing opponent, the opponent's shots until the agent's next decision).

use crate::action::{Action, Phase, ACTION_COUNT};
pub use crate::config::{ConfigError, MatchConfig, StartFatigue};
pub use crate::court::{BallDepth, Court, Position};
use crate::decisions::{DecisionState, DecisionTally};
use crate::observation::{Feature, Observation, OBSERVATION_SIZE};
use crate::opponent::{adaptive_table, Opponent};
use crate::reward::{step_reward, RewardMode, ShotResult};
use crate::rules::*;
use crate::score::{Player, PointEffect, Score};
use crate::shot::{
    opponent_factors, shot_odds_with_opponent, striker_factors, ShotContext, ShotOdds,
};
use crate::situation::{Situation, SituationError};
use crate::stats::MatchStats;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use thiserror::Error;

#[derive(Debug, Error, PartialEq, Eq)]
pub enum StepError {
    #[error("action {action} is not valid in the {phase} phase (valid: {valid:?})")]
    InvalidAction { action: Action, phase: Phase, valid: &'static [Action] },
    #[error("the match is over")]
    MatchOver,
    #[error("the opponent's action {action} is not valid in its {phase} phase")]
    InvalidOpponentAction { action: Action, phase: Phase },
    #[error("this match's opponent is given by the caller: step it with Match::step_against")]
    NoOpponentPolicy,
    #[error("a shot's outcome can be given only against the paper's opponent, whose shots are the odds' own")]
    OutcomeAgainstPlayingOpponent,
}

/// Chooses a playing opponent's shots (`Match::step_against`): `state` is the match with the
/// opponent about to strike (`Match::opponent_phase`; `point_game::PointNode::opponent_of_match`
/// gives its node); must return one of that phase's actions.
pub trait OpponentPolicy {
    fn choose(&mut self, state: &Match) -> Action;
}

/// Who chooses the playing opponent's shots in a step.
enum Chooser<'a> {
    /// Its style's table, drawn with the match's generator.
    Style,
    /// The caller's policy.
    Given(&'a mut dyn OpponentPolicy),
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    pub reward: f64,
    /// The winner of the point, if the shot ended it.
    pub point_winner: Option<Player>,
    /// The match ended by the rules: no bootstrapping from the next state.
    pub terminated: bool,
    /// The match hit its step limit: the next state must still be bootstrapped.
    pub truncated: bool,
}

impl StepOutcome {
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

#[derive(Clone, Debug)]
pub struct Match {
    config: MatchConfig,
    /// Opponent factors on the agent's win and lose probabilities, fixed for the match.
    opponent_factors: (f64, f64),
    /// The playing mode's factors on the opponent's own shots (unused in the paper's mode).
    opponent_striking_factors: (f64, f64),
    score: Score,
    rally_length: u16,
    agent_position: Position,
    opponent_position: Position,
    ball_depth: BallDepth,
    agent_fatigue: f64,
    opponent_fatigue: f64,
    rng: Xoshiro256PlusPlus,
    stats: MatchStats,
    decisions: DecisionTally,
    /// The observation's score features (points, games, sets, server, deuce and advantage flags,
    /// tiebreak, court side; the rest zero): they change only when a point ends, so the match
    /// keeps them (`score_view`) and each observation copies them.
    score_view: Observation,
}

impl Match {
    pub fn new(config: MatchConfig, seed: u64) -> Result<Match, ConfigError> {
        config.validate()?;
        Ok(Match {
            config,
            opponent_factors: if config.opponent.is_playing() {
                striker_factors(AGENT_SKILL, config.skill)
            } else {
                opponent_factors(config.skill)
            },
            opponent_striking_factors: striker_factors(config.skill, AGENT_SKILL),
            score: Score::new(config.best_of),
            rally_length: 0,
            agent_position: Position::Baseline,
            opponent_position: Position::Baseline,
            ball_depth: BallDepth::Neutral,
            agent_fatigue: 0.0,
            opponent_fatigue: 0.0,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            stats: MatchStats::default(),
            decisions: DecisionTally::default(),
            score_view: score_view(&Score::new(config.best_of)),
        })
    }

    /// A match placed in `situation` (checked to be reachable), played on from there with its
    /// own seeded generator; its statistics count from this point.
    pub fn at(
        config: MatchConfig,
        situation: &Situation,
        seed: u64,
    ) -> Result<Match, SituationError> {
        situation.validate(config.best_of, config.fatigue)?;
        if situation.opponent_at_net && !config.opponent.is_playing() {
            return Err(SituationError::OpponentNeverMoves);
        }
        let mut state = Match::new(config, seed).map_err(SituationError::Config)?;
        state.score = Score::at(
            config.best_of,
            situation.points,
            situation.games,
            situation.sets,
            situation.game_server(),
        );
        state.score_view = score_view(&state.score);
        state.rally_length = situation.rally_length;
        let position = |at_net: bool| if at_net { Position::Net } else { Position::Baseline };
        state.agent_position = position(situation.agent_at_net);
        state.opponent_position = position(situation.opponent_at_net);
        state.ball_depth = situation.ball_depth;
        [state.agent_fatigue, state.opponent_fatigue] = situation.fatigue;
        Ok(state)
    }

    /// A match placed at `score`, `rally_length` shots into the point on `court`, both fatigues
    /// as given (the exact evaluation of a policy asks it in every state this way).
    pub fn placed(
        config: MatchConfig,
        score: Score,
        rally_length: u16,
        court: Court,
        fatigue: [f64; 2],
    ) -> Result<Match, ConfigError> {
        let mut state = Match::new(config, 0)?;
        state.score = score;
        state.score_view = score_view(&state.score);
        state.rally_length = rally_length;
        (state.agent_position, state.opponent_position, state.ball_depth) =
            (court.agent, court.opponent, court.depth);
        [state.agent_fatigue, state.opponent_fatigue] = fatigue;
        Ok(state)
    }

    /// This match with both fatigues set before its first shot (a training match's exploring
    /// start, `StartFatigue`), each clamped to [0, 1]; with fatigue off both stay 0.
    pub fn starting_with_fatigue(mut self, fatigue: [f64; 2]) -> Match {
        if self.config.fatigue {
            [self.agent_fatigue, self.opponent_fatigue] =
                fatigue.map(|f| f.clamp(0.0, MAX_FATIGUE));
        }
        self
    }

    pub fn config(&self) -> &MatchConfig {
        &self.config
    }

    pub fn score(&self) -> &Score {
        &self.score
    }

    pub fn stats(&self) -> &MatchStats {
        &self.stats
    }

    pub fn into_stats(self) -> MatchStats {
        self.stats
    }

    /// Every decision so far, by the state the point model sees and the action taken.
    pub fn decisions(&self) -> &DecisionTally {
        &self.decisions
    }

    /// The state of the next decision as the fatigue-free point model sees it.
    pub fn decision_state(&self) -> DecisionState {
        DecisionState::new(
            self.is_pressure_point(),
            self.rally_length,
            self.agent_position == Position::Net,
        )
    }

    pub fn rally_length(&self) -> u16 {
        self.rally_length
    }

    pub fn agent_position(&self) -> Position {
        self.agent_position
    }

    pub fn opponent_position(&self) -> Position {
        self.opponent_position
    }

    pub fn ball_depth(&self) -> BallDepth {
        self.ball_depth
    }

    pub fn fatigue(&self) -> (f64, f64) {
        (self.agent_fatigue, self.opponent_fatigue)
    }

    pub fn agent_serving(&self) -> bool {
        self.score.server() == Player::Agent
    }

    pub fn is_pressure_point(&self) -> bool {
        self.score.is_pressure_point()
    }

    /// Over by the rules or by the step limit.
    pub fn is_over(&self) -> bool {
        self.score.is_over() || self.stats.truncated
    }

    pub fn phase(&self) -> Phase {
        Phase::of(self.rally_length, self.agent_serving())
    }

    pub fn valid_actions(&self) -> &'static [Action] {
        self.phase().actions()
    }

    pub fn action_mask(&self) -> [bool; ACTION_COUNT] {
        self.phase().mask()
    }

    /// The shot context the next shot is played in.
    pub fn shot_context(&self) -> ShotContext {
        ShotContext {
            skill: self.config.skill,
            fatigue_difference: self.agent_fatigue - self.opponent_fatigue,
            pressure: self.score.is_pressure_point(),
            rally_length: self.rally_length,
            agent_at_net: self.agent_position == Position::Net,
            opponent_at_net: self.opponent_position == Position::Net,
            facing_deep: self.config.opponent.is_playing() && self.ball_depth == BallDepth::Deep,
        }
    }

    /// The odds of the agent's shot `action` now (the paper's opponent or a playing one).
    pub fn agent_shot_odds(&self, action: Action) -> ShotOdds {
        let (opponent_win, opponent_lose) = self.opponent_factors;
        shot_odds_with_opponent(action, &self.shot_context(), opponent_win, opponent_lose)
    }

    /// The 18-float observation, unscaled, each feature in its place (`Feature`): the score's
    /// features as kept since the last point, then the shot's.
    pub fn observation(&self) -> Observation {
        let mut o = self.score_view;
        o[Feature::AgentFatigue.index()] = self.agent_fatigue as f32;
        o[Feature::OpponentFatigue.index()] = self.opponent_fatigue as f32;
        o[Feature::RallyLength.index()] = f32::from(self.rally_length);
        o[Feature::AgentPosition.index()] = f32::from(self.agent_position as u8);
        o[Feature::OpponentPosition.index()] = f32::from(self.opponent_position as u8);
        o[Feature::BallDepth.index()] = f32::from(self.ball_depth as u8);
        o
    }

    /// Plays one agent shot against a playing opponent whose shots `opponent` chooses (a
    /// checkpoint, a league's snapshot, an exact policy); it replaces the configured style. If
    /// the policy returns an action of another phase the step fails with the agent's shot played.
    pub fn step_against(
        &mut self,
        action: Action,
        opponent: &mut dyn OpponentPolicy,
    ) -> Result<StepOutcome, StepError> {
        self.check_shot(action)?;
        self.step_playing(action, Chooser::Given(opponent))
    }

    /// A shot may be played: the match goes on and the action is of its phase.
    fn check_shot(&self, action: Action) -> Result<(), StepError> {
        if self.is_over() {
            return Err(StepError::MatchOver);
        }
        let phase = self.phase();
        if action.phase() != phase {
            return Err(StepError::InvalidAction { action, phase, valid: phase.actions() });
        }
        Ok(())
    }

    /// Plays one agent shot.
    pub fn step(&mut self, action: Action) -> Result<StepOutcome, StepError> {
        self.check_shot(action)?;
        match self.config.opponent {
            Opponent::Paper => {}
            Opponent::External => return Err(StepError::NoOpponentPolicy),
            _ => return self.step_playing(action, Chooser::Style),
        }
        let odds = self.agent_shot_odds(action);
        let point_winner = self.draw_point_winner(odds);
        Ok(self.play_shot(action, point_winner))
    }

    /// Plays one agent shot against the paper's opponent with the point's outcome given rather
    /// than drawn (`None`: the rally goes on): what each outcome leads to, for valuing a shot by
    /// all of them (`tennis_solve::game_value`).
    pub fn step_with_outcome(
        &mut self,
        action: Action,
        point_winner: Option<Player>,
    ) -> Result<StepOutcome, StepError> {
        self.check_shot(action)?;
        if self.config.opponent != Opponent::Paper {
            return Err(StepError::OutcomeAgainstPlayingOpponent);
        }
        Ok(self.play_shot(action, point_winner))
    }

    /// The paper's mode's shot with its outcome known: statistics, score, court and fatigue.
    fn play_shot(&mut self, action: Action, point_winner: Option<Player>) -> StepOutcome {
        let agent_serving = self.agent_serving();
        let mut shot = ShotResult {
            action,
            point_winner,
            agent_points: self.score.points(Player::Agent),
            opponent_points: self.score.points(Player::Opponent),
            agent_serving,
            rally_length: self.rally_length,
            match_winner: None,
        };
        let mut terminated = false;
        self.stats.record_action(action);
        let decision = self.decision_state();
        self.decisions.record(decision, action);
        match point_winner {
            Some(winner) => terminated = self.award_point(winner, self.score.is_pressure_point()),
            None => {
                self.rally_length += 1;
                self.move_players(action);
            }
        }
        if self.config.fatigue {
            self.update_fatigue(action, point_winner.is_some());
        }
        shot.match_winner = self.score.winner();
        let reward = step_reward(self.config.reward_mode, &shot);
        self.finish_step(reward, point_winner, terminated)
    }

    /// The step's bookkeeping once its shots are played: steps, return, truncation, the winner.
    fn finish_step(
        &mut self,
        reward: f64,
        point_winner: Option<Player>,
        terminated: bool,
    ) -> StepOutcome {
        self.stats.steps += 1;
        self.stats.episode_return += reward;
        let truncated = !terminated && self.stats.steps >= self.config.max_steps;
        if terminated {
            self.stats.winner = self.score.winner();
        } else if truncated {
            self.stats.truncated = true;
            self.stats.winner = self.score.leader();
            self.stats.episode_return += TRUNCATION_RETURN_PENALTY;
        }
        if terminated || truncated {
            self.stats.sets = self.score.finished_sets().to_vec();
        }
        StepOutcome { reward, point_winner, terminated, truncated }
    }

    /// Records a point won by `winner` (statistics, score, games) and resets the court for the
    /// next; whether it ended the match.
    fn award_point(&mut self, winner: Player, pressure: bool) -> bool {
        let agent_serving = self.agent_serving();
        let won = winner == Player::Agent;
        let points = if agent_serving {
            &mut self.stats.serve_points
        } else {
            &mut self.stats.return_points
        };
        points.record(pressure, won);
        let tiebreak = self.score.in_tiebreak();
        let mut terminated = false;
        let game_winner = match self.score.award_point(winner) {
            PointEffect::None => None,
            PointEffect::Game(w) | PointEffect::Set(w) => Some(w),
            PointEffect::Match(w) => {
                terminated = true;
                Some(w)
            }
        };
        self.score_view = score_view(&self.score);
        if let Some(w) = game_winner {
            self.stats.games[w.index()] += 1;
            let games = match (tiebreak, agent_serving) {
                (true, _) => &mut self.stats.tiebreaks,
                (false, true) => &mut self.stats.service_games,
                (false, false) => &mut self.stats.return_games,
            };
            games.record(w == Player::Agent);
        }
        self.rally_length = 0;
        self.agent_position = Position::Baseline;
        self.opponent_position = Position::Baseline;
        self.ball_depth = BallDepth::Neutral;
        terminated
    }

    /// One agent step against a playing opponent: the agent's shot, the opponent's reply if the
    /// rally goes on, and after a point the opponent's serves of the next points until the agent
    /// has a shot to play (or the match ends). The reward is the mode's reward of the agent's shot
    /// and the point it led to; a point the opponent's serve decides before the agent touches
    /// the ball adds +1 or -1 (`paper` and `points` modes; `match` pays only at the end).
    fn step_playing(
        &mut self,
        action: Action,
        mut chooser: Chooser<'_>,
    ) -> Result<StepOutcome, StepError> {
        let pressure = self.score.is_pressure_point();
        let mut shot = ShotResult {
            action,
            point_winner: None,
            agent_points: self.score.points(Player::Agent),
            opponent_points: self.score.points(Player::Opponent),
            agent_serving: self.agent_serving(),
            rally_length: self.rally_length,
            match_winner: None,
        };
        self.stats.record_action(action);
        let decision = self.decision_state();
        self.decisions.record(decision, action);
        let mut point_winner = self.strike(Player::Agent, action);
        if point_winner.is_none() {
            let reply = self.opponent_choice(&mut chooser)?;
            point_winner = self.strike(Player::Opponent, reply);
        }
        let mut terminated = false;
        let mut untouched_points = 0.0;
        if let Some(winner) = point_winner {
            terminated = self.end_point(winner, pressure);
            while !terminated && !self.agent_serving() {
                let pressure = self.score.is_pressure_point();
                let serve = self.opponent_choice(&mut chooser)?;
                match self.strike(Player::Opponent, serve) {
                    None => break,
                    Some(winner) => {
                        untouched_points += if winner == Player::Agent { 1.0 } else { -1.0 };
                        terminated = self.end_point(winner, pressure);
                    }
                }
            }
        }
        shot.point_winner = point_winner;
        shot.match_winner = self.score.winner();
        let mut reward = step_reward(self.config.reward_mode, &shot);
        if self.config.reward_mode != RewardMode::Match {
            reward += untouched_points;
        }
        Ok(self.finish_step(reward, point_winner, terminated))
    }

    /// A point over in the playing mode: awarded, and both players recover.
    fn end_point(&mut self, winner: Player, pressure: bool) -> bool {
        let terminated = self.award_point(winner, pressure);
        if self.config.fatigue {
            self.agent_fatigue = (self.agent_fatigue - POINT_RECOVERY).max(0.0);
            self.opponent_fatigue = (self.opponent_fatigue - POINT_RECOVERY).max(0.0);
        }
        terminated
    }

    /// The opponent's shots so far in this point, when it is about to strike.
    pub fn opponent_shots(&self) -> u16 {
        if self.agent_serving() {
            self.rally_length.saturating_sub(1)
        } else {
            self.rally_length
        }
    }

    /// What the opponent sees when it is about to strike, as the agent's observation would show
    /// it from the opponent's seat (a network trained in the agent's seat can play the opponent).
    pub fn opponent_observation(&self) -> Observation {
        crate::observation::seat_swapped(&self.observation(), self.opponent_shots())
    }

    /// The opponent's phase when it is about to strike.
    pub fn opponent_phase(&self) -> Phase {
        Phase::of(self.opponent_shots(), !self.agent_serving())
    }

    /// The playing opponent's next shot: drawn from its style's table, or the caller's policy's.
    fn opponent_choice(&mut self, chooser: &mut Chooser<'_>) -> Result<Action, StepError> {
        let phase = self.opponent_phase();
        let action = match chooser {
            Chooser::Given(policy) => policy.choose(self),
            Chooser::Style => {
                let table = match self.config.opponent.table() {
                    Some(table) => *table,
                    None => adaptive_table(&self.stats.action_counts),
                };
                let u: f64 = self.rng.random();
                table.pick(
                    phase,
                    self.opponent_position == Position::Net,
                    self.agent_position == Position::Net,
                    u,
                )
            }
        };
        if action.phase() != phase {
            return Err(StepError::InvalidOpponentAction { action, phase });
        }
        Ok(action)
    }

    /// One shot of the playing mode by `striker`, seen from its side: the odds by both skills,
    /// positions, the depth it faces, pressure, its own shots so far and both fatigues; the draw;
    /// if the rally goes on, the striker's count and the court after its shot; its fatigue.
    /// The point's winner, if the shot ended it.
    fn strike(&mut self, striker: Player, action: Action) -> Option<Player> {
        let agent = striker == Player::Agent;
        let (own_at_net, other_at_net) = if agent {
            (self.agent_position, self.opponent_position)
        } else {
            (self.opponent_position, self.agent_position)
        };
        let (own_fatigue, other_fatigue) = if agent {
            (self.agent_fatigue, self.opponent_fatigue)
        } else {
            (self.opponent_fatigue, self.agent_fatigue)
        };
        let context = ShotContext {
            skill: self.config.skill,
            fatigue_difference: own_fatigue - other_fatigue,
            pressure: self.score.is_pressure_point(),
            rally_length: if agent { self.rally_length } else { self.opponent_shots() },
            agent_at_net: own_at_net == Position::Net,
            opponent_at_net: other_at_net == Position::Net,
            facing_deep: self.ball_depth == BallDepth::Deep,
        };
        let (win, lose) =
            if agent { self.opponent_factors } else { self.opponent_striking_factors };
        let odds = shot_odds_with_opponent(action, &context, win, lose);
        let outcome = self.draw_point_winner(odds);
        let winner = match (outcome, agent) {
            (Some(p), true) => Some(p),
            (Some(p), false) => Some(p.other()),
            (None, _) => None,
        };
        if winner.is_none() {
            if agent {
                self.rally_length += 1;
                self.move_players(action);
            } else {
                let court = Court {
                    agent: self.opponent_position,
                    opponent: self.agent_position,
                    depth: self.ball_depth,
                }
                .after(action);
                (self.opponent_position, self.agent_position, self.ball_depth) =
                    (court.agent, court.opponent, court.depth);
            }
        }
        if self.config.fatigue {
            let fatigue = if agent { &mut self.agent_fatigue } else { &mut self.opponent_fatigue };
            *fatigue = (*fatigue + AGENT_INTENSITY[action.id()]).min(MAX_FATIGUE);
        }
        winner
    }

    fn draw_point_winner(&mut self, odds: ShotOdds) -> Option<Player> {
        let u: f64 = self.rng.random();
        if u < odds.win {
            Some(Player::Agent)
        } else if u < odds.win + odds.lose {
            Some(Player::Opponent)
        } else {
            None
        }
    }

    /// Where the players and the ball are after a shot that keeps the rally going.
    fn move_players(&mut self, action: Action) {
        let court = Court {
            agent: self.agent_position,
            opponent: self.opponent_position,
            depth: self.ball_depth,
        }
        .after(action);
        (self.agent_position, self.opponent_position, self.ball_depth) =
            (court.agent, court.opponent, court.depth);
    }

    /// Fatigue after the shot; `rally_length` is already the value after the shot.
    fn update_fatigue(&mut self, action: Action, point_ended: bool) {
        self.agent_fatigue = (self.agent_fatigue + AGENT_INTENSITY[action.id()]).min(MAX_FATIGUE);
        let opponent_effort =
            OPPONENT_INTENSITY * (1.0 + OPPONENT_RALLY_COEFFICIENT * f64::from(self.rally_length));
        self.opponent_fatigue = (self.opponent_fatigue + opponent_effort).min(MAX_FATIGUE);
        if point_ended {
            self.agent_fatigue = (self.agent_fatigue - POINT_RECOVERY).max(0.0);
            self.opponent_fatigue = (self.opponent_fatigue - POINT_RECOVERY).max(0.0);
        }
    }
}

/// The observation's score features for `score`, every other feature zero.
pub fn score_view(score: &Score) -> Observation {
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    let [agent_points, opponent_points] = score.display_points();
    let [deuce, agent_advantage, opponent_advantage] = score.deuce_flags();
    let mut o = [0.0; OBSERVATION_SIZE];
    o[Feature::AgentPoints.index()] = f32::from(agent_points);
    o[Feature::OpponentPoints.index()] = f32::from(opponent_points);
    o[Feature::AgentGames.index()] = f32::from(score.games(Player::Agent));
    o[Feature::OpponentGames.index()] = f32::from(score.games(Player::Opponent));
    o[Feature::AgentSets.index()] = f32::from(score.sets(Player::Agent));
    o[Feature::OpponentSets.index()] = f32::from(score.sets(Player::Opponent));
    o[Feature::AgentServing.index()] = flag(score.server() == Player::Agent);
    o[Feature::Deuce.index()] = flag(deuce);
    o[Feature::AgentAdvantage.index()] = flag(agent_advantage);
    o[Feature::OpponentAdvantage.index()] = flag(opponent_advantage);
    o[Feature::Tiebreak.index()] = flag(score.in_tiebreak());
    o[Feature::AdCourt.index()] = flag(score.is_ad_court());
    o
}
