//! The 18-float observation by name: each feature's place, its scale to about [0, 1] and the
//! largest value the rules give it, and the decision an observation poses (its phase and the
//! point model's state). Everything that reads an observation (validation, the Python package,
//! scripts) takes the places from here.

use crate::action::Phase;
use crate::decisions::DecisionState;
use crate::rules::{MAX_FATIGUE, PRESSURE_POINTS};
use thiserror::Error;

pub const OBSERVATION_SIZE: usize = 18;
pub type Observation = [f32; OBSERVATION_SIZE];

/// The observation's features, in the contract's order (`Feature as usize` is the place).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Feature {
    /// Displayed points: 0-3 for love to 40, 4 for advantage; tiebreak points as they are.
    AgentPoints,
    OpponentPoints,
    AgentGames,
    OpponentGames,
    AgentSets,
    OpponentSets,
    /// 1 when the agent serves this point.
    AgentServing,
    Deuce,
    AgentAdvantage,
    OpponentAdvantage,
    Tiebreak,
    AgentFatigue,
    OpponentFatigue,
    /// 1 on the ad side of the court.
    AdCourt,
    /// Shots of the point so far: 0 at the serve or the return.
    RallyLength,
    /// 0 baseline, 1 midcourt, 2 net.
    AgentPosition,
    OpponentPosition,
    /// 0 short, 1 neutral, 2 deep.
    BallDepth,
}

impl Feature {
    pub const ALL: [Feature; OBSERVATION_SIZE] = [
        Feature::AgentPoints,
        Feature::OpponentPoints,
        Feature::AgentGames,
        Feature::OpponentGames,
        Feature::AgentSets,
        Feature::OpponentSets,
        Feature::AgentServing,
        Feature::Deuce,
        Feature::AgentAdvantage,
        Feature::OpponentAdvantage,
        Feature::Tiebreak,
        Feature::AgentFatigue,
        Feature::OpponentFatigue,
        Feature::AdCourt,
        Feature::RallyLength,
        Feature::AgentPosition,
        Feature::OpponentPosition,
        Feature::BallDepth,
    ];

    /// Its place in the observation.
    pub const fn index(self) -> usize {
        self as usize
    }

    pub const fn name(self) -> &'static str {
        match self {
            Feature::AgentPoints => "agent_points",
            Feature::OpponentPoints => "opponent_points",
            Feature::AgentGames => "agent_games",
            Feature::OpponentGames => "opponent_games",
            Feature::AgentSets => "agent_sets",
            Feature::OpponentSets => "opponent_sets",
            Feature::AgentServing => "agent_serving",
            Feature::Deuce => "deuce",
            Feature::AgentAdvantage => "agent_advantage",
            Feature::OpponentAdvantage => "opponent_advantage",
            Feature::Tiebreak => "tiebreak",
            Feature::AgentFatigue => "agent_fatigue",
            Feature::OpponentFatigue => "opponent_fatigue",
            Feature::AdCourt => "ad_court",
            Feature::RallyLength => "rally_length",
            Feature::AgentPosition => "agent_position",
            Feature::OpponentPosition => "opponent_position",
            Feature::BallDepth => "ball_depth",
        }
    }

    /// The factor that brings it to about [0, 1]: points / 4, games / 6, sets / 2, flags and
    /// fatigues as they are, rally length / 8, positions and depth / 2.
    pub const fn scale(self) -> f32 {
        match self {
            Feature::AgentPoints | Feature::OpponentPoints => 0.25,
            Feature::AgentGames | Feature::OpponentGames => 1.0 / 6.0,
            Feature::RallyLength => 0.125,
            Feature::AgentSets
            | Feature::OpponentSets
            | Feature::AgentPosition
            | Feature::OpponentPosition
            | Feature::BallDepth => 0.5,
            _ => 1.0,
        }
    }

    /// The largest value the rules give it; none for counts the rules leave unbounded (tiebreak
    /// points, rally length).
    pub fn bound(self) -> Option<f32> {
        match self {
            Feature::AgentPoints | Feature::OpponentPoints | Feature::RallyLength => None,
            // A set ends at 7 games (7-5 or 7-6); a best-of-three match at 2 sets.
            Feature::AgentGames | Feature::OpponentGames => Some(7.0),
            Feature::AgentFatigue | Feature::OpponentFatigue => Some(MAX_FATIGUE as f32),
            Feature::AgentSets
            | Feature::OpponentSets
            | Feature::AgentPosition
            | Feature::OpponentPosition
            | Feature::BallDepth => Some(2.0),
            _ => Some(1.0),
        }
    }

    /// This feature of an observation.
    pub fn of(self, observation: &[f32]) -> f32 {
        observation[self.index()]
    }
}

