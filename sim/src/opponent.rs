//! Who the agent plays, a mode of the rules: the paper's scripted opponent (`Opponent::Paper`, a
//! skill that scales the agent's odds: it never strikes and never moves), or a playing opponent
//! of a named style, which strikes in turn with the agent, drawing its shots from its style's
//! table (`rules::styles`) with the match's generator; the adaptive opponent changes its table
//! within a match against what the agent has done so far (a rule in `rules::styles`).

use crate::action::{Action, Phase, ACTION_COUNT};
use crate::rules::styles::{self, StyleTable};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Opponent {
    /// The paper's opponent: its skill scales the agent's shots; bit for bit the rules before.
    #[default]
    Paper,
    Baseliner,
    NetRusher,
    Counterpuncher,
    BigServer,
    /// The baseliner's table, changed within a match against the agent's play so far: it stays
    /// back against an agent that approaches often and attacks one that blocks its returns.
    Adaptive,
    /// A playing opponent whose shots the caller chooses (`Match::step_against`): a checkpoint,
    /// a league's snapshot, an exact policy.
    External,
}

impl Opponent {
    /// The opponents a name chooses (`External` is given in code, not by name).
    pub const ALL: [Opponent; 6] = [
        Opponent::Paper,
        Opponent::Baseliner,
        Opponent::NetRusher,
        Opponent::Counterpuncher,
        Opponent::BigServer,
        Opponent::Adaptive,
    ];
    /// The styles with a fixed table (the exact tools' opponents).
    pub const STYLES: [Opponent; 4] =
        [Opponent::Baseliner, Opponent::NetRusher, Opponent::Counterpuncher, Opponent::BigServer];

    pub fn name(self) -> &'static str {
        match self {
            Opponent::Paper => "paper",
            Opponent::Baseliner => "baseliner",
            Opponent::NetRusher => "net-rusher",
            Opponent::Counterpuncher => "counterpuncher",
            Opponent::BigServer => "big-server",
            Opponent::Adaptive => "adaptive",
            Opponent::External => "external",
        }
    }

    /// The style's fixed table; none for the paper's opponent, which does not strike, for the
    /// adaptive one (`adaptive_table`) and for an external one.
    pub fn table(self) -> Option<&'static StyleTable> {
        match self {
            Opponent::Paper | Opponent::Adaptive | Opponent::External => None,
            Opponent::Baseliner => Some(&styles::BASELINER),
            Opponent::NetRusher => Some(&styles::NET_RUSHER),
            Opponent::Counterpuncher => Some(&styles::COUNTERPUNCHER),
            Opponent::BigServer => Some(&styles::BIG_SERVER),
        }
    }

    pub fn is_playing(self) -> bool {
        self != Opponent::Paper
    }
}

/// The adaptive opponent's table given the agent's action counts in the match so far
/// (`MatchStats::action_counts`), by the rule of `rules::styles`.
pub fn adaptive_table(counts: &[u64; ACTION_COUNT]) -> StyleTable {
    let share = |of: &[Action], part: Action| {
        let total: u64 = of.iter().map(|a| counts[a.id()]).sum();
        (total >= styles::ADAPTIVE_MIN_SHOTS).then(|| counts[part.id()] as f64 / total as f64)
    };
    let approaches = share(Phase::Rally.actions(), Action::ApproachNet)
        .is_some_and(|s| s > styles::ADAPTIVE_APPROACH_SHARE);
    let blocks = share(Phase::Return.actions(), Action::ReturnBlock)
        .is_some_and(|s| s > styles::ADAPTIVE_BLOCK_SHARE);
    let mut table = styles::BASELINER;
    if blocks {
        table.serve = styles::ATTACK_SERVE;
        table.rally_baseline = styles::ATTACK_RALLY;
    }
    if approaches {
        table.rally_baseline = styles::STAY_BACK;
        table.rally_against_net = styles::PUNISH_NET;
    }
    table
}

impl StyleTable {
    /// The probability of each of the phase's actions (in id order) for a striker at the net or
    /// not, facing a receiver at the net or not.
    pub fn probabilities(&self, phase: Phase, at_net: bool, receiver_at_net: bool) -> &[f64] {
        match phase {
            Phase::Serve => &self.serve,
            Phase::Return => &self.ret,
            Phase::Rally if at_net => &self.rally_at_net,
            Phase::Rally if receiver_at_net => &self.rally_against_net,
            Phase::Rally => &self.rally_baseline,
        }
    }

    /// The action a uniform draw `u` in [0, 1) picks from those probabilities.
    pub fn pick(&self, phase: Phase, at_net: bool, receiver_at_net: bool, u: f64) -> Action {
        let actions = phase.actions();
        let mut cumulative = 0.0;
        for (&action, &p) in actions.iter().zip(self.probabilities(phase, at_net, receiver_at_net))
        {
            cumulative += p;
            if u < cumulative {
                return action;
            }
        }
        // Rounding left the draw past the last cumulative sum: the last action with any weight.
        let weights = self.probabilities(phase, at_net, receiver_at_net);
        let last = weights.iter().rposition(|&p| p > 0.0).expect("a style row has weight");
        actions[last]
    }
}

impl fmt::Display for Opponent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Opponent {
    type Err = String;

    fn from_str(text: &str) -> Result<Opponent, String> {
        Opponent::ALL.into_iter().find(|o| o.name() == text).ok_or_else(|| {
            let names: Vec<&str> = Opponent::ALL.iter().map(|o| o.name()).collect();
            format!("opponent {text:?}: use one of {}", names.join(", "))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_style_row_is_a_distribution_and_names_round_trip() {
        for opponent in Opponent::STYLES {
            let table = opponent.table().unwrap();
            for phase in Phase::ALL {
                for (at_net, receiver_at_net) in [(false, false), (false, true), (true, false)] {
                    let row = table.probabilities(phase, at_net, receiver_at_net);
                    assert_eq!(row.len(), phase.actions().len());
                    assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{opponent} {phase}");
                    assert!(row.iter().all(|&p| p >= 0.0));
                }
            }
        }
        for opponent in Opponent::ALL {
            assert_eq!(opponent.name().parse::<Opponent>(), Ok(opponent));
        }
        assert!("federer".parse::<Opponent>().unwrap_err().contains("net-rusher"));
        // The adaptive rule: the baseliner until the agent shows a habit.
        let mut counts = [0u64; ACTION_COUNT];
        assert_eq!(adaptive_table(&counts), styles::BASELINER);
        counts[Action::ApproachNet.id()] = 10;
        counts[Action::RallyNeutral.id()] = 20;
        let wary = adaptive_table(&counts);
        assert_eq!(
            (wary.rally_baseline, wary.rally_against_net),
            (styles::STAY_BACK, styles::PUNISH_NET)
        );
        assert_eq!(wary.serve, styles::BASELINER.serve);
        counts[Action::ReturnBlock.id()] = 15;
        counts[Action::ReturnNeutral.id()] = 5;
        let both = adaptive_table(&counts);
        assert_eq!((both.serve, both.rally_baseline), (styles::ATTACK_SERVE, styles::STAY_BACK));
        assert_eq!(Opponent::default(), Opponent::Paper);
    }
}
