//! Aggregated match statistics for one skill and the figures the paper reports from them, with
//! 95% Wilson intervals for rates; and the exact regret of the decisions played, by kind of
//! decision, against the optimum's fatigue-free action values.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tennis_sim::{
    Action, DecisionKind, DecisionState, DecisionTally, Match, MatchStats, Phase, PointSplit,
    PointTally, ACTION_COUNT,
};
use tennis_solve::PointModel;

/// The 97.5% quantile of the standard normal distribution.
const Z_95: f64 = 1.959_963_984_540_054;

/// The 95% Wilson score interval for `successes` out of `trials`.
pub fn wilson_interval(successes: u64, trials: u64) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = Z_95 * Z_95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z_95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    // At the extremes the interval touches 0 or 1 exactly; rounding would leave a tiny gap.
    let lo = if successes == 0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if successes == trials { 1.0 } else { (centre + half).min(1.0) };
    (lo, hi)
}

/// Running sums over many matches; merged across threads.
#[derive(Clone, Debug, Default)]
pub struct Aggregate {
    pub matches: u64,
    pub wins: u64,
    pub truncated: u64,
    return_sum: f64,
    return_square_sum: f64,
    return_best: f64,
    return_worst: f64,
    steps: u64,
    pub serve_points: PointSplit,
    pub return_points: PointSplit,
    pub service_games: PointTally,
    pub return_games: PointTally,
    action_counts: [u64; ACTION_COUNT],
    decisions: DecisionTally,
}

/// How a policy's decisions of one kind compare with the optimum's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecisionRegret {
    pub decisions: u64,
    /// Mean point-win probability given up per decision against the optimum's best action
    /// (fatigue-free action values at the decision's pressure, rally length and position).
    pub regret: f64,
    /// Share of decisions that took the optimum's action.
    pub agreement: f64,
}

/// The exact regret by kind of decision (`serve`, `return`, `rally_baseline`, `rally_net`) and
/// over all of them (`all`).
pub fn decision_regret(
    decisions: &DecisionTally,
    model: &PointModel,
) -> BTreeMap<String, DecisionRegret> {
    let mut sums: BTreeMap<&'static str, (u64, f64, u64)> = BTreeMap::new();
    for (state, action, count) in decisions.iter() {
        let phase = action.phase();
        let best = model.best_action(phase, state.pressure, state.rally_length, state.agent_at_net);
        let regret = model.regret(state, action);
        for key in [DecisionKind::of(phase, state.agent_at_net).name(), "all"] {
            let entry = sums.entry(key).or_default();
            entry.0 += count;
            entry.1 += regret * count as f64;
            entry.2 += if action == best { count } else { 0 };
        }
    }
    sums.into_iter()
        .map(|(key, (n, regret, agreed))| {
            let n_f = n.max(1) as f64;
            (
                key.to_string(),
                DecisionRegret {
                    decisions: n,
                    regret: regret / n_f,
                    agreement: agreed as f64 / n_f,
                },
            )
        })
        .collect()
}

/// How a policy played in one decision state: its most frequent action beside the optimum's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrategyCell {
    pub phase: Phase,
    pub pressure: bool,
    /// Capped at `STATIONARY_RALLY`.
    pub rally_length: u16,
    pub agent_at_net: bool,
    pub decisions: u64,
    /// The policy's most frequent action here and its share of the state's decisions.
    pub action: Action,
    pub share: f64,
    pub optimum: Action,
    /// Mean point-win probability given up per decision in this state.
    pub regret: f64,
}

