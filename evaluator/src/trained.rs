//! Evaluating a trained network: its checkpoint's online weights played greedily (epsilon 0).

use crate::sweep::{sweep_policy, MatchPlayer, SkillResult, SweepConfig};
use std::path::Path;
use tch::Device;
use tennis_dqn::checkpoint::{checkpoint_directory, load_online_network};
use tennis_dqn::{play_greedy_lockstep, Architecture, QNetwork};
use tennis_sim::Match;

/// Matches played together, one forward pass per step for all of them.
const LOCKSTEP_MATCHES: u64 = 64;

/// A network playing greedily, many matches in lockstep.
struct GreedyPlayer(QNetwork);

impl MatchPlayer for GreedyPlayer {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()> {
        Ok(play_greedy_lockstep(&self.0, matches)?)
    }
}

/// A checkpoint's online network as plain data, shareable across worker threads.
pub struct TrainedPolicy {
    pub name: String,
    architecture: Architecture,
    weights: Vec<f32>,
}

impl TrainedPolicy {
    /// Loads `online.safetensors` (or the checkpoint directory holding it), with every check the
    /// checkpoint format makes.
    pub fn load(path: &Path) -> anyhow::Result<TrainedPolicy> {
        let network = load_online_network(path)?;
        let name = format!("dqn:{}", checkpoint_directory(path).display());
        Ok(TrainedPolicy::from_network(&name, &network))
    }

    /// A network received some other way (a weight snapshot).
    pub fn from_network(name: &str, network: &QNetwork) -> TrainedPolicy {
        TrainedPolicy {
            name: name.to_string(),
            architecture: network.architecture(),
            weights: network.to_flat_vec(),
        }
    }

    fn player(&self) -> GreedyPlayer {
        let network = QNetwork::from_flat(self.architecture, &self.weights, Device::Cpu)
            .expect("weights checked when they were loaded");
        GreedyPlayer(network)
    }

    /// Plays the sweep greedily, 64 matches in lockstep per worker. libtorch runs one thread per
    /// worker (the sweep already uses every core).
    pub fn sweep(&self, skills: &[f64], config: &SweepConfig) -> anyhow::Result<Vec<SkillResult>> {
        tch::set_num_threads(1);
        sweep_policy(&self.name, skills, config, LOCKSTEP_MATCHES, |_, _| self.player(), |_| None)
    }
}
