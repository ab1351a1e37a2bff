//! Weight snapshots on the learner's side: its playing network (the online one, or their
//! average: `Learner::playing`; `tennis_dqn::snapshot`) and schedule position as a protocol
//! message.

use crate::learning::Learner;
use tennis_dqn::{named_tensors, QNetwork};
use tennis_protocol::{Header, WeightSnapshot};

/// The learner's current weights, every tensor by its PyTorch name with its shape.
pub fn weight_snapshot(learner: &Learner, run_id: &str, training_over: bool) -> WeightSnapshot {
    network_snapshot(learner, learner.playing(), learner.updates(), run_id, training_over)
}

/// `network` as a snapshot numbered `version`, with the learner's schedule.
pub fn network_snapshot(
    learner: &Learner,
    online: &QNetwork,
    version: u64,
    run_id: &str,
    training_over: bool,
) -> WeightSnapshot {
    WeightSnapshot {
        header: Header::new(run_id),
        version,
        matches: learner.matches(),
        schedule: learner.play_schedule(),
        training_over,
        architecture: online.architecture().name().to_string(),
        tensors: named_tensors(online),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Keeping, TrainConfig};
    use tennis_dqn::network_from_snapshot;
    use tennis_protocol::{decode, encode, validate, Message};

    #[test]
    fn a_snapshot_carries_the_network_and_the_schedule_across_the_wire() {
        let directory =
            std::env::temp_dir().join(format!("tennis-snapshot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        let learner = Learner::create(
            &directory,
            "run",
            TrainConfig::default(),
            Keeping::every(100),
            Default::default(),
        )
        .unwrap();
        let snapshot = weight_snapshot(&learner, "run", false);
        assert_eq!(snapshot.tensors.len(), 12);
        assert_eq!(snapshot.schedule.match_config.skill, 0.40);
        assert_eq!(snapshot.schedule.epsilon, 1.0);
        let bytes = encode(&Message::Weights(snapshot));
        let Ok(Message::Weights(received)) = decode(&bytes) else { panic!("a snapshot") };
        validate(&Message::Weights(received.clone()), "run").unwrap();
        let network = network_from_snapshot(&received).unwrap();
        assert_eq!(network.to_flat_vec(), learner.online().to_flat_vec());
        let mut unknown = received;
        unknown.architecture = "lstm".into();
        assert!(network_from_snapshot(&unknown).is_err());
        std::fs::remove_dir_all(&directory).unwrap();
    }
}
