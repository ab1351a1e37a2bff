//! The learner's state, shared by both modes (`local` and `run`): the networks it trains
//! (`networks`), the replay buffer, the gradient steps owed per transition taken in, the
//! global match count that drives the curriculum, epsilon and target schedules, and the run's
//! files. It is the one place where a finished match becomes its log line, its TensorBoard
//! scalars and, when due, a checkpoint that saves and restores all of the above.

use crate::checkpoints::{Checkpoints, Keeping, Write};
use crate::config::{FinalWeights, TrainConfig};
use crate::league::League;
use crate::n_step::NStep;
use crate::networks::Networks;
use crate::replay::ReplayBuffer;
use crate::run_files::RunFiles;
use anyhow::Context;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tennis_dqn::checkpoint::{self, CheckpointContents};
use tennis_dqn::tabular::TABULAR_FILE;
use tennis_dqn::{Compute, QNetwork};
use tennis_protocol::{FinishedMatch, PlaySchedule, TransitionBatch};
use tennis_runlog::{MatchRecord, RunDirectory};
use tennis_sim::ACTION_COUNT;

const WIN_RATE_WINDOW: usize = 100;
/// A run that ends with its online weights keeps them only where their greedy choices are the
/// playing average's on at least this share of the `END_STATES` newest states it reached.
const END_AGREEMENT: f64 = 0.98;
const END_STATES: usize = 20_000;
/// What a checkpoint records besides tensors.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    pub run_id: String,
    pub config: TrainConfig,
    pub matches: u64,
    pub updates: u64,
    /// Transitions inserted into the replay buffer.
    pub global_steps: u64,
    /// Gradient steps owed (fractional).
    pub updates_owed: f64,
    pub epsilon: f64,
    pub curriculum_phase: usize,
    pub skill: f64,
    pub recent_wins: Vec<bool>,
    pub wall_seconds: f64,
}

pub struct Learner {
    run_id: String,
    config: TrainConfig,
    files: RunFiles,
    /// How often it checkpoints, what it keeps, and the training state's writes.
    checkpoints: Checkpoints,
    networks: Networks,
    replay: ReplayBuffer,
    n_step: NStep,
    matches: u64,
    global_steps: u64,
    updates_owed: f64,
    recent_wins: VecDeque<bool>,
    /// TD loss summed over the updates since the last finished match, and their number.
    loss_since_match: (f64, u64),
    /// With `FinalWeights::Online`, the share of the newest states on which the online network's
    /// greedy choice is the playing average's, measured when the last match is counted.
    end_agreement: Option<f64>,
    league: League,
    wall_seconds_before: f64,
    session_started: Instant,
    steps_at_session_start: u64,
}

/// The share of `states` (rows of floats, each with its valid actions) on which two networks'
/// greedy choices are the same.
fn greedy_agreement(
    a: &QNetwork,
    b: &QNetwork,
    states: &[f32],
    masks: &[[bool; ACTION_COUNT]],
) -> f64 {
    let greedy = |network: &QNetwork| -> Vec<usize> {
        let q = network.q_values(states);
        (q.chunks(ACTION_COUNT).zip(masks))
            .map(|(values, mask)| {
                (0..ACTION_COUNT)
                    .filter(|&action| mask[action])
                    .max_by(|&x, &y| values[x].total_cmp(&values[y]))
                    .unwrap_or(0)
            })
            .collect()
    };
    let agreeing = greedy(a).iter().zip(greedy(b)).filter(|(x, y)| **x == *y).count();
    agreeing as f64 / masks.len().max(1) as f64
}

impl Learner {
    fn fresh(
        run_id: &str,
        config: TrainConfig,
        files: RunFiles,
        keeping: Keeping,
        compute: Compute,
        league: League,
    ) -> anyhow::Result<Learner> {
        config.validate()?;
        anyhow::ensure!(keeping.every > 0, "checkpoint interval must be at least one match");
        anyhow::ensure!(keeping.training_states > 0, "a run keeps at least one training state");
        Ok(Learner {
            run_id: run_id.to_string(),
            networks: Networks::new(&config, compute),
            replay: ReplayBuffer::new(config.replay_capacity, config.horizon, config.update.gamma)
                .point_discounted(config.point_discount.unwrap_or(1.0))
                .fatigue_priced(config.fatigue_price_at(0)),
            n_step: NStep::new(config.n_step, config.update.gamma, config.horizon),
            config,
            files,
            checkpoints: Checkpoints::new(keeping),
            matches: 0,
            global_steps: 0,
            updates_owed: 0.0,
            recent_wins: VecDeque::with_capacity(WIN_RATE_WINDOW),
            loss_since_match: (0.0, 0),
            end_agreement: None,
            league,
            wall_seconds_before: 0.0,
            session_started: Instant::now(),
            steps_at_session_start: 0,
        })
    }

