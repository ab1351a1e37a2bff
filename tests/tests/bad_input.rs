//! Bad input on every binary's command line: ids that are not single names (among them ones that
//! would lead out of the runs directory), values out of range, missing files. Each is refused in
//! one line on stderr with exit code 2, before anything is opened or written (the scratch
//! directory the binaries run in stays empty). The table of what is refused is in
//! docs/reliability.md.

use std::process::Command;
use tennis_e2e::{binary, scratch};

/// Runs `binary args` in an empty directory; asserts the refusal and that nothing was written.
fn refused(binary_name: &str, args: &[&str]) {
    let dir = scratch(&format!("bad-input-{binary_name}"));
    let output = Command::new(binary(binary_name))
        .args(args)
        .current_dir(&dir)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let what = format!("{binary_name} {}", args.join(" "));
    assert_eq!(
        output.status.code(),
        Some(2),
        "{what}: exit {:?}, stderr:\n{stderr}",
        output.status
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    // clap adds a usage hint after its one error line; the error itself is one line.
    assert!(
        lines.first().is_some_and(|l| l.starts_with("error:")),
        "{what}: the first line is not the error:\n{stderr}"
    );
    assert!(
        lines.len() == 1
            || lines
                .iter()
                .skip(1)
                .all(|l| l.starts_with("Usage:") || l.starts_with("For more information")),
        "{what}: more than one line of error:\n{stderr}"
    );
    let written: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(written.is_empty(), "{what}: wrote {written:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_ids_are_refused_by_every_binary_before_anything_is_written() {
    for id in ["../x", "..", ".", ".hidden", "a/b", "x*", ""] {
        refused("tennis-learner", &["local", "--run-id", id, "--matches", "1"]);
        refused("tennis-learner", &["run", "--run-id", id, "--listen", "tcp/127.0.0.1:0"]);
        refused("tennis-actor", &["--run-id", id, "--connect", "tcp/127.0.0.1:9"]);
        refused(
            "tennis-actor",
            &["--run-id", "ok", "--actor-id", id, "--connect", "tcp/127.0.0.1:9"],
        );
        refused("tennis-evaluator", &["watch", "--run-id", id, "--connect", "tcp/127.0.0.1:9"]);
    }
}

#[test]
fn values_out_of_range_are_refused() {
    let learner = [
        &["local", "--matches", "0"][..],
        &["local", "--lr", "-1"],
        &["local", "--gamma", "1.5"],
        &["local", "--batch-size", "0"],
        &["local", "--curriculum", "fixed:1.5"],
        &["local", "--epsilon-start", "2"],
        &["local", "--target-sync", "polyak:3"],
        &["local", "--updates-per-transition", "-1"],
        &["local", "--n-step", "0"],
        &["local", "--reward", "goals"],
        &["local", "--resume", "--run-id", "never-made"],
    ];
    for args in learner {
        refused("tennis-learner", args);
    }
    refused("tennis-actor", &["--run-id", "r", "--lockstep", "0", "--connect", "tcp/127.0.0.1:9"]);
    refused("tennis-actor", &["--run-id", "r", "--skill", "1.5", "--connect", "tcp/127.0.0.1:9"]);
    refused("tennis-actor", &["--run-id", "r", "--batch", "0", "--connect", "tcp/127.0.0.1:9"]);
    refused("tennis-actor", &["--run-id", "r", "--connect", "not-an-endpoint"]);
    let evaluator = [
        &["sweep", "--policy", "oracle", "--skills", "1.5"][..],
        &["sweep", "--policy", "oracle", "--matches", "0"],
        &["sweep", "--checkpoint", "no/such/checkpoint"],
        &["sweep", "--policy", "oracle", "--best-of", "5"],
        &["figures", "--sweep", "no-such.jsonl", "--out", "figures"],
        &["report", "no-such-run"],
        &["demo", "--policy", "oracle", "--skill", "-0.1"],
        &["demo", "--checkpoint", "no/such/checkpoint"],
        &["predict", "--policy", "oracle", "--score", "50-30"],
    ];
    for args in evaluator {
        refused("tennis-evaluator", args);
    }
}
