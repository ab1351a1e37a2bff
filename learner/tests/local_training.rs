//! The single-process trainer end to end on small budgets: reproducible by seed, resumable from a
//! checkpoint as if never interrupted, and refusing a checkpoint made with other settings.

use std::path::{Path, PathBuf};
use tennis_dqn::{checkpoint, Compute, UpdateRoute};
use tennis_learner::{Curriculum, FinalWeights, Keeping, Learner, LocalRun, TrainConfig};
use tennis_runlog::{read_json_lines, MatchRecord, RunDirectory};

const CHECKPOINT_EVERY: u64 = 3;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tennis-learner-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn small(matches: u64) -> TrainConfig {
    TrainConfig {
        matches,
        max_steps: 60,
        curriculum: Curriculum::FivePhase,
        ..TrainConfig::default()
    }
}

fn run(directory: &Path, config: TrainConfig) -> Vec<MatchRecord> {
    run_on(directory, config, Compute::default())
}

fn run_on(directory: &Path, config: TrainConfig, compute: Compute) -> Vec<MatchRecord> {
    let learner =
        Learner::create(directory, "test", config, Keeping::every(CHECKPOINT_EVERY), compute)
            .unwrap();
    LocalRun::new(learner).unwrap().train().unwrap();
    read_log(directory)
}

fn read_log(directory: &Path) -> Vec<MatchRecord> {
    read_json_lines(&RunDirectory::new(directory).train_log()).unwrap()
}

/// The record without its wall-clock fields.
fn deterministic(mut record: MatchRecord) -> MatchRecord {
    record.steps_per_second = 0.0;
    record.wall_seconds = 0.0;
    record
}

#[test]
fn the_same_seed_gives_the_same_training_log() {
    let root = scratch("seed");
    let first = run(&root.join("a"), small(50));
    // At most the newest two checkpoints that took the training state keep it, the last always
    // (which others took it depends on time: see the learner's pacing); every one keeps its
    // networks.
    let checkpoints = RunDirectory::new(root.join("a")).all_checkpoints();
    assert!(checkpoints.len() > 10);
    let resumable = checkpoints.iter().filter(|c| checkpoint::has_training_state(c)).count();
    assert!((1..=2).contains(&resumable), "{resumable} resumable checkpoints");
    assert!(checkpoint::has_training_state(checkpoints.last().unwrap()));
    assert!(checkpoints.iter().all(|c| c.join(checkpoint::ONLINE_FILE).exists()));
    let second = run(&root.join("b"), small(50));
    assert_eq!(first.len(), 50);
    assert!(first.iter().any(|r| r.mean_loss.is_some()), "training happened");
    let strip = |log: Vec<MatchRecord>| log.into_iter().map(deterministic).collect::<Vec<_>>();
    assert_eq!(strip(first.clone()), strip(second));
    let other = run(&root.join("c"), TrainConfig { seed: 1, ..small(50) });
    assert_ne!(strip(first), strip(other), "another seed, another run");
    std::fs::remove_dir_all(&root).unwrap();
}

/// The same run trained by the kernels route and by the autograd route (on the CPU): the two take
/// the same steps within float rounding, so the matches played and the losses logged agree.
#[test]
fn the_autograd_route_trains_as_the_kernels_route_does() {
    // One libtorch thread, as the learner runs by default: the autograd route's sums then come
    // in one order.
    tch::set_num_threads(1);
    let root = scratch("routes");
    let config = TrainConfig { max_steps: 200, ..small(24) };
    let kernels = run_on(&root.join("kernels"), config.clone(), Compute::default());
    let autograd = Compute { route: UpdateRoute::Autograd, ..Compute::default() };
    let reference = run_on(&root.join("autograd"), config, autograd);
    assert_eq!(kernels.len(), reference.len());
    let same_play = kernels
        .iter()
        .zip(&reference)
        .filter(|(a, b)| (a.steps, a.won, a.episode_return) == (b.steps, b.won, b.episode_return))
        .count();
    let losses: Vec<(f64, f64)> = kernels
        .iter()
        .zip(&reference)
        .filter_map(|(a, b)| Some((a.mean_loss?, b.mean_loss?)))
        .collect();
    let relative = |(a, b): &(f64, f64)| (a - b).abs() / b.abs().max(1e-3);
    let early = losses.iter().take(5).map(relative).fold(0.0, f64::max);
    let worst = losses.iter().map(relative).fold(0.0, f64::max);
    let total = |pick: fn(&(f64, f64)) -> f64| losses.iter().map(pick).sum::<f64>();
    let overall = relative(&(total(|l| l.0), total(|l| l.1)));
    eprintln!(
        "routes: {same_play} of {} matches played alike; the losses of the first 5 matches \
         within {early:.1e}, of every match within {worst:.1e}, of the run within {overall:.1e}",
        kernels.len()
    );
    // Rounding differences grow as the two runs go on (this seed, measured: 3e-2 in the
    // first 5 matches, 8e-2 at worst, 3e-2 over the run; 21 of 24 matches played alike).
    assert!(losses.len() >= 20, "training happened in most matches");
    assert!(4 * same_play >= 3 * kernels.len(), "{same_play} matches played alike");
    assert!(early < 0.05 && worst < 0.2 && overall < 0.08);
    std::fs::remove_dir_all(&root).unwrap();
}

