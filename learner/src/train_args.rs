//! The training arguments both subcommands share: the run, its run-time knobs and its training
//! configuration, a preset with any of its fields changed by a flag, and `open`, which makes or
//! resumes the run they name.

use std::path::PathBuf;
use tennis_dqn::{AdvantageGap, Algorithm, Compute, Inputs, NextActions, OutputInit, UpdateRoute};
use tennis_learner::{
    Curriculum, FinalWeights, Horizon, Keeping, Learner, LearningRateDecay, Preset, TargetSync,
    TrainConfig,
};
use tennis_process::exit_bad_input;
use tennis_protocol::{Keys, PhaseShares, Sparring, MAX_LEAGUE};
use tennis_sim::{Opponent, RewardMode};

/// What both modes share: the run, its run-time knobs and its training configuration, a preset
/// with any of its fields changed by a flag (the defaults are the preset's).
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Run directory name under --runs-dir (default: derived from the preset and seed).
    #[arg(long, value_parser = tennis_process::parse_id)]
    run_id: Option<String>,
    /// The directory run directories are made in.
    #[arg(long, default_value = "runs")]
    runs_dir: PathBuf,
    /// Continue the run from its latest checkpoint.
    #[arg(long)]
    resume: bool,
    /// A checkpoint every this many matches (and at the end).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_every: u64,
    /// Older than the newest ten, keep only the checkpoints whose matches are a multiple of this
    /// (0: keep every checkpoint).
    #[arg(long, default_value_t = 1000)]
    keep_every: u64,
    /// How many of the newest checkpoints keep the training state that resuming needs (its
    /// replay buffer is most of a checkpoint's bytes).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=1000))]
    training_states: u64,
    /// Threads of the update: the kernels route splits each batch over this many (each a share of
    /// the rows; the same step up to rounding), libtorch's autograd uses them as its own (default:
    /// the preset's: the paper's 1, so that its log stays the reference; the strategy and pacing
    /// presets' 2, both cores, which the actors paced by the learner leave mostly idle).
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=256))]
    threads: Option<i32>,
    /// Where the networks live and train: cpu, cuda or cuda:N.
    #[arg(long, default_value = "cpu")]
    device: String,
    /// Which code takes the gradient step: kernels (the hand-written CPU kernels, the CPU's
    /// default) or autograd (libtorch's autograd, on any device; a GPU's default and only route).
    #[arg(long)]
    update: Option<UpdateRoute>,
    /// Log as JSON lines.
    #[arg(long)]
    pub log_json: bool,
    /// The configuration to start from: the paper's, or the recipe that learns the strategy.
    #[arg(long, value_enum, default_value = "paper")]
    preset: Preset,
    /// The run's seed: networks, matches and exploration all derive from it.
    #[arg(long)]
    seed: Option<u64>,
    /// The seed the network's first weights are drawn from instead (a run with --seed S draws
    /// them from S): the same data with other first weights, or the reverse.
    #[arg(long)]
    init_seed: Option<u64>,
    /// Training matches (episodes).
    #[arg(long)]
    matches: Option<u64>,
    /// Agent shots after which a training match is truncated.
    #[arg(long)]
    max_steps: Option<u32>,
    /// dueling-double (the paper), double, dueling or dqn.
    #[arg(long)]
    algo: Option<Algorithm>,
    /// paper, five-phase or fixed:<skill>.
    #[arg(long)]
    curriculum: Option<Curriculum>,
    /// Gradient steps owed per transition taken in (the paper: one). In `run` mode 0 lets actors
    /// and learner run free.
    #[arg(long)]
    updates_per_transition: Option<f64>,
    /// Take the next-state maximum over all ten actions (the paper's code) instead of the valid ones.
    #[arg(long)]
    argmax_all_actions: bool,
    /// Reward mode: paper, points or match.
    #[arg(long)]
    reward: Option<RewardMode>,
    /// Where bootstrapping stops: match (the paper) or point (every point its own episode).
    #[arg(long, value_enum)]
    horizon: Option<Horizon>,
    /// Discount factor.
    #[arg(long)]
    gamma: Option<f64>,
    /// With --horizon match, the discount at each point's end on top of --gamma's, in [0, 1):
    /// the points a shot's fatigue reaches count, about 1 / (1 - D) of them, and a point's own
    /// shots are not discounted by it (needs --n-step 1).
    #[arg(long)]
    point_discount: Option<f64>,
    /// Fatigue priced at P in the reward's units, a unit of a player's fatigue f worth (1 - f^2)
    /// P (the opponent's to the agent, its own against it): a shaping potential where values
    /// bootstrap, and what the point's end leaves counted at that price where the point ends the
    /// horizon.
    #[arg(long)]
    fatigue_price: Option<f64>,
    /// Shots per transition: n-step returns, cut at the horizon (1 to 255).
    #[arg(long)]
    n_step: Option<usize>,
    /// Advantage-learning coefficient in [0, 1) (0: off).
    #[arg(long)]
    advantage_learning: Option<f64>,
    /// Clamp each bootstrapped next value to [-B, B] before the target is formed: the range
    /// every value lies in (1 with the points reward and --horizon point), so that values
    /// bootstrapped from values cannot run away (`none`: unclamped, the paper preset's; the strategy
    /// preset's is 1).
    #[arg(long, value_parser = value_bound)]
    value_bound: Option<ValueBound>,
    /// The action advantage learning's gap is measured to, valued by the target network: max
    /// (the best by the target network, the presets') or online (the online network's choice,
    /// as Double DQN picks the next action).
    #[arg(long)]
    advantage_gap: Option<AdvantageGap>,
    /// Adam's learning rate (at the first match, where it decays).
    #[arg(long)]
    lr: Option<f64>,
    /// Adam's learning rate at the last match: it falls geometrically from --lr over the run
    /// (`--lr-last none`: constant).
    #[arg(long, value_parser = lr_last)]
    lr_last: Option<LastRate>,
    /// Transitions per gradient step.
    #[arg(long)]
    batch_size: Option<usize>,
    /// Transitions the replay buffer keeps (the newest).
    #[arg(long)]
    replay_capacity: Option<usize>,
    /// Transitions in the buffer before training starts.
    #[arg(long)]
    learning_starts: Option<usize>,
    /// Target network: matches:<n> or updates:<n> (a hard copy every n matches or gradient
    /// steps), or polyak:<tau> (a soft update after every step).
    #[arg(long)]
    target_sync: Option<TargetSync>,
    /// Exploration rate of the first match.
    #[arg(long)]
    epsilon_start: Option<f64>,
    /// Factor on epsilon after every match.
    #[arg(long)]
    epsilon_decay: Option<f64>,
    /// The lowest exploration rate the decay reaches.
    #[arg(long)]
    epsilon_floor: Option<f64>,
    /// The share of each phase's decisions actors send to the learner, by phase name:
    /// rally=0.25 sends one rally shot in four, chosen at random (unnamed phases: 1; `all`).
    /// With more --matches, the learner's intake and updates go to the scarce decisions (needs
    /// --n-step 1; the strategy preset's: serve=0.5,rally=0.5).
    #[arg(long)]
    phase_shares: Option<PhaseShares>,
    /// What the network is shown: raw (the observation), scaled (each feature to about [0, 1]),
    /// point (the point's state: the score cleared, pressure kept; needs --horizon point) or
    /// point-phase (that and a flag for a rally shot).
    #[arg(long)]
    inputs: Option<Inputs>,
    /// The output layers' first weights: uniform (PyTorch's, as the hidden layers'), scaled:F
    /// (that draw times F, 0 < F < 1: every preference small, none tied) or zero (every Q-value
    /// starts at 0, no action preferred anywhere before the data say so; the strategy preset's).
    #[arg(long)]
    output_init: Option<OutputInit>,
    /// The width of the network's hidden layers, each dueling stream half of it: an even number
    /// from 2 to 1024 (the paper's 128; the strategy preset's 64).
    #[arg(long)]
    hidden_units: Option<i64>,
    /// Play without fatigue (both fatigues stay 0: the exactly solvable model).
    #[arg(long)]
    no_fatigue: bool,
    /// The opponent: paper (the paper's scripted opponent, the default) or a playing style:
    /// baseliner, net-rusher, counterpuncher, big-server, adaptive.
    #[arg(long, value_parser = opponent)]
    opponent: Option<Opponent>,
    /// Each match against one of these styles, drawn per match (a mix of styles across all
    /// actors' matches): STYLE,STYLE,...
    #[arg(long, value_parser = styles)]
    opponent_mix: Option<Styles>,
    /// Self-play: the share of matches played against the league of the run's own past
    /// snapshots (the rest against --opponent-mix's styles); 0 is off.
    #[arg(long)]
    league: Option<f64>,
    /// A new league member every this many gradient steps (default 2000; with only
    /// --opponent-checkpoint and no --league, never: the league is those checkpoints).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    league_every: Option<u64>,
    /// Checkpoints to train against: the league's first members (without --league, every match
    /// not against --opponent-mix's styles is against one of them).
    #[arg(long, num_args = 1..)]
    opponent_checkpoint: Vec<PathBuf>,
    /// League members kept (the newest).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u64).range(1..=MAX_LEAGUE as u64))]
    league_size: u64,
    /// The network that plays (actors, evaluator, checkpoints): an exponential average of the
    /// online weights over about UPDATES updates, or none (the online network itself).
    #[arg(long, value_parser = average_over)]
    average_over: Option<Average>,
    /// The average's span grows to this share of the updates so far, once that is longer than
    /// --average-over's (0.3: about the last 30% of the run at its end).
    #[arg(long)]
    average_share: Option<f64>,
    /// The weights the run ends with (its last checkpoint's policy, its final snapshot): the
    /// network that plays, or the online network.
    #[arg(long, value_enum)]
    final_weights: Option<FinalWeights>,
}

