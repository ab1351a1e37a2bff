//! What an update is configured by: the algorithm of the paper's ablations, which actions the
//! next-state maximisation runs over, the discount, Adam, clipping and advantage learning.

use crate::adam::AdamConfig;
use crate::network::{validate_hidden_units, Architecture, Shape, PAPER_HIDDEN_UNITS};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An update setting outside its range, or settings that do not go together.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("{0}")]
pub struct InvalidUpdateConfig(pub String);

/// The smooth-L1 (Huber) threshold of the TD loss: PyTorch's default, the paper's (other
/// thresholds were measured and retired: `docs/training.md`, "Retired levers").
pub const HUBER_BETA: f64 = 1.0;

impl From<String> for InvalidUpdateConfig {
    fn from(message: String) -> InvalidUpdateConfig {
        InvalidUpdateConfig(message)
    }
}

impl From<&str> for InvalidUpdateConfig {
    fn from(message: &str) -> InvalidUpdateConfig {
        InvalidUpdateConfig(message.to_string())
    }
}

/// The algorithms of the paper's ablations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Dueling network, Double-DQN targets from a target network (the paper's method).
    DuelingDouble,
    /// Plain network, Double-DQN targets.
    Double,
    /// Dueling network, max over the target network's Q-values.
    Dueling,
    /// Plain network, no target network: max over the online network's own Q-values.
    Dqn,
}

impl Algorithm {
    pub fn architecture(self) -> Architecture {
        match self {
            Algorithm::DuelingDouble | Algorithm::Dueling => Architecture::Dueling,
            Algorithm::Double | Algorithm::Dqn => Architecture::Plain,
        }
    }

    pub fn uses_target_network(self) -> bool {
        self != Algorithm::Dqn
    }

    pub fn name(self) -> &'static str {
        match self {
            Algorithm::DuelingDouble => "dueling-double",
            Algorithm::Double => "double",
            Algorithm::Dueling => "dueling",
            Algorithm::Dqn => "dqn",
        }
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Algorithm, String> {
        [Algorithm::DuelingDouble, Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn]
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                format!("unknown algorithm {s:?} (dueling-double, double, dueling, dqn)")
            })
    }
}

/// Which actions the next-state maximisation runs over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NextActions {
    /// The next state's valid actions (default).
    Valid,
    /// All ten actions, as the paper's code did.
    All,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateConfig {
    pub algorithm: Algorithm,
    /// The discount: a k-step transition's next value counts gamma^k (the replay buffer gives
    /// each transition its factor).
    pub gamma: f64,
    pub adam: AdamConfig,
    pub max_grad_norm: f64,
    pub next_actions: NextActions,
    /// Advantage learning (Bellemare et al. 2016): the target loses
    /// `alpha * (max_b Q'(s, b) - Q'(s, a))`, by the target network, which widens the gap between
    /// the best action and the others by 1 / (1 - alpha) without changing which is best. 0: off.
    pub advantage_learning: f64,
    /// Which action advantage learning measures the gap to.
    #[serde(default, skip_serializing_if = "AdvantageGap::is_max")]
    pub advantage_gap: AdvantageGap,
    /// What the dueling network is shown of an observation.
    #[serde(default)]
    pub inputs: Inputs,
    /// The bootstrapped next value clamped to [-bound, bound] before the target is formed: the
    /// range every value lies in (1 with the points reward and the point horizon), so that
    /// values bootstrapped from values cannot run away. None: unclamped (the paper's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value_bound: Option<f64>,
    /// The width of the network's hidden layers (each dueling stream half of it).
    #[serde(default = "paper_hidden_units")]
    pub hidden_units: i64,
    /// How the output layers' first weights are drawn: PyTorch's uniform ones, as every other
    /// layer's, those scaled down, or zeros, so that every Q-value starts at 0 and no action is
    /// preferred anywhere before the data say so.
    #[serde(default, skip_serializing_if = "OutputInit::is_uniform")]
    pub output_init: OutputInit,
}

/// The first weights of a network's output layers (`UpdateConfig::output_init`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutputInit {
    /// PyTorch's `nn.Linear` initialisation, as the hidden layers'.
    #[default]
    Uniform,
    /// Zeros: every Q-value 0 at the start.
    Zero,
    /// PyTorch's draw times this factor, in (0, 1): every preference small, none tied.
    Scaled(f32),
}

impl OutputInit {
    fn is_uniform(&self) -> bool {
        *self == OutputInit::Uniform
    }

    /// The factor the output layers' uniform draw is multiplied by (none: left as drawn).
    pub fn factor(&self) -> Option<f32> {
        match *self {
            OutputInit::Uniform => None,
            OutputInit::Zero => Some(0.0),
            OutputInit::Scaled(factor) => Some(factor),
        }
    }
}

impl std::str::FromStr for OutputInit {
    type Err = String;
    fn from_str(s: &str) -> Result<OutputInit, String> {
        let unknown =
            || format!("unknown output init {s:?} (uniform, zero or scaled:F, 0 < F < 1)");
        match s {
            "uniform" => Ok(OutputInit::Uniform),
            "zero" => Ok(OutputInit::Zero),
            _ => {
                let factor: f32 =
                    s.strip_prefix("scaled:").and_then(|f| f.parse().ok()).ok_or_else(unknown)?;
                (factor > 0.0 && factor < 1.0)
                    .then_some(OutputInit::Scaled(factor))
                    .ok_or_else(unknown)
            }
        }
    }
}

