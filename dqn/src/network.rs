//! The Q-networks, with all parameters in one flat buffer (so the optimiser and the gradient clip
//! are a handful of operations on one tensor, not a dozen on twelve) and named as the equivalent
//! PyTorch module would name them, so a checkpoint loads into PyTorch by name. The backward pass
//! is written out by hand into a flat gradient buffer of the same layout: for a network this
//! small, libtorch's autograd bookkeeping costs more than the arithmetic.
//!
//! - `Architecture::Dueling`, the paper's: 18 -> 128 -> ReLU -> 128 -> ReLU, then a value stream
//!   128 -> 64 -> ReLU -> 1 and an advantage stream 128 -> 64 -> ReLU -> 10, combined as
//!   Q = V + (A - mean over the 10 actions of A).
//! - `Architecture::Plain`, for the ablations: 18 -> 128 -> ReLU -> 128 -> ReLU -> 10.
//! - `Architecture::ScaledDueling`: the dueling network on observations scaled feature by feature
//!   to about [0, 1] (`tennis_sim::OBSERVATION_SCALE`), so that no raw count (games, rally
//!   length) moves the first layer more than a flag does. Same parameters, same names.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use tch::{Device, Kind, Tensor};
use tennis_sim::{ACTION_COUNT, OBSERVATION_SCALE, OBSERVATION_SIZE};

pub const HIDDEN_UNITS: i64 = 128;
pub const STREAM_UNITS: i64 = 64;
const OBSERVATIONS: i64 = OBSERVATION_SIZE as i64;
const ACTIONS: i64 = ACTION_COUNT as i64;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Architecture {
    Dueling,
    Plain,
    ScaledDueling,
}

/// One named parameter: where it sits in the flat buffer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParameterSlot {
    pub name: &'static str,
    pub shape: Vec<i64>,
    pub offset: i64,
    /// Inputs of the layer it belongs to (PyTorch's default initialisation bound is 1/sqrt(it)).
    pub fan_in: i64,
}

impl ParameterSlot {
    pub fn numel(&self) -> i64 {
        self.shape.iter().product()
    }
}

impl Architecture {
    /// The name a checkpoint sidecar or a weight snapshot gives it.
    pub fn name(self) -> &'static str {
        match self {
            Architecture::Dueling => "dueling",
            Architecture::Plain => "plain",
            Architecture::ScaledDueling => "scaled_dueling",
        }
    }

    pub fn from_name(name: &str) -> Option<Architecture> {
        [Architecture::Dueling, Architecture::Plain, Architecture::ScaledDueling]
            .into_iter()
            .find(|a| a.name() == name)
    }

    /// The network has the two dueling streams.
    pub fn is_dueling(self) -> bool {
        self != Architecture::Plain
    }

    /// The parameters in flat-buffer order. The dueling streams' first layers sit side by side
    /// (weights, then biases) so both run as one 128 -> 128 layer.
    pub fn layout(self) -> Vec<ParameterSlot> {
        let layers: &[(&'static str, &[i64], i64)] = match self {
            Architecture::Dueling | Architecture::ScaledDueling => &[
                ("fc1.weight", &[HIDDEN_UNITS, OBSERVATIONS], OBSERVATIONS),
                ("fc1.bias", &[HIDDEN_UNITS], OBSERVATIONS),
                ("fc2.weight", &[HIDDEN_UNITS, HIDDEN_UNITS], HIDDEN_UNITS),
                ("fc2.bias", &[HIDDEN_UNITS], HIDDEN_UNITS),
                ("value_fc.weight", &[STREAM_UNITS, HIDDEN_UNITS], HIDDEN_UNITS),
                ("adv_fc.weight", &[STREAM_UNITS, HIDDEN_UNITS], HIDDEN_UNITS),
                ("value_fc.bias", &[STREAM_UNITS], HIDDEN_UNITS),
                ("adv_fc.bias", &[STREAM_UNITS], HIDDEN_UNITS),
                ("value_out.weight", &[1, STREAM_UNITS], STREAM_UNITS),
                ("value_out.bias", &[1], STREAM_UNITS),
                ("adv_out.weight", &[ACTIONS, STREAM_UNITS], STREAM_UNITS),
                ("adv_out.bias", &[ACTIONS], STREAM_UNITS),
            ],
            Architecture::Plain => &[
                ("fc1.weight", &[HIDDEN_UNITS, OBSERVATIONS], OBSERVATIONS),
                ("fc1.bias", &[HIDDEN_UNITS], OBSERVATIONS),
                ("fc2.weight", &[HIDDEN_UNITS, HIDDEN_UNITS], HIDDEN_UNITS),
                ("fc2.bias", &[HIDDEN_UNITS], HIDDEN_UNITS),
                ("out.weight", &[ACTIONS, HIDDEN_UNITS], HIDDEN_UNITS),
                ("out.bias", &[ACTIONS], HIDDEN_UNITS),
            ],
        };
        let mut offset = 0;
        layers
            .iter()
            .map(|&(name, shape, fan_in)| {
                let slot = ParameterSlot { name, shape: shape.to_vec(), offset, fan_in };
                offset += slot.numel();
                slot
            })
            .collect()
    }

    pub fn parameter_count(self) -> i64 {
        self.layout().iter().map(ParameterSlot::numel).sum()
    }
}

