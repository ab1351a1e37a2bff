//! The Q-networks, with all parameters in one flat buffer (so the optimiser and the gradient clip
//! are a handful of operations on one tensor, not a dozen on twelve) and named as the equivalent
//! PyTorch module would name them, so a checkpoint loads into PyTorch by name. Every layer is
//! looked up by its name. The forward pass here is plain tensor operations, so it runs on any
//! device and under autograd (the update's reference route); the CPU's fast route has its own
//! kernels (`kernels`).
//!
//! - `Architecture::Dueling`, the paper's: 18 -> 128 -> ReLU -> 128 -> ReLU, then a value stream
//!   128 -> 64 -> ReLU -> 1 and an advantage stream 128 -> 64 -> ReLU -> 10, combined as
//!   Q = V + (A - mean over the 10 actions of A).
//! - `Architecture::Plain`, for the ablations: 18 -> 128 -> ReLU -> 128 -> ReLU -> 10.
//!
//! The paper's hidden layers are 128 wide (each dueling stream half of it); a `Shape` is an
//! architecture at a width of its own (`--hidden-units`).
//! - `Architecture::ScaledDueling`: the dueling network on observations scaled feature by feature
//!   to about [0, 1] (`tennis_sim::OBSERVATION_SCALE`), so that no raw count (games, rally
//!   length) moves the first layer more than a flag does. Same parameters, same names.
//! - `Architecture::PointDueling`: the dueling network on the point's state
//!   (`tennis_sim::point_state`: the score cleared, pressure kept), for runs whose bootstrapping
//!   stops at the end of every point, where no value depends on the score. Same parameters.
//! - `Architecture::PointPhaseDueling`: the same on the point's state with a flag for a rally
//!   shot (`tennis_sim::point_phase_state`), so that the first rally shot is not the serve's and
//!   the return's neighbour in rally length alone. Same parameters.
//! - `Architecture::PointFatigueDueling`: the dueling network on the point's state with the shapes
//!   of both fatigues in places it clears (`tennis_sim::point_fatigue_state`: the fatigue price's
//!   weights `1 - f^2` and hats of the fatigue difference). Same parameters.

use crate::cpu::{cpu_floats, flush_denormals_on_this_thread};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use tch::{Device, Kind, Tensor};
use tennis_sim::rules::PRESSURE_POINTS;
use tennis_sim::{
    point_fatigue_state, point_phase_state, point_state, Feature, ACTION_COUNT,
    FATIGUE_DIFFERENCE_KNOTS, OBSERVATION_SCALE, OBSERVATION_SIZE, POINT_STATE_FATIGUE_SHAPES,
    POINT_STATE_KEPT, POINT_STATE_PRESSURE, POINT_STATE_RALLY,
};
use thiserror::Error;

/// The paper's hidden-layer width.
pub const PAPER_HIDDEN_UNITS: i64 = 128;
/// The widths a network may have (even, so that each dueling stream is half).
pub const HIDDEN_UNITS_RANGE: std::ops::RangeInclusive<i64> = 2..=1024;
const OBSERVATIONS: i64 = OBSERVATION_SIZE as i64;
const ACTIONS: i64 = ACTION_COUNT as i64;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Architecture {
    Dueling,
    Plain,
    ScaledDueling,
    PointDueling,
    PointPhaseDueling,
    PointFatigueDueling,
}

/// Parameters that do not fit a network: a wrong count, name or shape, or a non-finite value.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("{0}")]
pub struct InvalidParameters(pub String);

impl From<String> for InvalidParameters {
    fn from(message: String) -> InvalidParameters {
        InvalidParameters(message)
    }
}

impl From<&str> for InvalidParameters {
    fn from(message: &str) -> InvalidParameters {
        InvalidParameters(message.to_string())
    }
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
    pub const ALL: [Architecture; 6] = [
        Architecture::Dueling,
        Architecture::Plain,
        Architecture::ScaledDueling,
        Architecture::PointDueling,
        Architecture::PointPhaseDueling,
        Architecture::PointFatigueDueling,
    ];

