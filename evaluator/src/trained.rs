//! Evaluating what a run trained: its checkpoint's network played greedily (epsilon 0), or the
//! tabular learner trained beside it (`--tabular-bins`), and the same greedy choices valued
//! exactly over every state of the fatigue-free model.

use crate::sweep::{
    read_in_game, sweep_policy, GameReading, MatchPlayer, PolicyExact, SkillResult, SweepConfig,
};
use anyhow::Context;
use std::path::{Path, PathBuf};
use tch::Device;
use tennis_dqn::checkpoint::{checkpoint_directory, load_playing_network};
use tennis_dqn::tabular::TABULAR_FILE;
use tennis_dqn::{play_greedy_lockstep, GreedyChoices, QNetwork, Shape, TabularQ};
use tennis_sim::{play_out, Action, Match, Observation, Policy};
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
}

/// A greedy player for one worker thread: of whole matches (a sweep) and of many observations
/// at once (the exact tables, readings in the game as played).
pub trait GreedyPlayerOf: MatchPlayer + ObservationPolicy {}

impl<T: MatchPlayer + ObservationPolicy> GreedyPlayerOf for T {}

impl MatchPlayer for Box<dyn GreedyPlayerOf + '_> {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()> {
        (**self).play(matches)
    }
}

/// Greedy choices for many matches at once (`tennis_solve::read_policy`'s chooser).
pub type Chooser<'a> = Box<dyn FnMut(&[&Match]) -> Vec<Action> + 'a>;

/// What a run trained, played greedily: a checkpoint's network (`TrainedPolicy`) or its tabular
/// learner (`TabularPolicy`), swept, read and judged the same way.
pub trait Trained: Sync {
    fn name(&self) -> &str;

    /// A player of its own, for one worker thread.
    fn player(&self) -> Box<dyn GreedyPlayerOf + '_>;

    /// Plays the sweep greedily, 64 matches a group per worker; libtorch runs one thread per
    /// worker (the sweep already uses every core). Against the paper's opponent each row has the
    /// same choices valued exactly over every state of the fatigue-free model.
    fn sweep(&self, skills: &[f64], config: &SweepConfig) -> anyhow::Result<Vec<SkillResult>> {
        tch::set_num_threads(1);
        let mut results = sweep_policy(
            self.name(),
            skills,
            config,
            LOCKSTEP_MATCHES,
            |_, _| self.player(),
            |_| None,
        )?;
        if config.against_paper() {
            let mut player = self.player();
            let tables = PolicyExact::READINGS
                .iter()
                .map(|&fatigue| Ok(PolicyTable::build(&mut *player, config.best_of, fatigue)?))
                .collect::<anyhow::Result<Vec<_>>>()?;
            for result in &mut results {
                result.policy_exact = Some(PolicyExact::of(&tables, result.skill));
            }
        }
        Ok(results)
    }

    /// Reads its row of a sweep in the game as played (`sweep::read_in_game`), one player per
    /// worker thread asked for all of its matches at once.
    fn read_in_game(&self, row: &mut SkillResult, reading: GameReading) -> anyhow::Result<()> {
        tch::set_num_threads(1);
        read_in_game(row, reading, || self.chooser())
    }

    /// A player of its own choosing greedily for many matches at once (`tennis_solve::read_policy`'s
    /// chooser).
    fn chooser(&self) -> Chooser<'_> {
        let mut player = self.player();
        Box::new(move |states: &[&Match]| {
            let observations: Vec<Observation> = states.iter().map(|m| m.observation()).collect();
            player.choose(&observations)
        })
    }
}

impl Trained for TrainedPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    /// A network of its own playing 64 matches in lockstep.
    fn player(&self) -> Box<dyn GreedyPlayerOf + '_> {
        let network = QNetwork::from_flat(self.shape, &self.weights, Device::Cpu)
            .expect("weights checked when they were loaded");
        Box::new(GreedyPlayer(network))
    }
}

/// A run's tabular learner played greedily (`tennis_dqn::tabular`).
pub struct TabularPolicy {
    pub name: String,
    table: TabularQ,
}

/// The table's greedy choices, one match or many observations at a time.
struct TabularPlayer<'a>(&'a TabularQ);

impl Policy for TabularPlayer<'_> {
    fn select_action(&mut self, state: &Match) -> Action {
        self.0.choose(&[state.observation()])[0]
    }
}

impl MatchPlayer for TabularPlayer<'_> {
    fn play(&mut self, matches: &mut [Match]) -> anyhow::Result<()> {
        for state in matches {
            play_out(state, self)?;
        }
        Ok(())
    }
}

impl ObservationPolicy for TabularPlayer<'_> {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        self.0.choose(observations)
    }
}

impl TabularPolicy {
    /// The table in a checkpoint directory (its `tabular.msgpack`) or in a file, checked.
    pub fn load(path: &Path) -> anyhow::Result<TabularPolicy> {
        let file = if path.is_dir() { path.join(TABULAR_FILE) } else { path.to_path_buf() };
        let table = TabularQ::load(&file)?;
        let name =
            format!("tabular{}:{}", table.fatigue_bins(), checkpoint_directory(&file).display());
        Ok(TabularPolicy { name, table })
    }
}

impl Trained for TabularPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn player(&self) -> Box<dyn GreedyPlayerOf + '_> {
        Box::new(TabularPlayer(&self.table))
    }
}
