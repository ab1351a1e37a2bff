//! The playing opponent's mode: the paper's opponent untouched by it, the two seats symmetric
//! (a style serving from the agent's seat wins its serve points as often as from the opponent's,
//! within 4.5 standard errors over many points), the opponent really at the net, and the rewards
//! accounting for every point, including those the opponent's serve decides alone.

use tennis_sim::observation::seat_swapped;
use tennis_sim::*;
use tennis_solve::*;

fn playing(opponent: Opponent, skill: f64, reward_mode: RewardMode) -> MatchConfig {
    MatchConfig { opponent, reward_mode, ..MatchConfig::evaluation(skill) }
}

/// Serve points won and played by the agent's seat and by the opponent's, over `matches`.
fn serve_points(agent: Opponent, opponent: Opponent, matches: u64) -> (PointTally, PointTally) {
    let (mut agent_serving, mut agent_returning) = (PointTally::default(), PointTally::default());
    for k in 0..matches {
        let mut state =
            Match::new(playing(opponent, AGENT_SKILL_FOR_TESTS, RewardMode::Points), k).unwrap();
        play_out(&mut state, &mut StylePolicy::new(agent, 1_000 + k).unwrap()).unwrap();
        agent_serving.add(&state.stats().serve_points.total());
        agent_returning.add(&state.stats().return_points.total());
    }
    (agent_serving, agent_returning)
}

/// The opponent's skill equal to the agent's, so that the seats differ by nothing but the seat.
const AGENT_SKILL_FOR_TESTS: f64 = rules::AGENT_SKILL;

#[test]
fn the_two_seats_are_symmetric() {
    let matches = 1500;
    for (a, b) in [
        (Opponent::NetRusher, Opponent::Counterpuncher),
        (Opponent::BigServer, Opponent::Baseliner),
    ] {
        // a in the agent's seat against b, then b in the agent's seat against a.
        let (a_serving, a_returning) = serve_points(a, b, matches);
        let (b_serving, b_returning) = serve_points(b, a, matches);
        // a's serve points: won in the agent's seat, and as the opponent (b's return points lost).
        for (seat_agent, seat_opponent, who) in
            [(&a_serving, &b_returning, a), (&b_serving, &a_returning, b)]
        {
            let p1 = seat_agent.rate();
            let p2 = 1.0 - seat_opponent.rate();
            let n1 = seat_agent.played as f64;
            let n2 = seat_opponent.played as f64;
            let se = (p1 * (1.0 - p1) / n1 + p2 * (1.0 - p2) / n2).sqrt();
            assert!(n1 > 50_000.0 && n2 > 50_000.0, "{n1} {n2}");
            assert!((p1 - p2).abs() < 4.5 * se, "{who} serving: {p1} vs {p2} (se {se})");
        }
    }
}

#[test]
fn the_papers_opponent_is_the_default_and_never_moves() {
    assert_eq!(MatchConfig::evaluation(0.7).opponent, Opponent::Paper);
    // A configuration written before the opponent existed reads as the paper's.
    let mut written = serde_json::to_value(MatchConfig::evaluation(0.7)).unwrap();
    assert_eq!(written["opponent"], "paper");
    written.as_object_mut().unwrap().remove("opponent");
    let old: MatchConfig = serde_json::from_value(written).unwrap();
    assert_eq!(old, MatchConfig::evaluation(0.7));
    let mut state = Match::new(MatchConfig::evaluation(0.7), 3).unwrap();
    let mut policy = StylePolicy::new(Opponent::NetRusher, 4).unwrap();
    while !state.is_over() {
        assert_eq!(state.opponent_position(), Position::Baseline);
        state.step(policy.select_action(&state)).unwrap();
    }
}

#[test]
fn a_net_rusher_comes_to_the_net_and_a_baseliner_seldom() {
    let share_at_net = |opponent: Opponent| {
        let (mut at_net, mut decisions) = (0u32, 0u32);
        for k in 0..200 {
            let mut state = Match::new(playing(opponent, 0.6, RewardMode::Paper), k).unwrap();
            let mut policy = RandomPolicy::new(k);
            while !state.is_over() {
                decisions += 1;
                at_net += u32::from(state.opponent_position() == Position::Net);
                state.step(policy.select_action(&state)).unwrap();
            }
        }
        f64::from(at_net) / f64::from(decisions)
    };
    let rusher = share_at_net(Opponent::NetRusher);
    let baseliner = share_at_net(Opponent::Baseliner);
    assert!(rusher > 0.15 && baseliner < 0.06 && rusher > 4.0 * baseliner, "{rusher} {baseliner}");
}

#[test]
fn every_point_is_paid_including_those_the_opponents_serve_decides() {
    for opponent in Opponent::STYLES {
        for k in 0..30 {
            let mut state = Match::new(playing(opponent, 0.8, RewardMode::Points), k).unwrap();
            let mut policy = RandomPolicy::new(k);
            let mut total = 0.0;
            while !state.is_over() {
                total += state.step(policy.select_action(&state)).unwrap().reward;
            }
            let stats = state.stats();
            let won = stats.serve_points.total().won + stats.return_points.total().won;
            let played = stats.serve_points.total().played + stats.return_points.total().played;
            assert_eq!(total, 2.0 * won as f64 - played as f64, "{opponent} match {k}");
            assert!(stats.winner.is_some());
        }
    }
}