    /// The name a checkpoint sidecar or a weight snapshot gives it.
    pub fn name(self) -> &'static str {
        match self {
            Architecture::Dueling => "dueling",
            Architecture::Plain => "plain",
            Architecture::ScaledDueling => "scaled_dueling",
            Architecture::PointDueling => "point_dueling",
            Architecture::PointPhaseDueling => "point_phase_dueling",
            Architecture::PointFatigueDueling => "point_fatigue_dueling",
        }
    }

    pub fn from_name(name: &str) -> Option<Architecture> {
        Architecture::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The network has the two dueling streams.
    pub fn is_dueling(self) -> bool {
        self != Architecture::Plain
    }

    /// The network's input from observations `[B, 18]`: as they are, scaled feature by feature, or
    /// reduced to the point state; `cpu_inputs` does the same to rows of CPU floats.
    fn inputs(self, observations: &Tensor) -> Tensor {
        let device = observations.device();
        let row = |values: &[f32]| Tensor::from_slice(values).to_device(device);
        match self {
            Architecture::ScaledDueling => observations * row(&OBSERVATION_SCALE),
            Architecture::PointDueling
            | Architecture::PointPhaseDueling
            | Architecture::PointFatigueDueling => {
                let feature = |f: Feature| observations.narrow(1, f.index() as i64, 1);
                let flag = |on: Tensor, at: Feature| {
                    let mut place = [0.0; OBSERVATION_SIZE];
                    place[at.index()] = 1.0;
                    on.to_kind(Kind::Float) * row(&place)
                };
                let pressure = feature(Feature::AgentPoints)
                    .minimum(&feature(Feature::OpponentPoints))
                    .ge(f64::from(PRESSURE_POINTS));
                let point =
                    observations * row(&POINT_STATE_KEPT) + flag(pressure, POINT_STATE_PRESSURE);
                match self {
                    Architecture::PointPhaseDueling => {
                        point + flag(feature(Feature::RallyLength).ge(1.0), POINT_STATE_RALLY)
                    }
                    Architecture::PointFatigueDueling => {
                        let (agent, opponent) =
                            (feature(Feature::AgentFatigue), feature(Feature::OpponentFatigue));
                        let width =
                            f64::from(FATIGUE_DIFFERENCE_KNOTS[1] - FATIGUE_DIFFERENCE_KNOTS[0]);
                        let difference = (&agent - &opponent).clamp(
                            f64::from(FATIGUE_DIFFERENCE_KNOTS[0]),
                            f64::from(FATIGUE_DIFFERENCE_KNOTS[4]),
                        );
                        let hats = FATIGUE_DIFFERENCE_KNOTS.map(|knot| {
                            ((&difference - f64::from(knot)).abs() / -width + 1.0).relu()
                        });
                        let shapes = [-(&agent * &agent) + 1.0, -(&opponent * &opponent) + 1.0]
                            .into_iter()
                            .chain(hats);
                        POINT_STATE_FATIGUE_SHAPES
                            .iter()
                            .zip(shapes)
                            .fold(point, |inputs, (&place, shape)| inputs + flag(shape, place))
                    }
                    _ => point,
                }
            }
            Architecture::Dueling | Architecture::Plain => observations.shallow_clone(),
        }
    }

    /// `inputs` on rows of 18 CPU floats, in place.
    pub(crate) fn cpu_inputs(self, rows: &mut [f32]) {
        let rows = rows.chunks_exact_mut(OBSERVATION_SIZE);
        match self {
            Architecture::ScaledDueling => {
                for row in rows {
                    row.iter_mut().zip(OBSERVATION_SCALE).for_each(|(v, s)| *v *= s);
                }
            }
            Architecture::PointDueling => rows.for_each(point_state),
            Architecture::PointPhaseDueling => rows.for_each(point_phase_state),
            Architecture::PointFatigueDueling => rows.for_each(point_fatigue_state),
            Architecture::Dueling | Architecture::Plain => {}
        }
    }
}

/// The layers whose outputs are the network's (their parameters' name prefixes).
const OUTPUT_LAYERS: [&str; 3] = ["value_out.", "adv_out.", "out."];

/// A network's shape: its architecture and the width of its hidden layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Shape {
    pub architecture: Architecture,
    pub hidden_units: i64,
}

