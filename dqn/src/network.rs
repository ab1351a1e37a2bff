//! The Q-networks, with all parameters in one flat buffer (so the optimiser and the gradient clip
//! are a handful of operations on one tensor, not a dozen on twelve) and named as the equivalent
//! PyTorch module would name them, so a checkpoint loads into PyTorch by name.
//!
//! - `Architecture::Dueling`, the paper's: 18 -> 128 -> ReLU -> 128 -> ReLU, then a value stream
//!   128 -> 64 -> ReLU -> 1 and an advantage stream 128 -> 64 -> ReLU -> 10, combined as
//!   Q = V + (A - mean over the 10 actions of A).
//! - `Architecture::Plain`, for the ablations: 18 -> 128 -> ReLU -> 128 -> ReLU -> 10.

use serde::{Deserialize, Serialize};
use tch::{Device, Kind, Tensor};
use tennis_sim::{ACTION_COUNT, OBSERVATION_SIZE};

pub const HIDDEN_UNITS: i64 = 128;
pub const STREAM_UNITS: i64 = 64;
const OBSERVATIONS: i64 = OBSERVATION_SIZE as i64;
const ACTIONS: i64 = ACTION_COUNT as i64;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Architecture {
    Dueling,
    Plain,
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
    /// The parameters in flat-buffer order. The dueling streams' first layers sit side by side
    /// (weights, then biases) so both run as one 128 -> 128 layer.
    pub fn layout(self) -> Vec<ParameterSlot> {
        let layers: &[(&'static str, &[i64], i64)] = match self {
            Architecture::Dueling => &[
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

/// A Q-network: the architecture and its flat parameter buffer.
#[derive(Debug)]
pub struct QNetwork {
    architecture: Architecture,
    layout: Vec<ParameterSlot>,
    parameters: Tensor,
}

impl QNetwork {
    /// A network with PyTorch's default initialisation of `nn.Linear`: weights and biases uniform
    /// in +-1/sqrt(fan_in), drawn from libtorch's generator (seed it with `tch::manual_seed`).
    pub fn new(architecture: Architecture, device: Device) -> QNetwork {
        let layout = architecture.layout();
        let parameters = Tensor::zeros([architecture.parameter_count()], (Kind::Float, device));
        tch::no_grad(|| {
            for slot in &layout {
                let bound = 1.0 / (slot.fan_in as f64).sqrt();
                let _ = parameters.narrow(0, slot.offset, slot.numel()).uniform_(-bound, bound);
            }
        });
        QNetwork { architecture, layout, parameters }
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

    /// Marks the parameters as trainable (the online network) or not (a target network).
    pub fn set_trainable(&mut self, trainable: bool) {
        self.parameters = self.parameters.detach().set_requires_grad(trainable);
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
        let p = self.views();
        let hidden =
            observations.linear(&p[0], Some(&p[1])).relu().linear(&p[2], Some(&p[3])).relu();
        match self.architecture {
            Architecture::Plain => hidden.linear(&p[4], Some(&p[5])),
            Architecture::Dueling => {
                // value_fc and adv_fc run as one layer: their weights, and their biases, are
                // adjacent in the buffer.
                let streams_weight = Tensor::cat(&[&p[4], &p[5]], 0);
                let streams_bias = Tensor::cat(&[&p[6], &p[7]], 0);
                let streams = hidden.linear(&streams_weight, Some(&streams_bias)).relu();
                let value = streams.narrow(1, 0, STREAM_UNITS).linear(&p[8], Some(&p[9]));
                let advantage =
                    streams.narrow(1, STREAM_UNITS, STREAM_UNITS).linear(&p[10], Some(&p[11]));
                let centred = &advantage - advantage.mean_dim(1, true, Kind::Float);
                centred + value
            }
        }
    }

    /// Value and advantage streams of the dueling network, for inspection and tests.
    pub fn dueling_streams(&self, observations: &Tensor) -> Option<(Tensor, Tensor)> {
        if self.architecture != Architecture::Dueling {
            return None;
        }
        let p = self.views();
        let hidden =
            observations.linear(&p[0], Some(&p[1])).relu().linear(&p[2], Some(&p[3])).relu();
        let value = hidden.linear(&p[4], Some(&p[6])).relu().linear(&p[8], Some(&p[9]));
        let advantage = hidden.linear(&p[5], Some(&p[7])).relu().linear(&p[10], Some(&p[11]));
        Some((value, advantage))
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
}

/// A float tensor's elements, flattened, on the host.
pub fn host_floats(tensor: &Tensor) -> Vec<f32> {
    Vec::<f32>::try_from(tensor.to_device(Device::Cpu).flatten(0, -1)).expect("a float tensor")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn network(architecture: Architecture) -> QNetwork {
        tch::manual_seed(0);
        QNetwork::new(architecture, Device::Cpu)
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

    #[test]
    fn forward_combines_the_streams_as_dueling() {
        let net = network(Architecture::Dueling);
        let observations = Tensor::randn([64, OBSERVATIONS], (Kind::Float, Device::Cpu)) * 3.0;
        let q = net.forward(&observations);
        assert_eq!(q.size(), vec![64, ACTIONS]);
        let (value, advantage) = net.dueling_streams(&observations).unwrap();
        assert_eq!(value.size(), vec![64, 1]);
        // The mean over actions of Q is V, and Q - V is A - mean(A).
        assert!(q.mean_dim(1, true, Kind::Float).allclose(&value, 1e-5, 1e-5, false));
        let centred = &advantage - advantage.mean_dim(1, true, Kind::Float);
        assert!((&q - &value).allclose(&centred, 1e-5, 1e-5, false));
        // One observation alone gives the same Q-values as inside the batch.
        let single = net.forward(&observations.narrow(0, 5, 1));
        assert!(single.allclose(&q.narrow(0, 5, 1), 1e-5, 1e-6, false));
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
        assert!(net.dueling_streams(&x).is_none());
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
}
