//! The update on the CPU with no libtorch operation on its hot path: the same arithmetic as
//! the autograd route (Double-DQN targets, advantage learning, Huber loss, the hand-written
//! backward pass, gradient-norm clip, Adam), on the networks' own flat buffers in place, with every
//! temporary preallocated and reused. The online network's forward pass runs once over the states
//! and the next states together; the target network's once over the next states (and the states,
//! for advantage learning). Matrix products are the `gemm` crate's kernels (AVX-512 where the CPU
//! has it); the element-wise loops are compiled for the widest vector unit (`multiversion`). It is
//! the one hand-written backward pass, tested against the autograd route (`update.rs`).

use crate::batch::CpuBatch;
use crate::config::{AdvantageGap, Algorithm, NextActions, UpdateConfig, HUBER_BETA};
use crate::network::{dense_names, slot, Architecture, ParameterSlot, QNetwork, Shape};
use tennis_sim::{Action, ACTION_COUNT, OBSERVATION_SIZE};

/// A dense layer's place in the flat buffer.
#[derive(Clone, Copy, Debug)]
struct Dense {
    weight: usize,
    bias: usize,
    inputs: usize,
    outputs: usize,
}

/// The layers of an architecture.
#[derive(Clone, Copy, Debug)]
enum Head {
    Plain(Dense),
    /// Both streams' first layers as one hidden -> hidden layer (value rows first), then the
    /// value (stream -> 1) and the advantage (stream -> 10) outputs.
    Dueling {
        streams: Dense,
        value: Dense,
        advantage: Dense,
    },
}

#[derive(Clone, Copy, Debug)]
struct Layers {
    first: Dense,
    second: Dense,
    head: Head,
    architecture: Architecture,
    /// The hidden layers' width and each dueling stream's.
    hidden: usize,
    stream: usize,
}

impl Layers {
    /// The layers by name in `layout`. The dueling streams' first layers run as one: their
    /// weights are adjacent in the buffer, and so are their biases.
    fn of(shape: Shape, layout: &[ParameterSlot]) -> Layers {
        let (hidden, stream) = (shape.hidden_units as usize, shape.stream_units() as usize);
        let dense = |layer: &str, inputs: usize, outputs: usize| {
            let (weight, bias) = dense_names(layer);
            Dense {
                weight: slot(layout, &weight).offset as usize,
                bias: slot(layout, &bias).offset as usize,
                inputs,
                outputs,
            }
        };
        let head = match shape.architecture {
            Architecture::Plain => Head::Plain(dense("out", hidden, ACTION_COUNT)),
            Architecture::Dueling
            | Architecture::ScaledDueling
            | Architecture::PointDueling
            | Architecture::PointPhaseDueling
            | Architecture::PointFatigueDueling => {
                let (value, advantage) =
                    (dense("value_fc", hidden, stream), dense("adv_fc", hidden, stream));
                assert!(
                    advantage.weight == value.weight + stream * hidden
                        && advantage.bias == value.bias + stream,
                    "the dueling streams' first layers sit side by side"
                );
                Head::Dueling {
                    streams: Dense { outputs: 2 * stream, ..value },
                    value: dense("value_out", stream, 1),
                    advantage: dense("adv_out", stream, ACTION_COUNT),
                }
            }
        };
        Layers {
            first: dense("fc1", OBSERVATION_SIZE, hidden),
            second: dense("fc2", hidden, hidden),
            head,
            architecture: shape.architecture,
            hidden,
            stream,
        }
    }
}

/// One forward pass's activations over `rows` rows, kept for the backward pass.
#[derive(Debug, Default)]
struct Pass {
    rows: usize,
    input: Vec<f32>,
    hidden1: Vec<f32>,
    hidden2: Vec<f32>,
    streams: Vec<f32>,
    value: Vec<f32>,
    advantage: Vec<f32>,
    q: Vec<f32>,
}

