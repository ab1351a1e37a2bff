//! What a receiver checks before anything reaches the replay buffer or a schedule: the checksum,
//! the protocol version, the run, the shapes of every block, action ids (in range and valid for
//! the phase of their observation), flags, masks and that every number is finite.

use crate::blocks::ByteBlock;
use crate::codec::{decode, DecodeError};
use crate::keys::valid_id;
use crate::messages::*;
use tennis_sim::{decision_of, Action, ACTION_COUNT, OBSERVATION_SIZE};
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum Rejection {
    #[error("corrupt message: {0}")]
    Corrupt(String),
    #[error("undecodable message: {0}")]
    Undecodable(String),
    #[error("protocol version {0} (this build speaks {PROTOCOL_VERSION})")]
    Version(u16),
    #[error("message of run {found:?}, this is run {expected:?}")]
    ForeignRun { found: String, expected: String },
    #[error("malformed: {0}")]
    Malformed(String),
    #[error("action {action} in transition {row}: {why}")]
    Action { row: usize, action: u8, why: &'static str },
    #[error("non-finite value in {0}")]
    NonFinite(&'static str),
}

impl Rejection {
    /// A short name for counting rejections by kind.
    pub fn reason(&self) -> &'static str {
        match self {
            Rejection::Corrupt(_) => "corrupt",
            Rejection::Undecodable(_) => "undecodable",
            Rejection::Version(_) => "version",
            Rejection::ForeignRun { .. } => "foreign_run",
            Rejection::Malformed(_) => "malformed",
            Rejection::Action { .. } => "action",
            Rejection::NonFinite(_) => "non_finite",
        }
    }
}

fn malformed(message: impl Into<String>) -> Rejection {
    Rejection::Malformed(message.into())
}

fn finite(values: &[f32], what: &'static str) -> Result<(), Rejection> {
    values.iter().all(|v| v.is_finite()).then_some(()).ok_or(Rejection::NonFinite(what))
}

fn finite64(values: &[f64], what: &'static str) -> Result<(), Rejection> {
    values.iter().all(|v| v.is_finite()).then_some(()).ok_or(Rejection::NonFinite(what))
}

fn unit_interval(value: f64, what: &str) -> Result<(), Rejection> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(malformed(format!("{what} {value} is outside [0, 1]")))
    }
}

fn id(value: &str, what: &str) -> Result<(), Rejection> {
    valid_id(value)
        .then_some(())
        .ok_or_else(|| malformed(format!("{what} {value:?} is not a valid id")))
}

fn length(block: usize, expected: usize, what: &str) -> Result<(), Rejection> {
    if block == expected {
        Ok(())
    } else {
        Err(malformed(format!("{what} holds {block} values, expected {expected}")))
    }
}

fn flags(block: &ByteBlock, what: &str) -> Result<(), Rejection> {
    block
        .0
        .iter()
        .all(|&f| f <= 1)
        .then_some(())
        .ok_or_else(|| malformed(format!("{what} flags must be 0 or 1")))
}

pub fn validate_transitions(batch: &TransitionBatch) -> Result<(), Rejection> {
    id(&batch.actor_id, "actor id")?;
    let n = batch.len();
    length(batch.observations.0.len(), n * OBSERVATION_SIZE, "observations")?;
    length(batch.next_observations.0.len(), n * OBSERVATION_SIZE, "next observations")?;
    length(batch.rewards.0.len(), n, "rewards")?;
    length(batch.next_masks.0.len(), 2 * n, "next masks (bytes)")?;
    length(batch.terminated.0.len(), n, "terminated")?;
    length(batch.truncated.0.len(), n, "truncated")?;
    length(batch.point_over.0.len(), n, "point over")?;
    length(batch.slots.0.len(), n, "slots")?;
    finite(&batch.observations.0, "observations")?;
    finite(&batch.next_observations.0, "next observations")?;
    finite(&batch.rewards.0, "rewards")?;
    flags(&batch.terminated, "terminated")?;
    flags(&batch.truncated, "truncated")?;
    flags(&batch.point_over, "point over")?;
    for row in 0..n {
        if batch.terminated.0[row] == 1 && batch.truncated.0[row] == 1 {
            return Err(malformed(format!("transition {row} is both terminal and truncated")));
        }
        if batch.terminated.0[row] == 1 && batch.point_over.0[row] == 0 {
            return Err(malformed(format!("transition {row} ends the match but not its point")));
        }
        let bits =
            u16::from_le_bytes([batch.next_masks.0[2 * row], batch.next_masks.0[2 * row + 1]]);
        if bits == 0 || bits >> ACTION_COUNT != 0 {
            return Err(malformed(format!("transition {row} has next mask {bits:#06x}")));
        }
        let code = batch.actions.0[row];
        let action = Action::from_id(usize::from(code)).ok_or(Rejection::Action {
            row,
            action: code,
            why: "out of range",
        })?;
        let observation =
            &batch.observations.0[row * OBSERVATION_SIZE..(row + 1) * OBSERVATION_SIZE];
        let (phase, _) = decision_of(observation)
            .map_err(|problem| malformed(format!("transition {row}: {problem}")))?;
        if action.phase() != phase {
            return Err(Rejection::Action {
                row,
                action: code,
                why: "not valid in its observation's phase",
            });
        }
    }
    Ok(())
}

