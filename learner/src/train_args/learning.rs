//! The learning flags: the algorithm, the objective (reward, horizon, discounts, n-step), the
//! update's targets (advantage learning, the value bound), the optimiser and the target network.

use super::{positive_or_none, set};
use tennis_dqn::{AdvantageGap, Algorithm, NextActions};
use tennis_learner::{Horizon, LearningRateDecay, TargetSync, TrainConfig};
use tennis_sim::RewardMode;

#[derive(clap::Args)]
#[command(next_help_heading = "Learning")]
pub struct LearningArgs {
    /// dueling-double (the paper), double, dueling or dqn.
    #[arg(long)]
    algo: Option<Algorithm>,
    /// Gradient steps owed per transition taken in (the paper: one). In `run` mode 0 lets actors
    /// and learner run free.
    #[arg(long)]
    updates_per_transition: Option<f64>,
    /// Take the next-state maximum over all ten actions (the paper's code) instead of the valid ones.
    #[arg(long)]
    argmax_all_actions: bool,
    /// Reward mode: paper, points or match.
    #[arg(long)]
    reward: Option<RewardMode>,
    /// Where bootstrapping stops: match (the paper) or point (every point its own episode).
    #[arg(long, value_enum)]
    horizon: Option<Horizon>,
    /// Discount factor.
    #[arg(long)]
    gamma: Option<f64>,
    /// With --horizon match, the discount at each point's end on top of --gamma's, in [0, 1):
    /// the points a shot's fatigue reaches count, about 1 / (1 - D) of them, and a point's own
    /// shots are not discounted by it (needs --n-step 1).
    #[arg(long)]
    point_discount: Option<f64>,
    /// Fatigue priced at P in the reward's units, a unit of a player's fatigue f worth (1 - f^2)
    /// P (the opponent's to the agent, its own against it): a shaping potential where values
    /// bootstrap, and what the point's end leaves counted at that price where the point ends the
    /// horizon.
    #[arg(long)]
    fatigue_price: Option<f64>,
    /// The price at the first match, falling linearly to --fatigue-price's at the last: the rest
    /// of the rally made cheap first, where the priced objective's margins are wide.
    #[arg(long)]
    fatigue_price_from: Option<f64>,
    /// Shots per transition: n-step returns, cut at the horizon (1 to 255).
    #[arg(long)]
    n_step: Option<usize>,
    /// Advantage-learning coefficient in [0, 1) (0: off).
    #[arg(long)]
    advantage_learning: Option<f64>,
    /// Clamp each bootstrapped next value to [-B, B] before the target is formed: the range
    /// every value lies in (1 with the points reward and --horizon point), so that values
    /// bootstrapped from values cannot run away (`none`: unclamped, the paper preset's; the strategy
    /// preset's is 1).
    #[arg(long, value_parser = value_bound)]
    value_bound: Option<ValueBound>,
    /// The action advantage learning's gap is measured to, valued by the target network: max
    /// (the best by the target network, the presets') or online (the online network's choice,
    /// as Double DQN picks the next action).
    #[arg(long)]
    advantage_gap: Option<AdvantageGap>,
    /// Adam's learning rate (at the first match, where it decays).
    #[arg(long)]
    lr: Option<f64>,
    /// Adam's learning rate at the last match: it falls geometrically from --lr over the run
    /// (`--lr-last none`: constant).
    #[arg(long, value_parser = lr_last)]
    lr_last: Option<LastRate>,
    /// Target network: matches:<n> or updates:<n> (a hard copy every n matches or gradient
    /// steps), or polyak:<tau> (a soft update after every step).
    #[arg(long)]
    target_sync: Option<TargetSync>,
}

/// `--lr-last`: a decay to that rate, or none.
#[derive(Clone, Copy)]
struct LastRate(Option<LearningRateDecay>);

fn lr_last(text: &str) -> Result<LastRate, String> {
    let last = positive_or_none(text, "a positive learning rate")?;
    Ok(LastRate(last.map(|last| LearningRateDecay { last })))
}

/// `--value-bound`: the bound, or none.
#[derive(Clone, Copy)]
struct ValueBound(Option<f64>);

fn value_bound(text: &str) -> Result<ValueBound, String> {
    positive_or_none(text, "a positive bound").map(ValueBound)
}

impl LearningArgs {
    pub fn apply(&self, c: &mut TrainConfig) {
        set(&mut c.update.algorithm, &self.algo);
        set(&mut c.updates_per_transition, &self.updates_per_transition);
        set(&mut c.reward_mode, &self.reward);
        set(&mut c.horizon, &self.horizon);
        set(&mut c.update.gamma, &self.gamma);
        if self.point_discount.is_some() {
            c.point_discount = self.point_discount;
        }
        if self.fatigue_price.is_some() {
            c.fatigue_price = self.fatigue_price;
        }
        if self.fatigue_price_from.is_some() {
            c.fatigue_price_from = self.fatigue_price_from;
        }
        set(&mut c.n_step, &self.n_step);
        set(&mut c.update.advantage_learning, &self.advantage_learning);
        if let Some(ValueBound(bound)) = self.value_bound {
            c.update.value_bound = bound;
        }
        set(&mut c.update.advantage_gap, &self.advantage_gap);
        set(&mut c.update.adam.learning_rate, &self.lr);
        if let Some(LastRate(decay)) = self.lr_last {
            c.lr_decay = decay;
        }
        set(&mut c.target_sync, &self.target_sync);
        if self.argmax_all_actions {
            c.update.next_actions = NextActions::All;
        }
    }
}
