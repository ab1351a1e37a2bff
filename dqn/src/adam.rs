//! Adam (PyTorch's algorithm, no weight decay) and the global gradient-norm clip, each a few
//! operations on the network's one flat parameter buffer.

use crate::cpu::cpu_slice;
use tch::Tensor;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AdamConfig {
    pub learning_rate: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub epsilon: f64,
}

impl Default for AdamConfig {
    /// The paper's learning rate with PyTorch's default betas and epsilon.
    fn default() -> AdamConfig {
        AdamConfig { learning_rate: 5e-4, beta1: 0.9, beta2: 0.999, epsilon: 1e-8 }
    }
}

#[derive(Debug)]
pub struct Adam {
    config: AdamConfig,
    first_moment: Tensor,
    second_moment: Tensor,
    steps: u64,
}

impl Adam {
    pub fn new(config: AdamConfig, parameters: &Tensor) -> Adam {
        Adam {
            config,
            first_moment: parameters.zeros_like().detach(),
            second_moment: parameters.zeros_like().detach(),
            steps: 0,
        }
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The learning rate of the steps from now on (a schedule's).
    pub fn set_learning_rate(&mut self, rate: f64) {
        self.config.learning_rate = rate;
    }

    /// The moment buffers and step count, for checkpoints.
    pub fn state(&self) -> (&Tensor, &Tensor, u64) {
        (&self.first_moment, &self.second_moment, self.steps)
    }

    pub fn restore(&mut self, first_moment: &Tensor, second_moment: &Tensor, steps: u64) {
        tch::no_grad(|| {
            self.first_moment.copy_(first_moment);
            self.second_moment.copy_(second_moment);
        });
        self.steps = steps;
    }

    /// One step on `parameters` along `gradient` (same shape).
    pub fn step(&mut self, parameters: &mut Tensor, gradient: &Tensor) {
        let c = self.config;
        self.steps += 1;
        let t = self.steps as i32;
        let bias_correction1 = 1.0 - c.beta1.powi(t);
        let bias_correction2 = 1.0 - c.beta2.powi(t);
        tch::no_grad(|| {
            let _ = self.first_moment.lerp_(gradient, 1.0 - c.beta1);
            let _ = self.second_moment.lerp_(&gradient.square(), 1.0 - c.beta2);
            // In place where possible: each temporary is a buffer the size of all parameters.
            let mut denominator = self.second_moment.sqrt();
            let _ = denominator.g_div_scalar_(bias_correction2.sqrt());
            let _ = denominator.g_add_scalar_(c.epsilon);
            let mut step = &self.first_moment / &denominator;
            let _ = step.g_mul_scalar_(c.learning_rate / bias_correction1);
            let _ = parameters.g_sub_(&step);
        });
    }
}

impl Adam {
    /// `step` on CPU buffers: the same arithmetic, one pass over the parameters, no temporaries.
    /// The moments are this optimiser's own tensors, which must be on the CPU.
    pub(crate) fn step_cpu(&mut self, parameters: &mut [f32], gradient: &[f32]) {
        let c = self.config;
        self.steps += 1;
        let t = self.steps as i32;
        let bias_correction1 = 1.0 - c.beta1.powi(t);
        let bias_correction2 = 1.0 - c.beta2.powi(t);
        // SAFETY: the moments are this optimiser's own buffers, touched by nothing else here.
        let (m, v) = unsafe { (cpu_slice(&self.first_moment), cpu_slice(&self.second_moment)) };
        let weights = ((1.0 - c.beta1) as f32, (1.0 - c.beta2) as f32);
        let root2 = bias_correction2.sqrt() as f32;
        let (epsilon, rate) = (c.epsilon as f32, (c.learning_rate / bias_correction1) as f32);
        adam_cpu(parameters, gradient, m, v, weights, root2, epsilon, rate);
    }
}

/// Adam's element-wise step, compiled for the widest vector unit the CPU has.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma"))]
#[allow(clippy::too_many_arguments)]
fn adam_cpu(
    parameters: &mut [f32],
    gradient: &[f32],
    m: &mut [f32],
    v: &mut [f32],
    (w1, w2): (f32, f32),
    root2: f32,
    epsilon: f32,
    rate: f32,
) {
    for (((p, &g), m), v) in parameters.iter_mut().zip(gradient).zip(m).zip(v) {
        *m += w1 * (g - *m);
        *v += w2 * (g * g - *v);
        *p -= rate * (*m / (v.sqrt() / root2 + epsilon));
    }
}

/// `clip_grad_norm` on a CPU buffer; returns the norm before clipping.
pub(crate) fn clip_grad_norm_cpu(gradient: &mut [f32], max_norm: f64) -> f64 {
    // Sixteen partial sums, as a vector unit keeps them (and closer to libtorch's blocked sum
    // than one running total).
    let mut lanes = [0.0f32; 16];
    let chunks = gradient.chunks_exact(16);
    let tail: f32 = chunks.remainder().iter().map(|g| g * g).sum();
    for chunk in chunks {
        for (lane, g) in lanes.iter_mut().zip(chunk) {
            *lane += g * g;
        }
    }
    let norm = f64::from(lanes.iter().sum::<f32>() + tail).sqrt();
    let factor = (max_norm / (norm + 1e-6)).min(1.0) as f32;
    if factor < 1.0 {
        for g in gradient.iter_mut() {
            *g *= factor;
        }
    }
    norm
}

/// Scales `gradient` in place so its 2-norm is at most `max_norm` (PyTorch's `clip_grad_norm_`:
/// the factor is `max_norm / (norm + 1e-6)`, capped at 1), without a round trip to CPU memory.
/// Returns the norm before clipping.
pub fn clip_grad_norm(gradient: &mut Tensor, max_norm: f64) -> Tensor {
    tch::no_grad(|| {
        let norm = gradient.norm();
        let factor = (max_norm / (&norm + 1e-6)).clamp_max(1.0);
        let _ = gradient.g_mul_(&factor);
        norm
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::nn::{self, OptimizerConfig};
    use tch::{Device, Kind};

    /// The flat Adam follows libtorch's own Adam step for step on the same gradients.
    #[test]
    fn matches_libtorch_adam() {
        let store = nn::VarStore::new(Device::Cpu);
        let reference = store.root().randn("w", &[300], 0.0, 1.0);
        let mut optimizer = nn::Adam::default().build(&store, 5e-4).unwrap();
        let mut flat = reference.detach().copy().set_requires_grad(true);
        let mut adam = Adam::new(AdamConfig::default(), &flat);
        for step in 0..50 {
            let target = Tensor::randn([300], (Kind::Float, Device::Cpu)) * (step as f64 + 1.0);
            optimizer.zero_grad();
            (&reference - &target).square().sum(Kind::Float).backward();
            optimizer.step();
            flat.zero_grad();
            (&flat - &target).square().sum(Kind::Float).backward();
            let gradient = flat.grad();
            adam.step(&mut flat, &gradient);
        }
        let difference = (&flat - &reference).abs().max().double_value(&[]);
        assert!(difference < 1e-6, "flat Adam drifted from libtorch's by {difference}");
        assert_eq!(adam.steps(), 50);
    }

    #[test]
    fn clipping_caps_the_norm_and_leaves_small_gradients() {
        let mut large = Tensor::from_slice(&[3.0f32, 4.0, 0.0, 0.0]);
        let norm = clip_grad_norm(&mut large, 1.0).double_value(&[]);
        assert!((norm - 5.0).abs() < 1e-6);
        assert!((large.norm().double_value(&[]) - 5.0 / (5.0 + 1e-6)).abs() < 1e-6);
        assert!((large.double_value(&[0]) - 0.6).abs() < 1e-5);
        let mut small = Tensor::from_slice(&[0.3f32, 0.4]);
        let _ = clip_grad_norm(&mut small, 1.0);
        assert!((small.double_value(&[1]) - 0.4).abs() < 1e-7, "a small gradient stays");
    }
}