fn validate_schedule(schedule: &PlaySchedule) -> Result<(), Rejection> {
    schedule.match_config.validate().map_err(|e| malformed(format!("match configuration: {e}")))?;
    unit_interval(schedule.epsilon, "epsilon")?;
    schedule.phase_shares.validate().map_err(malformed)?;
    if !schedule.start_fatigue.is_fresh() && !schedule.match_config.fatigue {
        return Err(malformed("fatigues drawn at the start of matches played without fatigue"));
    }
    if let Some(sparring) = &schedule.sparring {
        sparring.validate().map_err(|e| malformed(format!("sparring: {e}")))?;
    }
    Ok(())
}

pub fn validate_weights(snapshot: &WeightSnapshot) -> Result<(), Rejection> {
    validate_schedule(&snapshot.schedule)?;
    let mut names = std::collections::HashSet::new();
    for tensor in &snapshot.tensors {
        if !names.insert(tensor.name.as_str()) {
            return Err(malformed(format!("tensor {} appears twice", tensor.name)));
        }
        let count: u64 = tensor.shape.iter().map(|&d| u64::from(d)).product();
        length(tensor.values.0.len(), count as usize, &format!("tensor {}", tensor.name))?;
        finite(&tensor.values.0, "weights")?;
    }
    Ok(())
}

fn validate_body(message: &Message) -> Result<(), Rejection> {
    match message {
        Message::Transitions(batch) => validate_transitions(batch),
        Message::Weights(snapshot) => validate_weights(snapshot),
        Message::Summary(summary) => {
            id(&summary.actor_id, "actor id")?;
            let finished = &summary.finished;
            unit_interval(finished.skill, "skill")?;
            unit_interval(finished.epsilon, "epsilon")?;
            finite64(&[finished.stats.episode_return], "episode return")
        }
        Message::Flow(flow) => flow
            .received
            .keys()
            .chain(flow.summaries_received.keys())
            .try_for_each(|actor| id(actor, "actor id")),
        Message::LearnerStatus(status) => {
            finite64(&[status.transitions_per_second, status.updates_per_second], "learner status")
        }
    }
}

/// Checks a decoded message against this process's run.
pub fn validate(message: &Message, run_id: &str) -> Result<(), Rejection> {
    let header = message.header();
    if header.protocol_version != PROTOCOL_VERSION {
        return Err(Rejection::Version(header.protocol_version));
    }
    if header.run_id != run_id {
        return Err(Rejection::ForeignRun {
            found: header.run_id.clone(),
            expected: run_id.to_string(),
        });
    }
    validate_body(message)
}

/// Decodes and validates bytes from the wire.
pub fn receive(bytes: &[u8], run_id: &str) -> Result<Message, Rejection> {
    let message = decode(bytes).map_err(|e| match e {
        DecodeError::Corrupt(why) => Rejection::Corrupt(why),
        DecodeError::Undecodable(why) => Rejection::Undecodable(why),
    })?;
    validate(&message, run_id)?;
    Ok(message)
}
