//! The reading of a policy in the game as played (`read_matches`): exact where the control
//! variate is the policy's own value, unbiased whatever the values, and narrow where they are
//! the game's; its decisions priced by the game's action values, their regrets summing to the
//! shortfall from the optimum.

use tennis_sim::{Action, BestOf, Match, MatchConfig, Observation, Phase, Policy};
use tennis_solve::{
    evaluate, match_seed, point_optimum, read_matches, read_policy, solve, Agent, GameRegret,
    GameSpec, GameValue, GameValues, Mean, OptimumPolicy, Rounding, VALUES_SPACING,
};
use tennis_solve::{ObservationPolicy, OraclePolicy, PolicyTable};

const SKILL: f64 = 0.9;

fn best_of_one(fatigue: bool) -> MatchConfig {
    MatchConfig { best_of: BestOf::One, fatigue, ..MatchConfig::evaluation(SKILL) }
}

fn point_optimum_reads(values: &GameValues, config: MatchConfig, matches: u64) -> GameValue {
    let mut player = OraclePolicy::new(SKILL);
    let mut choose = |states: &[&Match]| -> Vec<Action> {
        states.iter().map(|m| player.select_action(m)).collect()
    };
    let seeds = (0..matches).map(|i| match_seed(77, SKILL, i));
    GameValue::of(&read_matches(values, config, seeds, 0, &mut choose).expect("the policy plays"))
}

#[test]
fn a_policy_read_with_its_own_values_reads_its_value_in_every_match() {
    // Fatigue off, the point optimum's own exact values: every point's d is 0, so every match
    // reads the start's value, whoever won it.
    let played = point_optimum(SKILL);
    let spec = GameSpec::fatigue_free(SKILL, BestOf::One);
    let values = GameValues::new(&evaluate(
        &spec,
        Rounding::Interpolate,
        Agent::PointPolicy(&played),
        |_| true,
    ));
    let read = point_optimum_reads(&values, best_of_one(false), 300);
    assert!(read.sampled.half_width > 0.03, "the matches' winners differ: {read:?}");
    assert!((read.value.mean - values.start()).abs() < 2e-6, "{read:?} against {}", values.start());
    assert!(read.value.half_width < 1e-6, "{read:?}");
    assert!(read.dropped < 1e-5);
}

#[test]
fn the_reading_is_the_match_win_whatever_the_values() {
    // Fatigue on, values that ignore it (the fatigue-free solve, which reads each point as if
    // both players were fresh): still unbiased, the mean of (reading - won) within 4.5 standard
    // errors of 0 over 3,000 matches (if not as narrow as the game's values make it, below).
    let values = GameValues::new(&solve(
        &GameSpec::fatigue_free(SKILL, BestOf::One),
        Rounding::Interpolate,
        |_| true,
    ));
    let config = best_of_one(true);
    let mut player = OraclePolicy::new(SKILL);
    let mut choose = |states: &[&Match]| -> Vec<Action> {
        states.iter().map(|m| player.select_action(m)).collect()
    };
    let readings =
        read_matches(&values, config, (0..3000).map(|i| match_seed(78, SKILL, i)), 0, &mut choose)
            .unwrap();
    let gap = Mean::of(readings.iter().map(|r| r.value - f64::from(u8::from(r.won))));
    assert!(gap.mean.abs() < 4.5 / 1.96 * gap.half_width, "{gap:?}");
    assert!(gap.half_width > 0.0 && gap.half_width < 0.02, "{gap:?}");
}

#[test]
fn the_games_values_read_a_policy_to_a_tenth_of_a_point_in_a_thousand_matches() {
    // The game's own values (the cache's grid, 0.1): the point optimum's match-win in the game as
    // played to within +-0.1 points of match-win (95%) from 1,000 matches of best of one, where
    // counting wins gives +-3 points.
    let values = GameValues::solved(SKILL, BestOf::One, VALUES_SPACING);
    let read = point_optimum_reads(&values, best_of_one(true), 1000);
    assert!(read.value.half_width < 0.001 && read.sampled.half_width > 0.02, "{read:?}");
    // The sampled check's 2,000,000 matches (docs/results/game-optimum.md): 58.548 +- 0.068%.
    assert!((read.value.mean - 0.58548).abs() < read.value.half_width + 0.00068, "{read:?}");
}

