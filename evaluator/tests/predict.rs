//! The predictor and the demo: the point optimum recommends its own action at zero regret
//! everywhere, the game's optimum says when fatigue decided its shot, the paper's confidence is a
//! softmax at temperature 2, a demo is the same match for the same seed and plays as the sweep's
//! point optimum does, and bad situations are one-line errors with exit 2.

use std::process::Command;
use tennis_evaluator::advisor::{advisor_from_args, AdvisorArgs, OptimumAdvice};
use tennis_evaluator::demo::{demo_text, play_demo, DemoOpponent};
use tennis_evaluator::sweep::Baseline;
use tennis_sim::{
    play_out, Action, BallDepth, Match, MatchConfig, Opponent, Phase, Position, Situation, Stream,
};
use tennis_solve::point_game::{style_side, PointGame, PointNode, Side};
use tennis_solve::predictor::Advice;
use tennis_solve::predictor::{predict, prediction_text, situation_state, softmax, SituationSpec};
use tennis_solve::OraclePolicy;

fn advisor(policy: Baseline) -> Box<dyn Advice> {
    advisor_from_args(&AdvisorArgs { policy: Some(policy), checkpoint: None }, 5, &[]).unwrap()
}

/// Situations of every phase, pressure or not, at the net or not, tired or not.
fn situations() -> Vec<Situation> {
    let mut all = Vec::new();
    for (serving, games) in [(true, [0, 0]), (false, [1, 0])] {
        for points in [[0, 0], [2, 1], [3, 3], [4, 3]] {
            for (rally_length, agent_at_net, ball_depth) in [
                (0, false, BallDepth::Neutral),
                (1, false, BallDepth::Neutral),
                (2, true, BallDepth::Deep),
                (9, false, BallDepth::Deep),
                (20, true, BallDepth::Neutral),
            ] {
                all.push(Situation {
                    agent_serving: serving,
                    points,
                    games,
                    rally_length,
                    agent_at_net,
                    ball_depth,
                    fatigue: [0.3, 0.1],
                    ..Situation::default()
                });
            }
        }
    }
    all
}

#[test]
fn the_oracle_recommends_its_own_action_at_zero_regret() {
    let mut oracle = advisor(Baseline::PointOptimum);
    for skill in [0.5, 0.9] {
        for situation in situations() {
            let p = predict(oracle.as_mut(), &situation, skill, Opponent::Paper).unwrap();
            assert_eq!(p.recommended, p.optimum, "{situation:?}");
            assert_eq!(p.phase, Phase::of(situation.rally_length, situation.agent_serving));
            assert_eq!(p.actions.len(), p.phase.actions().len());
            let best = p.actions.iter().find(|a| a.action == p.optimum).unwrap();
            assert_eq!(best.regret, 0.0);
            for a in &p.actions {
                // The oracle's value is the exact point-win probability, its regret the gap.
                assert!((a.value.unwrap() - a.point_win).abs() < 1e-6);
                assert!((best.point_win - a.point_win - a.regret).abs() < 1e-12);
            }
            let total: f64 = p.actions.iter().map(|a| a.confidence).sum();
            assert!((total - 1.0).abs() < 1e-12);
        }
    }
}

/// The game's optimum (here on a coarse grid of the opponent's fatigue, 0.5, to solve best of
/// three in seconds) has no values; its reason says whether fatigue decided the shot, and at the
/// first rally shot of the match, the agent fresher than the opponent or not, it does somewhere
/// (the point optimum approaches whatever the fatigues).
#[test]
fn the_games_optimum_says_when_fatigue_decided_its_shot() {
    use tennis_solve::{solve, GameSpec, OptimumPolicy, Rounding};
    let skill = 0.9;
    let best_of = MatchConfig::evaluation(skill).best_of;
    let solution = solve(&GameSpec::paper(skill, best_of, 0.5), Rounding::Interpolate, |_| true);
    let mut optimum = OptimumAdvice::new(vec![OptimumPolicy::new(&solution)]);
    let (mut decided, mut same) = (0, 0);
    for agent in [0.1, 0.3, 0.5, 0.7, 0.9] {
        for opponent in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let situation = Situation {
                agent_serving: true,
                rally_length: 1,
                fatigue: [agent, opponent],
                ..Situation::default()
            };
            let p = predict(&mut optimum, &situation, skill, Opponent::Paper).unwrap();
            assert_eq!(p.policy, "optimum");
            assert!(p.actions.iter().all(|a| a.value.is_none()));
            let reason = &p.reasons[0];
            if p.recommended == p.optimum {
                assert!(reason.contains("does not change it"), "{reason}");
                same += 1;
            } else {
                assert!(reason.starts_with("fatigue decided this shot"), "{reason}");
                assert!(reason.contains(&p.recommended.to_string()), "{reason}");
                decided += 1;
            }
        }
    }
    assert!(decided > 0 && same > 0, "fatigue decided {decided} of 25 shots");
}

