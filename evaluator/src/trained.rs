//! Evaluating a trained network: its checkpoint's online weights played greedily (epsilon 0), and
//! the same greedy choices valued exactly over every state of the fatigue-free model.

use crate::sweep::{
    read_in_game, sweep_policy, GameReading, MatchPlayer, PolicyExact, SkillResult, SweepConfig,
};
use anyhow::Context;
use std::path::{Path, PathBuf};
use tch::Device;
use tennis_dqn::checkpoint::{checkpoint_directory, load_playing_network};
use tennis_dqn::{play_greedy_lockstep, GreedyChoices, QNetwork, Shape};
use tennis_sim::{Action, BestOf, Match, Observation};
use tennis_solve::{ObservationPolicy, PolicyTable};

/// Matches played together, one forward pass per step for all of them.
const LOCKSTEP_MATCHES: u64 = 64;

/// A network playing greedily, many matches in lockstep.
pub(crate) struct GreedyPlayer(QNetwork);

impl MatchPlayer for GreedyPlayer {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()> {
        Ok(play_greedy_lockstep(&self.0, matches)?)
    }
}

impl ObservationPolicy for GreedyPlayer {
    /// The valid action with the highest Q-value, as in play.
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        GreedyChoices(&self.0).choose(observations)
    }
}

/// A checkpoint's online network as plain data, shareable across worker threads.
pub struct TrainedPolicy {
    pub name: String,
    shape: Shape,
    weights: Vec<f32>,
}

impl TrainedPolicy {
    /// Loads `online.safetensors` (or the checkpoint directory holding it), with every check the
    /// checkpoint format makes.
    pub fn load(path: &Path) -> anyhow::Result<TrainedPolicy> {
        let network = load_playing_network(path)?;
        let name = format!("dqn:{}", checkpoint_directory(path).display());
        Ok(TrainedPolicy::from_network(&name, &network))
    }

    /// Several networks of one shape (checkpoint directories or network files) played as one:
    /// the mean of their Q-values (`tennis_dqn::compose`); one is `load`.
    pub fn ensemble(paths: &[PathBuf]) -> anyhow::Result<TrainedPolicy> {
        if let [path] = paths {
            return TrainedPolicy::load(path)
                .with_context(|| format!("loading {}", path.display()));
        }
        let networks = paths
            .iter()
            .map(|path| {
                load_playing_network(path).with_context(|| format!("loading {}", path.display()))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        if let Some(other) = networks.iter().position(|n| n.shape() != networks[0].shape()) {
            anyhow::bail!(
                "an ensemble of one shape: {} holds a {:?} network, {} a {:?} one",
                paths[0].display(),
                networks[0].shape(),
                paths[other].display(),
                networks[other].shape()
            );
        }
        let names: Vec<String> =
            paths.iter().map(|p| checkpoint_directory(p).display().to_string()).collect();
        let composed = tennis_dqn::compose(&networks.iter().collect::<Vec<_>>());
        Ok(TrainedPolicy::from_network(&format!("dqn:mean({})", names.join(", ")), &composed))
    }

    /// A network received some other way (a weight snapshot).
    pub fn from_network(name: &str, network: &QNetwork) -> TrainedPolicy {
        TrainedPolicy {
            name: name.to_string(),
            shape: network.shape(),
            weights: network.to_flat_vec(),
        }
    }

    /// A player of its greedy choices (a network of its own, for one worker thread).
    pub(crate) fn player(&self) -> GreedyPlayer {
        let network = QNetwork::from_flat(self.shape, &self.weights, Device::Cpu)
            .expect("weights checked when they were loaded");
        GreedyPlayer(network)
    }

    /// Plays the sweep greedily, 64 matches in lockstep per worker. libtorch runs one thread per
    /// worker (the sweep already uses every core).
    pub fn sweep(&self, skills: &[f64], config: &SweepConfig) -> anyhow::Result<Vec<SkillResult>> {
        tch::set_num_threads(1);
        let mut results = sweep_policy(
            &self.name,
            skills,
            config,
            LOCKSTEP_MATCHES,
            |_, _| self.player(),
            |_| None,
        )?;
        if config.against_paper() {
            let tables = self.exact_tables(config.best_of)?;
            for result in &mut results {
                result.policy_exact = Some(PolicyExact::of(&tables, result.skill));
            }
        }
        Ok(results)
    }

    /// Reads the network's row of a sweep in the game as played (`sweep::read_in_game`), one
    /// network per worker thread asked for all of its matches at once.
    pub fn read_in_game(&self, row: &mut SkillResult, reading: GameReading) -> anyhow::Result<()> {
        tch::set_num_threads(1);
        read_in_game(row, reading, || self.chooser())
    }

    /// A network of its own choosing greedily for many matches at once, one forward pass for
    /// all (`tennis_solve::read_policy`'s chooser).
    pub fn chooser(&self) -> impl FnMut(&[&Match]) -> Vec<Action> {
        let mut player = self.player();
        move |states: &[&Match]| {
            let observations: Vec<Observation> = states.iter().map(|m| m.observation()).collect();
            player.choose(&observations)
        }
    }

    /// The network's greedy choices in every state of a match, once per fatigue reading.
    pub fn exact_tables(&self, best_of: BestOf) -> anyhow::Result<Vec<PolicyTable>> {
        let mut player = self.player();
        PolicyExact::READINGS
            .iter()
            .map(|&fatigue| Ok(PolicyTable::build(&mut player, best_of, fatigue)?))
            .collect()
    }
}