#[test]
fn values_of_another_game_are_refused() {
    let values = GameValues::new(&solve(
        &GameSpec::fatigue_free(0.5, BestOf::One),
        Rounding::Interpolate,
        |_| true,
    ));
    let mut choose =
        |states: &[&Match]| -> Vec<Action> { vec![Action::ServeFlatWide; states.len()] };
    let error = read_matches(&values, best_of_one(true), [1], 0, &mut choose).unwrap_err();
    assert!(error.contains("skill 0.5"), "{error}");
    let values = GameValues::new(&solve(
        &GameSpec::fatigue_free(SKILL, BestOf::One),
        Rounding::Interpolate,
        |_| true,
    ));
    let mut wrong =
        |states: &[&Match]| -> Vec<Action> { vec![Action::ServeFlatWide; states.len() + 1] };
    let error = read_matches(&values, best_of_one(true), [1], 0, &mut wrong).unwrap_err();
    assert!(error.contains("2 actions for 1 states"), "{error}");
}

#[test]
fn the_games_action_values_are_its_solve_and_its_players() {
    // A coarse best-of-one solve (grid 0.5): at the match's start the best action's value is the
    // start's value; one shot into the point (the opponent's fatigue at the point's start on the
    // grid) the best action is the solved player's, and no action is worth more.
    let solution =
        solve(&GameSpec::paper(SKILL, BestOf::One, 0.5), Rounding::Interpolate, |_| true);
    let (values, player) = (GameValues::new(&solution), OptimumPolicy::new(&solution));
    let mut state = Match::new(best_of_one(true), 5).unwrap();
    let best = |state: &Match| {
        let q = values.action_values(state).expect("a state a point reaches");
        q.iter().copied().fold((Action::ServeFlatWide, f64::NEG_INFINITY), |b, x| {
            if x.1 > b.1 {
                x
            } else {
                b
            }
        })
    };
    assert!(
        (best(&state).1 - values.start()).abs() < 1e-6,
        "{:?} {}",
        best(&state),
        values.start()
    );
    assert_eq!(best(&state).0, player.choose(&state));
    state.step_with_outcome(player.choose(&state), None).unwrap();
    let q = values.action_values(&state).unwrap();
    assert_eq!(q.len(), state.valid_actions().len());
    assert_eq!(best(&state).0, player.choose(&state), "{q:?}");
    // Over: no values.
    let mut over = Match::new(best_of_one(true), 6).unwrap();
    let mut player_ref = &player;
    tennis_sim::play_out(&mut over, &mut player_ref).unwrap();
    assert!(values.action_values(&over).is_none());
}

/// The point optimum, but the lob at every rally shot: a policy that gives something up.
struct LobInRallies(OraclePolicy);

impl LobInRallies {
    fn lob_in_rallies(action: Action) -> Action {
        if action.phase() == Phase::Rally {
            Action::DefensiveLob
        } else {
            action
        }
    }

    fn chooser(&mut self) -> impl FnMut(&[&Match]) -> Vec<Action> + '_ {
        |states: &[&Match]| {
            states.iter().map(|m| Self::lob_in_rallies(self.0.select_action(m))).collect()
        }
    }
}

impl ObservationPolicy for LobInRallies {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        self.0.choose(observations).into_iter().map(Self::lob_in_rallies).collect()
    }
}

/// `matches` matches read and priced by `values`, split across the worker threads, each with
/// a chooser of its own.
fn priced<C: FnMut(&[&Match]) -> Vec<Action>>(
    values: &GameValues,
    config: MatchConfig,
    matches: u64,
    chooser: impl Fn() -> C + Sync,
) -> GameRegret {
    let readings = read_policy(values, config, matches, matches, 79, chooser).unwrap();
    assert!(readings.iter().all(|r| r.priced.is_some()));
    GameRegret::of(&readings).expect("priced matches")
}