    /// A new run in `directory` (which must not hold one yet).
    pub fn create(
        directory: &Path,
        run_id: &str,
        config: TrainConfig,
        keeping: Keeping,
        compute: Compute,
    ) -> anyhow::Result<Learner> {
        config.validate()?;
        let league = League::new(&config)?;
        let files = RunFiles::create(directory, &config)?;
        Learner::fresh(run_id, config, files, keeping, compute, league)
    }

    /// Continues the run in `directory` from its latest checkpoint that holds the training state
    /// (newer ones, networks only, are dropped); the configuration must equal the saved one,
    /// except for the number of matches, which may grow.
    pub fn resume(
        directory: &Path,
        run_id: &str,
        config: TrainConfig,
        keeping: Keeping,
        compute: Compute,
    ) -> anyhow::Result<Learner> {
        if config.tabular_bins.is_some() {
            anyhow::bail!(
                "--resume with --tabular-bins: the tabular learner's table is not part of the \
                 training state"
            );
        }
        let all = RunDirectory::new(directory).all_checkpoints();
        let checkpoint =
            all.iter().rev().find(|c| checkpoint::has_training_state(c)).cloned().ok_or_else(
                || {
                    anyhow::anyhow!(
                        "--resume: no checkpoint with a training state under {}",
                        directory.display()
                    )
                },
            )?;
        let sidecar: checkpoint::Sidecar<Progress> = checkpoint::read_sidecar(&checkpoint)?;
        let shape = sidecar.shape();
        let progress = sidecar.record;
        let saved = TrainConfig { matches: config.matches, ..progress.config.clone() };
        if saved != config {
            anyhow::bail!(
                "checkpoint {} was made with another configuration; saved: {}; given: {}",
                checkpoint.display(),
                serde_json::to_string(&progress.config)?,
                serde_json::to_string(&config)?
            );
        }
        config.validate()?;
        let league = League::new(&config)?;
        // The run goes back to that checkpoint: the newer ones (networks only) are remade.
        for newer in all.iter().filter(|c| **c > checkpoint) {
            tracing::warn!(checkpoint = %newer.display(), "dropped: newer than the training state");
            std::fs::remove_dir_all(newer)
                .with_context(|| format!("removing {}", newer.display()))?;
        }
        let files = RunFiles::reopen(directory, progress.matches)?;
        let mut learner = Learner::fresh(run_id, config, files, keeping, compute, league)?;
        if shape != learner.networks.online().shape() {
            anyhow::bail!("checkpoint {} holds a {shape:?} network", checkpoint.display());
        }
        let state = checkpoint::load_state(&checkpoint)?;
        let tensor =
            |name: &str| state.get(name).with_context(|| format!("checkpoint lacks {name}"));
        let file = |name: &str| match name {
            "online" => checkpoint.join(checkpoint::ONLINE_FILE),
            "target" => checkpoint.join(checkpoint::TARGET_FILE),
            _ => checkpoint::averaged_file(&checkpoint)
                .unwrap_or_else(|| checkpoint.join(checkpoint::PLAYING_FILE)),
        };
        learner.networks.restore(
            |name| tensor(name).map(|t| t.shallow_clone()),
            |name, network| Ok(checkpoint::load_network(&file(name), network)?),
        )?;
        learner.replay.restore(&state)?;
        learner.matches = progress.matches;
        learner.global_steps = progress.global_steps;
        learner.steps_at_session_start = progress.global_steps;
        learner.updates_owed = progress.updates_owed;
        learner.recent_wins = progress.recent_wins.into_iter().collect();
        learner.wall_seconds_before = progress.wall_seconds;
        learner.checkpoints.resumed(progress.matches, progress.updates);
        learner.follow_schedules();
        let updates = learner.updates();
        learner.league.resumed(updates);
        tracing::info!(checkpoint = %checkpoint.display(), matches = learner.matches, "resuming");
        Ok(learner)
    }

    /// The learning rate and the price of fatigue of the next match.
    fn follow_schedules(&mut self) {
        self.networks.set_learning_rate(self.config.learning_rate(self.matches));
        self.replay.set_fatigue_price(self.config.fatigue_price_at(self.matches));
    }

