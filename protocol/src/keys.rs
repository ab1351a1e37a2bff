//! Zenoh key expressions, namespaced by run: `tennis/<run>/...`.

use thiserror::Error;

#[derive(Debug, Error, PartialEq, Eq)]
#[error(
    "{0:?} is not a valid id: use 1 to 64 of A-Z, a-z, 0-9, '_', '-', '.', not starting with '.'"
)]
pub struct InvalidId(pub String);

/// Run and actor ids are single key chunks and single directory names: no '/', no wildcards,
/// nothing Zenoh treats specially, and no leading '.' (so never "." or "..", which would lead
/// out of the runs directory).
pub fn valid_id(id: &str) -> bool {
    (1..=64).contains(&id.len())
        && !id.starts_with('.')
        && id.bytes().all(|b| b.is_ascii_alphanumeric() || b"_-.".contains(&b))
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    pub fn new(run_id: &str) -> Result<Keys, InvalidId> {
        if !valid_id(run_id) {
            return Err(InvalidId(run_id.to_string()));
        }
        Ok(Keys { prefix: format!("tennis/{run_id}") })
    }

    fn actor_key(&self, topic: &str, actor_id: &str) -> Result<String, InvalidId> {
        if !valid_id(actor_id) {
            return Err(InvalidId(actor_id.to_string()));
        }
        Ok(format!("{}/{topic}/{actor_id}", self.prefix))
    }

    pub fn transitions(&self, actor_id: &str) -> Result<String, InvalidId> {
        self.actor_key("transitions", actor_id)
    }

    pub fn all_transitions(&self) -> String {
        format!("{}/transitions/*", self.prefix)
    }

    pub fn summaries(&self, actor_id: &str) -> Result<String, InvalidId> {
        self.actor_key("summaries", actor_id)
    }

    pub fn all_summaries(&self) -> String {
        format!("{}/summaries/*", self.prefix)
    }

    pub fn learner_status(&self) -> String {
        format!("{}/status/learner", self.prefix)
    }

    /// Weight snapshots, latest wins (also answered as a query, for late joiners).
    pub fn weights(&self) -> String {
        format!("{}/weights", self.prefix)
    }

    /// The league's member of `version` (a past weight snapshot, for self-play).
    pub fn league_member(&self, version: u64) -> String {
        format!("{}/league/{version}", self.prefix)
    }

    /// Every league member (subscribed to, and queried by late joiners).
    pub fn league(&self) -> String {
        format!("{}/league/*", self.prefix)
    }

    /// The flow signal every actor gets: the pause and the window, no acknowledgements, so that
    /// its size does not grow with the actors.
    pub fn flow(&self) -> String {
        format!("{}/flow", self.prefix)
    }

    /// The flow signal with one actor's acknowledgements, which only its host receives.
    pub fn acknowledgements(&self, actor_id: &str) -> Result<String, InvalidId> {
        self.actor_key("flow", actor_id)
    }

    /// Every actor's acknowledgements (for followers: the evaluator, a dashboard, a test).
    pub fn all_acknowledgements(&self) -> String {
        format!("{}/flow/*", self.prefix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_namespaced_by_run() {
        let keys = Keys::new("paper-seed0").unwrap();
        assert_eq!(keys.transitions("actor-1").unwrap(), "tennis/paper-seed0/transitions/actor-1");
        assert_eq!(keys.all_transitions(), "tennis/paper-seed0/transitions/*");
        assert_eq!(keys.summaries("a").unwrap(), "tennis/paper-seed0/summaries/a");
        assert_eq!(keys.weights(), "tennis/paper-seed0/weights");
        assert_eq!(keys.flow(), "tennis/paper-seed0/flow");
        assert_eq!(keys.acknowledgements("h1-2").unwrap(), "tennis/paper-seed0/flow/h1-2");
        assert_eq!(keys.all_acknowledgements(), "tennis/paper-seed0/flow/*");
        assert_eq!(keys.learner_status(), "tennis/paper-seed0/status/learner");
    }

    #[test]
    fn ids_that_would_break_a_key_are_refused() {
        for bad in ["", "a/b", "*", "**", "a$b", "run?", "x".repeat(65).as_str(), "space here"] {
            assert!(Keys::new(bad).is_err(), "{bad:?}");
        }
        // Nor anything that leads out of the runs directory or hides in it.
        for bad in [".", "..", "../x", ".hidden"] {
            assert!(!valid_id(bad) && Keys::new(bad).is_err(), "{bad:?}");
        }
        assert!(valid_id("seed.1"));
        let keys = Keys::new("run").unwrap();
        assert!(keys.transitions("actor/1").is_err());
        assert!(Keys::new("a.b_c-9").is_ok());
    }
}