/// Per feature, the factor that brings the observation to about [0, 1] (`Feature::scale`).
pub const OBSERVATION_SCALE: Observation = {
    let mut scale = [0.0; OBSERVATION_SIZE];
    let mut i = 0;
    while i < OBSERVATION_SIZE {
        scale[i] = Feature::ALL[i].scale();
        i += 1;
    }
    scale
};

/// The features that come in pairs, one for each player (the agent's first).
const PAIRED: [(Feature, Feature); 5] = [
    (Feature::AgentPoints, Feature::OpponentPoints),
    (Feature::AgentGames, Feature::OpponentGames),
    (Feature::AgentSets, Feature::OpponentSets),
    (Feature::AgentAdvantage, Feature::OpponentAdvantage),
    (Feature::AgentFatigue, Feature::OpponentFatigue),
];

/// The same moment seen from the other seat: each pair of the players' features swapped (and
/// their positions) and the serve flag flipped; the rally length, which counts the striker's own
/// shots, is the caller's (`Match::opponent_observation`).
pub fn seat_swapped(observation: &Observation, rally_length: u16) -> Observation {
    let mut o = *observation;
    for (a, b) in PAIRED.iter().chain(&[(Feature::AgentPosition, Feature::OpponentPosition)]) {
        o.swap(a.index(), b.index());
    }
    o[Feature::AgentServing.index()] = 1.0 - o[Feature::AgentServing.index()];
    o[Feature::RallyLength.index()] = f32::from(rally_length);
    o
}

/// A pressure point: both players at 3 points or more (deuce or advantage in a game, 3-3 on in a
/// tiebreak), read from the points the observation shows.
fn shows_pressure(observation: &[f32]) -> bool {
    [Feature::AgentPoints, Feature::OpponentPoints]
        .iter()
        .all(|f| f.of(observation) >= f32::from(PRESSURE_POINTS))
}

/// Where the point state keeps an observation's feature (1) and where it clears it (0): it keeps
/// what a point's odds depend on (the serve, both fatigues, the rally length, both positions, the
/// ball's depth) and clears the score, whose one effect on the odds, pressure, it carries in the
/// `Deuce` place (`point_state`).
pub const POINT_STATE_KEPT: Observation = {
    let mut kept = [0.0; OBSERVATION_SIZE];
    let mut i = 0;
    while i < OBSERVATION_SIZE {
        kept[i] = match Feature::ALL[i] {
            Feature::AgentServing
            | Feature::AgentFatigue
            | Feature::OpponentFatigue
            | Feature::RallyLength
            | Feature::AgentPosition
            | Feature::OpponentPosition
            | Feature::BallDepth => 1.0,
            _ => 0.0,
        };
        i += 1;
    }
    kept
};

/// The place where the point state carries the pressure flag.
pub const POINT_STATE_PRESSURE: Feature = Feature::Deuce;

/// The place where the point-and-phase state carries the rally flag (`point_phase_state`).
pub const POINT_STATE_RALLY: Feature = Feature::Tiebreak;

/// An observation (a row of 18) reduced in place to the point's state: the score cleared, pressure
/// in the `Deuce` place (`POINT_STATE_KEPT`). When bootstrapping stops at the end of every point
/// (the points reward's `Horizon::Point`), every value the agent learns is a function of it alone:
/// two moments of a match that differ only in their score, pressure aside, are the same decision.
pub fn point_state(observation: &mut [f32]) {
    let pressure = shows_pressure(observation);
    for (value, kept) in observation.iter_mut().zip(POINT_STATE_KEPT) {
        *value *= kept;
    }
    observation[POINT_STATE_PRESSURE.index()] = f32::from(u8::from(pressure));
}

/// The point state with the phase shown as well: 1 in the `Tiebreak` place at a rally shot, 0 at
/// the serve or the return (`POINT_STATE_RALLY`). In the point state only the rally length, 0
/// against 1, tells the first rally shot from the serve and the return; with the flag the network
/// can set the phases apart without bending its values along the rally length.
pub fn point_phase_state(observation: &mut [f32]) {
    let rally = Feature::RallyLength.of(observation) >= 1.0;
    point_state(observation);
    observation[POINT_STATE_RALLY.index()] = f32::from(u8::from(rally));
}

/// Where the point-and-fatigue state carries the shapes of both fatigues (`point_fatigue_state`),
/// in places the point state clears: the weights `1 - f^2` of the agent's fatigue and the
/// opponent's (the fatigue price's, `--fatigue-price`), then a hat function of their difference
/// at each of `FATIGUE_DIFFERENCE_KNOTS`.
pub const POINT_STATE_FATIGUE_SHAPES: [Feature; 7] = [
    Feature::AgentPoints,
    Feature::OpponentPoints,
    Feature::AgentGames,
    Feature::OpponentGames,
    Feature::AgentSets,
    Feature::OpponentSets,
    Feature::AgentAdvantage,
];

