//! Schedules that advance with the number of finished matches: the opponent-skill curriculum,
//! epsilon's decay and the learning rate's.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Opponent skill by match index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Curriculum {
    /// 0.40 from match 0, 0.44 from 400, 0.47 from 800, 0.50 from 1200.
    Paper,
    /// 0.35, 0.40, 0.45, 0.50, 0.55, 300 matches each (then 0.55).
    FivePhase,
    /// One skill throughout.
    Fixed(f64),
}

const PAPER_PHASES: [(u64, f64); 4] = [(0, 0.40), (400, 0.44), (800, 0.47), (1200, 0.50)];
const FIVE_PHASE_SKILLS: [f64; 5] = [0.35, 0.40, 0.45, 0.50, 0.55];
const FIVE_PHASE_MATCHES: u64 = 300;

impl Curriculum {
    pub fn skill(&self, match_index: u64) -> f64 {
        self.phase(match_index).1
    }

    /// The curriculum phase (0-based) and its skill.
    pub fn phase(&self, match_index: u64) -> (usize, f64) {
        match self {
            Curriculum::Paper => {
                let phase = PAPER_PHASES
                    .iter()
                    .rposition(|&(start, _)| match_index >= start)
                    .expect("phase 0 starts at 0");
                (phase, PAPER_PHASES[phase].1)
            }
            Curriculum::FivePhase => {
                let phase =
                    ((match_index / FIVE_PHASE_MATCHES) as usize).min(FIVE_PHASE_SKILLS.len() - 1);
                (phase, FIVE_PHASE_SKILLS[phase])
            }
            Curriculum::Fixed(skill) => (0, *skill),
        }
    }
}

impl fmt::Display for Curriculum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Curriculum::Paper => f.write_str("paper"),
            Curriculum::FivePhase => f.write_str("five-phase"),
            Curriculum::Fixed(skill) => write!(f, "fixed:{skill}"),
        }
    }
}

impl std::str::FromStr for Curriculum {
    type Err = String;
    fn from_str(s: &str) -> Result<Curriculum, String> {
        match s {
            "paper" => Ok(Curriculum::Paper),
            "five-phase" => Ok(Curriculum::FivePhase),
            _ => {
                let skill =
                    s.strip_prefix("fixed:").and_then(|v| v.parse::<f64>().ok()).ok_or_else(
                        || format!("unknown curriculum {s:?} (paper, five-phase, fixed:<skill>)"),
                    )?;
                if !(0.0..=1.0).contains(&skill) {
                    return Err(format!("skill {skill} is outside [0, 1]"));
                }
                Ok(Curriculum::Fixed(skill))
            }
        }
    }
}

/// Epsilon for exploration: starts at `start`, multiplied by `decay` after every match, floored;
/// an exploring shot draws uniformly among the valid actions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpsilonSchedule {
    pub start: f64,
    pub decay: f64,
    pub floor: f64,
}

impl Default for EpsilonSchedule {
    fn default() -> EpsilonSchedule {
        EpsilonSchedule { start: 1.0, decay: 0.9975, floor: 0.01 }
    }
}

impl EpsilonSchedule {
    /// Epsilon during match `match_index` (after `match_index` decays).
    pub fn epsilon(&self, match_index: u64) -> f64 {
        (self.start * self.decay.powf(match_index as f64)).max(self.floor)
    }
}

/// Adam's learning rate falling geometrically over a run, from the configured rate at its first
/// match to `last` at its last (the paper keeps it constant).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearningRateDecay {
    pub last: f64,
}

impl LearningRateDecay {
    /// The rate during match `match_index` of a run of `matches` that starts at `start`.
    pub fn rate(&self, start: f64, match_index: u64, matches: u64) -> f64 {
        let progress = (match_index as f64 / (matches.max(2) - 1) as f64).min(1.0);
        start * (self.last / start).powf(progress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_curriculum_boundaries() {
        let c = Curriculum::Paper;
        let cases = [
            (0, 0.40),
            (399, 0.40),
            (400, 0.44),
            (799, 0.44),
            (800, 0.47),
            (1199, 0.47),
            (1200, 0.50),
            (1499, 0.50),
        ];
        for (index, skill) in cases {
            assert_eq!(c.skill(index), skill, "match {index}");
        }
        assert_eq!(c.phase(1300), (3, 0.50));
    }

    #[test]
    fn five_phase_and_fixed() {
        let c = Curriculum::FivePhase;
        assert_eq!(c.skill(0), 0.35);
        assert_eq!(c.skill(299), 0.35);
        assert_eq!(c.skill(300), 0.40);
        assert_eq!(c.skill(1200), 0.55);
        assert_eq!(c.skill(5000), 0.55);
        assert_eq!(Curriculum::Fixed(0.5).skill(1234), 0.5);
    }

    #[test]
    fn parsing() {
        assert_eq!("paper".parse::<Curriculum>(), Ok(Curriculum::Paper));
        assert_eq!("five-phase".parse::<Curriculum>(), Ok(Curriculum::FivePhase));
        assert_eq!("fixed:0.5".parse::<Curriculum>(), Ok(Curriculum::Fixed(0.5)));
        assert!("fixed:1.5".parse::<Curriculum>().is_err());
        assert!("fixed".parse::<Curriculum>().is_err());
        assert_eq!(
            Curriculum::Fixed(0.5).to_string().parse::<Curriculum>(),
            Ok(Curriculum::Fixed(0.5))
        );
    }

    #[test]
    fn epsilon_decays_per_match_to_its_floor() {
        let e = EpsilonSchedule::default();
        assert_eq!(e.epsilon(0), 1.0);
        assert!((e.epsilon(1) - 0.9975).abs() < 1e-12);
        // After 1500 matches: 0.9975^1500 = 0.0234 (the paper's final epsilon, 0.023).
        assert!((e.epsilon(1500) - 0.0234).abs() < 1e-4);
        assert_eq!(e.epsilon(5000), 0.01);
    }

    #[test]
    fn the_learning_rate_falls_geometrically_to_its_last_value() {
        let decay = LearningRateDecay { last: 1e-6 };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b;
        assert!(close(decay.rate(1e-4, 0, 101), 1e-4));
        assert!(close(decay.rate(1e-4, 50, 101), 1e-5), "the midpoint is the geometric mean");
        assert!(close(decay.rate(1e-4, 100, 101), 1e-6));
        assert!(close(decay.rate(1e-4, 500, 101), 1e-6), "past the end it stays at the last");
    }
}
