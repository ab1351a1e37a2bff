//! The networks a run trains: one online network with its target, optimiser and playing average,
//! or an ensemble of several (`--ensemble`), each from its own first weights and on its own draws
//! from the buffer, updated side by side on the cores and playing as one: the mean of their
//! Q-values, composed exactly as one wider network (`tennis_dqn::compose`), which is what actors,
//! the evaluator and checkpoints' network files see. Each member's own weights and optimiser go
//! with the training state, so an ensemble resumes as a single network does.

use crate::config::{TargetSync, TrainConfig};
use crate::replay::ReplayBuffer;
use rand::Rng;
use rayon::prelude::*;
use std::cell::OnceCell;
use tch::Tensor;
use tennis_dqn::{compose, Compute, CpuBatch, QNetwork, Trainer};
use tennis_sim::Stream;

/// One network of the run with everything that trains it.
struct Member {
    trainer: Trainer,
    /// The average of the online weights that plays, in a run with `average_over`.
    average: Option<QNetwork>,
    batch: CpuBatch,
}

impl Member {
    /// One gradient step on the member's batch, its average and target following; the TD loss.
    fn update(&mut self, config: &TrainConfig) -> f64 {
        let loss = self.trainer.update(&self.batch).loss;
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
}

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
    members: Vec<Member>,
    /// An ensemble's composed online and playing networks, made when first asked for after an
    /// update (a single network is its own).
    composed_online: OnceCell<QNetwork>,
    composed_average: OnceCell<QNetwork>,
}

/// The first weights of member `index`: the first member's are a single network's.
fn member_seed(seed: u64, index: usize) -> u64 {
    match index {
        0 => Stream::Network.seed(seed, &[]),
        k => Stream::Network.seed(seed, &[k as u64]),
    }
}

impl Networks {
    pub fn new(config: &TrainConfig, compute: Compute) -> Networks {
        let seed = config.init_seed.unwrap_or(config.seed);
        let members = (0..config.ensemble)
            .map(|index| {
                let trainer = Trainer::new(config.update, member_seed(seed, index), compute);
                let average = config.average_over.map(|_| {
                    let online = trainer.online();
                    let mut average = QNetwork::zeros(online.shape(), online.device());
                    average.copy_from(online);
                    average
                });
                Member { trainer, average, batch: CpuBatch::with_capacity(config.batch_size) }
            })
            .collect();
        Networks { members, composed_online: OnceCell::new(), composed_average: OnceCell::new() }
    }

    pub fn updates(&self) -> u64 {
        self.members[0].trainer.updates()
    }

    pub fn set_learning_rate(&mut self, rate: f64) {
        self.members.iter_mut().for_each(|m| m.trainer.set_learning_rate(rate));
    }

    /// After the run's `matches`-th match: the target networks synced where the rule counts
    /// matches (the rules that count updates follow each update: `Member::update`).
    pub fn finish_match(&mut self, matches: u64, config: &TrainConfig) {
        if let TargetSync::EveryMatches(every) = config.target_sync {
            if matches.is_multiple_of(every) {
                self.members.iter_mut().for_each(|m| m.trainer.sync_target());
            }
        }
    }

    /// One gradient step for every member, each on its own uniform draw from `replay`; the
    /// members' mean TD loss.
    pub fn update(
        &mut self,
        replay: &ReplayBuffer,
        config: &TrainConfig,
        sampling: &mut impl Rng,
    ) -> f64 {
        for member in &mut self.members {
            replay.sample_into(config.batch_size, sampling, &mut member.batch);
        }
        self.composed_online.take();
        self.composed_average.take();
        if let [member] = self.members.as_mut_slice() {
            return member.update(config);
        }
        let losses: f64 = self.members.par_iter_mut().map(|m| m.update(config)).sum();
        losses / self.members.len() as f64
    }

    fn composed<'a>(
        &'a self,
        cell: &'a OnceCell<QNetwork>,
        of: fn(&Member) -> &QNetwork,
    ) -> &'a QNetwork {
        match self.members.as_slice() {
            [member] => of(member),
            members => cell.get_or_init(|| compose(&members.iter().map(of).collect::<Vec<_>>())),
        }
    }

    /// The online network (an ensemble's members' composed).
    pub fn online(&self) -> &QNetwork {
        self.composed(&self.composed_online, |m| m.trainer.online())
    }

    /// The playing average (an ensemble's composed), in a run with one.
    pub fn average(&self) -> Option<&QNetwork> {
        self.members[0].average.as_ref()?;
        Some(self.composed(&self.composed_average, |m| m.average.as_ref().expect("an average")))
    }

    /// The target network (an ensemble's composed), where the algorithm has one.
    pub fn target(&self) -> Option<QNetwork> {
        let targets: Option<Vec<&QNetwork>> =
            self.members.iter().map(|m| m.trainer.target()).collect();
        targets.map(|targets| compose(&targets))
    }

    /// The tensors of the training state that are the networks' own: Adam's moments and step
    /// count, and, for an ensemble, every member's online, target and average weights (the
    /// checkpoint's network files hold only their composition).
    pub fn state_tensors(&self) -> Vec<(String, Tensor)> {
        let mut tensors = Vec::new();
        let single = self.members.len() == 1;
        for (k, member) in self.members.iter().enumerate() {
            let prefix = if single { String::new() } else { format!("member{k}.") };
            let (first, second, steps) = member.trainer.optimizer().state();
            tensors.push((format!("{prefix}adam.first_moment"), first.shallow_clone()));
            tensors.push((format!("{prefix}adam.second_moment"), second.shallow_clone()));
            tensors.push((format!("{prefix}adam.steps"), Tensor::from_slice(&[steps as i64])));
            if !single {
                let networks = [
                    ("online", Some(member.trainer.online())),
                    ("target", member.trainer.target()),
                    ("average", member.average.as_ref()),
                ];
                for (name, network) in networks {
                    if let Some(network) = network {
                        tensors.push((
                            format!("{prefix}{name}"),
                            network.parameters().shallow_clone(),
                        ));
                    }
                }
            }
        }
        tensors
    }

    /// Restores what `state_tensors` and the checkpoint's network files (`load`: online, target,
    /// policy) saved.
    pub fn restore(
        &mut self,
        tensor: impl Fn(&str) -> anyhow::Result<Tensor>,
        load: impl Fn(&str, &mut QNetwork) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let single = self.members.len() == 1;
        for (k, member) in self.members.iter_mut().enumerate() {
            let prefix = if single { String::new() } else { format!("member{k}.") };
            let (online, target, optimizer) = member.trainer.parts_mut();
            if single {
                load("online", online)?;
                if let Some(target) = target {
                    load("target", target)?;
                }
                if let Some(average) = &mut member.average {
                    load("policy", average)?;
                }
            } else {
                let mut networks = vec![("online", online)];
                networks.extend(target.map(|t| ("target", t)));
                networks.extend(member.average.as_mut().map(|a| ("average", a)));
                for (name, network) in networks {
                    let values = tennis_dqn::cpu_floats(&tensor(&format!("{prefix}{name}"))?);
                    network
                        .load_flat(&values)
                        .map_err(|e| anyhow::anyhow!("{prefix}{name}: {e}"))?;
                }
            }
            let steps = tensor(&format!("{prefix}adam.steps"))?.int64_value(&[0]) as u64;
            optimizer.restore(
                &tensor(&format!("{prefix}adam.first_moment"))?,
                &tensor(&format!("{prefix}adam.second_moment"))?,
                steps,
            );
        }
        self.composed_online.take();
        self.composed_average.take();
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