fn paper_hidden_units() -> i64 {
    PAPER_HIDDEN_UNITS
}

/// The action whose value advantage learning's gap is measured to, both valued by the target
/// network: the best one by the target network itself (`max`, Bellemare et al.), or the online
/// network's choice (`online`), which, as Double DQN does for the next state, keeps one network's
/// noise from both picking and valuing: the gap is 0 wherever the action taken is the online
/// network's, where the max of noisy values lowers the greedy action's target too.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AdvantageGap {
    #[default]
    Max,
    Online,
}

impl AdvantageGap {
    pub fn name(self) -> &'static str {
        match self {
            AdvantageGap::Max => "max",
            AdvantageGap::Online => "online",
        }
    }

    pub fn is_max(&self) -> bool {
        *self == AdvantageGap::Max
    }
}

impl std::str::FromStr for AdvantageGap {
    type Err = String;
    fn from_str(s: &str) -> Result<AdvantageGap, String> {
        [AdvantageGap::Max, AdvantageGap::Online]
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or_else(|| format!("unknown advantage gap {s:?} (max, online)"))
    }
}

/// What the network is shown of an observation: the observation itself, scaled feature by feature
/// (`Architecture::ScaledDueling`), or the point's state, the score cleared
/// (`Architecture::PointDueling`: for runs that bootstrap within the point only), or that with a
/// flag for a rally shot (`Architecture::PointPhaseDueling`), or the point's state with the shapes
/// of both fatigues (`Architecture::PointFatigueDueling`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Inputs {
    #[default]
    Raw,
    Scaled,
    Point,
    PointPhase,
    PointFatigue,
}

impl Inputs {
    /// The point's state, the score cleared (with or without more shown): values may depend only
    /// on the point.
    pub fn is_point(self) -> bool {
        matches!(self, Inputs::Point | Inputs::PointPhase | Inputs::PointFatigue)
    }

    pub fn name(self) -> &'static str {
        match self {
            Inputs::Raw => "raw",
            Inputs::Scaled => "scaled",
            Inputs::Point => "point",
            Inputs::PointPhase => "point-phase",
            Inputs::PointFatigue => "point-fatigue",
        }
    }
}

impl std::str::FromStr for Inputs {
    type Err = String;
    fn from_str(s: &str) -> Result<Inputs, String> {
        [Inputs::Raw, Inputs::Scaled, Inputs::Point, Inputs::PointPhase, Inputs::PointFatigue]
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| {
                format!("unknown inputs {s:?} (raw, scaled, point, point-phase, point-fatigue)")
            })
    }
}

impl UpdateConfig {
    /// The network the algorithm trains.
    pub fn architecture(&self) -> Architecture {
        match (self.algorithm.architecture(), self.inputs) {
            (Architecture::Dueling, Inputs::Scaled) => Architecture::ScaledDueling,
            (Architecture::Dueling, Inputs::Point) => Architecture::PointDueling,
            (Architecture::Dueling, Inputs::PointPhase) => Architecture::PointPhaseDueling,
            (Architecture::Dueling, Inputs::PointFatigue) => Architecture::PointFatigueDueling,
            (architecture, _) => architecture,
        }
    }

    /// The network's architecture at its width.
    pub fn shape(&self) -> Shape {
        Shape { architecture: self.architecture(), hidden_units: self.hidden_units }
    }

    pub fn validate(&self) -> Result<(), InvalidUpdateConfig> {
        validate_hidden_units(self.hidden_units)?;
        if self.inputs != Inputs::Raw && !self.algorithm.architecture().is_dueling() {
            return Err(format!(
                "{} inputs are a variant of the dueling network",
                self.inputs.name()
            )
            .into());
        }
        if let Some(bound) = self.value_bound {
            if !(bound > 0.0 && bound.is_finite()) {
                return Err(format!("value bound {bound} must be positive").into());
            }
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(format!("gamma {} must lie in [0, 1]", self.gamma).into());
        }
        if !(0.0..1.0).contains(&self.advantage_learning) {
            return Err(format!(
                "advantage learning {} must lie in [0, 1)",
                self.advantage_learning
            )
            .into());
        }
        if !(self.adam.learning_rate > 0.0 && self.adam.learning_rate.is_finite()) {
            return Err(
                format!("learning rate {} must be positive", self.adam.learning_rate).into()
            );
        }
        if self.advantage_learning > 0.0 && !self.algorithm.uses_target_network() {
            return Err("advantage learning needs a target network".into());
        }
        if self.advantage_gap != AdvantageGap::Max && self.advantage_learning == 0.0 {
            return Err("an advantage gap other than max needs advantage learning".into());
        }
        Ok(())
    }
}

impl Default for UpdateConfig {
    fn default() -> UpdateConfig {
        UpdateConfig {
            algorithm: Algorithm::DuelingDouble,
            gamma: 0.99,
            adam: AdamConfig::default(),
            max_grad_norm: 1.0,
            next_actions: NextActions::Valid,
            advantage_learning: 0.0,
            advantage_gap: AdvantageGap::Max,
            inputs: Inputs::Raw,
            value_bound: None,
            hidden_units: PAPER_HIDDEN_UNITS,
            output_init: OutputInit::Uniform,
        }
    }
}
