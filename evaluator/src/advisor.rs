//! The policy a person asks or watches (`predict`, `demo`): a trained network played greedily, the
//! exact optimum, or the random policy, each a `tennis_sim::predictor::Advice` (the values it
//! gives the valid actions and the action it plays).

use crate::sweep::Baseline;
use std::path::PathBuf;
use tennis_dqn::checkpoint::{checkpoint_directory, load_playing_network};
use tennis_dqn::QNetwork;
use tennis_sim::predictor::{Advice, Exact, OracleAdvice};
use tennis_sim::{greedy_action, Action, Match, RandomPolicy, ACTION_COUNT};

/// Which policy: `--checkpoint C` or `--policy oracle|random`.
#[derive(clap::Args, Clone, Debug)]
pub struct AdvisorArgs {
    /// A baseline policy.
    #[arg(long, value_enum, required_unless_present = "checkpoint")]
    pub policy: Option<Baseline>,
    /// A trained network played greedily: a checkpoint directory (the network it plays with) or
    /// one of its network files.
    #[arg(long, conflicts_with = "policy")]
    pub checkpoint: Option<PathBuf>,
}

/// A trained network, greedy over its Q-values among the valid actions.
pub struct NetworkAdvice {
    /// `dqn:` and the checkpoint directory.
    pub name: String,
    pub network: QNetwork,
}

impl Advice for NetworkAdvice {
    fn name(&self) -> &str {
        &self.name
    }

    fn values(&self, state: &Match, _: &Exact) -> Option<[f32; ACTION_COUNT]> {
        let q = self.network.q_values(&state.observation());
        Some(q.try_into().expect("ten Q-values for one observation"))
    }

    fn choose(&mut self, state: &Match, exact: &Exact) -> Action {
        let q = self.values(state, exact).expect("a network has Q-values");
        greedy_action(&q, &state.action_mask())
    }
}

/// The advisor the arguments name; `seed` seeds the random policy.
pub fn advisor_from_args(args: &AdvisorArgs, seed: u64) -> anyhow::Result<Box<dyn Advice>> {
    match (&args.checkpoint, args.policy) {
        (Some(path), _) => {
            let network = load_playing_network(path)
                .map_err(|e| anyhow::anyhow!("loading {}: {e}", path.display()))?;
            let name = format!("dqn:{}", checkpoint_directory(path).display());
            Ok(Box::new(NetworkAdvice { name, network }))
        }
        (None, Some(Baseline::Oracle)) => Ok(Box::new(OracleAdvice)),
        (None, Some(Baseline::Random)) => Ok(Box::new(RandomPolicy::new(seed))),
        (None, None) => anyhow::bail!("give --checkpoint or --policy"),
    }
}
