//! The training arguments both subcommands share, in groups (each in its own module with its
//! parsing): the run's directory and checkpoints, compute, learning, replay, exploration, the
//! network and the opponent; and at the top the preset, the seed and the match rules. A preset
//! with any of its fields changed by a flag, and `open`, which makes or resumes the run they name.

mod compute;
mod exploration;
mod files;
mod learning;
mod network;
mod opponent;
mod replay;

use compute::ComputeArgs;
use exploration::ExplorationArgs;
use files::FilesArgs;
use learning::LearningArgs;
use network::NetworkArgs;
use opponent::OpponentArgs;
use replay::ReplayArgs;
use tennis_learner::{Curriculum, Learner, Preset, TrainConfig};
use tennis_process::exit_bad_input;
use tennis_protocol::Keys;
use tennis_sim::StartFatigue;

/// What both modes share: the run, its run-time knobs and its training configuration, a preset
/// with any of its fields changed by a flag (the defaults are the preset's).
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Log as JSON lines.
    #[arg(long)]
    pub log_json: bool,
    /// The configuration to start from: the paper's, or the recipe that learns the strategy.
    #[arg(long, value_enum, default_value = "paper")]
    preset: Preset,
    /// The run's seed: networks, matches and exploration all derive from it.
    #[arg(long)]
    seed: Option<u64>,
    /// Training matches (episodes).
    #[arg(long)]
    matches: Option<u64>,
    /// Agent shots after which a training match is truncated.
    #[arg(long)]
    max_steps: Option<u32>,
    /// paper, five-phase or fixed:<skill>.
    #[arg(long)]
    curriculum: Option<Curriculum>,
    /// Play without fatigue (both fatigues stay 0: the exactly solvable model).
    #[arg(long)]
    no_fatigue: bool,
    /// Where training matches' fatigues start: fresh (the game's start) or uniform (both drawn
    /// over [0, 1] on thousandths, each match from its own stream: exploring starts, so that
    /// every pair of fatigues gets data; evaluation matches start fresh)
    #[arg(long, value_name = "fresh|uniform")]
    start_fatigue: Option<StartFatigue>,
    #[command(flatten)]
    files: FilesArgs,
    #[command(flatten)]
    compute: ComputeArgs,
    #[command(flatten)]
    learning: LearningArgs,
    #[command(flatten)]
    replay: ReplayArgs,
    #[command(flatten)]
    exploration: ExplorationArgs,
    #[command(flatten)]
    network: NetworkArgs,
    #[command(flatten)]
    opponent: OpponentArgs,
}

/// Sets `field` to the flag's value, where the flag was given.
fn set<T: Clone>(field: &mut T, flag: &Option<T>) {
    if let Some(value) = flag {
        *field = value.clone();
    }
}

/// A value of a flag that also takes `none`: `None` for `none`, else the value `parse` reads.
fn or_none<T>(
    text: &str,
    parse: impl FnOnce(&str) -> Result<T, String>,
) -> Result<Option<T>, String> {
    if text == "none" {
        Ok(None)
    } else {
        parse(text).map(Some)
    }
}

/// A positive number, or none.
fn positive_or_none(text: &str, what: &str) -> Result<Option<f64>, String> {
    or_none(text, |text| match text.parse::<f64>() {
        Ok(value) if value > 0.0 && value.is_finite() => Ok(value),
        _ => Err(format!("{text:?} is neither {what} nor none")),
    })
}

impl TrainArgs {
    /// The preset with every flag given applied to it.
    fn config(&self) -> TrainConfig {
        let mut c = self.preset.config();
        set(&mut c.seed, &self.seed);
        set(&mut c.matches, &self.matches);
        set(&mut c.max_steps, &self.max_steps);
        set(&mut c.curriculum, &self.curriculum);
        if self.no_fatigue {
            c.fatigue = false;
        }
        set(&mut c.start_fatigue, &self.start_fatigue);
        self.learning.apply(&mut c);
        self.replay.apply(&mut c);
        self.exploration.apply(&mut c);
        self.network.apply(&mut c);
        self.opponent.apply(&mut c);
        c
    }

    fn run_id(&self, mode: &str, config: &TrainConfig) -> String {
        self.files.run_id.clone().unwrap_or_else(|| {
            let preset = format!("{:?}", self.preset).to_lowercase();
            format!(
                "{mode}-{preset}-{}-{}-seed{}",
                config.update.algorithm.name(),
                config.curriculum,
                config.seed
            )
            .replace(':', "_")
        })
    }

    /// The configuration the flags give, or a one-line error and exit 2 where it is not valid.
    pub fn checked_config(&self) -> TrainConfig {
        let config = self.config();
        if let Err(problem) = config.validate() {
            exit_bad_input(problem);
        }
        config
    }

    /// A new learner, or the one its latest checkpoint holds, with the run's files; a bad setting
    /// is refused before anything is written.
    pub fn open(&self, mode: &str) -> anyhow::Result<Learner> {
        let config = self.checked_config();
        let run_id = self.run_id(mode, &config);
        if let Err(problem) = Keys::new(&run_id) {
            exit_bad_input(format!("--run-id {run_id:?}: {problem}"));
        }
        let compute = self.compute.compute(self.preset);
        let directory = self.files.runs_dir.join(&run_id);
        let keeping = self.files.keeping();
        // A run that cannot be resumed or created (no checkpoint, another configuration, a runs
        // directory that cannot be written) is the user's to fix.
        let learner = if self.files.resume {
            Learner::resume(&directory, &run_id, config.clone(), keeping, compute)
        } else {
            Learner::create(&directory, &run_id, config.clone(), keeping, compute)
        }
        .unwrap_or_else(|e| exit_bad_input(format!("{e:#}")));
        tracing::info!(
            run = %run_id,
            device = self.compute.device,
            update = compute.route.name(),
            config = %serde_json::to_string(&config)?,
            "configuration"
        );
        Ok(learner)
    }
}