/// A chooser of the point optimum's shots.
fn point_optimum_chooser(oracle: &OraclePolicy) -> impl FnMut(&[&Match]) -> Vec<Action> {
    let mut player = oracle.clone();
    move |states: &[&Match]| states.iter().map(|m| player.select_action(m)).collect()
}

#[test]
fn priced_regrets_sum_to_the_shortfall_from_the_optimum() {
    // Fatigue off, the optimum's exact values (the fatigue-free solve): the point optimum gives
    // up nothing anywhere, and a policy that lobs at every rally shot gives up, summed over a
    // match's decisions, what its exact match-win (`PolicyTable`) falls short of the optimum's
    // (the performance difference lemma): within 4.5 standard errors over 2,000 matches.
    let values = GameValues::new(&solve(
        &GameSpec::fatigue_free(SKILL, BestOf::One),
        Rounding::Interpolate,
        |_| true,
    ));
    let config = best_of_one(false);
    let oracle = OraclePolicy::new(SKILL);
    let none = priced(&values, config, 50, || point_optimum_chooser(&oracle));
    assert!(none.total.mean.abs() < 1e-9 && none.at_zero_share == [1.0; 3], "{none:?}");
    let mut lobbing = LobInRallies(OraclePolicy::new(SKILL));
    let exact = PolicyTable::build(&mut lobbing, BestOf::One, 0.0).unwrap().value(SKILL);
    let shortfall = values.start() - exact.match_win;
    let regret = priced(&values, config, 2000, || {
        let mut lobbing = LobInRallies(oracle.clone());
        move |states: &[&Match]| lobbing.chooser()(states)
    });
    assert!(shortfall > 0.05, "the lob gives up: {shortfall}");
    assert!(
        (regret.total.mean - shortfall).abs() < 4.5 / 1.96 * regret.total.half_width,
        "{regret:?} against {shortfall}"
    );
    // All of it in the rallies, and the serve and return are the optimum's.
    let [serve, ret, rally] = regret.per_match.map(|m| m.mean);
    assert!(serve.abs() < 1e-9 && ret.abs() < 1e-9 && rally > 0.05, "{regret:?}");
    assert!(regret.at_zero_share[Phase::Rally.index()] < 0.5, "{regret:?}");
}

#[test]
fn with_fatigue_the_games_optimum_gives_up_nothing_and_the_point_optimum_its_shortfall() {
    // Fatigue on, a best-of-one solve at the values' grid (0.1): its own player's decisions are
    // priced at next to nothing; the point optimum's regrets sum to the gain the sampled check
    // measured (the game's optimum played against it on 2,000,000 matches' seeds,
    // docs/results/game-optimum/sample.jsonl: +0.953 +- 0.057 points), within the two intervals
    // and 0.2 points for the grid, and all of it in the rallies.
    let solution =
        solve(&GameSpec::paper(SKILL, BestOf::One, VALUES_SPACING), Rounding::Interpolate, |_| {
            true
        });
    let (values, player) = (GameValues::new(&solution), OptimumPolicy::new(&solution));
    let config = best_of_one(true);
    let own = priced(&values, config, 30, || {
        |states: &[&Match]| states.iter().map(|m| player.choose(m)).collect()
    });
    assert!(own.total.mean < 0.0005, "{own:?}");
    let oracle = OraclePolicy::new(SKILL);
    let regret = priced(&values, config, 150, || point_optimum_chooser(&oracle));
    let (gain, gain_half_width) = (0.0095285, 0.00057);
    assert!(
        (regret.total.mean - gain).abs() < regret.total.half_width + gain_half_width + 0.002,
        "{regret:?} against {gain}"
    );
    let [serve, ret, rally] = regret.per_match.map(|m| m.mean);
    assert!(serve < 0.0002 && ret < 0.0002 && rally > 0.005, "{regret:?}");
}
