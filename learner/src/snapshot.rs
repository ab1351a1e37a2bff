//! Weight snapshots: the learner's online network and schedule position as a protocol message;
//! the network rebuilt from one; and the client side that actors and the evaluator share (Acme's
//! variable client): the newest snapshot by query, for late joiners, and by subscription.

use crate::learning::Learner;
use std::time::Duration;
use tch::Device;
use tennis_dqn::{host_floats, Architecture, QNetwork};
use tennis_protocol::{
    receive, transport_error, FloatBlock, Header, Keys, Message, NamedTensor, TransportError,
    WeightSnapshot,
};
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// How long one query for the weights waits for answers.
const QUERY_TIMEOUT: Duration = Duration::from_millis(500);

/// The learner's current weights, every tensor by its PyTorch name with its shape.
pub fn weight_snapshot(learner: &Learner, run_id: &str, training_over: bool) -> WeightSnapshot {
    let online = learner.trainer().online();
    let tensors = online
        .named_parameters()
        .into_iter()
        .map(|(name, view)| NamedTensor {
            name: name.to_string(),
            shape: view.size().iter().map(|&d| d as u32).collect(),
            values: FloatBlock(host_floats(&view)),
        })
        .collect();
    WeightSnapshot {
        header: Header::new(run_id),
        version: learner.updates(),
        matches: learner.matches(),
        match_config: learner.config().match_config(learner.skill()),
        epsilon: learner.epsilon(),
        training_over,
        architecture: online.architecture().name().to_string(),
        tensors,
    }
}

/// The network a (validated) snapshot carries.
pub fn network_from_snapshot(snapshot: &WeightSnapshot) -> Result<QNetwork, String> {
    let architecture = Architecture::from_name(&snapshot.architecture)
        .ok_or_else(|| format!("unknown architecture {:?}", snapshot.architecture))?;
    let mut network = QNetwork::zeros(architecture, Device::Cpu);
    network.load_named(snapshot.tensors.iter().map(|t| {
        (t.name.as_str(), t.shape.iter().map(|&d| i64::from(d)).collect(), t.values.0.as_slice())
    }))?;
    Ok(network)
}

/// Follows a run's weights: only the newest snapshot is kept; what fails validation is logged and
/// skipped.
pub struct WeightClient {
    session: Session,
    keys: Keys,
    run_id: String,
    latest: Subscriber<RingChannelHandler<Sample>>,
}

impl WeightClient {
    pub fn new(session: &Session, run_id: &str) -> anyhow::Result<WeightClient> {
        let keys = Keys::new(run_id)?;
        let latest = session
            .declare_subscriber(keys.weights())
            .with(RingChannel::new(1))
            .wait()
            .map_err(transport_error("subscribing to the weights"))?;
        Ok(WeightClient { session: session.clone(), keys, run_id: run_id.to_string(), latest })
    }

    fn decode(&self, sample: &Sample) -> Option<WeightSnapshot> {
        match receive(&sample.payload().to_bytes(), &self.run_id) {
            Ok(Message::Weights(snapshot)) => Some(snapshot),
            Ok(_) => None,
            Err(rejection) => {
                tracing::warn!(reason = rejection.reason(), "ignored weights: {rejection}");
                None
            }
        }
    }

    /// Asks for the newest snapshot (the learner keeps it for late joiners); none if nobody
    /// answers within half a second.
    pub fn query(&self) -> Result<Option<WeightSnapshot>, TransportError> {
        let replies = self
            .session
            .get(self.keys.weights())
            .timeout(QUERY_TIMEOUT)
            .wait()
            .map_err(transport_error("querying the weights"))?;
        let mut newest: Option<WeightSnapshot> = None;
        while let Ok(reply) = replies.recv() {
            if let Some(snapshot) = reply.result().ok().and_then(|s| self.decode(s)) {
                if newest.as_ref().is_none_or(|n| snapshot.version >= n.version) {
                    newest = Some(snapshot);
                }
            }
        }
        Ok(newest)
    }

    /// The newest snapshot published since the last call, if any.
    pub fn try_newest(&self) -> Option<WeightSnapshot> {
        let sample = self.latest.try_recv().ok().flatten()?;
        self.decode(&sample)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TrainConfig;
    use tennis_protocol::{decode, encode, validate, Message};

    #[test]
    fn a_snapshot_carries_the_network_and_the_schedule_across_the_wire() {
        let learner = Learner::new("run", TrainConfig::default()).unwrap();
        let snapshot = weight_snapshot(&learner, "run", false);
        assert_eq!(snapshot.tensors.len(), 12);
        assert_eq!(snapshot.match_config.skill, 0.40);
        assert_eq!(snapshot.epsilon, 1.0);
        let bytes = encode(&Message::Weights(snapshot));
        let Ok(Message::Weights(received)) = decode(&bytes) else { panic!("a snapshot") };
        validate(&Message::Weights(received.clone()), "run").unwrap();
        let network = network_from_snapshot(&received).unwrap();
        assert_eq!(network.to_flat_vec(), learner.trainer().online().to_flat_vec());
        let mut unknown = received;
        unknown.architecture = "lstm".into();
        assert!(network_from_snapshot(&unknown).is_err());
    }
}