/// What the forward pass keeps for the backward pass.
#[derive(Debug)]
pub struct Activations {
    pub observations: Tensor,
    pub hidden1: Tensor,
    pub hidden2: Tensor,
    /// Both dueling streams after their ReLU, value first (dueling only).
    pub streams: Option<Tensor>,
    pub q_values: Tensor,
}

/// A Q-network: the architecture and its flat parameter buffer.
#[derive(Debug)]
pub struct QNetwork {
    architecture: Architecture,
    layout: Vec<ParameterSlot>,
    parameters: Tensor,
}

impl QNetwork {
    /// A network with PyTorch's default initialisation of `nn.Linear`: weights and biases uniform
    /// in +-1/sqrt(fan_in). The values come from a generator seeded with `seed`, not libtorch's
    /// global one, so they do not depend on what other threads draw meanwhile.
    pub fn new(architecture: Architecture, seed: u64, device: Device) -> QNetwork {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut values = Vec::with_capacity(architecture.parameter_count() as usize);
        for slot in architecture.layout() {
            let bound = 1.0 / (slot.fan_in as f32).sqrt();
            values.extend((0..slot.numel()).map(|_| rng.random_range(-bound..bound)));
        }
        QNetwork::from_flat(architecture, &values, device)
            .expect("finite values of the right count")
    }

    /// A network with every parameter 0, to load weights into.
    pub fn zeros(architecture: Architecture, device: Device) -> QNetwork {
        QNetwork {
            architecture,
            layout: architecture.layout(),
            parameters: Tensor::zeros([architecture.parameter_count()], (Kind::Float, device)),
        }
    }

    /// A network with the given parameters (host floats in layout order).
    pub fn from_flat(
        architecture: Architecture,
        values: &[f32],
        device: Device,
    ) -> Result<QNetwork, String> {
        let mut network = QNetwork::zeros(architecture, device);
        network.load_flat(values)?;
        Ok(network)
    }

    pub fn architecture(&self) -> Architecture {
        self.architecture
    }

    pub fn layout(&self) -> &[ParameterSlot] {
        &self.layout
    }

    /// The flat parameter buffer.
    pub fn parameters(&self) -> &Tensor {
        &self.parameters
    }

    pub fn device(&self) -> Device {
        self.parameters.device()
    }

    /// Copies another network's parameters into this one (the hard target update).
    pub fn copy_from(&mut self, other: &QNetwork) {
        assert_eq!(self.architecture, other.architecture, "copy between architectures");
        tch::no_grad(|| self.parameters.copy_(&other.parameters));
    }

    /// The parameters as views, in layout order. One `split` (whose backward is one
    /// concatenation) instead of a `narrow` per parameter (whose backward each fills a zeroed
    /// buffer the size of all parameters).
    fn views(&self) -> Vec<Tensor> {
        let sizes: Vec<i64> = self.layout.iter().map(ParameterSlot::numel).collect();
        self.parameters
            .split_with_sizes(&sizes, 0)
            .into_iter()
            .zip(&self.layout)
            .map(|(chunk, slot)| chunk.view(slot.shape.as_slice()))
            .collect()
    }

    /// Every parameter by its PyTorch name (views into the buffer).
    pub fn named_parameters(&self) -> Vec<(&'static str, Tensor)> {
        self.layout.iter().zip(self.views()).map(|(slot, view)| (slot.name, view)).collect()
    }

