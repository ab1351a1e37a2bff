//! Match-level rules checked through the public API: phases and errors, the greedy choice over
//! the valid actions, the observation,
//! positions and fatigue shot by shot, truncation, reward modes and determinism by seed.

use tennis_sim::*;

fn training(skill: f64) -> MatchConfig {
    MatchConfig::training(skill)
}

#[test]
fn the_start_of_a_match() {
    let state = Match::new(training(0.5), 1).unwrap();
    assert_eq!(state.phase(), Phase::Serve);
    assert_eq!(
        state.valid_actions(),
        &[Action::ServeFlatWide, Action::ServeFlatT, Action::ServeKickBody]
    );
    let mut mask = [false; ACTION_COUNT];
    mask[..3].fill(true);
    assert_eq!(state.action_mask(), mask);
    let expected: Observation =
        [0., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 1.];
    assert_eq!(state.observation(), expected);
}

#[test]
fn invalid_actions_are_errors_never_replaced() {
    let mut state = Match::new(training(0.5), 3).unwrap();
    for action in [Action::ReturnBlock, Action::RallyNeutral, Action::DefensiveLob] {
        let error = state.step(action).unwrap_err();
        assert!(
            matches!(error, StepError::InvalidAction { phase: Phase::Serve, .. }),
            "{action}: {error}"
        );
    }
    assert_eq!(state.stats().steps, 0, "a rejected action must not change the match");
    // Play until the agent receives, then serving is invalid.
    let mut policy = RandomPolicy::new(0);
    while state.phase() != Phase::Return {
        state.step(policy.select_action(&state)).unwrap();
    }
    assert!(matches!(
        state.step(Action::ServeFlatT),
        Err(StepError::InvalidAction { phase: Phase::Return, .. })
    ));
    // Play until a rally, then serves and returns are invalid.
    while state.phase() != Phase::Rally {
        state.step(policy.select_action(&state)).unwrap();
    }
    for action in [Action::ServeFlatWide, Action::ReturnAggressive] {
        assert!(matches!(
            state.step(action),
            Err(StepError::InvalidAction { phase: Phase::Rally, .. })
        ));
    }
}

#[test]
fn a_shot_with_its_outcome_given_is_the_drawn_shot_with_that_outcome() {
    // Step a match by its own draws and a copy by the outcomes those draws gave: the two stay the
    // same match (score, court, fatigue, observation) shot by shot.
    let mut drawn = Match::new(MatchConfig::evaluation(0.9), 11).unwrap();
    let mut given = drawn.clone();
    for _ in 0..400 {
        let action =
            drawn.valid_actions()[drawn.rally_length() as usize % drawn.valid_actions().len()];
        let outcome = drawn.step(action).unwrap();
        let same = given.step_with_outcome(action, outcome.point_winner).unwrap();
        assert_eq!(
            (same.point_winner, same.reward, same.terminated),
            (outcome.point_winner, outcome.reward, outcome.terminated)
        );
        assert_eq!(given.observation(), drawn.observation());
        assert_eq!(given.fatigue(), drawn.fatigue());
        if drawn.is_over() {
            break;
        }
    }
    let mut playing =
        Match::new(MatchConfig { opponent: Opponent::Baseliner, ..training(0.5) }, 1).unwrap();
    assert_eq!(
        playing.step_with_outcome(Action::ServeFlatWide, None).unwrap_err(),
        StepError::OutcomeAgainstPlayingOpponent
    );
}

#[test]
fn a_finished_match_refuses_more_steps() {
    let mut state = Match::new(MatchConfig::evaluation(0.5), 5).unwrap();
    play_out(&mut state, &mut RandomPolicy::new(5)).unwrap();
    assert!(state.score().is_over());
    let action = state.valid_actions()[0];
    assert_eq!(state.step(action), Err(StepError::MatchOver));
}

