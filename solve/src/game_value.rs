//! The value of any deterministic policy in the game as played (fatigue on), read from sampled
//! matches with the game's values as a control variate.
//!
//! A match of the policy visits point starts `s_0, s_1, ..., s_K` (`s_K`: the match over, worth
//! 1 or 0). For any fixed function `V` of a point's start (`GameValues`, a solve's values) the sum
//! `sum_k (V(s_k) - E[V(s_k+1) | s_k])` has expectation `V(s_0) - P(win)`, so
//! `V(s_0) - sum_k d_k` with `d_k = V(s_k) - E[V(s_k+1) | s_k]` is an unbiased reading of the
//! policy's match-win, whatever `V` is. Each expectation is exact: against the paper's opponent a
//! deterministic policy's point is one chain of states (each shot either wins the point, loses
//! it or leads to the one next state), so the point is followed to its end under the policy's own
//! choices, every outcome of every shot weighed by its odds (`Match::step_with_outcome`, the
//! simulator's own arithmetic), until the chance that it is still going falls below `DROPPED`
//! (that mass is counted at half its largest effect: `Reading::dropped` bounds the error). The
//! match itself is played on, its shots the same choices. Where `V` is close to the policy's own
//! values every `d_k` is near 0: a policy near the game's optimum is read to a few hundredths of a
//! point from a few thousand matches, where counting wins needs millions.
//!
//! The first matches of a reading can also be **priced** (`Priced`): each of the policy's
//! decisions in the played match given the regret the game's action values put on it at the state
//! reached (score, both fatigues, the point's state), `max_a Q(s, a) - Q(s, chosen)`
//! (`GameValues::regret`). By the
//! performance difference lemma the regrets summed over a match have as their expectation the
//! policy's shortfall from the game's optimum, `V*(s_0) - P(win)`, so the sum splits that shortfall
//! by phase (serve, return, rally) up to the values' grid error.

use crate::values::GameValues;
use rayon::prelude::*;
use tennis_sim::tennis_match::StepError;
use tennis_sim::{derive_seed, Action, Match, MatchConfig, Phase, Player, PHASE_COUNT};

/// A point's continuation is followed until the chance that it is still going is below this.
pub const DROPPED: f64 = 1e-7;

/// The seed of match `index` of evaluation seed `seed` at `skill` (the judge's matches).
pub fn match_seed(seed: u64, skill: f64, index: u64) -> u64 {
    derive_seed(&[seed, skill.to_bits(), index])
}

/// One match's reading.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reading {
    /// The control-variate reading of the policy's match-win, `V(s_0) - sum_k d_k`.
    pub value: f64,
    /// Whether the match was won (the plain reading).
    pub won: bool,
    /// The most the dropped continuations can move `value`.
    pub dropped: f64,
    /// The shots the policy was asked, its match's and the continuations'.
    pub shots: u64,
    /// Its decisions in the played match priced by the game's action values, where asked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub priced: Option<Priced>,
}

/// One match's decisions priced by the game's action values, by phase (`Phase::index`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Priced {
    /// The regret summed over the phase's decisions (match-win).
    pub regret: [f64; PHASE_COUNT],
    pub decisions: [u64; PHASE_COUNT],
    /// The decisions priced at zero: a best action at both grid rows around the state.
    pub at_zero: [u64; PHASE_COUNT],
}

impl Priced {
    /// A regret this small is a tie with the best action.
    const TIE: f64 = 1e-12;

    /// Prices `action` in `state` by the game's values (`GameValues::regret`).
    fn add(&mut self, state: &Match, action: Action, values: &GameValues) -> Result<(), String> {
        let regret = values
            .regret(state, action)
            .ok_or_else(|| format!("the game's values price no {action:?} in {state:?}"))?;
        let k = state.phase().index();
        self.regret[k] += regret;
        self.decisions[k] += 1;
        self.at_zero[k] += u64::from(regret <= Self::TIE);
        Ok(())
    }
}

/// One match being read: the match played on, the point's chain being valued.
struct Lane {
    played: Match,
    /// The point's state the policy is asked next: the played match's own while its point goes
    /// on (`live`), then the continuation's.
    chain: Match,
    live: bool,
    /// The chance that the point reaches `chain`'s state.
    mass: f64,
    /// `E[V(next point's start)]` of the point's outcomes weighed so far.
    expected: f64,
    /// `V` at the point's start.
    start: f64,
    /// `V(s_0) - sum_k d_k` over the points finished so far.
    value: f64,
    dropped: f64,
    shots: u64,
    done: bool,
    priced: Option<Priced>,
}