    /// Q-values `[B, 10]` for observations `[B, 18]`.
    pub fn forward(&self, observations: &Tensor) -> Tensor {
        self.forward_saving(observations).q_values
    }

    /// The forward pass, keeping what the backward pass needs. Subnormal floats are flushed to
    /// zero on the calling thread first (see `flush_denormals_on_this_thread`).
    pub fn forward_saving(&self, observations: &Tensor) -> Activations {
        flush_denormals_on_this_thread();
        let p = self.views();
        let observations = match self.architecture {
            Architecture::ScaledDueling => {
                let scale = Tensor::from_slice(&OBSERVATION_SCALE).to_device(observations.device());
                observations * scale
            }
            Architecture::Dueling | Architecture::Plain => observations.shallow_clone(),
        };
        let hidden1 = observations.linear(&p[0], Some(&p[1])).relu();
        let hidden2 = hidden1.linear(&p[2], Some(&p[3])).relu();
        let (q_values, streams) = match self.architecture {
            Architecture::Plain => (hidden2.linear(&p[4], Some(&p[5])), None),
            Architecture::Dueling | Architecture::ScaledDueling => {
                // value_fc and adv_fc run as one 128 -> 128 layer: their weights, and their
                // biases, are adjacent in the buffer.
                let streams =
                    hidden2.linear(&self.stream_weight(), Some(&self.stream_bias())).relu();
                let value = streams.narrow(1, 0, STREAM_UNITS).linear(&p[8], Some(&p[9]));
                let advantage =
                    streams.narrow(1, STREAM_UNITS, STREAM_UNITS).linear(&p[10], Some(&p[11]));
                let centred = &advantage - advantage.mean_dim(1, true, Kind::Float);
                (centred + value, Some(streams))
            }
        };
        Activations { observations, hidden1, hidden2, streams, q_values }
    }

    /// The two dueling streams' first layers as one `[128, 128]` weight and `[128]` bias.
    fn stream_weight(&self) -> Tensor {
        self.parameters
            .narrow(0, self.layout[4].offset, 2 * STREAM_UNITS * HIDDEN_UNITS)
            .view([2 * STREAM_UNITS, HIDDEN_UNITS])
    }

    fn stream_bias(&self) -> Tensor {
        self.parameters.narrow(0, self.layout[6].offset, 2 * STREAM_UNITS)
    }

    /// Writes d(loss)/d(parameters) into `gradient` (flat, this network's layout), given the
    /// saved activations and d(loss)/d(Q-values).
    pub fn backward(&self, saved: &Activations, q_gradient: &Tensor, gradient: &Tensor) {
        let p = self.views();
        let g: Vec<Tensor> = self
            .layout
            .iter()
            .map(|slot| gradient.narrow(0, slot.offset, slot.numel()).view(slot.shape.as_slice()))
            .collect();
        // A linear layer y = x W^T + b: dW = dy^T x, db = sum over rows of dy, dx = dy W.
        let linear = |dy: &Tensor, x: &Tensor, weight_grad: &Tensor, bias_grad: &Tensor| {
            let _ = dy.tr().mm_out(weight_grad, x);
            let _ = dy.sum_intlist_out(bias_grad, 0, false, Kind::Float);
        };
        let hidden2_gradient = match (self.architecture, &saved.streams) {
            (Architecture::Plain, None) => {
                linear(q_gradient, &saved.hidden2, &g[4], &g[5]);
                q_gradient.mm(&p[4])
            }
            (Architecture::Dueling | Architecture::ScaledDueling, Some(streams)) => {
                // Q = V + A - mean(A): dV = sum over actions of dQ, dA = dQ - mean(dQ).
                let value_gradient = q_gradient.sum_dim_intlist(1, true, Kind::Float);
                let advantage_gradient = q_gradient - q_gradient.mean_dim(1, true, Kind::Float);
                linear(&value_gradient, &streams.narrow(1, 0, STREAM_UNITS), &g[8], &g[9]);
                linear(
                    &advantage_gradient,
                    &streams.narrow(1, STREAM_UNITS, STREAM_UNITS),
                    &g[10],
                    &g[11],
                );
                let stream_gradient =
                    Tensor::cat(&[value_gradient.mm(&p[8]), advantage_gradient.mm(&p[10])], 1);
                let stream_gradient = streams.threshold_backward(&stream_gradient, 0.0);
                let weight = gradient
                    .narrow(0, self.layout[4].offset, 2 * STREAM_UNITS * HIDDEN_UNITS)
                    .view([2 * STREAM_UNITS, HIDDEN_UNITS]);
                let bias = gradient.narrow(0, self.layout[6].offset, 2 * STREAM_UNITS);
                linear(&stream_gradient, &saved.hidden2, &weight, &bias);
                stream_gradient.mm(&self.stream_weight())
            }
            (architecture, streams) => {
                unreachable!("{architecture:?} saved streams: {}", streams.is_some())
            }
        };
        let hidden2_gradient = saved.hidden2.threshold_backward(&hidden2_gradient, 0.0);
        linear(&hidden2_gradient, &saved.hidden1, &g[2], &g[3]);
        let hidden1_gradient = saved.hidden1.threshold_backward(&hidden2_gradient.mm(&p[2]), 0.0);
        linear(&hidden1_gradient, &saved.observations, &g[0], &g[1]);
    }