    /// The opponent checkpoints' networks: the league's first members.
    pub fn opponent_networks(&self) -> &[QNetwork] {
        self.league.opponents()
    }

    /// Whether the online network is to join the league now (`League::member_due`).
    pub fn league_member_due(&mut self) -> bool {
        let updates = self.updates();
        self.league.member_due(updates)
    }

    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    pub fn directory(&self) -> &Path {
        self.files.directory()
    }

    /// Matches finished so far (by every actor).
    pub fn matches(&self) -> u64 {
        self.matches
    }

    /// The run has all its matches.
    pub fn training_over(&self) -> bool {
        self.matches >= self.config.matches
    }

    pub fn global_steps(&self) -> u64 {
        self.global_steps
    }

    pub fn updates(&self) -> u64 {
        self.networks.updates()
    }

    pub fn online(&self) -> &QNetwork {
        self.networks.online()
    }

    /// The network that plays: the average of the online weights, or the online network; once
    /// the last match is played, the online network where the run ends with it, unless the last
    /// updates tipped it (`END_AGREEMENT`).
    pub fn playing(&self) -> &QNetwork {
        let ends_online = self.config.final_weights == FinalWeights::Online
            && self.matches >= self.config.matches
            && self.end_agreement.is_none_or(|agreement| agreement >= END_AGREEMENT);
        match self.networks.average() {
            Some(average) if !ends_online => average,
            _ => self.networks.online(),
        }
    }

    /// With `FinalWeights::Online`, once the last match is counted: the share of the newest
    /// states on which the online weights' greedy choice is the playing average's.
    pub fn end_agreement(&self) -> Option<f64> {
        self.end_agreement
    }

    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// Gradient steps owed under `updates_per_transition`.
    pub fn updates_owed(&self) -> f64 {
        self.updates_owed
    }

    /// Wall-clock seconds of training, counting the sessions before a resume.
    pub fn wall_seconds(&self) -> f64 {
        self.wall_seconds_before + self.session_started.elapsed().as_secs_f64()
    }

    /// What actors are to play next, from the schedules: the curriculum's skill and the run's
    /// rules, the exploration rate, and the configuration's phase shares and sparring (the one place a weight snapshot's schedule and the local actor's are made).
    pub fn play_schedule(&self) -> PlaySchedule {
        let config = &self.config;
        PlaySchedule {
            match_config: config.match_config(self.skill()),
            epsilon: self.epsilon(),
            phase_shares: config.phase_shares,
            sparring: config.sparring.clone(),
            start_fatigue: config.start_fatigue,
        }
    }

    /// The opponent skill of the next match to start.
    pub fn skill(&self) -> f64 {
        self.config.curriculum.skill(self.matches)
    }

    /// The exploration rate of the next match to start.
    pub fn epsilon(&self) -> f64 {
        self.config.epsilon.epsilon(self.matches)
    }

    /// Wins over the last 100 matches.
    pub fn win_rate(&self) -> f64 {
        self.recent_wins.iter().filter(|&&w| w).count() as f64
            / self.recent_wins.len().max(1) as f64
    }

    /// Takes in a (validated) batch (its transitions reach the buffer as n-step transitions);
    /// once the buffer holds `learning_starts`, each transition in it owes
    /// `updates_per_transition` gradient steps.
    pub fn insert(&mut self, batch: &TransitionBatch) {
        self.global_steps += batch.len() as u64;
        let before = self.replay.len();
        let inserted = self.n_step.take(batch, &mut self.replay);
        for k in 1..=inserted {
            if (before + k).min(self.replay.capacity()) >= self.config.learning_starts {
                self.updates_owed += self.config.updates_per_transition;
            }
        }
    }

    /// The buffer holds enough transitions to train.
    pub fn can_update(&self) -> bool {
        self.replay.len() >= self.config.learning_starts
    }

    /// At least one whole gradient step is owed.
    pub fn owes_update(&self) -> bool {
        self.updates_owed >= 1.0
    }

    /// One gradient step on a uniform sample of the buffer,
    /// paying one owed step (if any); returns the TD loss.
    pub fn update(&mut self, sampling: &mut impl Rng) -> f64 {
        self.updates_owed = (self.updates_owed - 1.0).max(0.0);
        let loss = self.networks.update(&self.replay, &self.config, sampling);
        self.loss_since_match.0 += loss;
        self.loss_since_match.1 += 1;
        loss
    }