#[test]
fn skill_outside_the_unit_interval_is_refused() {
    assert_eq!(Match::new(training(1.2), 0).unwrap_err(), ConfigError::SkillOutOfRange(1.2));
    assert!(Match::new(training(-0.01), 0).is_err());
    assert!(Match::new(training(f64::NAN), 0).is_err());
    assert!(Match::new(training(1.0), 0).is_ok());
}

/// Replays random matches shot by shot against hand-written expectations of the contract's
/// physical rules (positions, ball depth, rally length, fatigue) and the observation layout.
#[test]
fn positions_fatigue_and_observation_follow_every_shot() {
    let intensity = [0.022, 0.022, 0.018, 0.024, 0.020, 0.016, 0.028, 0.020, 0.030, 0.018];
    for seed in 0..40 {
        let mut state = Match::new(training(0.47), seed).unwrap();
        let mut policy = RandomPolicy::new(seed + 1000);
        let (mut agent_fatigue, mut opponent_fatigue) = (0.0f64, 0.0f64);
        while !state.is_over() {
            let before = state.observation();
            let action = policy.select_action(&state);
            let outcome = state.step(action).unwrap();
            let after = state.observation();
            let ended = outcome.point_winner.is_some();
            if ended {
                assert_eq!(after[14], 0.0, "rally length resets");
                assert_eq!((after[15], after[16], after[17]), (0.0, 0.0, 1.0), "positions reset");
            } else {
                assert_eq!(after[14], before[14] + 1.0);
                let (agent, depth) = match action {
                    Action::ApproachNet => (2.0, 2.0),
                    Action::DefensiveLob => (0.0, 2.0),
                    Action::RallyAggressive => (before[15], 2.0),
                    Action::RallyNeutral => (before[15], 1.0),
                    _ => (before[15], before[17]),
                };
                assert_eq!((after[15], after[16], after[17]), (agent, 0.0, depth), "{action}");
            }
            agent_fatigue = (agent_fatigue + intensity[action.id()]).min(1.0);
            opponent_fatigue =
                (opponent_fatigue + 0.02 * (1.0 + 0.002 * f64::from(after[14]))).min(1.0);
            if ended {
                agent_fatigue = (agent_fatigue - 0.025).max(0.0);
                opponent_fatigue = (opponent_fatigue - 0.025).max(0.0);
            }
            let (a, o) = state.fatigue();
            assert!((a - agent_fatigue).abs() < 1e-12 && (o - opponent_fatigue).abs() < 1e-12);
            assert_eq!((after[11], after[12]), (a as f32, o as f32));
            // Serving flag, phase and the score block agree with the score.
            let score = state.score();
            assert_eq!(after[6] == 1.0, score.server() == Player::Agent);
            assert_eq!(after[2], f32::from(score.games(Player::Agent)));
            assert_eq!(after[5], f32::from(score.sets(Player::Opponent)));
            assert_eq!(after[10] == 1.0, score.in_tiebreak());
            assert_eq!(after[13] == 1.0, score.points_played() % 2 == 1);
            let flags = after[7] + after[8] + after[9];
            assert!(flags <= 1.0, "at most one of deuce and the advantages");
        }
    }
}

#[test]
fn fatigue_switched_off_stays_zero() {
    let config = MatchConfig { fatigue: false, ..training(0.5) };
    let mut state = Match::new(config, 11).unwrap();
    let mut policy = RandomPolicy::new(11);
    while !state.is_over() {
        state.step(policy.select_action(&state)).unwrap();
        assert_eq!(state.fatigue(), (0.0, 0.0));
    }
}

#[test]
fn fatigue_accumulates_over_a_long_rally() {
    // A point that continues: the agent gains the shot's intensity, the opponent 0.02 * (1 +
    // 0.002 * rally length after the shot), and nothing is recovered.
    let seed = (0..)
        .find(|&s| {
            let mut m = Match::new(training(0.5), s).unwrap();
            m.step(Action::ServeKickBody).unwrap().point_winner.is_none()
        })
        .unwrap();
    let mut state = Match::new(training(0.5), seed).unwrap();
    state.step(Action::ServeKickBody).unwrap();
    let (a, o) = state.fatigue();
    assert!((a - 0.018).abs() < 1e-12);
    assert!((o - 0.02 * 1.002).abs() < 1e-12);
}

