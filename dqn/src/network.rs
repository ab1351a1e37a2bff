//! The dueling Q-network: 18 -> 128 -> ReLU -> 128 -> ReLU, then a value stream 128 -> 64 -> ReLU
//! -> 1 and an advantage stream 128 -> 64 -> ReLU -> 10, combined as Q = V + (A - mean(A)).

use tch::nn::{self, Module};
use tch::Tensor;
use tennis_sim::{ACTION_COUNT, OBSERVATION_SIZE};

pub const HIDDEN_UNITS: i64 = 128;
pub const STREAM_UNITS: i64 = 64;

/// A linear layer with PyTorch's default initialisation: weight and bias uniform in
/// +-1/sqrt(fan_in) (tch's own default weight init is Kaiming with the ReLU gain, which differs).
fn pytorch_linear(path: nn::Path, inputs: i64, outputs: i64) -> nn::Linear {
    let bound = 1.0 / (inputs as f64).sqrt();
    let uniform = nn::Init::Uniform { lo: -bound, up: bound };
    nn::linear(
        path,
        inputs,
        outputs,
        nn::LinearConfig { ws_init: uniform, bs_init: Some(uniform), bias: true },
    )
}

#[derive(Debug)]
pub struct DuelingQNet {
    fc1: nn::Linear,
    fc2: nn::Linear,
    value_fc: nn::Linear,
    value_out: nn::Linear,
    adv_fc: nn::Linear,
    adv_out: nn::Linear,
}

impl DuelingQNet {
    pub fn new(root: &nn::Path) -> DuelingQNet {
        let observations = OBSERVATION_SIZE as i64;
        let actions = ACTION_COUNT as i64;
        DuelingQNet {
            fc1: pytorch_linear(root / "fc1", observations, HIDDEN_UNITS),
            fc2: pytorch_linear(root / "fc2", HIDDEN_UNITS, HIDDEN_UNITS),
            value_fc: pytorch_linear(root / "value_fc", HIDDEN_UNITS, STREAM_UNITS),
            value_out: pytorch_linear(root / "value_out", STREAM_UNITS, 1),
            adv_fc: pytorch_linear(root / "adv_fc", HIDDEN_UNITS, STREAM_UNITS),
            adv_out: pytorch_linear(root / "adv_out", STREAM_UNITS, actions),
        }
    }

    /// The state value V and the advantages A for a batch of observations `[B, 18]`.
    pub fn streams(&self, observations: &Tensor) -> (Tensor, Tensor) {
        let features = observations.apply(&self.fc1).relu().apply(&self.fc2).relu();
        let value = features.apply(&self.value_fc).relu().apply(&self.value_out);
        let advantage = features.apply(&self.adv_fc).relu().apply(&self.adv_out);
        (value, advantage)
    }
}

impl Module for DuelingQNet {
    /// Q-values `[B, 10]` for observations `[B, 18]`.
    fn forward(&self, observations: &Tensor) -> Tensor {
        let (value, advantage) = self.streams(observations);
        let centred = &advantage - advantage.mean_dim(1, true, tch::Kind::Float);
        value + centred
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::{Device, Kind};

    fn network() -> (nn::VarStore, DuelingQNet) {
        tch::manual_seed(0);
        let store = nn::VarStore::new(Device::Cpu);
        let net = DuelingQNet::new(&store.root());
        (store, net)
    }

    #[test]
    fn parameters_have_pytorch_names_and_shapes() {
        let (store, _) = network();
        let mut shapes: Vec<(String, Vec<i64>)> =
            store.variables().into_iter().map(|(name, t)| (name, t.size())).collect();
        shapes.sort();
        let expected = [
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
        let expected: Vec<(String, Vec<i64>)> =
            expected.into_iter().map(|(n, s)| (n.to_string(), s)).collect();
        assert_eq!(shapes, expected);
        let count: i64 = store.variables().values().map(|t| t.numel() as i64).sum();
        assert_eq!(
            count,
            18 * 128 + 128 + 128 * 128 + 128 + 2 * (128 * 64 + 64) + 65 + 64 * 10 + 10
        );
    }

    #[test]
    fn initialisation_is_pytorch_default() {
        let (store, _) = network();
        for (name, tensor) in store.variables() {
            let fan_in = match name.split('.').next().unwrap() {
                "fc1" => 18.0,
                "value_out" | "adv_out" => 64.0,
                _ => 128.0,
            };
            let bound = 1.0 / f64::sqrt(fan_in);
            let max = tensor.abs().max().double_value(&[]);
            assert!(max <= bound, "{name}: |w| reaches {max} > {bound}");
            if tensor.numel() >= 1000 {
                // Uniform(-b, b) has variance b^2 / 3; with n >= 1000 draws the sample variance
                // is within 15% of it far beyond 4 standard errors.
                let variance = tensor.var(true).double_value(&[]);
                let expected = bound * bound / 3.0;
                assert!(
                    (variance / expected - 1.0).abs() < 0.15,
                    "{name}: variance {variance} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn forward_combines_the_streams_as_dueling() {
        let (_store, net) = network();
        let observations =
            Tensor::randn([64, OBSERVATION_SIZE as i64], (Kind::Float, Device::Cpu)) * 3.0;
        let q = net.forward(&observations);
        assert_eq!(q.size(), vec![64, ACTION_COUNT as i64]);
        let (value, advantage) = net.streams(&observations);
        assert_eq!(value.size(), vec![64, 1]);
        // mean over actions of Q is V, and Q - V is A - mean(A).
        let q_mean = q.mean_dim(1, true, Kind::Float);
        assert!(q_mean.allclose(&value, 1e-5, 1e-5, false));
        let centred = &advantage - advantage.mean_dim(1, true, Kind::Float);
        assert!((&q - &value).allclose(&centred, 1e-5, 1e-5, false));
        // One observation alone gives the same Q-values as inside the batch.
        let single = net.forward(&observations.narrow(0, 5, 1));
        assert!(single.allclose(&q.narrow(0, 5, 1), 1e-5, 1e-6, false));
        assert!(q.isfinite().all().int64_value(&[]) == 1);
    }
}