    /// Counts a finished match: the schedules advance, the target network is synced when due,
    /// its line goes into `train.jsonl` and TensorBoard, and a checkpoint is saved every
    /// `keeping.every` matches.
    pub fn finish_match(&mut self, end: &FinishedMatch) -> anyhow::Result<MatchRecord> {
        let index = self.matches;
        let won = end.stats.agent_won();
        self.matches += 1;
        self.follow_schedules();
        self.networks.finish_match(self.matches, &self.config);
        if self.recent_wins.len() == WIN_RATE_WINDOW {
            self.recent_wins.pop_front();
        }
        self.recent_wins.push_back(won);
        let (loss_sum, losses) = std::mem::take(&mut self.loss_since_match);
        let session_seconds = self.session_started.elapsed().as_secs_f64().max(1e-9);
        let record = MatchRecord {
            r#match: index,
            skill: end.skill,
            episode_return: end.stats.episode_return,
            steps: end.stats.steps,
            won,
            truncated: end.stats.truncated,
            epsilon: end.epsilon,
            mean_loss: (losses > 0).then(|| loss_sum / losses as f64),
            updates: self.updates(),
            global_steps: self.global_steps,
            win_rate_100: self.win_rate(),
            steps_per_second: (self.global_steps - self.steps_at_session_start) as f64
                / session_seconds,
            wall_seconds: self.wall_seconds(),
        };
        self.files.record_match(&record)?;
        if self.matches == self.config.matches {
            self.judge_the_end();
        }
        if self.matches.is_multiple_of(self.checkpoints.keeping.every) {
            self.checkpoint(false)?;
        }
        Ok(record)
    }

    /// With the online weights to end with and an average beside them, measures how often their
    /// greedy choices agree on the states the latest play reached, and logs it: the run ends with
    /// the average instead where they agree on fewer than `END_AGREEMENT` of them (the online
    /// weights have drifted in the last updates, which the average over many does not follow).
    fn judge_the_end(&mut self) {
        let Some(average) = self.networks.average() else { return };
        if self.config.final_weights != FinalWeights::Online {
            return;
        }
        let (states, masks) = self.replay.newest_states(END_STATES);
        if masks.is_empty() {
            return;
        }
        let agreement = greedy_agreement(self.networks.online(), average, &states, &masks);
        self.end_agreement = Some(agreement);
        if agreement >= END_AGREEMENT {
            tracing::info!(
                agreement,
                states = masks.len(),
                "final weights: online, as the average plays"
            );
        } else {
            tracing::warn!(
                agreement,
                states = masks.len(),
                "final weights: the average, the online weights having drifted from it in the last updates"
            );
        }
    }

    /// Saves a checkpoint of the current state, unless the last one holds it already.
    pub fn final_checkpoint(&mut self) -> anyhow::Result<()> {
        self.checkpoints.finish_write(self.files.directory(), true)?;
        if !self.checkpoints.holds_state_at(self.matches, self.updates()) {
            self.checkpoint(true)?;
        }
        Ok(())
    }

    /// Saves a checkpoint; with the training state where `last` or due (`Checkpoints::plan`).
    fn checkpoint(&mut self, last: bool) -> anyhow::Result<PathBuf> {
        let directory = self.files.checkpoint_directory(self.matches);
        let (write, started) = self.checkpoints.plan(self.files.directory(), last)?;
        match write {
            Write::StateOnThread => {
                self.save_checkpoint(&directory, None)?;
                // The learner waits only for a copy of the buffer (one pass over its memory); the
                // writer makes the tensors and writes them while training goes on.
                let (networks, replay) = (self.networks_state(), self.replay.clone());
                self.checkpoints.write_state_beside(started, directory.clone(), networks, replay);
            }
            Write::WithState | Write::NetworksOnly => {
                let state = (write == Write::WithState).then(|| {
                    let mut state = self.networks_state();
                    state.extend(self.replay.to_tensors());
                    state
                });
                self.save_checkpoint(&directory, state)?;
            }
        }
        if let (true, Some(tabular)) = (last, self.networks.tabular()) {
            tabular.save(&directory.join(TABULAR_FILE))?;
        }
        let at = (self.matches, self.updates());
        self.checkpoints.saved(self.files.directory(), at, write, started)?;
        tracing::info!(
            matches = self.matches,
            updates = self.updates(),
            win_rate_100 = self.win_rate(),
            epsilon = self.epsilon(),
            skill = self.skill(),
            directory = %directory.display(),
            training_state = write != Write::NetworksOnly,
            "checkpoint"
        );
        Ok(directory)
    }

    /// The networks' part of the training state (the optimiser's moments), each tensor a copy of
    /// its own, so that training can go on while it is written.
    fn networks_state(&self) -> Vec<(String, tch::Tensor)> {
        self.networks.state_tensors().into_iter().map(|(name, t)| (name, t.copy())).collect()
    }