#[test]
fn truncation_is_not_termination() {
    let config = MatchConfig { max_steps: 25, ..training(0.5) };
    let mut state = Match::new(config, 2).unwrap();
    let mut policy = RandomPolicy::new(2);
    let mut rewards = 0.0;
    let mut last = None;
    for _ in 0..25 {
        let outcome = state.step(policy.select_action(&state)).unwrap();
        rewards += outcome.reward;
        last = Some(outcome);
    }
    let last = last.unwrap();
    assert!(last.truncated && !last.terminated && last.done());
    assert!(state.is_over() && !state.score().is_over());
    let stats = state.stats();
    assert!(stats.truncated);
    assert_eq!(stats.steps, 25);
    assert!(
        (stats.episode_return - (rewards - 1.0)).abs() < 1e-9,
        "the -1 goes to the logged return only"
    );
    assert_eq!(stats.winner, state.score().leader());
    assert_eq!(state.step(Action::RallyNeutral), Err(StepError::MatchOver));
}

#[test]
fn reward_modes_add_up_as_documented() {
    for seed in 0..20 {
        for mode in [RewardMode::Points, RewardMode::Match] {
            let config = MatchConfig { reward_mode: mode, ..MatchConfig::evaluation(0.8) };
            let mut state = Match::new(config, seed).unwrap();
            let mut policy = RandomPolicy::new(seed);
            let mut nonzero = 0;
            while !state.is_over() {
                let outcome = state.step(policy.select_action(&state)).unwrap();
                if outcome.reward != 0.0 {
                    nonzero += 1;
                    assert_eq!(outcome.reward.abs(), 1.0);
                    if mode == RewardMode::Match {
                        assert!(outcome.terminated);
                    } else {
                        assert_eq!(
                            outcome.reward > 0.0,
                            outcome.point_winner == Some(Player::Agent)
                        );
                    }
                }
            }
            let stats = state.stats();
            let won = stats.serve_points.total().won + stats.return_points.total().won;
            let played = stats.serve_points.total().played + stats.return_points.total().played;
            match mode {
                RewardMode::Points => {
                    assert_eq!(stats.episode_return, won as f64 - (played - won) as f64);
                    assert_eq!(nonzero as u64, played);
                }
                _ => {
                    assert_eq!(stats.episode_return, if stats.agent_won() { 1.0 } else { -1.0 });
                    assert_eq!(nonzero, 1);
                }
            }
        }
    }
}

#[test]
fn the_same_seed_and_actions_replay_the_same_match() {
    let run = |seed: u64| {
        let mut state = Match::new(training(0.5), seed).unwrap();
        let mut policy = RandomPolicy::new(99);
        let mut trace = Vec::new();
        while !state.is_over() {
            let action = policy.select_action(&state);
            let outcome = state.step(action).unwrap();
            trace.push((
                action,
                outcome.point_winner,
                outcome.reward.to_bits(),
                state.observation(),
            ));
        }
        (trace, state.into_stats())
    };
    let (first, first_stats) = run(42);
    let (again, again_stats) = run(42);
    assert_eq!(first, again);
    assert_eq!(first_stats, again_stats);
    let (other, _) = run(43);
    assert_ne!(first, other, "a different seed gives a different match");
}