/// Also with a playing average of the online weights, which the checkpoints hold as the playing network.
#[test]
fn a_resumed_run_continues_exactly() {
    for average_over in [None, Some(50)] {
        let root = scratch(&format!("resume-{average_over:?}"));
        let config = |matches| TrainConfig { average_over, ..small(matches) };
        let whole = run(&root.join("whole"), config(9));
        let split = root.join("split");
        run(&split, config(4)); // checkpoints at 3 and 4; the 4th match will be replayed from 3
        let run_directory = RunDirectory::new(&split);
        // The newest checkpoint holds its networks only (as when the state was not due): the
        // run goes back to the one before, and the newer one is remade.
        checkpoint::drop_training_state(&run_directory.checkpoint(4)).unwrap();
        let learner = Learner::resume(
            &split,
            "test",
            config(9),
            Keeping::every(CHECKPOINT_EVERY),
            Default::default(),
        )
        .unwrap();
        assert_eq!(learner.matches(), 3);
        assert_eq!(run_directory.latest_checkpoint(), Some(run_directory.checkpoint(3)));
        LocalRun::new(learner).unwrap().train().unwrap();
        let resumed = read_log(&split);
        assert_eq!(resumed.len(), 9, "the log keeps matches 0-2 and continues from 3");
        let strip = |log: Vec<MatchRecord>| log.into_iter().map(deterministic).collect::<Vec<_>>();
        assert_eq!(strip(resumed), strip(whole), "{average_over:?}");
        let last = run_directory.checkpoint(9);
        let online = checkpoint::load_playing_network(&last.join(checkpoint::ONLINE_FILE));
        let playing = checkpoint::load_playing_network(&last).unwrap().to_flat_vec();
        assert_eq!(
            playing == online.unwrap().to_flat_vec(),
            average_over.is_none(),
            "the checkpoint plays the average where there is one"
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}

/// With `FinalWeights::Online` the average plays until the last match, and the run ends with the
/// online weights (the last checkpoint's playing network, where earlier ones hold the average) where their
/// greedy choices are the average's on the newest states, and with the average where not.
#[test]
fn a_run_ends_with_its_online_weights_unless_they_drifted_from_the_average() {
    let root = scratch("final-online");
    // An average of the last update is the online weights; one of the last 50 lags them.
    for average_over in [1, 50] {
        let directory = root.join(format!("average-{average_over}"));
        let config = TrainConfig {
            average_over: Some(average_over),
            final_weights: FinalWeights::Online,
            ..small(6)
        };
        let learner = Learner::create(
            &directory,
            "test",
            config,
            Keeping::every(CHECKPOINT_EVERY),
            Compute::default(),
        )
        .unwrap();
        let mut local = LocalRun::new(learner).unwrap();
        local.train().unwrap();
        let agreement = local.learner().end_agreement().expect("measured at the last match");
        let run_directory = RunDirectory::new(&directory);
        let plays_online = |matches| {
            let checkpoint = run_directory.checkpoint(matches);
            let online =
                checkpoint::load_playing_network(&checkpoint.join(checkpoint::ONLINE_FILE));
            let playing = checkpoint::load_playing_network(&checkpoint).unwrap();
            playing.to_flat_vec() == online.unwrap().to_flat_vec()
        };
        if average_over == 50 {
            assert!(!plays_online(3), "before the end the average plays");
        } else {
            assert_eq!(agreement, 1.0, "the average of one update is the online weights");
        }
        assert_eq!(plays_online(6), agreement >= 0.98, "average over {average_over}: {agreement}");
    }
    std::fs::remove_dir_all(&root).unwrap();
}

/// `init_seed` draws the first weights from another run's seed and nothing else from it.
#[test]
fn the_first_weights_can_come_from_another_seed() {
    let root = scratch("init-seed");
    let first_weights = |name: &str, config: TrainConfig| {
        let learner = Learner::create(
            &root.join(name),
            "test",
            config,
            Keeping::every(CHECKPOINT_EVERY),
            Compute::default(),
        )
        .unwrap();
        learner.online().to_flat_vec()
    };
    let seed_one = first_weights("one", TrainConfig { seed: 1, ..small(3) });
    let seed_two = first_weights("two", TrainConfig { seed: 2, ..small(3) });
    let crossed = first_weights("crossed", TrainConfig { seed: 1, init_seed: Some(2), ..small(3) });
    assert_ne!(seed_one, seed_two);
    assert_eq!(crossed, seed_two, "seed 1's run with seed 2's first weights");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_checkpoint_from_other_settings_is_refused() {
    let root = scratch("mismatch");
    run(&root, small(3));
    let checkpoint = RunDirectory::new(&root).latest_checkpoint().unwrap();
    assert!(checkpoint.ends_with("match-00003"));
    let other = TrainConfig { updates_per_transition: 0.5, ..small(6) };
    let message =
        Learner::resume(&root, "test", other, Keeping::every(CHECKPOINT_EVERY), Default::default())
            .err()
            .unwrap()
            .to_string();
    assert!(message.contains("another configuration"), "{message}");
    assert!(
        Learner::create(
            &root,
            "test",
            small(3),
            Keeping::every(CHECKPOINT_EVERY),
            Default::default()
        )
        .is_err(),
        "a new run never overwrites an old one"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
