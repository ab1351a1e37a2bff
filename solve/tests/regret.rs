//! The exact regret of a decision: zero for the optimum's own actions, the gaps the point model
//! implies for the others, and consistent with a point won or lost by one shot's odds.

use tennis_sim::*;
use tennis_solve::*;

fn model(skill: f64) -> PointModel {
    PointModel::solve(skill, PointObjective::WinMaximising)
}

#[test]
fn the_optimum_gives_up_nothing_and_every_other_action_something() {
    for skill in [0.5, 0.9, 1.0] {
        let model = model(skill);
        for pressure in [false, true] {
            for rally_length in 0..=20u16 {
                for at_net in [false, true] {
                    let state = DecisionState::new(pressure, rally_length, at_net);
                    let phases: &[Phase] = if rally_length == 0 {
                        if at_net {
                            continue;
                        }
                        &[Phase::Serve, Phase::Return]
                    } else {
                        &[Phase::Rally]
                    };
                    for &phase in phases {
                        let best = model.best_action(phase, pressure, rally_length, at_net);
                        assert!(model.regret(state, best) < 1e-12, "{skill} {state:?} {best}");
                        for &action in phase.actions() {
                            let regret = model.regret(state, action);
                            assert!((0.0..0.2).contains(&regret), "{state:?} {action}: {regret}");
                            assert!(
                                model.action_value(state, action)
                                    <= model.state_value(phase, state) + 1e-12
                            );
                        }
                    }
                }
            }
        }
    }
}

/// The gaps quoted in the project's issue, skill 0.90, normal points, in percentage points.
#[test]
fn the_gaps_at_skill_0_90() {
    let model = model(0.9);
    let pp = |state, action| 100.0 * model.regret(state, action);
    let start = DecisionState::new(false, 0, false);
    let baseline = DecisionState::new(false, 1, false);
    let net = DecisionState::new(false, 2, true);
    let cases = [
        (start, Action::ServeFlatT, 0.30),
        (start, Action::ServeKickBody, 3.2),
        (start, Action::ReturnNeutral, 0.08),
        (start, Action::ReturnAggressive, 2.0),
        (baseline, Action::RallyNeutral, 0.09),
        (baseline, Action::RallyAggressive, 1.5),
        (net, Action::ApproachNet, 0.9),
    ];
    for (state, action, gap) in cases {
        let found = pp(state, action);
        assert!(
            (found - gap).abs() < 0.06 * gap.max(1.0),
            "{action} at {state:?}: {found:.3} pp, quoted {gap}"
        );
    }
}
