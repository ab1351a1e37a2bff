//! The policy a person asks or watches (`predict`, `demo`): a trained network played greedily, the
//! exact optimum, or the random policy; with the values each one gives the valid actions.

use crate::sweep::Baseline;
use std::path::PathBuf;
use tennis_dqn::checkpoint::{checkpoint_directory, load_online_network};
use tennis_dqn::{greedy_action, QNetwork};
use tennis_sim::{Action, Match, PointModel, Policy, RandomPolicy, ACTION_COUNT};

/// Which policy: `--checkpoint C` or `--policy oracle|random`.
#[derive(clap::Args, Clone, Debug)]
pub struct AdvisorArgs {
    /// A baseline policy.
    #[arg(long, value_enum, required_unless_present = "checkpoint")]
    pub policy: Option<Baseline>,
    /// A trained network played greedily: a checkpoint directory or its online.safetensors.
    #[arg(long, conflicts_with = "policy")]
    pub checkpoint: Option<PathBuf>,
}

pub enum Advisor {
    /// Greedy over the network's Q-values.
    Network { name: String, network: QNetwork },
    /// The win-maximising action of the fatigue-free point model at the opponent's skill.
    Oracle,
    /// Uniform over the valid actions, from its own seeded generator.
    Random(RandomPolicy),
}

impl Advisor {
    /// The advisor the arguments name; `seed` seeds the random policy.
    pub fn from_args(args: &AdvisorArgs, seed: u64) -> anyhow::Result<Advisor> {
        match (&args.checkpoint, args.policy) {
            (Some(path), _) => {
                let network = load_online_network(path)
                    .map_err(|e| anyhow::anyhow!("loading {}: {e}", path.display()))?;
                let name = format!("dqn:{}", checkpoint_directory(path).display());
                Ok(Advisor::Network { name, network })
            }
            (None, Some(Baseline::Oracle)) => Ok(Advisor::Oracle),
            (None, Some(Baseline::Random)) => Ok(Advisor::Random(RandomPolicy::new(seed))),
            (None, None) => anyhow::bail!("give --checkpoint or --policy"),
        }
    }

    pub fn name(&self) -> &str {
        match self {
            Advisor::Network { name, .. } => name,
            Advisor::Oracle => Baseline::Oracle.name(),
            Advisor::Random(_) => Baseline::Random.name(),
        }
    }

    /// The advisor's own value of each action in `state`: the network's Q-values, the optimum's
    /// point-win probabilities (`model` is the optimum at the match's skill); none for random.
    pub fn values(&self, state: &Match, model: &PointModel) -> Option<[f32; ACTION_COUNT]> {
        match self {
            Advisor::Network { network, .. } => {
                let q = network.q_values(&state.observation());
                Some(q.try_into().expect("ten Q-values for one observation"))
            }
            Advisor::Oracle => {
                let decision = state.decision_state();
                Some(std::array::from_fn(|id| {
                    let action = Action::from_id(id).expect("an action id");
                    model.action_value(decision, action) as f32
                }))
            }
            Advisor::Random(_) => None,
        }
    }

    /// The action the advisor plays in `state`.
    pub fn choose(&mut self, state: &Match, model: &PointModel) -> Action {
        match self {
            Advisor::Random(policy) => policy.select_action(state),
            Advisor::Oracle => {
                let decision = state.decision_state();
                model.best_action(
                    state.phase(),
                    decision.pressure,
                    decision.rally_length,
                    decision.agent_at_net,
                )
            }
            Advisor::Network { .. } => {
                let q = self.values(state, model).expect("a network has Q-values");
                greedy_action(&q, &state.action_mask())
            }
        }
    }
}