/// Against a style the optimum is the best response to it: its action is the point game's, its
/// values the point game's values, the opponent's position counts, and it differs from the
/// optimum against the paper's opponent somewhere.
#[test]
fn against_a_style_the_oracle_recommends_the_best_response() {
    let mut oracle = advisor(Baseline::PointOptimum);
    let mut differs = 0;
    for style in Opponent::STYLES {
        let game = PointGame::solve(0.9, Side::Optimise, Side::Fixed(&style_side(style)));
        for situation in situations().into_iter().flat_map(|s| {
            let opponent_at_net = Situation { opponent_at_net: true, ..s.clone() };
            [Some(s.clone()), (s.rally_length > 0).then_some(opponent_at_net)]
        }) {
            let Some(situation) = situation else { continue };
            let p = predict(oracle.as_mut(), &situation, 0.9, style).unwrap();
            let state = situation_state(&situation, 0.9, style).unwrap();
            let node = PointNode::of_match(&state);
            assert_eq!(node.receiver_at_net, situation.opponent_at_net);
            assert_eq!((p.recommended, Some(p.optimum)), (p.optimum, game.best_action(&node)));
            for a in &p.actions {
                assert!((a.point_win - game.action_value(&node, a.action)).abs() < 1e-12);
                assert!((a.value.unwrap() - a.point_win).abs() < 1e-6);
            }
            let paper = predict(
                oracle.as_mut(),
                &Situation { opponent_at_net: false, ..situation },
                0.9,
                Opponent::Paper,
            );
            differs += usize::from(paper.unwrap().optimum != p.optimum);
            assert!(prediction_text(&p).contains(&format!("the best response to {style}")));
        }
    }
    assert!(differs > 0, "the best responses all play as against the paper's opponent");
}

#[test]
fn confidence_is_the_softmax_at_temperature_two_and_uniform_for_random() {
    let c = softmax(&[1.0, 3.0], 2.0);
    let expected = 1.0 / (1.0 + 1f64.exp());
    assert!((c[0] - expected).abs() < 1e-12 && (c[1] - (1.0 - expected)).abs() < 1e-12);
    let mut random = advisor(Baseline::Random);
    let p = predict(random.as_mut(), &Situation::default(), 0.5, Opponent::Paper).unwrap();
    assert!(p
        .actions
        .iter()
        .all(|a| a.value.is_none() && (a.confidence - 1.0 / 3.0).abs() < 1e-12));
}

