//! The networks a run trains: the online network with its target and optimiser (`Trainer`), the
//! playing average where the run keeps one, the tabular learner beside them where the run has one
//! (`--tabular-bins`, learning from the same batches), and the batch each update draws into.

use crate::config::{TargetSync, TrainConfig};
use crate::replay::ReplayBuffer;
use rand::Rng;
use tch::Tensor;
use tennis_dqn::{Compute, CpuBatch, QNetwork, TabularQ, Trainer};
use tennis_sim::Stream;

/// The playing average after the online network's `updates`-th update: a running mean over the
/// first `span` updates, then an exponential average with rate 1 / `span`; with a `share`, the
/// span grows to that share of the updates so far once it is the longer.
fn follow_average(
    average: &mut QNetwork,
    online: &QNetwork,
    updates: u64,
    span: u64,
    share: Option<f64>,
) {
    let span = share.map_or(span, |share| span.max((share * updates as f64) as u64));
    average.follow(online, 1.0 / updates.clamp(1, span) as f64);
}

pub struct Networks {
    trainer: Trainer,
    /// The average of the online weights that plays, in a run with `average_over`.
    average: Option<QNetwork>,
    /// The tabular learner, in a run with `tabular_bins`.
    tabular: Option<TabularQ>,
    batch: CpuBatch,
}

impl Networks {
    pub fn new(config: &TrainConfig, compute: Compute) -> Networks {
        let seed = Stream::Network.seed(config.init_seed.unwrap_or(config.seed), &[]);
        let trainer = Trainer::new(config.update, seed, compute);
        let average = config.average_over.map(|_| {
            let online = trainer.online();
            let mut average = QNetwork::zeros(online.shape(), online.device());
            average.copy_from(online);
            average
        });
        let tabular = config
            .tabular_bins
            .map(|bins| TabularQ::new(bins).expect("bins checked with the configuration"));
        Networks { trainer, average, tabular, batch: CpuBatch::with_capacity(config.batch_size) }
    }

    pub fn updates(&self) -> u64 {
        self.trainer.updates()
    }

    pub fn set_learning_rate(&mut self, rate: f64) {
        self.trainer.set_learning_rate(rate);
    }

    /// After the run's `matches`-th match: the target network synced where the rule counts
    /// matches (the rules that count updates follow each update).
    pub fn finish_match(&mut self, matches: u64, config: &TrainConfig) {
        if let TargetSync::EveryMatches(every) = config.target_sync {
            if matches.is_multiple_of(every) {
                self.trainer.sync_target();
            }
        }
    }

    /// One gradient step on a uniform draw from `replay`, the average and the target following;
    /// the TD loss.
    pub fn update(
        &mut self,
        replay: &ReplayBuffer,
        config: &TrainConfig,
        sampling: &mut impl Rng,
    ) -> f64 {
        replay.sample_into(config.batch_size, sampling, &mut self.batch);
        let loss = self.trainer.update(&self.batch).loss;
        if let Some(tabular) = &mut self.tabular {
            tabular.learn(&self.batch);
        }
        if let (Some(average), Some(span)) = (&mut self.average, config.average_over) {
            let (online, updates) = (self.trainer.online(), self.trainer.updates());
            follow_average(average, online, updates, span, config.average_share);
        }
        match config.target_sync {
            TargetSync::Polyak(tau) => self.trainer.soft_update_target(tau),
            TargetSync::EveryUpdates(every) if self.trainer.updates().is_multiple_of(every) => {
                self.trainer.sync_target()
            }
            _ => {}
        }
        loss
    }

    pub fn online(&self) -> &QNetwork {
        self.trainer.online()
    }

    /// The playing average, in a run with one.
    pub fn average(&self) -> Option<&QNetwork> {
        self.average.as_ref()
    }

    /// The tabular learner, in a run with one.
    pub fn tabular(&self) -> Option<&TabularQ> {
        self.tabular.as_ref()
    }

    /// The target network, where the algorithm has one.
    pub fn target(&self) -> Option<&QNetwork> {
        self.trainer.target()
    }