impl Lane {
    fn new(played: Match, values: &GameValues, priced: bool) -> Lane {
        let start = values.at(&played);
        Lane {
            chain: played.clone(),
            played,
            live: true,
            mass: 1.0,
            expected: 0.0,
            start,
            value: start,
            dropped: 0.0,
            shots: 0,
            done: false,
            priced: priced.then(Priced::default),
        }
    }

    /// Plays `action` in the chain's state: each outcome weighed, the played match stepped if its
    /// point is still going, the chain moved on to the rally going on.
    /// Prices `action` where this match is priced and the policy is asked the played state.
    fn price(&mut self, action: Action, values: &GameValues) -> Result<(), String> {
        match self.priced.as_mut().filter(|_| self.live) {
            Some(priced) => priced.add(&self.played, action, values),
            None => Ok(()),
        }
    }

    fn advance(&mut self, action: Action, values: &GameValues) -> Result<(), StepError> {
        self.shots += 1;
        let odds = self.chain.agent_shot_odds(action);
        for (winner, chance) in [(Player::Agent, odds.win), (Player::Opponent, odds.lose)] {
            let mut ended = self.chain.clone();
            ended.step_with_outcome(action, Some(winner))?;
            self.expected += self.mass * chance * values.at(&ended);
        }
        if self.live {
            let outcome = self.played.step(action)?;
            self.live = outcome.point_winner.is_none();
        }
        self.chain.step_with_outcome(action, None)?;
        self.mass *= 1.0 - odds.win - odds.lose;
        if self.live || self.mass >= DROPPED {
            return Ok(());
        }
        // The point valued: d = V(start) - E[V(next)], the dropped mass at its middle value.
        let d = self.start - self.expected - 0.5 * self.mass;
        self.value -= d;
        self.dropped += 0.5 * self.mass;
        if self.played.is_over() {
            self.done = true;
            return Ok(());
        }
        self.start = values.at(&self.played);
        self.chain = self.played.clone();
        self.live = true;
        self.mass = 1.0;
        self.expected = 0.0;
        Ok(())
    }

    fn reading(&self) -> Reading {
        Reading {
            value: self.value,
            won: self.played.stats().agent_won(),
            dropped: self.dropped,
            shots: self.shots,
            priced: self.priced,
        }
    }
}

/// Reads the policy `choose` (one action per state, asked for many matches at once) on the
/// matches of `seeds` at `config` (the paper's opponent, fatigue on, the values' match length),
/// all in lockstep, the first `priced` of them priced.
pub fn read_matches(
    values: &GameValues,
    config: MatchConfig,
    seeds: impl IntoIterator<Item = u64>,
    priced: usize,
    choose: &mut dyn FnMut(&[&Match]) -> Vec<Action>,
) -> Result<Vec<Reading>, String> {
    if config.best_of != values.best_of() || config.skill != values.skill() {
        return Err(format!(
            "the game's values are of skill {} and {:?}, the matches of skill {} and {:?}",
            values.skill(),
            values.best_of(),
            config.skill,
            config.best_of
        ));
    }
    let mut lanes = (seeds.into_iter().enumerate())
        .map(|(k, seed)| {
            let played = Match::new(config, seed).map_err(|e| e.to_string())?;
            Ok(Lane::new(played, values, k < priced))
        })
        .collect::<Result<Vec<_>, String>>()?;
    loop {
        let open: Vec<usize> = (0..lanes.len()).filter(|&k| !lanes[k].done).collect();
        if open.is_empty() {
            break;
        }
        let states: Vec<&Match> = open.iter().map(|&k| &lanes[k].chain).collect();
        let actions = choose(&states);
        if actions.len() != open.len() {
            return Err(format!(
                "the policy gave {} actions for {} states",
                actions.len(),
                open.len()
            ));
        }
        for (&k, action) in open.iter().zip(actions) {
            lanes[k].price(action, values)?;
            lanes[k].advance(action, values).map_err(|e| e.to_string())?;
            if lanes[k].played.stats().truncated {
                return Err("a match reached the evaluation's step cap".into());
            }
        }
    }
    Ok(lanes.iter().map(Lane::reading).collect())
}

