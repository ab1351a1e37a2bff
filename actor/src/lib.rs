//! tennis-actor: plays matches for the learner. `lockstep` is the acting itself (V matches side
//! by side, one batched forward pass per step); `service` joins it to the learner over Zenoh.

pub mod lockstep;
pub mod service;

pub use lockstep::{FinishedMatch, Lockstep, PolicyState};
pub use service::{ActorOptions, ActorReport, ActorService};