#[test]
fn match_statistics_are_consistent() {
    for seed in 0..30 {
        let mut state = Match::new(MatchConfig::evaluation(0.9), seed).unwrap();
        play_out(&mut state, &mut RandomPolicy::new(seed)).unwrap();
        let stats = state.stats();
        assert!(!stats.truncated);
        let sets_won = stats.sets.iter().filter(|s| s[0] > s[1]).count();
        assert_eq!(stats.agent_won(), sets_won == 2);
        assert_eq!(stats.winner, state.score().winner());
        let games: u32 = stats.sets.iter().map(|s| u32::from(s[0])).sum();
        assert_eq!(stats.games[0], games);
        assert_eq!(
            stats.service_games.won + stats.return_games.won + stats.tiebreaks.won,
            u64::from(stats.games[0])
        );
        assert_eq!(stats.action_counts.iter().sum::<u64>(), u64::from(stats.steps));
        let serve_actions: u64 = stats.action_counts[0..3].iter().sum();
        assert_eq!(
            serve_actions,
            stats.serve_points.total().played,
            "every point on serve starts with a serve"
        );
        let return_actions: u64 = stats.action_counts[3..6].iter().sum();
        assert_eq!(return_actions, stats.return_points.total().played);
    }
}

#[test]
fn greedy_ignores_invalid_actions() {
    let q = [9.0, 1.0, 2.0, 8.0, 0.5, 0.7, -1.0, -0.5, -3.0, -0.5];
    assert_eq!(greedy_action(&q, &Phase::Serve.mask()), Action::ServeFlatWide);
    assert_eq!(greedy_action(&q, &Phase::Return.mask()), Action::ReturnAggressive);
    // Ties go to the lowest id.
    assert_eq!(greedy_action(&q, &Phase::Rally.mask()), Action::RallyNeutral);
}

#[test]
fn exploring_starts_cover_the_fatigue_plane_uniformly_and_fresh_draws_nothing() {
    use rand::SeedableRng;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    assert_eq!(StartFatigue::Fresh.draw(&mut rng), [0.0; 2]);
    let mut untouched = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    assert_eq!(
        rand::Rng::random::<u64>(&mut rng),
        rand::Rng::random::<u64>(&mut untouched),
        "a fresh start draws nothing from the stream"
    );
    // 40,000 pairs in a 4 x 4 grid of the plane: 2,500 expected a cell (sd 48.4); each cell
    // within 5 sd, both fatigues on thousandths, the two uncorrelated within 0.03 (sd 0.005).
    let draws: Vec<[f64; 2]> = (0..40_000).map(|_| StartFatigue::Uniform.draw(&mut rng)).collect();
    let mut cells = [0u32; 16];
    for &[agent, opponent] in &draws {
        assert!((0.0..=1.0).contains(&agent) && (0.0..=1.0).contains(&opponent));
        assert!([agent, opponent].iter().all(|f| ((f * 1000.0).round() - f * 1000.0).abs() < 1e-9));
        let cell = |f: f64| ((f * 4.0) as usize).min(3);
        cells[cell(agent) * 4 + cell(opponent)] += 1;
    }
    for count in cells {
        assert!((f64::from(count) - 2500.0).abs() < 5.0 * 48.4, "{cells:?}");
    }
    let mean = |i: usize| draws.iter().map(|d| d[i]).sum::<f64>() / draws.len() as f64;
    let (ma, mo) = (mean(0), mean(1));
    let cov = draws.iter().map(|d| (d[0] - ma) * (d[1] - mo)).sum::<f64>() / draws.len() as f64;
    assert!((cov / (1.0 / 12.0)).abs() < 0.03, "correlation {}", cov * 12.0);
    assert!(draws.iter().any(|d| d[0] == 0.0) && draws.iter().any(|d| d[1] == 1.0));

    let tired = Match::new(training(0.5), 1).unwrap().starting_with_fatigue([0.3, 1.7]);
    assert_eq!(tired.fatigue(), (0.3, 1.0));
    let off = MatchConfig { fatigue: false, ..training(0.5) };
    assert_eq!(Match::new(off, 1).unwrap().starting_with_fatigue([0.3, 0.7]).fatigue(), (0.0, 0.0));
    assert_eq!("uniform".parse::<StartFatigue>(), Ok(StartFatigue::Uniform));
    assert_eq!(
        StartFatigue::Uniform.to_string().parse::<StartFatigue>(),
        Ok(StartFatigue::Uniform)
    );
    let error = "tired".parse::<StartFatigue>().unwrap_err();
    assert_eq!(error, "start fatigue \"tired\": fresh or uniform");
}
