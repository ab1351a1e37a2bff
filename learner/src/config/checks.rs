//! What makes a training configuration valid, one check per group of the learner's flags (as
//! `train_args` groups them: the run, learning, replay, exploration, network, opponent), each
//! with the cross-checks its own fields need of another group's; `TrainConfig::validate` runs
//! them all, for flags and for configurations read back from a run alike.

use super::{InvalidTrainConfig, TrainConfig};
use crate::replay::Horizon;
use tennis_sim::RewardMode;

type Checked = Result<(), InvalidTrainConfig>;

impl TrainConfig {
    pub fn validate(&self) -> Checked {
        self.check_run()?;
        self.check_learning()?;
        self.check_replay()?;
        self.check_exploration()?;
        self.check_network()?;
        self.check_opponent()
    }

    /// The run's length and its match rules.
    fn check_run(&self) -> Checked {
        if self.matches == 0 {
            return Err("a run trains at least one match".into());
        }
        if !self.start_fatigue.is_fresh() && !self.fatigue {
            return Err("--start-fatigue draws fatigues: it needs fatigue on".into());
        }
        Ok(self.match_config(self.curriculum.skill(0)).validate()?)
    }

    /// The objective, the update and its rates.
    fn check_learning(&self) -> Checked {
        if !(1..=255).contains(&self.n_step) {
            return Err(format!("n-step returns of {} shots: 1 to 255", self.n_step).into());
        }
        if !(self.updates_per_transition >= 0.0 && self.updates_per_transition.is_finite()) {
            return Err(format!(
                "updates per transition {} must be finite and non-negative",
                self.updates_per_transition
            )
            .into());
        }
        if let Some(decay) = self.lr_decay {
            if !(decay.last > 0.0 && decay.last.is_finite()) {
                return Err(
                    format!("the last learning rate {} must be positive", decay.last).into()
                );
            }
        }
        if let Some(d) = self.point_discount {
            if !(0.0..1.0).contains(&d) || self.horizon != Horizon::Match || self.n_step != 1 {
                return Err(format!(
                    "a point discount of {d}: a number in [0, 1), with --horizon match and \
                     --n-step 1"
                )
                .into());
            }
        }
        if let Some(price) = self.fatigue_price {
            if !price.is_finite() {
                return Err(format!("a fatigue price of {price}: a finite number").into());
            }
        }
        if let Some(first) = self.fatigue_price_from {
            if !first.is_finite() || self.fatigue_price.is_none() {
                return Err(format!(
                    "a fatigue price from {first}: a finite number, with --fatigue-price (the \
                     price it falls to)"
                )
                .into());
            }
        }
        Ok(self.update.validate()?)
    }

    /// The buffer, its batches and what the actors send.
    fn check_replay(&self) -> Checked {
        if !self.phase_shares.is_all() && self.n_step != 1 {
            return Err(format!(
                "phase shares send some one-shot transitions of a match: n-step returns of {} \
                 shots need --phase-shares all",
                self.n_step
            )
            .into());
        }
        self.phase_shares.validate()?;
        if self.batch_size == 0 || self.replay_capacity < self.batch_size {
            return Err("the replay buffer must hold at least one batch".into());
        }
        if self.learning_starts < self.batch_size || self.learning_starts > self.replay_capacity {
            return Err(
                "learning_starts must be between one batch and the buffer's capacity".into()
            );
        }
        Ok(())
    }

    fn check_exploration(&self) -> Checked {
        let e = &self.epsilon;
        if ![e.start, e.decay, e.floor].iter().all(|v| (0.0..=1.0).contains(v)) {
            return Err("epsilon start, decay and floor must lie in [0, 1]".into());
        }
        Ok(())
    }

    /// What the network is shown and the network that plays.
    fn check_network(&self) -> Checked {
        // With a point discount the score reaches a value only through the match's end, which
        // the discount makes small: the point's state is then allowed too.
        if self.update.inputs.is_point()
            && (self.reward_mode != RewardMode::Points
                || (self.horizon != Horizon::Point && self.point_discount.is_none()))
        {
            return Err("point inputs clear the score, which values depend on unless the \
                        reward is points and the horizon the point (--reward points --horizon \
                        point) or discounted at each point's end (--point-discount)"
                .into());
        }
        if let Some(bins) = self.tabular_bins {
            if !self.update.inputs.is_point() {
                return Err("--tabular-bins: the table's cells are the point state's; it needs \
                            --inputs point, point-phase or point-fatigue"
                    .into());
            }
            tennis_dqn::TabularQ::new(bins).map_err(|e| e.to_string())?;
        }
        if self.average_over == Some(0) {
            return Err("an average over 0 updates: give at least 1, or none".into());
        }
        if let Some(share) = self.average_share {
            if self.average_over.is_none() || !(share > 0.0 && share <= 1.0) {
                return Err(format!(
                    "an average share of {share}: a number in (0, 1], with --average-over"
                )
                .into());
            }
        }
        Ok(())
    }