/// `--lr-last`: a decay to that rate, or none.
#[derive(Clone, Copy)]
struct LastRate(Option<LearningRateDecay>);

/// An opponent named on the command line (not `external`, which only code can give).
fn opponent(text: &str) -> Result<Opponent, String> {
    text.parse()
}

/// `--opponent-mix`: the playing styles to draw from.
#[derive(Clone)]
struct Styles(Vec<Opponent>);

fn styles(text: &str) -> Result<Styles, String> {
    let styles = text.split(',').map(str::parse).collect::<Result<Vec<Opponent>, String>>()?;
    Sparring::styles(styles.clone()).validate()?;
    Ok(Styles(styles))
}

/// `--average-over`: the average's span in updates, or none (the online network plays).
#[derive(Clone, Copy)]
struct Average(Option<u64>);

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

fn average_over(text: &str) -> Result<Average, String> {
    let updates = or_none(text, |text| match text.parse::<u64>() {
        Ok(updates) if updates >= 1 => Ok(updates),
        _ => Err(format!("{text:?} is neither a number of updates (1 or more) nor none")),
    })?;
    Ok(Average(updates))
}

/// A positive number, or none.
fn positive_or_none(text: &str, what: &str) -> Result<Option<f64>, String> {
    or_none(text, |text| match text.parse::<f64>() {
        Ok(value) if value > 0.0 && value.is_finite() => Ok(value),
        _ => Err(format!("{text:?} is neither {what} nor none")),
    })
}