/// `c = a b`, a: m x k, b: k x n, c: m x n, each with its own
/// row and column strides: the one place the kernel is chosen.
///
/// # Safety
/// Each pointer must cover its matrix under its strides, and `c` must not overlap `a` or `b`.
#[allow(clippy::too_many_arguments)]
unsafe fn product(
    (m, k, n): (usize, usize, usize),
    a: (*const f32, isize, isize),
    b: (*const f32, isize, isize),
    c: (*mut f32, isize, isize),
) {
    // SAFETY: the caller's promise.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.0,
            c.2,
            c.1,
            false,
            a.0,
            a.2,
            a.1,
            b.0,
            b.2,
            b.1,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// `out = x W^T + b` over `rows` rows (`x` with row stride `x_stride`), then ReLU if asked.
fn dense_forward(
    p: &[f32],
    layer: Dense,
    x: &[f32],
    x_stride: usize,
    rows: usize,
    out: &mut [f32],
    relu: bool,
) {
    let (n, k) = (layer.outputs, layer.inputs);
    // SAFETY: every pointer covers its matrix under the strides given: x is rows x k with row
    // stride x_stride, W is n x k row-major (read transposed), out is rows x n row-major.
    unsafe {
        product(
            (rows, k, n),
            (x.as_ptr(), x_stride as isize, 1),
            (p[layer.weight..layer.weight + n * k].as_ptr(), 1, k as isize),
            (out.as_mut_ptr(), n as isize, 1),
        );
    }
    add_bias(&mut out[..rows * n], &p[layer.bias..layer.bias + n], relu);
}

/// Adds the bias to every row, then the ReLU if asked, in one pass.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma"))]
fn add_bias(out: &mut [f32], bias: &[f32], relu: bool) {
    for row in out.chunks_exact_mut(bias.len()) {
        for (v, b) in row.iter_mut().zip(bias) {
            let sum = *v + b;
            *v = if relu { sum.max(0.0) } else { sum };
        }
    }
}

/// Adds d(loss)/dW = dy^T x and d(loss)/db = column sums of dy into `g`; writes dx = dy W into
/// `dx` (row stride `dx_stride`) if given.
#[allow(clippy::too_many_arguments)]
fn dense_backward(
    p: &[f32],
    g: &mut [f32],
    layer: Dense,
    x: &[f32],
    x_stride: usize,
    rows: usize,
    dy: &[f32],
    dx: Option<(&mut [f32], usize)>,
) {
    let (n, k) = (layer.outputs, layer.inputs);
    // SAFETY: dy is rows x n row-major (read transposed), x rows x k with row stride x_stride,
    // the weight gradient n x k row-major.
    unsafe {
        product(
            (n, rows, k),
            (dy.as_ptr(), 1, n as isize),
            (x.as_ptr(), x_stride as isize, 1),
            (g[layer.weight..layer.weight + n * k].as_mut_ptr(), k as isize, 1),
        );
    }
    let bias = &mut g[layer.bias..layer.bias + n];
    bias.fill(0.0);
    for row in dy[..rows * n].chunks_exact(n) {
        for (b, d) in bias.iter_mut().zip(row) {
            *b += d;
        }
    }
    if let Some((dx, dx_stride)) = dx {
        // SAFETY: dy rows x n, W n x k row-major, dx rows x k with row stride dx_stride.
        unsafe {
            product(
                (rows, n, k),
                (dy.as_ptr(), n as isize, 1),
                (p[layer.weight..].as_ptr(), k as isize, 1),
                (dx.as_mut_ptr(), dx_stride as isize, 1),
            );
        }
    }
}

/// Zeroes the gradient where the ReLU's output was 0.
fn relu_backward(activation: &[f32], gradient: &mut [f32]) {
    for (g, &a) in gradient.iter_mut().zip(activation) {
        *g = if a > 0.0 { *g } else { 0.0 };
    }
}

fn resize(buffer: &mut Vec<f32>, len: usize) {
    buffer.resize(len, 0.0);
}

impl Pass {
    /// The forward pass of the network `p` over `observations` (rows of 18), keeping every
    /// activation.
    fn forward(&mut self, layers: &Layers, p: &[f32], observations: &[&[f32]]) {
        let rows: usize = observations.iter().map(|o| o.len() / OBSERVATION_SIZE).sum();
        self.rows = rows;
        self.input.clear();
        for part in observations {
            self.input.extend_from_slice(part);
        }
        layers.architecture.cpu_inputs(&mut self.input);
        resize(&mut self.q, rows * ACTION_COUNT);
        if rows == 0 {
            return;
        }
        resize(&mut self.hidden1, rows * layers.hidden);
        resize(&mut self.hidden2, rows * layers.hidden);
        dense_forward(
            p,
            layers.first,
            &self.input,
            OBSERVATION_SIZE,
            rows,
            &mut self.hidden1,
            true,
        );
        dense_forward(
            p,
            layers.second,
            &self.hidden1,
            layers.hidden,
            rows,
            &mut self.hidden2,
            true,
        );
        match layers.head {
            Head::Plain(out) => {
                dense_forward(p, out, &self.hidden2, layers.hidden, rows, &mut self.q, false)
            }
            Head::Dueling { streams, value, advantage } => {
                resize(&mut self.streams, rows * 2 * layers.stream);
                resize(&mut self.value, rows);
                resize(&mut self.advantage, rows * ACTION_COUNT);
                dense_forward(
                    p,
                    streams,
                    &self.hidden2,
                    layers.hidden,
                    rows,
                    &mut self.streams,
                    true,
                );
                dense_forward(
                    p,
                    value,
                    &self.streams,
                    2 * layers.stream,
                    rows,
                    &mut self.value,
                    false,
                );
                dense_forward(
                    p,
                    advantage,
                    &self.streams[layers.stream..],
                    2 * layers.stream,
                    rows,
                    &mut self.advantage,
                    false,
                );
                for ((q, a), &v) in self
                    .q
                    .chunks_exact_mut(ACTION_COUNT)
                    .zip(self.advantage.chunks_exact(ACTION_COUNT))
                    .zip(&self.value)
                {
                    let mean = a.iter().sum::<f32>() / ACTION_COUNT as f32;
                    for (q, a) in q.iter_mut().zip(a) {
                        *q = a - mean + v;
                    }
                }
            }
        }
    }

    fn q_row(&self, row: usize) -> &[f32] {
        &self.q[row * ACTION_COUNT..(row + 1) * ACTION_COUNT]
    }
}

/// Q-values of `network` for `observations` (rows of 18), copied out to CPU memory: the forward
/// pass of acting and evaluation. On the CPU by the CPU kernels, with no libtorch operation on
/// it (the same numbers as `QNetwork::forward` within 1e-5, tested); elsewhere by libtorch.
pub fn q_values(network: &QNetwork, observations: &[f32]) -> Vec<f32> {
    if network.device() != tch::Device::Cpu {
        return network.q_values(observations);
    }
    crate::cpu::flush_denormals_on_this_thread();
    // SAFETY: read only, while `network` is borrowed; the buffer is contiguous floats.
    let parameters = unsafe { crate::cpu::cpu_slice(network.parameters()) };
    let mut pass = Pass::default();
    let layers = Layers::of(network.shape(), network.layout());
    pass.forward(&layers, parameters, &[observations]);
    pass.q
}

/// The best valid action of a row of Q-values and its value (ties to the lowest id, as argmax).
fn best(q: &[f32], mask: Option<&[bool]>) -> (usize, f32) {
    let mut best = (0, f32::NEG_INFINITY);
    for (a, &v) in q.iter().enumerate() {
        if mask.is_none_or(|m| m[a]) && v > best.1 {
            best = (a, v);
        }
    }
    best
}

/// The preallocated state of the kernels route.
#[derive(Debug)]
pub(crate) struct KernelUpdate {
    layers: Layers,
    online: Pass,
    target: Pass,
    /// The next states of the rows that bootstrap (a discount above 0), and each row's place
    /// among them: the forward passes skip the next states whose value the target ignores.
    bootstrapped: Vec<f32>,
    bootstrap_row: Vec<Option<usize>>,
    targets: Vec<f32>,
    q_gradient: Vec<f32>,
    value_gradient: Vec<f32>,
    advantage_gradient: Vec<f32>,
    streams_gradient: Vec<f32>,
    hidden2_gradient: Vec<f32>,
    hidden1_gradient: Vec<f32>,
    /// Row `a`: the valid actions of the phase that action `a` belongs to.
    phase_masks: [[bool; ACTION_COUNT]; ACTION_COUNT],
}

impl KernelUpdate {
    pub fn new(shape: Shape, layout: &[ParameterSlot]) -> KernelUpdate {
        KernelUpdate {
            layers: Layers::of(shape, layout),
            online: Pass::default(),
            target: Pass::default(),
            bootstrapped: Vec::new(),
            bootstrap_row: Vec::new(),
            targets: Vec::new(),
            q_gradient: Vec::new(),
            value_gradient: Vec::new(),
            advantage_gradient: Vec::new(),
            streams_gradient: Vec::new(),
            hidden2_gradient: Vec::new(),
            hidden1_gradient: Vec::new(),
            phase_masks: std::array::from_fn(|a| Action::ALL[a].phase().mask()),
        }
    }

    /// The TD targets of the batch, into `self.targets`; runs the forward passes (the online
    /// network's over the states and the next states that bootstrap, kept for the backward pass;
    /// a row whose discount is 0 takes its reward alone, so its next state is not evaluated).
    fn compute_targets(
        &mut self,
        config: &UpdateConfig,
        online: &[f32],
        target: Option<&[f32]>,
        batch: &CpuBatch,
    ) {
        let rows = batch.len();
        let layers = self.layers;
        self.bootstrapped.clear();
        self.bootstrap_row.clear();
        for (row, next) in batch.next_observations.chunks_exact(OBSERVATION_SIZE).enumerate() {
            let bootstraps = batch.discounts[row] != 0.0;
            let place = self.bootstrapped.len() / OBSERVATION_SIZE;
            self.bootstrap_row.push(bootstraps.then_some(place));
            if bootstraps {
                self.bootstrapped.extend_from_slice(next);
            }
        }
        let live = self.bootstrapped.len() / OBSERVATION_SIZE;
        self.online.forward(&layers, online, &[&batch.observations, &self.bootstrapped]);
        let alpha = config.advantage_learning as f32;
        if let Some(target) = target {
            let inputs: &[&[f32]] = if alpha > 0.0 {
                &[&self.bootstrapped, &batch.observations]
            } else {
                &[&self.bootstrapped]
            };
            self.target.forward(&layers, target, inputs);
        }
        let valid = config.next_actions == NextActions::Valid;
        self.targets.clear();
        for row in 0..rows {
            let mut value = batch.rewards[row];
            if let Some(next_row) = self.bootstrap_row[row] {
                let mask =
                    valid.then(|| &batch.next_masks[row * ACTION_COUNT..(row + 1) * ACTION_COUNT]);
                let next = match config.algorithm {
                    Algorithm::DuelingDouble | Algorithm::Double => {
                        let (chosen, _) = best(self.online.q_row(rows + next_row), mask);
                        self.target.q_row(next_row)[chosen]
                    }
                    Algorithm::Dueling => best(self.target.q_row(next_row), mask).1,
                    Algorithm::Dqn => best(self.online.q_row(rows + next_row), mask).1,
                };
                let next = match config.value_bound {
                    Some(bound) => next.clamp(-bound as f32, bound as f32),
                    None => next,
                };
                value += next * batch.discounts[row];
            }
            if alpha > 0.0 {
                let action = batch.actions[row] as usize;
                let q = self.target.q_row(live + row);
                let valid = Some(&self.phase_masks[action][..]);
                let top = match config.advantage_gap {
                    AdvantageGap::Max => best(q, valid).1,
                    AdvantageGap::Online => q[best(self.online.q_row(row), valid).0],
                };
                value -= (top - q[action]) * alpha;
            }
            self.targets.push(value);
        }
    }

    /// One update: `online` and `gradient` are the online network's parameters and gradient
    /// buffer; returns the (row-weighted) loss, and each row's absolute TD error into
    /// `td_errors` (clipping and the optimiser step are the caller's).
    pub fn loss_and_gradient(
        &mut self,
        config: &UpdateConfig,
        online: &[f32],
        target: Option<&[f32]>,
        batch: &CpuBatch,
        gradient: &mut [f32],
        td_errors: &mut Vec<f32>,
    ) -> f64 {
        crate::cpu::flush_denormals_on_this_thread();
        let rows = batch.len();
        self.compute_targets(config, online, target, batch);
        let beta = HUBER_BETA as f32;
        resize(&mut self.q_gradient, rows * ACTION_COUNT);
        self.q_gradient.fill(0.0);
        let mut loss = 0.0f64;
        td_errors.clear();
        for row in 0..rows {
            let action = batch.actions[row] as usize;
            let difference = self.online.q_row(row)[action] - self.targets[row];
            let size = difference.abs();
            td_errors.push(size);
            loss +=
                f64::from(if size < beta { 0.5 * size * size / beta } else { size - 0.5 * beta });
            self.q_gradient[row * ACTION_COUNT + action] =
                (difference / beta).clamp(-1.0, 1.0) / rows as f32;
        }
        self.backward(online, rows, gradient);
        loss / rows as f64
    }

    /// The backward pass over the first `rows` rows of the online pass.
    fn backward(&mut self, p: &[f32], rows: usize, g: &mut [f32]) {
        let layers = self.layers;
        let pass = &self.online;
        resize(&mut self.hidden2_gradient, rows * layers.hidden);
        resize(&mut self.hidden1_gradient, rows * layers.hidden);
        match layers.head {
            Head::Plain(out) => dense_backward(
                p,
                g,
                out,
                &pass.hidden2,
                layers.hidden,
                rows,
                &self.q_gradient,
                Some((&mut self.hidden2_gradient, layers.hidden)),
            ),
            Head::Dueling { streams, value, advantage } => {
                resize(&mut self.value_gradient, rows);
                resize(&mut self.advantage_gradient, rows * ACTION_COUNT);
                resize(&mut self.streams_gradient, rows * 2 * layers.stream);
                // Q = V + A - mean(A): dV = sum over actions of dQ, dA = dQ - mean(dQ).
                for ((dq, dv), da) in self
                    .q_gradient
                    .chunks_exact(ACTION_COUNT)
                    .zip(&mut self.value_gradient)
                    .zip(self.advantage_gradient.chunks_exact_mut(ACTION_COUNT))
                {
                    let sum: f32 = dq.iter().sum();
                    *dv = sum;
                    let mean = sum / ACTION_COUNT as f32;
                    for (da, dq) in da.iter_mut().zip(dq) {
                        *da = dq - mean;
                    }
                }
                dense_backward(
                    p,
                    g,
                    value,
                    &pass.streams,
                    2 * layers.stream,
                    rows,
                    &self.value_gradient,
                    Some((&mut self.streams_gradient, 2 * layers.stream)),
                );
                dense_backward(
                    p,
                    g,
                    advantage,
                    &pass.streams[layers.stream..],
                    2 * layers.stream,
                    rows,
                    &self.advantage_gradient,
                    Some((&mut self.streams_gradient[layers.stream..], 2 * layers.stream)),
                );
                relu_backward(
                    &pass.streams[..rows * 2 * layers.stream],
                    &mut self.streams_gradient,
                );
                dense_backward(
                    p,
                    g,
                    streams,
                    &pass.hidden2,
                    layers.hidden,
                    rows,
                    &self.streams_gradient,
                    Some((&mut self.hidden2_gradient, layers.hidden)),
                );
            }
        }
        relu_backward(&pass.hidden2[..rows * layers.hidden], &mut self.hidden2_gradient);
        dense_backward(
            p,
            g,
            layers.second,
            &pass.hidden1,
            layers.hidden,
            rows,
            &self.hidden2_gradient,
            Some((&mut self.hidden1_gradient, layers.hidden)),
        );
        relu_backward(&pass.hidden1[..rows * layers.hidden], &mut self.hidden1_gradient);
        dense_backward(
            p,
            g,
            layers.first,
            &pass.input,
            OBSERVATION_SIZE,
            rows,
            &self.hidden1_gradient,
            None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::{Device, Kind, Tensor};

    #[test]
    fn the_kernels_forward_pass_is_libtorchs() {
        for architecture in Architecture::ALL {
            for hidden_units in [crate::network::PAPER_HIDDEN_UNITS, 64] {
                let shape = Shape { architecture, hidden_units };
                let net = QNetwork::new(shape, 5, Device::Cpu);
                let x = Tensor::randn([64, OBSERVATION_SIZE as i64], (Kind::Float, Device::Cpu))
                    * 3.0
                    + 2.0;
                let rows = Vec::<f32>::try_from(x.flatten(0, -1)).unwrap();
                let kernels =
                    Tensor::from_slice(&q_values(&net, &rows)).view([64, ACTION_COUNT as i64]);
                let expected = tch::no_grad(|| net.forward(&x));
                assert!(kernels.allclose(&expected, 1e-5, 1e-5, false), "{shape:?}");
            }
        }
    }
}