/// The fatigue differences (the agent's less the opponent's, the one thing a shot's odds read of
/// fatigue) where the point-and-fatigue state's hats peak, a hat's half-width apart; differences
/// beyond the outer ones read as those.
pub const FATIGUE_DIFFERENCE_KNOTS: [f32; 5] = [-0.3, -0.15, 0.0, 0.15, 0.3];

/// The shapes of both fatigues in `POINT_STATE_FATIGUE_SHAPES`' order: `1 - f^2` of each, then
/// the hats of their difference, which sum to 1 (a piecewise-linear code of it).
pub fn fatigue_shapes(agent: f32, opponent: f32) -> [f32; 7] {
    let width = FATIGUE_DIFFERENCE_KNOTS[1] - FATIGUE_DIFFERENCE_KNOTS[0];
    let (low, high) = (FATIGUE_DIFFERENCE_KNOTS[0], FATIGUE_DIFFERENCE_KNOTS[4]);
    let difference = (agent - opponent).clamp(low, high);
    let mut shapes = [0.0; 7];
    shapes[0] = 1.0 - agent * agent;
    shapes[1] = 1.0 - opponent * opponent;
    for (shape, knot) in shapes[2..].iter_mut().zip(FATIGUE_DIFFERENCE_KNOTS) {
        *shape = (1.0 - (difference - knot).abs() / width).max(0.0);
    }
    shapes
}

/// The point state with the shapes of both fatigues beside them (`fatigue_shapes`, in the places
/// `POINT_STATE_FATIGUE_SHAPES` names): what a fatigue-priced objective's margins are made of,
/// given to the network as inputs rather than left for its first layer to bend out of two raw
/// fatigues.
pub fn point_fatigue_state(observation: &mut [f32]) {
    let shapes = fatigue_shapes(
        Feature::AgentFatigue.of(observation),
        Feature::OpponentFatigue.of(observation),
    );
    point_state(observation);
    for (place, shape) in POINT_STATE_FATIGUE_SHAPES.iter().zip(shapes) {
        observation[place.index()] = shape;
    }
}

/// An observation the rules cannot make: the wrong size, or a rally length that is not a count.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("{0}")]
pub struct InvalidObservation(pub String);

impl From<String> for InvalidObservation {
    fn from(message: String) -> InvalidObservation {
        InvalidObservation(message)
    }
}

