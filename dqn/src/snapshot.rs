//! A network as a weight snapshot carries it and back: every parameter by its PyTorch name with
//! its shape. The one home of both conversions, shared by the learner (which publishes), the
//! actors and the evaluator (which read).

use crate::cpu::cpu_floats;
use crate::network::{validate_hidden_units, Architecture, InvalidParameters, QNetwork, Shape};
use tch::Device;
use tennis_protocol::{FloatBlock, NamedTensor, WeightSnapshot};

/// The network's parameters as a snapshot's named tensors.
pub fn named_tensors(network: &QNetwork) -> Vec<NamedTensor> {
    network
        .named_parameters()
        .into_iter()
        .map(|(name, view)| NamedTensor {
            name: name.to_string(),
            shape: view.size().iter().map(|&d| d as u32).collect(),
            values: FloatBlock(cpu_floats(&view)),
        })
        .collect()
}

/// The network a (validated) snapshot carries, on the CPU.
pub fn network_from_snapshot(snapshot: &WeightSnapshot) -> Result<QNetwork, InvalidParameters> {
    let architecture = Architecture::from_name(&snapshot.architecture).ok_or_else(|| {
        InvalidParameters(format!("unknown architecture {:?}", snapshot.architecture))
    })?;
    // The width is the first layer's, as the tensors' shapes give it; `load_named` then checks
    // every shape against it.
    let hidden_units = snapshot
        .tensors
        .iter()
        .find(|t| t.name == "fc1.bias")
        .and_then(|t| t.shape.first())
        .ok_or_else(|| InvalidParameters("no tensor fc1.bias of one dimension".to_string()))?;
    let hidden_units = i64::from(*hidden_units);
    validate_hidden_units(hidden_units)?;
    let mut network = QNetwork::zeros(Shape { architecture, hidden_units }, Device::Cpu);
    network.load_named(snapshot.tensors.iter().map(|t| {
        (t.name.as_str(), t.shape.iter().map(|&d| i64::from(d)).collect(), t.values.0.as_slice())
    }))?;
    Ok(network)
}