/// Whether `hidden_units` is a width a network may have.
pub fn validate_hidden_units(hidden_units: i64) -> Result<(), String> {
    if HIDDEN_UNITS_RANGE.contains(&hidden_units) && hidden_units % 2 == 0 {
        return Ok(());
    }
    Err(format!(
        "{hidden_units} hidden units: an even number from {} to {}",
        HIDDEN_UNITS_RANGE.start(),
        HIDDEN_UNITS_RANGE.end()
    ))
}

impl Shape {
    /// The architecture at the paper's width.
    pub fn paper(architecture: Architecture) -> Shape {
        Shape { architecture, hidden_units: PAPER_HIDDEN_UNITS }
    }

    /// The width of each dueling stream's first layer: half the hidden layers'.
    pub fn stream_units(self) -> i64 {
        self.hidden_units / 2
    }

    /// The parameters in flat-buffer order. The dueling streams' first layers sit side by side
    /// (weights, then biases) so both run as one layer as wide as the hidden ones.
    pub fn layout(self) -> Vec<ParameterSlot> {
        let (hidden, stream) = (self.hidden_units, self.stream_units());
        let layers: Vec<(&'static str, Vec<i64>, i64)> = match self.architecture {
            Architecture::Dueling
            | Architecture::ScaledDueling
            | Architecture::PointDueling
            | Architecture::PointPhaseDueling
            | Architecture::PointFatigueDueling => {
                vec![
                    ("fc1.weight", vec![hidden, OBSERVATIONS], OBSERVATIONS),
                    ("fc1.bias", vec![hidden], OBSERVATIONS),
                    ("fc2.weight", vec![hidden, hidden], hidden),
                    ("fc2.bias", vec![hidden], hidden),
                    ("value_fc.weight", vec![stream, hidden], hidden),
                    ("adv_fc.weight", vec![stream, hidden], hidden),
                    ("value_fc.bias", vec![stream], hidden),
                    ("adv_fc.bias", vec![stream], hidden),
                    ("value_out.weight", vec![1, stream], stream),
                    ("value_out.bias", vec![1], stream),
                    ("adv_out.weight", vec![ACTIONS, stream], stream),
                    ("adv_out.bias", vec![ACTIONS], stream),
                ]
            }
            Architecture::Plain => vec![
                ("fc1.weight", vec![hidden, OBSERVATIONS], OBSERVATIONS),
                ("fc1.bias", vec![hidden], OBSERVATIONS),
                ("fc2.weight", vec![hidden, hidden], hidden),
                ("fc2.bias", vec![hidden], hidden),
                ("out.weight", vec![ACTIONS, hidden], hidden),
                ("out.bias", vec![ACTIONS], hidden),
            ],
        };
        let mut offset = 0;
        layers
            .into_iter()
            .map(|(name, shape, fan_in)| {
                let slot = ParameterSlot { name, shape, offset, fan_in };
                offset += slot.numel();
                slot
            })
            .collect()
    }

    pub fn parameter_count(self) -> i64 {
        self.layout().iter().map(ParameterSlot::numel).sum()
    }
}

/// The slot of the parameter `name` in a layout.
pub fn slot<'a>(layout: &'a [ParameterSlot], name: &str) -> &'a ParameterSlot {
    layout
        .iter()
        .find(|slot| slot.name == name)
        .unwrap_or_else(|| panic!("no parameter {name} in this layout"))
}

/// The names of a dense layer's weight and bias: `fc1` -> `fc1.weight`, `fc1.bias`.
pub fn dense_names(layer: &str) -> (String, String) {
    (format!("{layer}.weight"), format!("{layer}.bias"))
}

/// A Q-network: its shape and its flat parameter buffer.
#[derive(Debug)]
pub struct QNetwork {
    shape: Shape,
    layout: Vec<ParameterSlot>,
    parameters: Tensor,
}

