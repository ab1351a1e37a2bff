//! The policy a person asks or watches (`predict`, `demo`): a trained network played greedily, the
//! point optimum (fatigue-free, exact), the game's optimum (fatigue on, solved), or the random
//! policy, each a `tennis_solve::predictor::Advice` (the values it gives the valid actions and the
//! action it plays).

use crate::sweep::Baseline;
use std::path::PathBuf;
use tennis_dqn::checkpoint::{checkpoint_directory, load_playing_network};
use tennis_dqn::QNetwork;
use tennis_sim::{greedy_action, Action, Match, MatchConfig, RandomPolicy, ACTION_COUNT};
use tennis_solve::predictor::{Advice, Exact, OracleAdvice};
use tennis_solve::OptimumPolicy;

/// Which policy: `--checkpoint C` or `--policy point-optimum|optimum|random`.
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

/// The game's optimum (fatigue on) at the skills asked about, read from the per-user cache; it
/// keeps the best shot of each state, not the shots' values.
pub struct OptimumAdvice {
    players: Vec<OptimumPolicy>,
}

impl Advice for OptimumAdvice {
    fn name(&self) -> &str {
        Baseline::Optimum.name()
    }

    fn values(&self, _: &Match, _: &Exact) -> Option<[f32; ACTION_COUNT]> {
        None
    }

    fn choose(&mut self, state: &Match, _: &Exact) -> Action {
        self.player(state).choose(state)
    }

    /// Whether fatigue decided the shot: the game's optimum against the point optimum's shot.
    fn reason(&self, state: &Match, chosen: Action, exact: &Exact) -> Option<String> {
        let point_optimum = exact.best_action(state);
        let (agent, opponent) = state.fatigue();
        Some(if chosen == point_optimum {
            format!(
                "the game's optimum (fatigue on, over the score and both fatigues) plays {chosen}, \
                 the point optimum's shot: fatigue does not change it here"
            )
        } else {
            format!(
                "fatigue decided this shot: with the agent at {agent:.2} and the opponent at \
                 {opponent:.2} the game's optimum plays {chosen}, where the point optimum (which \
                 sees no fatigue) plays {point_optimum}"
            )
        })
    }
}

impl OptimumAdvice {
    /// The advisor of these players (one per skill and match length it is asked about).
    pub fn new(players: Vec<OptimumPolicy>) -> OptimumAdvice {
        OptimumAdvice { players }
    }

    fn player(&self, state: &Match) -> &OptimumPolicy {
        let config = state.config();
        (self.players.iter())
            .find(|p| p.skill() == config.skill && p.best_of() == config.best_of)
            .expect("the optimum was loaded at every skill asked about")
    }
}

/// The advisor the arguments name; `seed` seeds the random policy; the game's optimum is loaded
/// at `skills` (of the evaluation's matches, best of three).
pub fn advisor_from_args(
    args: &AdvisorArgs,
    seed: u64,
    skills: &[f64],
) -> anyhow::Result<Box<dyn Advice>> {
    match (&args.checkpoint, args.policy) {
        (Some(path), _) => {
            let network = load_playing_network(path)
                .map_err(|e| anyhow::anyhow!("loading {}: {e}", path.display()))?;
            let name = format!("dqn:{}", checkpoint_directory(path).display());
            Ok(Box::new(NetworkAdvice { name, network }))
        }
        (None, Some(Baseline::PointOptimum)) => Ok(Box::new(OracleAdvice)),
        (None, Some(Baseline::Optimum)) => {
            let best_of = MatchConfig::evaluation(0.0).best_of;
            let players = (skills.iter())
                .map(|&skill| OptimumPolicy::cached(skill, best_of).map_err(anyhow::Error::msg))
                .collect::<anyhow::Result<_>>()?;
            Ok(Box::new(OptimumAdvice::new(players)))
        }
        (None, Some(Baseline::Random)) => Ok(Box::new(RandomPolicy::new(seed))),
        (None, None) => anyhow::bail!("give --checkpoint or --policy"),
    }
}