    fn progress(&self) -> Progress {
        let (phase, skill) = self.config.curriculum.phase(self.matches);
        Progress {
            run_id: self.run_id.clone(),
            config: self.config.clone(),
            matches: self.matches,
            updates: self.networks.updates(),
            global_steps: self.global_steps,
            updates_owed: self.updates_owed,
            epsilon: self.epsilon(),
            curriculum_phase: phase,
            skill,
            recent_wins: self.recent_wins.iter().copied().collect(),
            wall_seconds: self.wall_seconds(),
        }
    }

    /// Saves networks and progress into a checkpoint directory, with the training state
    /// (optimiser and replay buffer) where it is given.
    fn save_checkpoint(
        &self,
        directory: &Path,
        state: Option<Vec<(String, tch::Tensor)>>,
    ) -> anyhow::Result<()> {
        let progress = self.progress();
        let contents = CheckpointContents {
            online: self.networks.online(),
            target: self.networks.target(),
            playing: self.networks.average().map(|_| self.playing()),
            state,
            record: &progress,
        };
        checkpoint::save(directory, &contents)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;
    use tennis_dqn::{Architecture, Shape};

    #[test]
    fn greedy_choices_agree_with_themselves_and_not_with_another_network() {
        let network =
            |seed| QNetwork::new(Shape::paper(Architecture::Dueling), seed, tch::Device::Cpu);
        let (a, b) = (network(1), network(2));
        // 400 states of random floats in [0, 1), each with every action valid but the last.
        let mut next = 0.5f32;
        let states: Vec<f32> = (0..400 * tennis_sim::OBSERVATION_SIZE)
            .map(|_| {
                next = (next * 9.73 + 0.31).fract();
                next
            })
            .collect();
        let mut mask = [true; ACTION_COUNT];
        mask[ACTION_COUNT - 1] = false;
        let masks = vec![mask; 400];
        assert_eq!(greedy_agreement(&a, &a, &states, &masks), 1.0);
        let across = greedy_agreement(&a, &b, &states, &masks);
        assert!(across < 0.9, "two networks of other first weights agree on {across}");
    }

    /// A slow training state is written on a thread of its own while training goes on, and it
    /// is the state of its checkpoint's moment: a run resumed from it continues exactly.
    #[test]
    fn a_slow_training_state_is_written_beside_training_and_resumes_exactly() {
        let root = std::env::temp_dir()
            .join(format!("tennis-learner-state-thread-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let config = TrainConfig { matches: 8, max_steps: 60, ..TrainConfig::default() };
        // As if the last write had taken a second, long ago: the next is due, and slow.
        let slow = |directory: &Path| {
            let mut learner = Learner::create(
                directory,
                "test",
                config.clone(),
                Keeping::every(4),
                Compute::default(),
            )
            .unwrap();
            let ago = Instant::now().checked_sub(Duration::from_secs(100)).unwrap();
            learner.checkpoints.pacing.written(ago, ago + Duration::from_secs(1));
            learner
        };
        let mut learner = slow(&root.join("direct"));
        let directory = learner.checkpoint(false).unwrap();
        assert!(learner.checkpoints.writing.is_some(), "the slow state went on a thread");
        learner.final_checkpoint().unwrap();
        assert!(learner.checkpoints.writing.is_none(), "the run's end waits for it");
        assert!(checkpoint::has_training_state(&directory));

        let run = root.join("run");
        crate::LocalRun::new(slow(&run)).unwrap().train().unwrap();
        let log = || {
            let records: Vec<MatchRecord> =
                tennis_runlog::read_json_lines(&RunDirectory::new(&run).train_log()).unwrap();
            let strip =
                |r: MatchRecord| MatchRecord { steps_per_second: 0.0, wall_seconds: 0.0, ..r };
            records.into_iter().map(strip).collect::<Vec<_>>()
        };
        let uninterrupted = log();
        assert_eq!(uninterrupted.len(), 8);
        // The last checkpoint's state dropped: the run goes back to match 4's, written on a thread.
        checkpoint::drop_training_state(&RunDirectory::new(&run).checkpoint(8)).unwrap();
        let learner =
            Learner::resume(&run, "test", config.clone(), Keeping::every(4), Compute::default())
                .unwrap();
        assert_eq!(learner.matches(), 4);
        crate::LocalRun::new(learner).unwrap().train().unwrap();
        assert_eq!(log(), uninterrupted);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
