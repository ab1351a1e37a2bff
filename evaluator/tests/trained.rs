//! Evaluating a checkpoint: greedy play is reproducible, and a broken checkpoint is refused; a
//! run's tabular learner plays what its table learned.

use tch::Device;
use tennis_dqn::checkpoint::{save, CheckpointContents, ONLINE_FILE};
use tennis_dqn::tabular::TABULAR_FILE;
use tennis_dqn::{Architecture, CpuBatch, QNetwork, Shape, TabularQ};
use tennis_evaluator::sweep::{sweep_baseline, Baseline, PolicyExact, SweepConfig};
use tennis_evaluator::trained::{TabularPolicy, Trained, TrainedPolicy};
use tennis_sim::{Action, BestOf, Feature, Match, MatchConfig, RewardMode, ACTION_COUNT};

/// Twenty best-of-one matches a skill against the paper's opponent, fatigue on.
fn short_sweep() -> SweepConfig {
    SweepConfig {
        matches: 20,
        seed: 3,
        best_of: BestOf::One,
        reward_mode: RewardMode::Paper,
        fatigue: true,
        opponent: tennis_sim::Opponent::Paper,
    }
}

#[test]
fn a_checkpoint_plays_greedily_and_reproducibly() {
    let dir = std::env::temp_dir().join(format!("tennis-evaluator-trained-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let online = QNetwork::new(Shape::paper(Architecture::Dueling), 11, Device::Cpu);
    let record = serde_json::json!({"note": "untrained"});
    save(
        &dir.join("match-00001"),
        &CheckpointContents {
            online: &online,
            target: None,
            playing: None,
            state: None,
            record: &record,
        },
    )
    .unwrap();
    let trained = TrainedPolicy::load(&dir.join("match-00001").join(ONLINE_FILE)).unwrap();
    let config = short_sweep();
    let first = trained.sweep(&[0.5, 0.9], &config).unwrap();
    let again = trained.sweep(&[0.5, 0.9], &config).unwrap();
    assert_eq!(first.len(), 2);
    assert!(first[0].policy.starts_with("dqn:"));
    assert!(first[0].exact.is_none());
    for (a, b) in first.iter().zip(&again) {
        assert_eq!(
            a.summary.action_counts, b.summary.action_counts,
            "greedy play is deterministic"
        );
    }
    // A greedy policy plays one action per phase-state it sees; an untrained network still
    // never plays an invalid action (the sweep would have failed).
    assert_eq!(first[0].summary.matches, 20);
    // Its exact match-win, by every fatigue reading, below the optimum's; the optimum's own gap
    // is zero.
    for result in &first {
        let exact = result.policy_exact.as_ref().expect("a network has its exact value");
        assert_eq!(exact.readings.len(), PolicyExact::READINGS.len());
        assert!(exact.gap() > 0.0 && exact.headline().match_win > 0.0, "{exact:?}");
        assert_eq!(exact.headline().fatigue, PolicyExact::READING);
    }
    for oracle in sweep_baseline(Baseline::PointOptimum, &[0.5, 0.9], &config).unwrap() {
        let exact = oracle.policy_exact.expect("the optimum has its exact value");
        assert!(exact.gap().abs() < 1e-10, "{exact:?}");
        let chain = oracle.exact.unwrap().scoring.match_win;
        assert!((exact.headline().match_win - chain).abs() < 1e-10);
    }

    std::fs::write(dir.join("match-00001").join(ONLINE_FILE), b"not a tensor file").unwrap();
    let message = TrainedPolicy::load(&dir.join("match-00001")).err().unwrap().to_string();
    assert!(message.contains("not a safetensors file"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_tabular_learner_plays_the_serve_its_table_learned_at_every_fatigue() {
    let dir = std::env::temp_dir().join(format!("tennis-evaluator-tabular-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // One bin a fatigue: the kick serve won its one sample, on pressure points and off them.
    let mut table = TabularQ::new(1).unwrap();
    let mut batch = CpuBatch::with_capacity(2);
    let serve = Match::new(MatchConfig::evaluation(0.9), 1).unwrap().observation();
    for pressure_points in [0.0, 3.0] {
        let mut observation = serve;
        observation[Feature::AgentPoints.index()] = pressure_points;
        observation[Feature::OpponentPoints.index()] = pressure_points;
        let end = [true; ACTION_COUNT];
        batch.push(&observation, Action::ServeKickBody.id(), 1.0, &observation, &end, 0.0);
    }
    table.learn(&batch);
    table.save(&dir.join(TABULAR_FILE)).unwrap();
    let tabular = TabularPolicy::load(&dir).unwrap();
    assert!(tabular.name.starts_with("tabular1:"), "{}", tabular.name);
    let config = short_sweep();
    let rows = tabular.sweep(&[0.9], &config).unwrap();
    let serves = &rows[0].summary.action_usage["serve"];
    assert!(serves["serve_kick_body"] > 0.0, "{serves:?}");
    for other in ["serve_flat_wide", "serve_flat_t"] {
        assert_eq!(serves.get(other).copied().unwrap_or(0.0), 0.0, "{serves:?}");
    }
    assert!(rows[0].policy_exact.is_some(), "valued exactly as a network is");

    std::fs::write(dir.join(TABULAR_FILE), b"not a table").unwrap();
    let message = TabularPolicy::load(&dir).err().unwrap().to_string();
    assert!(message.contains("not a tabular learner's table"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}