/// Always the same shot of each phase: `serve`, `ret`, `rally` (and `rally` at the net too).
struct Habit {
    serve: Action,
    ret: Action,
    rally: Action,
}

impl Policy for Habit {
    fn select_action(&mut self, state: &Match) -> Action {
        match state.phase() {
            Phase::Serve => self.serve,
            Phase::Return => self.ret,
            Phase::Rally => self.rally,
        }
    }
}

/// The share of the agent's decisions, after its first `settle` shots of each match, with the
/// opponent at the net, over 300 matches.
fn opponent_at_net(opponent: Opponent, habit: &mut Habit, settle: u32) -> f64 {
    let (mut at_net, mut decisions) = (0u32, 0u32);
    for k in 0..300 {
        let mut state = Match::new(playing(opponent, 0.5, RewardMode::Points), k).unwrap();
        while !state.is_over() {
            if state.stats().steps >= settle {
                decisions += 1;
                at_net += u32::from(state.opponent_position() == Position::Net);
            }
            state.step(habit.select_action(&state)).unwrap();
        }
    }
    f64::from(at_net) / f64::from(decisions)
}

#[test]
fn the_adaptive_opponent_stays_back_against_an_approacher_and_attacks_a_blocker() {
    let mut approacher =
        Habit { serve: Action::ServeFlatT, ret: Action::ReturnNeutral, rally: Action::ApproachNet };
    let mut blocker =
        Habit { serve: Action::ServeFlatT, ret: Action::ReturnBlock, rally: Action::RallyNeutral };
    let mut neither = Habit {
        serve: Action::ServeFlatT,
        ret: Action::ReturnNeutral,
        rally: Action::RallyNeutral,
    };
    // The baseliner comes in now and then whoever it plays; the adaptive opponent, once it has
    // seen the agent's habit, never against an approacher and far more often against a blocker.
    let baseliner = opponent_at_net(Opponent::Baseliner, &mut approacher, 100);
    let wary = opponent_at_net(Opponent::Adaptive, &mut approacher, 100);
    let attacking = opponent_at_net(Opponent::Adaptive, &mut blocker, 100);
    let plain = opponent_at_net(Opponent::Adaptive, &mut neither, 100);
    assert!(baseliner > 0.01 && wary == 0.0, "{baseliner} {wary}");
    assert!(attacking > 3.0 * plain && attacking > 0.15, "{attacking} {plain}");
}

/// Records what the opponent's seat shows at each of its shots, and plays its style's table.
struct Watching {
    /// A low-discrepancy stream of uniform draws for the table.
    u: f64,
    seen: Vec<(Observation, PointNode, Phase)>,
}

impl OpponentPolicy for Watching {
    fn choose(&mut self, state: &Match) -> Action {
        self.seen.push((
            state.opponent_observation(),
            PointNode::opponent_of_match(state),
            state.opponent_phase(),
        ));
        let node = PointNode::opponent_of_match(state);
        self.u = (self.u + 0.618_034).fract();
        let table = Opponent::Counterpuncher.table().unwrap();
        table.pick(node.phase(), node.striker_at_net, node.receiver_at_net, self.u)
    }
}

#[test]
fn the_opponents_seat_sees_the_point_as_the_agent_would_from_it() {
    let config = playing(Opponent::External, 0.5, RewardMode::Points);
    let mut watching = Watching { u: 0.0, seen: vec![] };
    let mut agent = StylePolicy::new(Opponent::NetRusher, 4).unwrap();
    for seed in 0..20 {
        let mut state = Match::new(config, seed).unwrap();
        while !state.is_over() {
            let action = agent.select_action(&state);
            state.step_against(action, &mut watching).unwrap();
        }
    }
    assert!(watching.seen.len() > 2000, "{} opponent shots", watching.seen.len());
    let mut at_net = 0;
    for (observation, node, phase) in &watching.seen {
        let (seen_phase, decision) = decision_of(observation).unwrap();
        assert_eq!(seen_phase, *phase, "{observation:?}");
        assert_eq!(decision.pressure, node.pressure);
        assert_eq!(decision.agent_at_net, node.striker_at_net);
        // The node seen from its striker's seat, as the exact tools show it, agrees.
        let shown = node.observation(0.0);
        assert_eq!(decision_of(&shown).unwrap().0, *phase);
        for feature in [
            Feature::AgentServing,
            Feature::RallyLength,
            Feature::AgentPosition,
            Feature::OpponentPosition,
        ] {
            assert_eq!(feature.of(&shown), feature.of(observation), "{feature:?}");
        }
        at_net += usize::from(node.striker_at_net);
    }
    assert!(at_net > 0, "the opponent came to the net");
    // Swapped twice, a seat is back where it was.
    let (observation, _, _) = watching.seen[7];
    let rally = Feature::RallyLength.of(&observation) as u16;
    let twice = seat_swapped(&seat_swapped(&observation, 5), rally);
    assert_eq!(twice, observation);
}
