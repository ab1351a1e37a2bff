//! The game's optimum and the point optimum played in the simulator on the same match seeds: the
//! sampled check of the solve (the optimum's win rate against its bracket) and the paired gain of
//! pacing, with the fatigue of both players through the match under each.

use crate::player::OptimumPolicy;
use crate::OraclePolicy;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tennis_sim::tennis_match::Match;
use tennis_sim::{derive_seed, Action, BestOf, MatchConfig, Policy, ACTION_COUNT};

/// The points through a match that the fatigue profile follows.
pub const PROFILE_POINTS: usize = 300;

/// One policy's matches.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Played {
    pub wins: u64,
    /// The win rate and its 95% interval's half-width (normal approximation).
    pub rate: f64,
    pub half_width: f64,
    /// The share of each action among the agent's shots, by id.
    pub action_shares: Vec<f64>,
    /// Both players' mean fatigue at the start of each point of the match that got there
    /// (the agent's, the opponent's), and how many matches got there.
    pub fatigue_profile: Vec<(f64, f64, u64)>,
}

/// The paired check: both policies on the same seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Paired {
    pub matches: u64,
    pub optimum: Played,
    pub point_optimum: Played,
    /// The mean of (optimum won) - (point optimum won) over the seeds and its 95% half-width.
    pub gain: f64,
    pub gain_half_width: f64,
}

#[derive(Clone)]
struct Tally {
    wins: u64,
    actions: [u64; ACTION_COUNT],
    profile: Vec<(f64, f64, u64)>,
}

impl Tally {
    fn new() -> Tally {
        Tally { wins: 0, actions: [0; ACTION_COUNT], profile: vec![(0.0, 0.0, 0); PROFILE_POINTS] }
    }

    fn add(mut self, other: &Tally) -> Tally {
        self.wins += other.wins;
        for (a, b) in self.actions.iter_mut().zip(other.actions) {
            *a += b;
        }
        for (a, b) in self.profile.iter_mut().zip(&other.profile) {
            *a = (a.0 + b.0, a.1 + b.1, a.2 + b.2);
        }
        self
    }

    fn played(&self, matches: u64) -> Played {
        let rate = self.wins as f64 / matches as f64;
        let shots = self.actions.iter().sum::<u64>().max(1) as f64;
        Played {
            wins: self.wins,
            rate,
            half_width: 1.96 * (rate * (1.0 - rate) / matches as f64).sqrt(),
            action_shares: self.actions.iter().map(|&n| n as f64 / shots).collect(),
            fatigue_profile: (self.profile.iter())
                .map(
                    |&(a, o, n)| {
                        if n == 0 {
                            (0.0, 0.0, 0)
                        } else {
                            (a / n as f64, o / n as f64, n)
                        }
                    },
                )
                .collect(),
        }
    }
}

/// Plays one match with `policy`, tallying its shots and the fatigues at each point's start;
/// whether the agent won.
fn play(mut state: Match, policy: &mut impl Policy, tally: &mut Tally) -> bool {
    let mut last_point = usize::MAX;
    while !state.is_over() {
        let stats = state.stats();
        let point =
            (stats.serve_points.total().played + stats.return_points.total().played) as usize;
        if point != last_point && point < PROFILE_POINTS {
            let (a, o) = state.fatigue();
            let slot = &mut tally.profile[point];
            *slot = (slot.0 + a, slot.1 + o, slot.2 + 1);
        }
        last_point = point;
        let action: Action = policy.select_action(&state);
        tally.actions[action.id()] += 1;
        state.step(action).expect("a policy's own valid action");
    }
    state.stats().agent_won()
}

/// `matches` matches of each on the seeds of `seed` (the evaluation's match config at the
/// optimum's skill and match length, fatigue on).
pub fn paired(optimum: &OptimumPolicy, matches: u64, seed: u64) -> Paired {
    let config =
        MatchConfig { best_of: optimum.best_of(), ..MatchConfig::evaluation(optimum.skill()) };
    let skill_key = optimum.skill().to_bits();
    let point_optimum = OraclePolicy::new(optimum.skill());
    let chunk = 10_000u64;
    let (a, b, difference_sum, difference_squares) = (0..matches.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let (mut a, mut b) = (Tally::new(), Tally::new());
            let (mut difference_sum, mut difference_squares) = (0i64, 0u64);
            let mut play_point_optimum = point_optimum.clone();
            for index in c * chunk..((c + 1) * chunk).min(matches) {
                let match_seed = derive_seed(&[seed, skill_key, index]);
                let fresh = || Match::new(config, match_seed).expect("the evaluation's config");
                let x = play(fresh(), &mut &*optimum, &mut a);
                let y = play(fresh(), &mut play_point_optimum, &mut b);
                a.wins += u64::from(x);
                b.wins += u64::from(y);
                let d = i64::from(x) - i64::from(y);
                difference_sum += d;
                difference_squares += (d * d) as u64;
            }
            (a, b, difference_sum, difference_squares)
        })
        .reduce(
            || (Tally::new(), Tally::new(), 0, 0),
            |x, y| (x.0.add(&y.0), x.1.add(&y.1), x.2 + y.2, x.3 + y.3),
        );
    let n = matches as f64;
    let gain = difference_sum as f64 / n;
    let variance = (difference_squares as f64 / n - gain * gain) * n / (n - 1.0).max(1.0);
    Paired {
        matches,
        optimum: a.played(matches),
        point_optimum: b.played(matches),
        gain,
        gain_half_width: 1.96 * (variance / n).sqrt(),
    }
}

/// One skill's sampled check as the results file records it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sampled {
    pub best_of: BestOf,
    pub skill: f64,
    pub spacing: f64,
    pub seed: u64,
    /// The solve's estimate of the optimum's match-win (interpolated grid).
    pub estimate: f64,
    pub runs: usize,
    /// Solving the game and keeping its player (or reading it from the cache).
    pub solve_seconds: f64,
    pub play_seconds: f64,
    pub threads: usize,
    #[serde(flatten)]
    pub paired: Paired,
}