    /// The tensors of the training state that are the networks' own: Adam's moments and step
    /// count (the weights are the checkpoint's network files).
    pub fn state_tensors(&self) -> Vec<(String, Tensor)> {
        let (first, second, steps) = self.trainer.optimizer().state();
        vec![
            ("adam.first_moment".into(), first.shallow_clone()),
            ("adam.second_moment".into(), second.shallow_clone()),
            ("adam.steps".into(), Tensor::from_slice(&[steps as i64])),
        ]
    }

    /// Restores what `state_tensors` and the checkpoint's network files (`load`: online, target,
    /// playing) saved.
    pub fn restore(
        &mut self,
        tensor: impl Fn(&str) -> anyhow::Result<Tensor>,
        load: impl Fn(&str, &mut QNetwork) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let (online, target, optimizer) = self.trainer.parts_mut();
        load("online", online)?;
        if let Some(target) = target {
            load("target", target)?;
        }
        if let Some(average) = &mut self.average {
            load("playing", average)?;
        }
        let steps = tensor("adam.steps")?.int64_value(&[0]) as u64;
        optimizer.restore(&tensor("adam.first_moment")?, &tensor("adam.second_moment")?, steps);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_playing_average_is_a_running_mean_then_an_exponential_one() {
        use tennis_dqn::{Architecture, Shape};
        let networks: Vec<QNetwork> = (0..6)
            .map(|seed| QNetwork::new(Shape::paper(Architecture::Dueling), seed, tch::Device::Cpu))
            .collect();
        let flat: Vec<Vec<f32>> = networks.iter().map(QNetwork::to_flat_vec).collect();
        let mut average = QNetwork::zeros(Shape::paper(Architecture::Dueling), tch::Device::Cpu);
        let span = 3;
        let mut expected = vec![0.0f64; flat[0].len()];
        for (update, online) in networks.iter().enumerate().map(|(i, n)| (i as u64 + 1, n)) {
            follow_average(&mut average, online, update, span, None);
            let rate = 1.0 / update.min(span) as f64;
            for (e, &w) in expected.iter_mut().zip(&flat[update as usize - 1]) {
                *e += rate * (f64::from(w) - *e);
            }
        }
        // After 3 updates the mean of the first three; then each new one weighs a third.
        let got = average.to_flat_vec();
        let worst = got.iter().zip(&expected).map(|(&g, &e)| (f64::from(g) - e).abs());
        assert!(worst.fold(0.0, f64::max) < 1e-6);
        let mean3: Vec<f64> = (0..flat[0].len())
            .map(|i| flat[..3].iter().map(|f| f64::from(f[i])).sum::<f64>() / 3.0)
            .collect();
        let mut again = QNetwork::zeros(Shape::paper(Architecture::Dueling), tch::Device::Cpu);
        for (update, online) in networks[..3].iter().enumerate() {
            follow_average(&mut again, online, update as u64 + 1, span, None);
        }
        let gap =
            again.to_flat_vec().into_iter().zip(&mean3).map(|(g, &m)| (f64::from(g) - m).abs());
        assert!(gap.fold(0.0, f64::max) < 1e-6, "the running mean of the first span");
        // A span growing to the whole run (share 1) keeps the running mean of every update.
        let mut growing = QNetwork::zeros(Shape::paper(Architecture::Dueling), tch::Device::Cpu);
        for (update, online) in networks.iter().enumerate() {
            follow_average(&mut growing, online, update as u64 + 1, span, Some(1.0));
        }
        let mean_all: Vec<f64> = (0..flat[0].len())
            .map(|i| flat.iter().map(|f| f64::from(f[i])).sum::<f64>() / flat.len() as f64)
            .collect();
        let gap = growing
            .to_flat_vec()
            .into_iter()
            .zip(&mean_all)
            .map(|(g, &m)| (f64::from(g) - m).abs());
        assert!(gap.fold(0.0, f64::max) < 1e-6, "the running mean of every update");
    }
}