impl QNetwork {
    /// A network with PyTorch's default initialisation of `nn.Linear`: weights and biases uniform
    /// in +-1/sqrt(fan_in). The values come from a generator seeded with `seed`, not libtorch's
    /// global one, so they do not depend on what other threads draw meanwhile.
    pub fn new(shape: Shape, seed: u64, device: Device) -> QNetwork {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut values = Vec::with_capacity(shape.parameter_count() as usize);
        for slot in shape.layout() {
            let bound = 1.0 / (slot.fan_in as f32).sqrt();
            values.extend((0..slot.numel()).map(|_| rng.random_range(-bound..bound)));
        }
        QNetwork::from_flat(shape, &values, device).expect("finite values of the right count")
    }

    /// Multiplies the output layers' weights and biases (the dueling streams' value and
    /// advantage outputs, or a plain network's last layer) by `factor`: at 0 every Q-value is 0.
    pub fn scale_output_layers(&mut self, factor: f32) {
        let mut values = self.to_flat_vec();
        for slot in
            self.layout.iter().filter(|s| OUTPUT_LAYERS.iter().any(|l| s.name.starts_with(l)))
        {
            values[slot.offset as usize..(slot.offset + slot.numel()) as usize]
                .iter_mut()
                .for_each(|value| *value *= factor);
        }
        self.load_flat(&values).expect("finite values of the right count");
    }

    /// A network with every parameter 0, to load weights into.
    pub fn zeros(shape: Shape, device: Device) -> QNetwork {
        QNetwork {
            shape,
            layout: shape.layout(),
            parameters: Tensor::zeros([shape.parameter_count()], (Kind::Float, device)),
        }
    }

    /// A network with the given parameters (CPU floats in layout order).
    pub fn from_flat(
        shape: Shape,
        values: &[f32],
        device: Device,
    ) -> Result<QNetwork, InvalidParameters> {
        let mut network = QNetwork::zeros(shape, device);
        network.load_flat(values)?;
        Ok(network)
    }

    pub fn architecture(&self) -> Architecture {
        self.shape.architecture
    }