    /// Q-values for a batch of observations given as rows of floats, copied out to the host.
    pub fn q_values(&self, observations: &[f32]) -> Vec<f32> {
        let rows = (observations.len() / OBSERVATION_SIZE) as i64;
        let input =
            Tensor::from_slice(observations).view([rows, OBSERVATIONS]).to_device(self.device());
        let q = tch::no_grad(|| self.forward(&input));
        host_floats(&q)
    }

    /// The parameters as host floats, in layout order (what travels in a weight snapshot).
    pub fn to_flat_vec(&self) -> Vec<f32> {
        host_floats(&self.parameters.detach())
    }

    /// Loads parameters from host floats in layout order.
    pub fn load_flat(&mut self, values: &[f32]) -> Result<(), String> {
        let expected = self.architecture.parameter_count() as usize;
        if values.len() != expected {
            return Err(format!(
                "{} parameters given, {:?} needs {expected}",
                values.len(),
                self.architecture
            ));
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err("parameters contain a non-finite value".to_string());
        }
        let source = Tensor::from_slice(values).to_device(self.device());
        tch::no_grad(|| self.parameters.copy_(&source));
        Ok(())
    }

    /// Loads parameters given by PyTorch name and shape, in any order (as a weight snapshot
    /// carries them). Every parameter of the layout must appear exactly once with its shape.
    pub fn load_named<'a>(
        &mut self,
        named: impl IntoIterator<Item = (&'a str, Vec<i64>, &'a [f32])>,
    ) -> Result<(), String> {
        let mut given: std::collections::HashMap<&str, (Vec<i64>, &[f32])> =
            std::collections::HashMap::new();
        for (name, shape, values) in named {
            if given.insert(name, (shape, values)).is_some() {
                return Err(format!("parameter {name} given twice"));
            }
        }
        if given.len() != self.layout.len() {
            return Err(format!(
                "{} parameters given, {:?} has {}",
                given.len(),
                self.architecture,
                self.layout.len()
            ));
        }
        let mut flat = Vec::with_capacity(self.architecture.parameter_count() as usize);
        for slot in &self.layout {
            let (shape, values) =
                given.get(slot.name).ok_or_else(|| format!("parameter {} missing", slot.name))?;
            if *shape != slot.shape || values.len() as i64 != slot.numel() {
                return Err(format!(
                    "parameter {} has shape {shape:?} and {} values, expected {:?}",
                    slot.name,
                    values.len(),
                    slot.shape
                ));
            }
            flat.extend_from_slice(values);
        }
        self.load_flat(&flat)
    }
}

/// Treats subnormal floats as zero on the calling thread, as `torch.set_flush_denormal(True)`
/// does. As training converges, Adam's second moments and some gradients sink into the subnormal
/// range, where x86 arithmetic is many times slower; the values flushed are below 1.2e-38. Every
/// pass through a network sets it, so results never depend on which thread ran first.
pub fn flush_denormals_on_this_thread() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: setting the flush-to-zero (bit 15) and denormals-are-zero (bit 6) flags of MXCSR
    // changes only how subnormal results and inputs are rounded.
    #[allow(deprecated)]
    unsafe {
        use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
        _mm_setcsr(_mm_getcsr() | 0x8040);
    }
}

/// A float tensor's elements, flattened, on the host.
pub fn host_floats(tensor: &Tensor) -> Vec<f32> {
    Vec::<f32>::try_from(tensor.to_device(Device::Cpu).flatten(0, -1)).expect("a float tensor")
}