#[test]
fn situations_from_flags_and_json_agree_and_bad_ones_are_refused() {
    let from_json: SituationSpec = serde_json::from_str(
        r#"{"returning": true, "score": "AD-40", "games": "2-3", "sets": "1-0", "rally": 3,
            "at_net": true, "depth": "deep", "fatigue": 0.2, "skill": 0.8}"#,
    )
    .unwrap();
    let (situation, skill) = from_json.situation().unwrap();
    assert_eq!(skill, 0.8);
    assert_eq!(situation.points, [4, 3]);
    assert_eq!((situation.games, situation.sets), ([2, 3], [1, 0]));
    assert!(!situation.agent_serving && situation.agent_at_net);
    assert_eq!(situation.ball_depth, BallDepth::Deep);
    assert!(serde_json::from_str::<SituationSpec>(r#"{"scor": "40-30"}"#).is_err());
    for bad in [
        r#"{"score": "40-30", "points": "3-2"}"#,
        r#"{"games": "6-6", "score": "40-30"}"#,
        r#"{"sets": "x-1"}"#,
        r#"{"skill": 1.5}"#,
    ] {
        let spec: SituationSpec = serde_json::from_str(bad).unwrap();
        assert!(spec.situation().is_err(), "{bad} was accepted");
    }
}

#[test]
fn a_demo_is_the_same_match_for_a_seed_and_plays_as_the_oracle_policy() {
    let first =
        play_demo(advisor(Baseline::PointOptimum).as_mut(), &DemoOpponent::Paper, 0.9, 4, None)
            .unwrap();
    let again =
        play_demo(advisor(Baseline::PointOptimum).as_mut(), &DemoOpponent::Paper, 0.9, 4, None)
            .unwrap();
    assert_eq!(serde_json::to_string(&first).unwrap(), serde_json::to_string(&again).unwrap());
    assert!(first.finished && first.winner.is_some());
    // The same match played by the sweep's oracle policy.
    let mut state = Match::new(MatchConfig::evaluation(0.9), Stream::Match.seed(4, &[])).unwrap();
    play_out(&mut state, &mut OraclePolicy::new(0.9)).unwrap();
    assert_eq!(first.shots.len() as u32, state.stats().steps);
    assert_eq!(first.summary.serve_win, state.stats().serve_points.total().rate());
    let played: Vec<_> = first.shots.iter().filter_map(|s| s.score_after.clone()).collect();
    assert_eq!(played.len() as u32, first.points_played);
    let short =
        play_demo(advisor(Baseline::Random).as_mut(), &DemoOpponent::Paper, 0.5, 4, Some(12))
            .unwrap();
    assert_eq!(short.points_played, 12);
    assert!(!short.finished);
}

#[test]
fn a_demo_against_a_playing_opponent_shows_its_shots_and_replays_for_a_seed() {
    let opponent = DemoOpponent::Style(Opponent::NetRusher);
    let play = || play_demo(advisor(Baseline::Random).as_mut(), &opponent, 0.5, 2, None).unwrap();
    let (first, again) = (play(), play());
    assert_eq!(serde_json::to_string(&first).unwrap(), serde_json::to_string(&again).unwrap());
    assert!(first.finished && first.opponent == "net-rusher");
    let replies: Vec<Action> = first.shots.iter().flat_map(|s| s.opponent_shots.clone()).collect();
    assert!(replies.len() > first.shots.len() / 2, "{} opponent shots", replies.len());
    // The net-rusher comes in: its approaches are among its shots, and it was seen at the net.
    assert!(replies.contains(&Action::ApproachNet));
    assert!(first.shots.iter().any(|s| s.opponent_position == Position::Net));
    assert!(demo_text(&first).contains("opponent plays"));
}

#[test]
fn the_command_line_refuses_a_bad_situation_in_one_line_with_exit_2() {
    let evaluator = env!("CARGO_BIN_EXE_tennis-evaluator");
    for args in [
        &["--score", "50-30"][..],
        &["--returning"],
        &["--rally", "1", "--at-net"],
        &["--games", "6-3"],
        &["--skill", "2"],
        &["--rally", "3", "--opponent-at-net"],
        &["--rally", "0", "--opponent-at-net", "--opponent", "baseliner"],
        &["--opponent", "adaptive"],
    ] {
        let output = Command::new(evaluator)
            .args(["predict", "--policy", "oracle"]) // the point optimum by its old name
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(output.stdout.is_empty());
    }
    let output = Command::new(evaluator)
        .args([
            "predict",
            "--policy",
            "point-optimum",
            "--score",
            "30-30",
            "--skill",
            "0.9",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(output.status.success());
    let answer: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(answer["recommended"], answer["optimum"]);
}

#[test]
fn a_prediction_priced_by_the_game_shows_each_actions_match_win_and_regret() {
    let situation = Situation { rally_length: 1, ..Situation::default() };
    let mut prediction =
        predict(advisor(Baseline::PointOptimum).as_mut(), &situation, 0.9, Opponent::Paper)
            .unwrap();
    assert!(prediction.actions.iter().all(|a| a.game.is_none()));
    assert!(!prediction_text(&prediction).contains("Priced by the game's values"));
    // Each action's match-win given (the last the best), one left out.
    let n = prediction.actions.len();
    let values: Vec<(Action, f64)> = (prediction.actions.iter().enumerate())
        .skip(1)
        .map(|(i, a)| (a.action, 0.6 + 0.01 * i as f64))
        .collect();
    prediction.price_by_the_game(&values);
    assert!(prediction.actions[0].game.is_none());
    let last = prediction.actions[n - 1].game.unwrap();
    assert_eq!((last.match_win, last.regret), (0.6 + 0.01 * (n - 1) as f64, 0.0));
    let second = prediction.actions[1].game.unwrap();
    assert!((second.regret - 0.01 * (n - 2) as f64).abs() < 1e-12);
    let text = prediction_text(&prediction);
    assert!(text.contains("Priced by the game's values") && text.contains("| 0.000 |"), "{text}");
}