fn lr_last(text: &str) -> Result<LastRate, String> {
    let last = positive_or_none(text, "a positive learning rate")?;
    Ok(LastRate(last.map(|last| LearningRateDecay { last })))
}

/// `--value-bound`: the bound, or none.
#[derive(Clone, Copy)]
struct ValueBound(Option<f64>);

fn value_bound(text: &str) -> Result<ValueBound, String> {
    positive_or_none(text, "a positive bound").map(ValueBound)
}

impl TrainArgs {
    /// The preset with every flag given applied to it.
    fn config(&self) -> TrainConfig {
        let mut c = self.preset.config();
        fn set<T: Clone>(field: &mut T, flag: &Option<T>) {
            if let Some(value) = flag {
                *field = value.clone();
            }
        }
        set(&mut c.seed, &self.seed);
        if self.init_seed.is_some() {
            c.init_seed = self.init_seed;
        }
        set(&mut c.matches, &self.matches);
        set(&mut c.max_steps, &self.max_steps);
        set(&mut c.update.algorithm, &self.algo);
        set(&mut c.curriculum, &self.curriculum);
        set(&mut c.updates_per_transition, &self.updates_per_transition);
        set(&mut c.reward_mode, &self.reward);
        set(&mut c.horizon, &self.horizon);
        set(&mut c.update.gamma, &self.gamma);
        if self.point_discount.is_some() {
            c.point_discount = self.point_discount;
        }
        if self.fatigue_price.is_some() {
            c.fatigue_price = self.fatigue_price;
        }
        set(&mut c.n_step, &self.n_step);
        set(&mut c.update.advantage_learning, &self.advantage_learning);
        if let Some(ValueBound(bound)) = self.value_bound {
            c.update.value_bound = bound;
        }
        set(&mut c.update.advantage_gap, &self.advantage_gap);
        set(&mut c.update.adam.learning_rate, &self.lr);
        if let Some(LastRate(decay)) = self.lr_last {
            c.lr_decay = decay;
        }
        set(&mut c.update.inputs, &self.inputs);
        set(&mut c.update.output_init, &self.output_init);
        set(&mut c.update.hidden_units, &self.hidden_units);
        set(&mut c.batch_size, &self.batch_size);
        set(&mut c.replay_capacity, &self.replay_capacity);
        set(&mut c.learning_starts, &self.learning_starts);
        set(&mut c.target_sync, &self.target_sync);
        set(&mut c.epsilon.start, &self.epsilon_start);
        set(&mut c.epsilon.decay, &self.epsilon_decay);
        set(&mut c.epsilon.floor, &self.epsilon_floor);
        set(&mut c.phase_shares, &self.phase_shares);
        if self.argmax_all_actions {
            c.update.next_actions = NextActions::All;
        }
        if self.no_fatigue {
            c.fatigue = false;
        }
        set(&mut c.opponent, &self.opponent);
        let styles = self.opponent_mix.clone().map(|Styles(s)| s).unwrap_or_default();
        let fixed_league = self.league.is_none() && !self.opponent_checkpoint.is_empty();
        let league_share = match self.league {
            Some(share) => share,
            None if fixed_league && styles.is_empty() => 1.0,
            None if fixed_league => exit_bad_input(
                "--opponent-checkpoint with --opponent-mix: give --league SHARE, the share of \
                 matches against the checkpoints",
            ),
            None => 0.0,
        };
        let league_every = match (self.league_every, fixed_league) {
            (Some(every), _) => every,
            (None, true) => u64::MAX,
            (None, false) => 2000,
        };
        if !styles.is_empty() || league_share > 0.0 {
            c.sparring = Some(Sparring {
                styles,
                league_share,
                league_every,
                league_size: self.league_size as usize,
            });
        }
        if !self.opponent_checkpoint.is_empty() {
            c.opponent_checkpoints = self.opponent_checkpoint.clone();
        }
        if let Some(Average(updates)) = self.average_over {
            c.average_over = updates;
        }
        if self.average_share.is_some() {
            c.average_share = self.average_share;
        }
        if let Some(final_weights) = self.final_weights {
            c.final_weights = final_weights;
        }
        c
    }