/// The networks written with plain tensor operations under autograd: the reference the
/// hand-written passes are tested against.
#[cfg(test)]
pub(crate) mod reference {
    use super::*;

    /// The network written with plain tensor operations on its named parameters, under autograd.
    pub(crate) fn reference_forward(net: &QNetwork, parameters: &Tensor, x: &Tensor) -> Tensor {
        let sizes: Vec<i64> = net.layout().iter().map(ParameterSlot::numel).collect();
        let p: Vec<Tensor> = parameters
            .split_with_sizes(&sizes, 0)
            .into_iter()
            .zip(net.layout())
            .map(|(t, slot)| t.view(slot.shape.as_slice()))
            .collect();
        let dense = |x: &Tensor, w: &Tensor, b: &Tensor| x.matmul(&w.tr()) + b;
        let x = match net.architecture() {
            Architecture::ScaledDueling => x * Tensor::from_slice(&OBSERVATION_SCALE),
            Architecture::Dueling | Architecture::Plain => x.shallow_clone(),
        };
        let h = dense(&dense(&x, &p[0], &p[1]).relu(), &p[2], &p[3]).relu();
        match net.architecture() {
            Architecture::Plain => dense(&h, &p[4], &p[5]),
            Architecture::Dueling | Architecture::ScaledDueling => {
                let value = dense(&dense(&h, &p[4], &p[6]).relu(), &p[8], &p[9]);
                let advantage = dense(&dense(&h, &p[5], &p[7]).relu(), &p[10], &p[11]);
                &value + &advantage - advantage.mean_dim(1, true, Kind::Float)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn network(architecture: Architecture) -> QNetwork {
        QNetwork::new(architecture, 0, Device::Cpu)
    }

    #[test]
    fn parameters_have_pytorch_names_and_shapes() {
        let net = network(Architecture::Dueling);
        let mut shapes: Vec<(&str, Vec<i64>)> =
            net.named_parameters().into_iter().map(|(name, t)| (name, t.size())).collect();
        shapes.sort();
        let expected: Vec<(&str, Vec<i64>)> = vec![
            ("adv_fc.bias", vec![64]),
            ("adv_fc.weight", vec![64, 128]),
            ("adv_out.bias", vec![10]),
            ("adv_out.weight", vec![10, 64]),
            ("fc1.bias", vec![128]),
            ("fc1.weight", vec![128, 18]),
            ("fc2.bias", vec![128]),
            ("fc2.weight", vec![128, 128]),
            ("value_fc.bias", vec![64]),
            ("value_fc.weight", vec![64, 128]),
            ("value_out.bias", vec![1]),
            ("value_out.weight", vec![1, 64]),
        ];
        assert_eq!(shapes, expected);
        let count = 18 * 128 + 128 + 128 * 128 + 128 + 2 * (128 * 64 + 64) + 65 + 64 * 10 + 10;
        assert_eq!(Architecture::Dueling.parameter_count(), count);
        assert_eq!(Architecture::Plain.parameter_count(), 18 * 128 + 128 + 128 * 128 + 128 + 1290);
    }

    #[test]
    fn initialisation_is_pytorch_default() {
        for architecture in [Architecture::Dueling, Architecture::Plain] {
            let net = network(architecture);
            for (slot, (name, tensor)) in net.layout().iter().zip(net.named_parameters()) {
                let bound = 1.0 / (slot.fan_in as f64).sqrt();
                let max = tensor.abs().max().double_value(&[]);
                assert!(max <= bound, "{name}: |w| reaches {max} > {bound}");
                if tensor.numel() >= 1000 {
                    // Uniform(-b, b) has variance b^2 / 3; with n >= 1000 draws the sample
                    // variance is within 15% of it far beyond 4 standard errors.
                    let variance = tensor.var(true).double_value(&[]);
                    let expected = bound * bound / 3.0;
                    assert!(
                        (variance / expected - 1.0).abs() < 0.15,
                        "{name}: {variance} vs {expected}"
                    );
                }
            }
        }
    }

    use super::reference::reference_forward;

    #[test]
    fn forward_and_hand_written_backward_match_autograd() {
        for architecture in
            [Architecture::Dueling, Architecture::Plain, Architecture::ScaledDueling]
        {
            let net = network(architecture);
            let x = Tensor::randn([64, OBSERVATIONS], (Kind::Float, Device::Cpu)) * 3.0;
            let parameters = net.parameters().detach().copy().set_requires_grad(true);
            let reference = reference_forward(&net, &parameters, &x);
            let saved = net.forward_saving(&x);
            assert!(
                saved.q_values.allclose(&reference, 1e-5, 1e-5, false),
                "{architecture:?} forward"
            );
            // An arbitrary upstream gradient, as a loss would give.
            let upstream = Tensor::randn([64, ACTIONS], (Kind::Float, Device::Cpu));
            (&reference * &upstream).sum(Kind::Float).backward();
            let gradient = net.parameters().zeros_like();
            net.backward(&saved, &upstream, &gradient);
            let autograd = parameters.grad();
            let error = (&gradient - &autograd).abs().max().double_value(&[]);
            let scale = autograd.abs().max().double_value(&[]);
            assert!(
                error < 1e-4 * scale,
                "{architecture:?}: gradient differs by {error} (scale {scale})"
            );
        }
    }

    #[test]
    fn dueling_q_centres_the_advantages() {
        let net = network(Architecture::Dueling);
        let x = Tensor::randn([32, OBSERVATIONS], (Kind::Float, Device::Cpu));
        let saved = net.forward_saving(&x);
        let p: Vec<Tensor> = net.named_parameters().into_iter().map(|(_, t)| t).collect();
        let streams = saved.streams.as_ref().unwrap();
        let value = streams.narrow(1, 0, 64).matmul(&p[8].tr()) + &p[9];
        // The mean over actions of Q is V.
        assert!(saved.q_values.mean_dim(1, true, Kind::Float).allclose(&value, 1e-5, 1e-5, false));
        assert_eq!(saved.q_values.size(), vec![32, ACTIONS]);
    }

    #[test]
    fn plain_network_is_three_linear_layers() {
        let net = network(Architecture::Plain);
        let x = Tensor::randn([7, OBSERVATIONS], (Kind::Float, Device::Cpu));
        let p: Vec<Tensor> = net.named_parameters().into_iter().map(|(_, t)| t).collect();
        let expected =
            x.matmul(&p[0].tr()).g_add(&p[1]).relu().matmul(&p[2].tr()).g_add(&p[3]).relu();
        let expected = expected.matmul(&p[4].tr()).g_add(&p[5]);
        assert!(net.forward(&x).allclose(&expected, 1e-5, 1e-6, false));
        assert!(net.forward_saving(&x).streams.is_none());
    }

    #[test]
    fn flat_round_trip_and_host_q_values() {
        let net = network(Architecture::Dueling);
        let mut other = network(Architecture::Dueling);
        tch::no_grad(|| {
            let _ = other.parameters.fill_(0.5);
        });
        other.load_flat(&net.to_flat_vec()).unwrap();
        let rows: Vec<f32> = (0..3 * OBSERVATION_SIZE).map(|i| (i % 5) as f32).collect();
        assert_eq!(net.q_values(&rows), other.q_values(&rows));
        assert_eq!(net.q_values(&rows).len(), 30);
        assert!(other.load_flat(&[0.0; 3]).is_err());
        let mut poisoned = net.to_flat_vec();
        poisoned[17] = f32::NAN;
        assert!(other.load_flat(&poisoned).is_err());
    }

    #[test]
    fn named_parameters_load_in_any_order_and_are_checked() {
        let net = network(Architecture::Dueling);
        let host: Vec<(&str, Vec<i64>, Vec<f32>)> = net
            .named_parameters()
            .into_iter()
            .map(|(name, view)| (name, view.size(), host_floats(&view)))
            .rev()
            .collect();
        let named = || host.iter().map(|(n, s, v)| (*n, s.clone(), v.as_slice()));
        let mut other = QNetwork::zeros(Architecture::Dueling, Device::Cpu);
        other.load_named(named()).unwrap();
        assert_eq!(other.to_flat_vec(), net.to_flat_vec());
        assert!(other.load_named(named().skip(1)).unwrap_err().contains("parameters given"));
        let wrong_shape = named().map(|(n, s, v)| (n, s.into_iter().rev().collect(), v));
        assert!(other.load_named(wrong_shape).unwrap_err().contains("shape"));
        let twice = named().map(|(_, s, v)| ("fc1.bias", s, v));
        assert!(other.load_named(twice).unwrap_err().contains("twice"));
        let mut plain = QNetwork::zeros(Architecture::Plain, Device::Cpu);
        assert!(plain.load_named(named()).is_err());
    }
}
