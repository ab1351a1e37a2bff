//! The rate limiter, in the spirit of Reverb's samples-per-insert: the learner owes
//! `updates_per_transition` gradient steps for every transition it inserts (the credit kept by
//! `Learner`). When actors run ahead and the credit owed exceeds the tolerance, they are paused by
//! a flow signal (their data is never dropped); they resume once the learner has worked the
//! credit down to half the tolerance. With zero updates per transition nothing is owed: actors
//! and learner run free.

#[derive(Clone, Debug, PartialEq)]
pub struct RateLimiter {
    /// Gradient steps owed beyond which actors are paused.
    tolerance_updates: f64,
    paused: bool,
}

impl RateLimiter {
    pub fn new(tolerance_updates: f64) -> RateLimiter {
        assert!(tolerance_updates >= 1.0, "a tolerance of at least one update");
        RateLimiter { tolerance_updates, paused: false }
    }

    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Updates the pause decision from the credit owed; returns whether it changed.
    pub fn observe(&mut self, credit_owed: f64) -> bool {
        let paused = if self.paused {
            credit_owed > self.tolerance_updates / 2.0
        } else {
            credit_owed > self.tolerance_updates
        };
        std::mem::replace(&mut self.paused, paused) != paused
    }

    /// Pauses the actors for good (training is over: nothing they play would be trained on);
    /// returns whether it changed.
    pub fn hold(&mut self) -> bool {
        !std::mem::replace(&mut self.paused, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pauses_above_the_tolerance_and_resumes_at_half_of_it() {
        let mut limiter = RateLimiter::new(100.0);
        assert!(!limiter.observe(100.0));
        assert!(!limiter.paused());
        assert!(limiter.observe(100.5));
        assert!(limiter.paused());
        assert!(!limiter.observe(60.0), "still paused between half and the tolerance");
        assert!(limiter.paused());
        assert!(limiter.observe(50.0));
        assert!(!limiter.paused());
        assert!(!limiter.observe(0.0));
        assert!(limiter.hold(), "held at the end of training");
        assert!(!limiter.hold() && limiter.paused(), "and held still");
    }
}