/// The policy's play state by state (the strategy map), from its decision counts.
pub fn strategy_cells(decisions: &DecisionTally, model: &PointModel) -> Vec<StrategyCell> {
    let mut cells: BTreeMap<(usize, DecisionState), ([u64; ACTION_COUNT], f64)> = BTreeMap::new();
    for (state, action, count) in decisions.iter() {
        let cell = cells.entry((action.phase().index(), state)).or_default();
        cell.0[action.id()] += count;
        cell.1 += model.regret(state, action) * count as f64;
    }
    cells
        .into_iter()
        .map(|((phase, state), (counts, regret))| {
            let phase = Phase::ALL[phase];
            let decisions: u64 = counts.iter().sum();
            let modal = phase
                .actions()
                .iter()
                .copied()
                .max_by_key(|a| (counts[a.id()], std::cmp::Reverse(a.id())))
                .expect("a phase has actions");
            StrategyCell {
                phase,
                pressure: state.pressure,
                rally_length: state.rally_length,
                agent_at_net: state.agent_at_net,
                decisions,
                action: modal,
                share: counts[modal.id()] as f64 / decisions as f64,
                optimum: model.best_action(
                    phase,
                    state.pressure,
                    state.rally_length,
                    state.agent_at_net,
                ),
                regret: regret / decisions as f64,
            }
        })
        .collect()
}

impl Aggregate {
    /// The aggregate of one finished match.
    pub fn of_match(state: &Match) -> Aggregate {
        Aggregate { decisions: state.decisions().clone(), ..Aggregate::of(state.stats()) }
    }

    /// The aggregate of one match's statistics (no decisions).
    pub fn of(stats: &MatchStats) -> Aggregate {
        let r = stats.episode_return;
        Aggregate {
            matches: 1,
            wins: u64::from(stats.agent_won()),
            truncated: u64::from(stats.truncated),
            return_sum: r,
            return_square_sum: r * r,
            return_best: r,
            return_worst: r,
            steps: u64::from(stats.steps),
            serve_points: stats.serve_points,
            return_points: stats.return_points,
            service_games: stats.service_games,
            return_games: stats.return_games,
            action_counts: stats.action_counts,
            decisions: DecisionTally::default(),
        }
    }

    pub fn merge(mut self, other: Aggregate) -> Aggregate {
        if other.matches == 0 {
            return self;
        }
        if self.matches == 0 {
            return other;
        }
        self.matches += other.matches;
        self.wins += other.wins;
        self.truncated += other.truncated;
        self.return_sum += other.return_sum;
        self.return_square_sum += other.return_square_sum;
        self.return_best = self.return_best.max(other.return_best);
        self.return_worst = self.return_worst.min(other.return_worst);
        self.steps += other.steps;
        self.serve_points.add(&other.serve_points);
        self.return_points.add(&other.return_points);
        self.service_games.add(&other.service_games);
        self.return_games.add(&other.return_games);
        for (total, count) in self.action_counts.iter_mut().zip(other.action_counts) {
            *total += count;
        }
        self.decisions.add(&other.decisions);
        self
    }

    /// The summary, with the decisions priced by `model` (the optimum at the skill played).
    pub fn summary(&self, model: &PointModel) -> Summary {
        let n = self.matches as f64;
        let mean = self.return_sum / n;
        let variance = (self.return_square_sum - n * mean * mean) / (n - 1.0).max(1.0);
        let mut action_usage = BTreeMap::new();
        for phase in Phase::ALL {
            let total: u64 = phase.actions().iter().map(|a| self.action_counts[a.id()]).sum();
            let shares = phase
                .actions()
                .iter()
                .map(|a| (a.name().to_string(), self.action_counts[a.id()] as f64 / total as f64))
                .collect();
            action_usage.insert(phase.name().to_string(), shares);
        }
        Summary {
            matches: self.matches,
            win_rate: self.wins as f64 / n,
            win_ci95: wilson_interval(self.wins, self.matches),
            return_mean: mean,
            return_sd: variance.max(0.0).sqrt(),
            return_best: self.return_best,
            return_worst: self.return_worst,
            steps_mean: self.steps as f64 / n,
            serve_win: self.serve_points.total().rate(),
            return_win: self.return_points.total().rate(),
            serve_points: self.serve_points,
            return_points: self.return_points,
            service_game_win: self.service_games.rate(),
            return_game_win: self.return_games.rate(),
            action_usage,
            action_counts: Action::ALL
                .iter()
                .map(|a| (a.name().to_string(), self.action_counts[a.id()]))
                .collect(),
            truncated: self.truncated,
            regret: decision_regret(&self.decisions, model),
            strategy: strategy_cells(&self.decisions, model),
        }
    }
}