    pub fn shape(&self) -> Shape {
        self.shape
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

    /// Moves this network's parameters a share `rate` of the way to another's (a Polyak or
    /// exponential average: `self += rate (other - self)`).
    pub fn follow(&mut self, other: &QNetwork, rate: f64) {
        assert_eq!(self.shape, other.shape, "an average between shapes");
        tch::no_grad(|| {
            let _ = self.parameters.shallow_clone().lerp_(&other.parameters, rate);
        });
    }

    /// Copies another network's parameters into this one (the hard target update).
    pub fn copy_from(&mut self, other: &QNetwork) {
        assert_eq!(self.shape, other.shape, "copy between shapes");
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

    /// A dense layer's weight and bias, by the layer's name (views into the buffer).
    fn dense(&self, views: &[Tensor], layer: &str) -> (Tensor, Tensor) {
        let (weight, bias) = dense_names(layer);
        let index = |name: &str| {
            self.layout.iter().position(|s| s.name == name).expect("a parameter of this layout")
        };
        (views[index(&weight)].shallow_clone(), views[index(&bias)].shallow_clone())
    }

    /// Q-values `[B, 10]` for observations `[B, 18]`, on the network's device; differentiable
    /// with respect to the parameter buffer when it requires a gradient. Subnormal floats are
    /// flushed to zero on the calling thread first (see `flush_denormals_on_this_thread`).
    pub fn forward(&self, observations: &Tensor) -> Tensor {
        flush_denormals_on_this_thread();
        let views = self.views();
        let layer = |x: &Tensor, name: &str| {
            let (weight, bias) = self.dense(&views, name);
            x.linear(&weight, Some(&bias))
        };
        let observations = self.architecture().inputs(observations);
        let hidden = layer(&layer(&observations, "fc1").relu(), "fc2").relu();
        match self.architecture() {
            Architecture::Plain => layer(&hidden, "out"),
            Architecture::Dueling
            | Architecture::ScaledDueling
            | Architecture::PointDueling
            | Architecture::PointPhaseDueling
            | Architecture::PointFatigueDueling => {
                // value_fc and adv_fc run as one layer as wide as the hidden ones: their
                // weights, and their biases, are adjacent in the buffer.
                let streams =
                    hidden.linear(&self.stream_weight(), Some(&self.stream_bias())).relu();
                let stream = self.shape.stream_units();
                let value = layer(&streams.narrow(1, 0, stream), "value_out");
                let advantage = layer(&streams.narrow(1, stream, stream), "adv_out");
                let centred = &advantage - advantage.mean_dim(1, true, Kind::Float);
                centred + value
            }
        }
    }

    /// The two dueling streams' first layers as one `[hidden, hidden]` weight and `[hidden]`
    /// bias.
    fn stream_weight(&self) -> Tensor {
        let value = slot(&self.layout, "value_fc.weight");
        debug_assert_eq!(slot(&self.layout, "adv_fc.weight").offset, value.offset + value.numel());
        let hidden = self.shape.hidden_units;
        self.parameters.narrow(0, value.offset, hidden * hidden).view([hidden, hidden])
    }

    fn stream_bias(&self) -> Tensor {
        let offset = slot(&self.layout, "value_fc.bias").offset;
        self.parameters.narrow(0, offset, self.shape.hidden_units)
    }

    /// Q-values for a batch of observations given as rows of floats, by libtorch (`forward`),
    /// copied out to CPU memory; `crate::q_values` takes the CPU kernels on the CPU.
    pub fn q_values(&self, observations: &[f32]) -> Vec<f32> {
        let rows = (observations.len() / OBSERVATION_SIZE) as i64;
        let input =
            Tensor::from_slice(observations).view([rows, OBSERVATIONS]).to_device(self.device());
        let q = tch::no_grad(|| self.forward(&input));
        cpu_floats(&q)
    }

    /// The parameters as CPU floats, in layout order (what travels in a weight snapshot).
    pub fn to_flat_vec(&self) -> Vec<f32> {
        cpu_floats(&self.parameters.detach())
    }

    /// Loads parameters from CPU floats in layout order.
    pub fn load_flat(&mut self, values: &[f32]) -> Result<(), InvalidParameters> {
        let expected = self.shape.parameter_count() as usize;
        if values.len() != expected {
            return Err(format!(
                "{} parameters given, {:?} needs {expected}",
                values.len(),
                self.shape
            )
            .into());
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err("parameters contain a non-finite value".to_string().into());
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
    ) -> Result<(), InvalidParameters> {
        let mut given: std::collections::HashMap<&str, (Vec<i64>, &[f32])> =
            std::collections::HashMap::new();
        for (name, shape, values) in named {
            if given.insert(name, (shape, values)).is_some() {
                return Err(format!("parameter {name} given twice").into());
            }
        }
        if given.len() != self.layout.len() {
            return Err(format!(
                "{} parameters given, {:?} has {}",
                given.len(),
                self.shape,
                self.layout.len()
            )
            .into());
        }
        let mut flat = Vec::with_capacity(self.shape.parameter_count() as usize);
        for slot in &self.layout {
            let (shape, values) =
                given.get(slot.name).ok_or_else(|| format!("parameter {} missing", slot.name))?;
            if *shape != slot.shape || values.len() as i64 != slot.numel() {
                return Err(format!(
                    "parameter {} has shape {shape:?} and {} values, expected {:?}",
                    slot.name,
                    values.len(),
                    slot.shape
                )
                .into());
            }
            flat.extend_from_slice(values);
        }
        self.load_flat(&flat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn network(architecture: Architecture) -> QNetwork {
        QNetwork::new(Shape::paper(architecture), 0, Device::Cpu)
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
        assert_eq!(Shape::paper(Architecture::Dueling).parameter_count(), count);
        let plain = 18 * 128 + 128 + 128 * 128 + 128 + 1290;
        assert_eq!(Shape::paper(Architecture::Plain).parameter_count(), plain);
        let narrow = Shape { architecture: Architecture::PointDueling, hidden_units: 64 };
        let count = 18 * 64 + 64 + 64 * 64 + 64 + 2 * (64 * 32 + 32) + 33 + 32 * 10 + 10;
        assert_eq!(narrow.parameter_count(), count);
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

    /// The network written out layer by layer from its named parameters, each dueling stream on
    /// its own (the forward pass runs both as one layer).
    fn layers_written_out(net: &QNetwork, x: &Tensor) -> Tensor {
        let named: std::collections::HashMap<&str, Tensor> =
            net.named_parameters().into_iter().collect();
        let dense = |x: &Tensor, layer: &str| {
            let (weight, bias) = dense_names(layer);
            x.matmul(&named[weight.as_str()].tr()) + &named[bias.as_str()]
        };
        // The input by the CPU transform (the forward pass has its own, on tensors).
        let mut rows = cpu_floats(x);
        net.architecture().cpu_inputs(&mut rows);
        let x = Tensor::from_slice(&rows).view([-1, OBSERVATIONS]);
        let h = dense(&dense(&x, "fc1").relu(), "fc2").relu();
        match net.architecture() {
            Architecture::Plain => dense(&h, "out"),
            Architecture::Dueling
            | Architecture::ScaledDueling
            | Architecture::PointDueling
            | Architecture::PointPhaseDueling
            | Architecture::PointFatigueDueling => {
                let value = dense(&dense(&h, "value_fc").relu(), "value_out");
                let advantage = dense(&dense(&h, "adv_fc").relu(), "adv_out");
                &value + &advantage - advantage.mean_dim(1, true, Kind::Float)
            }
        }
    }

    #[test]
    fn forward_follows_the_layers_written_out() {
        for architecture in Architecture::ALL {
            for hidden_units in [PAPER_HIDDEN_UNITS, 64] {
                let shape = Shape { architecture, hidden_units };
                let net = QNetwork::new(shape, 0, Device::Cpu);
                // Points from -4 to 8 or so: pressure points and others.
                let x = Tensor::randn([64, OBSERVATIONS], (Kind::Float, Device::Cpu)) * 3.0 + 2.0;
                let expected = layers_written_out(&net, &x);
                assert!(net.forward(&x).allclose(&expected, 1e-5, 1e-5, false), "{shape:?}");
            }
        }
    }

    #[test]
    fn dueling_q_centres_the_advantages() {
        let net = network(Architecture::Dueling);
        let x = Tensor::randn([32, OBSERVATIONS], (Kind::Float, Device::Cpu));
        let q = net.forward(&x);
        let named: std::collections::HashMap<&str, Tensor> =
            net.named_parameters().into_iter().collect();
        let dense = |x: &Tensor, layer: &str| {
            let (weight, bias) = dense_names(layer);
            x.linear(&named[weight.as_str()], Some(&named[bias.as_str()]))
        };
        let hidden = dense(&dense(&x, "fc1").relu(), "fc2").relu();
        let value = dense(&dense(&hidden, "value_fc").relu(), "value_out");
        // The mean over actions of Q is V.
        assert!(q.mean_dim(1, true, Kind::Float).allclose(&value, 1e-5, 1e-5, false));
        assert_eq!(q.size(), vec![32, ACTIONS]);
    }

    #[test]
    fn flat_round_trip_and_kernel_q_values() {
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
        let on_cpu: Vec<(&str, Vec<i64>, Vec<f32>)> = net
            .named_parameters()
            .into_iter()
            .map(|(name, view)| (name, view.size(), cpu_floats(&view)))
            .rev()
            .collect();
        let named = || on_cpu.iter().map(|(n, s, v)| (*n, s.clone(), v.as_slice()));
        let mut other = QNetwork::zeros(Shape::paper(Architecture::Dueling), Device::Cpu);
        other.load_named(named()).unwrap();
        assert_eq!(other.to_flat_vec(), net.to_flat_vec());
        assert!(other.load_named(named().skip(1)).unwrap_err().0.contains("parameters given"));
        let wrong_shape = named().map(|(n, s, v)| (n, s.into_iter().rev().collect(), v));
        assert!(other.load_named(wrong_shape).unwrap_err().0.contains("shape"));
        let twice = named().map(|(_, s, v)| ("fc1.bias", s, v));
        assert!(other.load_named(twice).unwrap_err().0.contains("twice"));
        let mut plain = QNetwork::zeros(Shape::paper(Architecture::Plain), Device::Cpu);
        assert!(plain.load_named(named()).is_err());
        let narrow = Shape { architecture: Architecture::Dueling, hidden_units: 64 };
        let mut narrow = QNetwork::zeros(narrow, Device::Cpu);
        assert!(narrow.load_named(named()).unwrap_err().0.contains("shape"));
    }
}