/// The decision an observation poses: its phase (from the rally length and who serves) and the
/// point model's state (pressure, rally length, the agent at the net). An observation whose size
/// or rally length is not one the rules make is an error.
pub fn decision_of(observation: &[f32]) -> Result<(Phase, DecisionState), InvalidObservation> {
    if observation.len() != OBSERVATION_SIZE {
        return Err(format!(
            "an observation has {OBSERVATION_SIZE} floats, not {}",
            observation.len()
        )
        .into());
    }
    let rally = Feature::RallyLength.of(observation);
    if !(rally >= 0.0 && rally.fract() == 0.0 && rally <= f32::from(u16::MAX)) {
        return Err(format!("rally length {rally} is not a count").into());
    }
    let rally = rally as u16;
    let pressure = shows_pressure(observation);
    let at_net = Feature::AgentPosition.of(observation) == 2.0;
    let serving = Feature::AgentServing.of(observation) == 1.0;
    Ok((Phase::of(rally, serving), DecisionState::new(pressure, rally, at_net)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_are_in_place_order_with_distinct_names() {
        for (place, feature) in Feature::ALL.iter().enumerate() {
            assert_eq!(feature.index(), place);
        }
        let mut names: Vec<&str> = Feature::ALL.iter().map(|f| f.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), OBSERVATION_SIZE);
        assert_eq!(OBSERVATION_SCALE[Feature::RallyLength.index()], 0.125);
    }

    #[test]
    fn the_point_fatigue_state_adds_the_fatigue_shapes_in_cleared_places() {
        for place in POINT_STATE_FATIGUE_SHAPES {
            assert_eq!(POINT_STATE_KEPT[place.index()], 0.0, "{place:?} is a cleared place");
            assert_ne!(place, POINT_STATE_PRESSURE);
        }
        let mut game = crate::Match::new(crate::MatchConfig::evaluation(0.5), 3).unwrap();
        game = game.starting_with_fatigue([0.8, 0.6]);
        let observation = game.observation();
        let (mut point, mut fatigue) = (observation, observation);
        point_state(&mut point);
        point_fatigue_state(&mut fatigue);
        let shapes: Vec<f32> =
            POINT_STATE_FATIGUE_SHAPES.iter().map(|place| fatigue[place.index()]).collect();
        // 1 - 0.64, 1 - 0.36; the difference 0.2 between the knots 0.15 and 0.3: 2/3 and 1/3.
        let expected = [0.36, 0.64, 0.0, 0.0, 0.0, 2.0 / 3.0, 1.0 / 3.0];
        for (got, want) in shapes.iter().zip(expected) {
            assert!((got - want).abs() < 1e-5, "{shapes:?}");
        }
        for place in POINT_STATE_FATIGUE_SHAPES {
            fatigue[place.index()] = point[place.index()];
        }
        assert_eq!(fatigue, point, "the point state elsewhere");
        // The hats are a partition of unity, and clamp beyond the outer knots.
        for (agent, opponent) in [(0.0, 1.0), (1.0, 0.0), (0.31, 0.3), (0.5, 0.5), (0.97, 0.93)] {
            let shapes = fatigue_shapes(agent, opponent);
            assert!((shapes[2..].iter().sum::<f32>() - 1.0).abs() < 1e-6, "{shapes:?}");
        }
        assert_eq!(fatigue_shapes(0.0, 1.0)[2..], [1.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(fatigue_shapes(1.0, 0.0)[2..], [0.0, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn the_point_phase_state_adds_the_rally_flag_to_the_point_state() {
        use rand::{Rng, SeedableRng};
        let mut game = crate::Match::new(crate::MatchConfig::evaluation(0.5), 11).unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let mut seen = [0u32; 2];
        while !game.is_over() {
            let observation = game.observation();
            let (mut point, mut phase) = (observation, observation);
            point_state(&mut point);
            point_phase_state(&mut phase);
            let actions = game.valid_actions();
            let rally = actions[0].phase() == crate::Phase::Rally;
            assert_eq!(phase[POINT_STATE_RALLY.index()], f32::from(u8::from(rally)));
            assert_eq!(POINT_STATE_KEPT[POINT_STATE_RALLY.index()], 0.0, "a cleared place");
            point[POINT_STATE_RALLY.index()] = phase[POINT_STATE_RALLY.index()];
            assert_eq!(point, phase, "the point state elsewhere");
            seen[usize::from(rally)] += 1;
            game.step(actions[rng.random_range(0..actions.len())]).unwrap();
        }
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    #[test]
    fn the_point_state_keeps_the_point_and_clears_the_score() {
        use rand::{Rng, SeedableRng};
        // A whole match of random play at evaluation length: every state it passes through.
        let mut game = crate::Match::new(crate::MatchConfig::evaluation(0.5), 7).unwrap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let (mut pressure_seen, mut calm_seen) = (0, 0);
        while !game.is_over() {
            let observation = game.observation();
            let mut state = observation;
            point_state(&mut state);
            let pressure = state[POINT_STATE_PRESSURE.index()];
            assert_eq!(pressure == 1.0, game.is_pressure_point(), "{observation:?}");
            if pressure == 1.0 {
                pressure_seen += 1;
            } else {
                calm_seen += 1;
            }
            for feature in Feature::ALL.into_iter().filter(|&f| f != POINT_STATE_PRESSURE) {
                let kept = POINT_STATE_KEPT[feature.index()] * feature.of(&observation);
                assert_eq!(feature.of(&state), kept, "{feature:?}");
            }
            let actions = game.valid_actions();
            game.step(actions[rng.random_range(0..actions.len())]).unwrap();
        }
        assert!(pressure_seen > 0 && calm_seen > 0, "{pressure_seen} / {calm_seen}");
        // A tiebreak shows raw counts: 5-4 is a pressure point, 6-2 is not.
        let mut tiebreak = [0.0; OBSERVATION_SIZE];
        tiebreak[Feature::Tiebreak.index()] = 1.0;
        for (points, pressure) in [([5.0, 4.0], 1.0), ([6.0, 2.0], 0.0)] {
            let mut state = tiebreak;
            state[Feature::AgentPoints.index()] = points[0];
            state[Feature::OpponentPoints.index()] = points[1];
            point_state(&mut state);
            assert_eq!(state[POINT_STATE_PRESSURE.index()], pressure, "{points:?}");
            assert_eq!(state.iter().sum::<f32>(), pressure, "the score cleared");
        }
        // Kept: the serve, both fatigues, the rally, both positions, the depth.
        assert_eq!(POINT_STATE_KEPT.iter().sum::<f32>(), 7.0);
    }

    #[test]
    fn a_bad_observation_poses_no_decision() {
        assert!(decision_of(&[0.0; 17]).unwrap_err().0.contains("18 floats"));
        let mut observation = [0.0; OBSERVATION_SIZE];
        observation[Feature::RallyLength.index()] = 1.5;
        assert!(decision_of(&observation).unwrap_err().0.contains("rally length"));
        observation[Feature::RallyLength.index()] = 0.0;
        observation[Feature::AgentServing.index()] = 1.0;
        assert_eq!(decision_of(&observation).unwrap().0, Phase::Serve);
    }
}