    fn run_id(&self, mode: &str, config: &TrainConfig) -> String {
        self.run_id.clone().unwrap_or_else(|| {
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

    /// A new learner, or the one its latest checkpoint holds, with the run's files; a bad setting
    /// is refused before anything is written.
    pub fn open(&self, mode: &str) -> anyhow::Result<Learner> {
        let config = self.config();
        if let Err(problem) = config.validate() {
            exit_bad_input(problem);
        }
        let run_id = self.run_id(mode, &config);
        if let Err(problem) = Keys::new(&run_id) {
            exit_bad_input(format!("--run-id {run_id:?}: {problem}"));
        }
        let threads = self.threads.unwrap_or(self.preset.threads());
        let compute = Compute::parse(&self.device, self.update)
            .map(|compute| Compute { kernel_threads: threads as usize, ..compute })
            .unwrap_or_else(|e| exit_bad_input(format!("--device {}: {e}", self.device)));
        tch::set_num_threads(threads);
        let directory = self.runs_dir.join(&run_id);
        let keeping = Keeping {
            every: self.checkpoint_every,
            spacing: self.keep_every,
            training_states: self.training_states as usize,
        };
        // A run that cannot be resumed or created (no checkpoint, another configuration, a runs
        // directory that cannot be written) is the user's to fix.
        let learner = if self.resume {
            Learner::resume(&directory, &run_id, config.clone(), keeping, compute)
        } else {
            Learner::create(&directory, &run_id, config.clone(), keeping, compute)
        }
        .unwrap_or_else(|e| exit_bad_input(format!("{e:#}")));
        tracing::info!(
            run = %run_id,
            device = self.device,
            update = compute.route.name(),
            config = %serde_json::to_string(&config)?,
            "configuration"
        );
        Ok(learner)
    }
}
