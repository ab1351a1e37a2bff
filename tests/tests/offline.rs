//! The evaluator's offline commands (`sweep`, `predict`, `demo`, `figures`, `report`) open no
//! Zenoh session: run with Zenoh's logs at trace level, none of them writes a line of Zenoh's,
//! while `watch`, which opens one, writes many.

use std::process::Command;
use tennis_e2e::{binary, free_endpoint, scratch, Process};

const ZENOH_TRACE: &str = "info,zenoh=trace";

/// Runs `tennis-evaluator args...` to success with Zenoh's logs on; returns its standard error.
fn offline(args: &[&str]) -> String {
    let output = Command::new(binary("tennis-evaluator"))
        .args(args)
        .env("RUST_LOG", ZENOH_TRACE)
        .output()
        .expect("tennis-evaluator runs");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{args:?}: {stderr}");
    stderr
}

#[test]
fn offline_commands_open_no_zenoh_session() {
    let dir = scratch("offline");
    let runs = dir.join("runs");
    let status = Command::new(binary("tennis-learner"))
        .args(["local", "--matches", "2", "--max-steps", "30", "--run-id", "tiny"])
        .arg("--runs-dir")
        .arg(&runs)
        .output()
        .unwrap()
        .status;
    assert!(status.success());
    let sweep = dir.join("sweep.jsonl");
    let (sweep, figures, run) = (sweep.to_str().unwrap(), dir.join("figures"), runs.join("tiny"));
    let commands: [Vec<&str>; 5] = [
        vec![
            "sweep",
            "--policy",
            "point-optimum",
            "--skills",
            "0.9",
            "--matches",
            "20",
            "--json",
            sweep,
        ],
        vec![
            "predict",
            "--policy",
            "point-optimum",
            "--serving",
            "--score",
            "30-30",
            "--skill",
            "0.9",
        ],
        vec!["demo", "--policy", "point-optimum", "--skill", "0.9", "--seed", "1", "--points", "2"],
        vec!["figures", "--sweep", sweep, "--out", figures.to_str().unwrap()],
        vec!["report", run.to_str().unwrap(), "--matches", "20", "--skills", "0.9"],
    ];
    for args in &commands {
        let stderr = offline(args);
        assert!(!stderr.contains("zenoh"), "{args:?} logged Zenoh: {stderr}");
    }
    // The control: a command that opens a session logs Zenoh's lines under the same filter.
    let endpoint = free_endpoint();
    let watch_args = ["watch", "--run-id", "control", "--listen", &endpoint, "--runs-dir"];
    let mut command = Command::new(binary("tennis-evaluator"));
    command.args(watch_args).arg(&runs).env("RUST_LOG", ZENOH_TRACE);
    let mut watch = Process::start_with(&dir, "watch", &mut command);
    watch.wait_for_log("zenoh");
    watch.terminate();
    watch.wait();
    std::fs::remove_dir_all(&dir).unwrap();
}