    /// Whom the run's matches are against.
    fn check_opponent(&self) -> Checked {
        let Some(sparring) = &self.sparring else {
            return match self.opponent_checkpoints.is_empty() {
                true => Ok(()),
                false => Err(OPPONENTS_NEED_A_LEAGUE.into()),
            };
        };
        sparring.validate()?;
        if !self.opponent_checkpoints.is_empty() && sparring.league_share == 0.0 {
            return Err(OPPONENTS_NEED_A_LEAGUE.into());
        }
        if self.opponent_checkpoints.len() > sparring.league_size {
            return Err(format!(
                "{} opponent checkpoints in a league of {}: raise --league-size",
                self.opponent_checkpoints.len(),
                sparring.league_size
            )
            .into());
        }
        Ok(())
    }
}

const OPPONENTS_NEED_A_LEAGUE: &str =
    "opponent checkpoints are league members: give the league a share";

#[cfg(test)]
mod tests {
    use super::super::Preset;
    use super::*;
    use tennis_protocol::PhaseShares;
    use tennis_sim::StartFatigue;

    #[test]
    fn a_point_discount_goes_with_the_match_as_the_horizon_and_one_shot_transitions() {
        let pacing = Preset::Pacing.config();
        let refused = |config: TrainConfig| config.validate().unwrap_err().to_string();
        for d in [1.0, -0.1, f64::NAN] {
            assert!(refused(TrainConfig { point_discount: Some(d), ..pacing.clone() })
                .contains("a number in [0, 1)"));
        }
        let point = TrainConfig { horizon: Horizon::Point, ..pacing.clone() };
        assert!(refused(point).contains("--horizon match"));
        let n_step =
            TrainConfig { n_step: 3, phase_shares: PhaseShares::default(), ..pacing.clone() };
        assert!(refused(n_step).contains("--n-step 1"));
        // Without it, the point's state (the score cleared) needs the point as the horizon.
        let undiscounted = TrainConfig { point_discount: None, ..pacing };
        assert!(refused(undiscounted).contains("point inputs clear the score"));
    }

    #[test]
    fn a_tabular_learner_needs_point_inputs_and_bins_in_range() {
        let strategy = Preset::Strategy.config();
        TrainConfig { tabular_bins: Some(20), ..strategy.clone() }.validate().unwrap();
        let refused = |config: TrainConfig| config.validate().unwrap_err().to_string();
        let none = TrainConfig { tabular_bins: Some(0), ..strategy.clone() };
        assert!(refused(none).contains("1 to 100 fatigue bins"));
        let paper = TrainConfig { tabular_bins: Some(20), ..Preset::Paper.config() };
        assert!(refused(paper).contains("needs --inputs point"));
    }

    #[test]
    fn exploring_starts_need_fatigue() {
        let drawn =
            TrainConfig { start_fatigue: StartFatigue::Uniform, ..Preset::Strategy.config() };
        drawn.validate().unwrap();
        let error = TrainConfig { fatigue: false, ..drawn }.validate().unwrap_err().to_string();
        assert!(error.contains("needs fatigue on"), "{error}");
    }

    #[test]
    fn a_price_schedule_falls_linearly_to_the_price_and_needs_one() {
        let strategy = Preset::Strategy.config();
        let scheduled = TrainConfig {
            fatigue_price: Some(3.0),
            fatigue_price_from: Some(8.0),
            matches: 101,
            ..strategy.clone()
        };
        scheduled.validate().unwrap();
        assert_eq!(scheduled.fatigue_price_at(0), 8.0);
        assert_eq!(scheduled.fatigue_price_at(50), 5.5);
        assert_eq!(scheduled.fatigue_price_at(100), 3.0);
        assert_eq!(scheduled.fatigue_price_at(500), 3.0, "after the last match it stays");
        let flat = TrainConfig { fatigue_price: Some(3.0), ..strategy.clone() };
        assert_eq!(flat.fatigue_price_at(0), 3.0);
        assert_eq!(strategy.fatigue_price_at(7), 0.0);
        let refused = |config: TrainConfig| config.validate().unwrap_err().to_string();
        let alone = TrainConfig { fatigue_price_from: Some(8.0), ..strategy.clone() };
        assert!(refused(alone).contains("with --fatigue-price"));
        let infinite = TrainConfig { fatigue_price_from: Some(f64::INFINITY), ..scheduled };
        assert!(refused(infinite).contains("a finite number"));
    }
}
