//! The fatigue of the game as played, as the solver holds it: the agent's fatigue on its exact
//! lattice (every intensity and the recovery are whole thousandths), the opponent's on a grid of a
//! chosen spacing, where its exact value (a lattice of 0.00004: its effort grows with the rally)
//! is rounded at each point's end in the direction a bound asks for.

use tennis_sim::rules::{
    AGENT_INTENSITY, MAX_FATIGUE, OPPONENT_INTENSITY, OPPONENT_RALLY_COEFFICIENT, POINT_RECOVERY,
};
use tennis_sim::ACTION_COUNT;

/// The fatigue rules in lattice units: what a shot adds and a point's end takes away.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FatigueRules {
    /// The agent's fatigue unit (0.001 in the paper's game).
    pub agent_unit: f64,
    /// Each action's intensity, in agent units.
    pub agent_steps: [usize; ACTION_COUNT],
    /// The recovery at a point's end, in agent units.
    pub agent_recovery: usize,
    /// The cap, in agent units (1000: fatigue 1).
    pub agent_cap: usize,
    /// The opponent's effort per shot, `intensity * (1 + coefficient * rally)`, exact as the
    /// simulator adds it; its recovery and cap.
    pub opponent_intensity: f64,
    pub opponent_rally_coefficient: f64,
    pub opponent_recovery: f64,
    pub opponent_cap: f64,
}

/// A number of `unit`s that must be whole.
fn whole_units(value: f64, unit: f64) -> usize {
    let units = (value / unit).round();
    assert!((units * unit - value).abs() < 1e-12, "{value} is not a whole number of {unit}");
    units as usize
}

impl FatigueRules {
    /// The paper's fatigue (`docs/simulator.md`), the agent's on its lattice of thousandths.
    pub fn paper() -> FatigueRules {
        let unit = 0.001;
        FatigueRules {
            agent_unit: unit,
            agent_steps: AGENT_INTENSITY.map(|x| whole_units(x, unit)),
            agent_recovery: whole_units(POINT_RECOVERY, unit),
            agent_cap: whole_units(MAX_FATIGUE, unit),
            opponent_intensity: OPPONENT_INTENSITY,
            opponent_rally_coefficient: OPPONENT_RALLY_COEFFICIENT,
            opponent_recovery: POINT_RECOVERY,
            opponent_cap: MAX_FATIGUE,
        }
    }

    /// No fatigue at all: both players stay at 0 (the point model's game).
    pub fn off() -> FatigueRules {
        FatigueRules {
            agent_unit: 1.0,
            agent_steps: [0; ACTION_COUNT],
            agent_recovery: 0,
            agent_cap: 0,
            opponent_intensity: 0.0,
            opponent_rally_coefficient: 0.0,
            opponent_recovery: 0.0,
            opponent_cap: 1.0,
        }
    }

    /// The agent's fatigue after a shot of `steps` units from `i`, and after the point's end.
    #[inline]
    pub fn agent_after(&self, i: usize, steps: usize) -> (usize, usize) {
        let shot = (i + steps).min(self.agent_cap);
        (shot, shot.saturating_sub(self.agent_recovery))
    }

    /// The opponent's fatigue after the agent's shot: the rally going on to `rally_after` shots,
    /// or the point ended (its effort counted at rally length 0, then the recovery), both in the
    /// simulator's own arithmetic.
    #[inline]
    pub fn opponent_after(&self, o: f64, rally_after: u16) -> f64 {
        let effort = self.opponent_intensity
            * (1.0 + self.opponent_rally_coefficient * f64::from(rally_after));
        (o + effort).min(self.opponent_cap)
    }

    /// The opponent's fatigue at the point's start, given it now, `rally` shots of the agent's
    /// into the point (each added the opponent's effort at the rally length after it).
    pub fn opponent_at_start(&self, now: f64, rally: u16) -> f64 {
        (1..=rally).rev().fold(now, |o, r| {
            let effort =
                self.opponent_intensity * (1.0 + self.opponent_rally_coefficient * f64::from(r));
            (o - effort).max(0.0)
        })
    }

    #[inline]
    pub fn opponent_point_end(&self, o: f64) -> f64 {
        (self.opponent_after(o, 0) - self.opponent_recovery).max(0.0)
    }
}

/// How the opponent's exact fatigue at a point's end is put on the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rounding {
    /// Down: the opponent less tired than it is, which costs the agent wherever its value rises
    /// with the opponent's fatigue (the lower bound).
    Down,
    /// Up: the opponent more tired, which helps the agent there (the upper bound).
    Up,
    /// Linear interpolation between the two grid points (the estimate).
    Interpolate,
}

/// The opponent's grid: `count` points `0, spacing, ..., cap`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OpponentGrid {
    pub spacing: f64,
    pub count: usize,
}

/// Slack on grid positions, so that a value the simulator's arithmetic puts a rounding error off a
/// grid point counts as on it.
const ON_GRID: f64 = 1e-9;

impl OpponentGrid {
    pub fn new(spacing: f64, cap: f64) -> OpponentGrid {
        OpponentGrid { spacing, count: whole_units(cap, spacing) + 1 }
    }

    pub fn value(&self, j: usize) -> f64 {
        j as f64 * self.spacing
    }

    /// The grid points a fatigue is read from, with the weight of the second.
    #[inline]
    pub fn place(&self, o: f64, rounding: Rounding) -> (usize, usize, f64) {
        let x = (o / self.spacing).clamp(0.0, (self.count - 1) as f64);
        match rounding {
            Rounding::Down => {
                let j = (x + ON_GRID).floor() as usize;
                (j, j, 0.0)
            }
            Rounding::Up => {
                let j = ((x - ON_GRID).ceil().max(0.0)) as usize;
                (j, j, 0.0)
            }
            Rounding::Interpolate => {
                let j = (x.floor() as usize).min(self.count - 2);
                let t = x - j as f64;
                if t < ON_GRID {
                    (j, j, 0.0)
                } else {
                    (j, j + 1, t)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_intensities_are_whole_thousandths() {
        let rules = FatigueRules::paper();
        assert_eq!(rules.agent_steps, [22, 22, 18, 24, 20, 16, 28, 20, 30, 18]);
        assert_eq!((rules.agent_recovery, rules.agent_cap), (25, 1000));
    }

    #[test]
    fn grid_rounding_goes_the_way_it_is_asked() {
        let grid = OpponentGrid::new(0.002, 1.0);
        assert_eq!(grid.count, 501);
        assert_eq!(grid.place(0.0031, Rounding::Down), (1, 1, 0.0));
        assert_eq!(grid.place(0.0031, Rounding::Up), (2, 2, 0.0));
        let (a, b, t) = grid.place(0.0031, Rounding::Interpolate);
        assert_eq!((a, b), (1, 2));
        assert!((t - 0.55).abs() < 1e-9);
        // On a grid point (up to the arithmetic's rounding) each rounding reads that point.
        for rounding in [Rounding::Down, Rounding::Up, Rounding::Interpolate] {
            assert_eq!(grid.place(0.3 * 0.02 / 0.03, rounding).0, 100);
            assert_eq!(grid.place(1.0, rounding).0.max(grid.place(1.0, rounding).1), 500);
        }
    }
}