/// Reads `matches` matches of evaluation seed `seed` (`match_seed`), the first `priced` of them
/// priced, split across the worker threads, each reading its share in lockstep with a chooser of
/// its own (`chooser`); the readings in the matches' order, whatever the threads.
pub fn read_policy<C: FnMut(&[&Match]) -> Vec<Action>>(
    values: &GameValues,
    config: MatchConfig,
    matches: u64,
    priced: u64,
    seed: u64,
    chooser: impl Fn() -> C + Sync,
) -> Result<Vec<Reading>, String> {
    let threads = rayon::current_num_threads();
    let shares = (0..threads)
        .into_par_iter()
        .map(|t| {
            let mut choose = chooser();
            let seeds =
                (t as u64..matches).step_by(threads).map(|i| match_seed(seed, config.skill, i));
            // This share's matches below `priced`: i = t, t + threads, ...
            let share_priced =
                priced.min(matches).saturating_sub(t as u64).div_ceil(threads as u64);
            read_matches(values, config, seeds, share_priced as usize, &mut choose)
        })
        .collect::<Result<Vec<_>, String>>()?;
    // Match i is share (i mod threads)'s (i / threads)th.
    Ok((0..matches as usize).map(|i| shares[i % threads][i / threads]).collect())
}

/// A mean with its 95% interval's half-width.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mean {
    pub mean: f64,
    pub half_width: f64,
}

impl Mean {
    pub fn of(xs: impl Iterator<Item = f64> + Clone) -> Mean {
        let n = xs.clone().count() as f64;
        let mean = xs.clone().sum::<f64>() / n;
        let variance = xs.map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        Mean { mean, half_width: 1.959_963_984_540_054 * (variance / n).sqrt() }
    }
}

/// What a policy's readings say: its match-win by the control variate and by counting wins.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GameValue {
    pub matches: u64,
    pub value: Mean,
    pub sampled: Mean,
    /// The most the dropped continuations can move `value.mean` (their mean over the matches).
    pub dropped: f64,
    /// The shots the policy was asked per match.
    pub shots_per_match: f64,
    /// Its decisions priced by the game's action values, where the reading priced some.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regret: Option<GameRegret>,
}

/// What the priced matches of a reading say: the regret per match by phase (match-win, summed
/// over the match's decisions of that phase) and in all (whose expectation is the shortfall from
/// the game's optimum), with 95% intervals; the decisions per match and the share of them that
/// were priced at zero, by phase.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GameRegret {
    pub matches: u64,
    pub per_match: [Mean; PHASE_COUNT],
    pub total: Mean,
    pub decisions_per_match: [f64; PHASE_COUNT],
    pub at_zero_share: [f64; PHASE_COUNT],
}

impl GameRegret {
    /// `None` where no reading was priced.
    pub fn of(readings: &[Reading]) -> Option<GameRegret> {
        let priced: Vec<&Priced> = readings.iter().filter_map(|r| r.priced.as_ref()).collect();
        if priced.is_empty() {
            return None;
        }
        let n = priced.len() as f64;
        let by_phase = |k: usize| Mean::of(priced.iter().map(move |p| p.regret[k]));
        let decisions = |k: usize| priced.iter().map(|p| p.decisions[k]).sum::<u64>();
        let at_zero = |k: usize| priced.iter().map(|p| p.at_zero[k]).sum::<u64>();
        Some(GameRegret {
            matches: priced.len() as u64,
            per_match: Phase::ALL.map(|phase| by_phase(phase.index())),
            total: Mean::of(priced.iter().map(|p| p.regret.iter().sum::<f64>())),
            decisions_per_match: Phase::ALL.map(|phase| decisions(phase.index()) as f64 / n),
            at_zero_share: Phase::ALL.map(|phase| {
                at_zero(phase.index()) as f64 / decisions(phase.index()).max(1) as f64
            }),
        })
    }
}

impl GameValue {
    pub fn of(readings: &[Reading]) -> GameValue {
        let n = readings.len() as f64;
        GameValue {
            matches: readings.len() as u64,
            value: Mean::of(readings.iter().map(|r| r.value)),
            sampled: Mean::of(readings.iter().map(|r| f64::from(u8::from(r.won)))),
            dropped: readings.iter().map(|r| r.dropped).sum::<f64>() / n,
            shots_per_match: readings.iter().map(|r| r.shots as f64).sum::<f64>() / n,
            regret: GameRegret::of(readings),
        }
    }
}

/// The paired difference `a - b` of two policies' readings on the same matches.
pub fn paired_difference(a: &[Reading], b: &[Reading]) -> Mean {
    assert_eq!(a.len(), b.len(), "readings of the same matches");
    Mean::of(a.iter().zip(b).map(|(x, y)| x.value - y.value))
}