/// What a sweep reports for one skill.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub matches: u64,
    pub win_rate: f64,
    pub win_ci95: (f64, f64),
    pub return_mean: f64,
    pub return_sd: f64,
    pub return_best: f64,
    pub return_worst: f64,
    pub steps_mean: f64,
    /// Points won on serve and on return (the paper's serve and return efficiency).
    pub serve_win: f64,
    pub return_win: f64,
    /// The same split into normal and pressure points.
    pub serve_points: PointSplit,
    pub return_points: PointSplit,
    pub service_game_win: f64,
    pub return_game_win: f64,
    /// Share of each action within its phase, by phase.
    pub action_usage: BTreeMap<String, BTreeMap<String, f64>>,
    pub action_counts: BTreeMap<String, u64>,
    /// Matches that hit the step limit.
    pub truncated: u64,
    /// The exact regret and the agreement with the optimum, by kind of decision and overall.
    pub regret: BTreeMap<String, DecisionRegret>,
    /// The policy's play by decision state beside the optimum's (absent from older sweeps).
    #[serde(default)]
    pub strategy: Vec<StrategyCell>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_reference_values() {
        // 8 of 10: the textbook interval (0.4902, 0.9433).
        let (lo, hi) = wilson_interval(8, 10);
        assert!((lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4, "{lo} {hi}");
        // All successes: the upper end is 1 and the lower end n / (n + z^2).
        let (lo, hi) = wilson_interval(50, 50);
        assert!((lo - 50.0 / (50.0 + Z_95 * Z_95)).abs() < 1e-12 && hi == 1.0);
        let (lo, hi) = wilson_interval(0, 100);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.03699).abs() < 1e-4);
    }

    fn stats(ret: f64, won: bool, actions: [u64; ACTION_COUNT]) -> MatchStats {
        MatchStats {
            steps: actions.iter().sum::<u64>() as u32,
            episode_return: ret,
            winner: Some(if won {
                tennis_sim::Player::Agent
            } else {
                tennis_sim::Player::Opponent
            }),
            action_counts: actions,
            ..MatchStats::default()
        }
    }

    #[test]
    fn summary_of_known_matches() {
        let a = stats(10.0, true, [3, 1, 0, 0, 0, 4, 1, 1, 1, 1]);
        let b = stats(20.0, false, [1, 0, 0, 1, 1, 0, 0, 0, 0, 4]);
        let c = stats(30.0, true, [0; ACTION_COUNT]);
        let all = Aggregate::of(&a).merge(Aggregate::of(&b)).merge(Aggregate::of(&c));
        let first = Aggregate::default().merge(Aggregate::of(&a));
        let second = Aggregate::of(&b).merge(Aggregate::of(&c).merge(Aggregate::default()));
        let model = PointModel::solve(0.5, tennis_solve::PointObjective::WinMaximising);
        let summary = all.summary(&model);
        // Debug formatting compares the NaN rates of these point-less matches as equal.
        let merged = first.merge(second).summary(&model);
        assert_eq!(
            format!("{summary:?}"),
            format!("{merged:?}"),
            "merging is associative and has the empty aggregate as identity"
        );
        assert_eq!(summary.matches, 3);
        assert!((summary.win_rate - 2.0 / 3.0).abs() < 1e-12);
        assert!((summary.return_mean - 20.0).abs() < 1e-12);
        assert!((summary.return_sd - 10.0).abs() < 1e-12, "sample standard deviation");
        assert_eq!((summary.return_best, summary.return_worst), (30.0, 10.0));
        assert!((summary.steps_mean - 19.0 / 3.0).abs() < 1e-12);
        assert_eq!(summary.action_usage["serve"]["serve_flat_wide"], 0.8);
        assert_eq!(summary.action_usage["return"]["return_block"], 4.0 / 6.0);
        assert_eq!(summary.action_usage["rally"]["defensive_lob"], 5.0 / 8.0);
        assert_eq!(summary.action_counts["defensive_lob"], 5);
    }
}
