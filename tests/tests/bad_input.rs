//! Bad input on every binary's command line: ids that are not single names (among them ones that
//! would lead out of the runs directory), values out of range, missing files. Each is refused in
//! one line on stderr with exit code 2, before anything is opened or written (the scratch
//! directory the binaries run in stays empty). The table of what is refused is in
//! docs/reliability.md.

use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tennis_e2e::{binary, scratch};

/// How long a refusal may take (starting the process included).
const DEADLINE: Duration = Duration::from_secs(20);

/// Runs `binary args` in an empty directory of its own; the problem if it was not refused in one
/// line with exit 2, or wrote something.
fn refusal_problem(binary_name: &str, args: &[&str]) -> Option<String> {
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let dir = scratch(&format!("bad-input-{}", CALLS.fetch_add(1, Ordering::Relaxed)));
    // A binary that accepted its input would run on (an actor waiting for a learner that is not
    // there): it is stopped by its pid after a deadline, and that is a problem too.
    let mut child = Command::new(binary(binary_name))
        .args(args)
        .current_dir(&dir)
        .env("RUST_LOG", "warn")
        // An empty cache: the game's optimum is not solved there.
        .env("TENNIS_RL_CACHE", &dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() && started.elapsed() < DEADLINE {
        std::thread::sleep(Duration::from_millis(20));
    }
    if child.try_wait().unwrap().is_none() {
        let _ = child.kill();
    }
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let what = format!("{binary_name} {}", args.join(" "));
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    // clap adds a usage hint after its one error line; the error itself is one line.
    let one_line = lines.first().is_some_and(|l| l.starts_with("error:"))
        && lines.iter().skip(1).all(|l| l.starts_with("Usage:") || l.starts_with("For more"));
    let written: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    let _ = std::fs::remove_dir_all(&dir);
    if output.status.code() != Some(2) || !one_line {
        return Some(format!("{what}: exit {:?}, stderr:\n{stderr}", output.status.code()));
    }
    (!written.is_empty()).then(|| format!("{what}: wrote {written:?}"))
}

/// Asserts that every invocation is refused, listing all that are not.
fn all_refused(binary_name: &str, invocations: &[&[&str]]) {
    let problems: Vec<String> =
        invocations.iter().filter_map(|args| refusal_problem(binary_name, args)).collect();
    assert!(problems.is_empty(), "{} not refused:\n{}", problems.len(), problems.join("\n"));
}

#[test]
fn bad_ids_are_refused_by_every_binary_before_anything_is_written() {
    let too_long = "x".repeat(65);
    for id in ["../x", "..", ".", ".hidden", "a/b", "x*", "", too_long.as_str()] {
        all_refused(
            "tennis-learner",
            &[
                &["local", "--run-id", id, "--matches", "1"],
                &["run", "--run-id", id, "--listen", "tcp/127.0.0.1:0"],
            ],
        );
        all_refused(
            "tennis-actor",
            &[
                &["--run-id", id, "--connect", "tcp/127.0.0.1:9"],
                &["--run-id", "ok", "--actor-id", id, "--connect", "tcp/127.0.0.1:9"],
            ],
        );
        all_refused(
            "tennis-evaluator",
            &[&["watch", "--run-id", id, "--connect", "tcp/127.0.0.1:9"]],
        );
    }
}

#[test]
fn values_out_of_range_are_refused() {
    all_refused(
        "tennis-learner",
        &[
            &["local", "--matches", "0"],
            &["local", "--lr", "-1"],
            &["local", "--lr-last", "0"],
            &["local", "--lr-last", "fast"],
            &["local", "--gamma", "1.5"],
            &["local", "--batch-size", "0"],
            &["local", "--curriculum", "fixed:1.5"],
            &["local", "--epsilon-start", "2"],
            &["local", "--opponent-mix", "paper"],
            &["local", "--opponent-mix", "baseliner,tiger"],
            &["local", "--league", "1.5", "--opponent-mix", "baseliner"],
            &["local", "--league", "0.5"],
            &["local", "--league", "1", "--league-size", "65"],
            &["local", "--opponent-checkpoint", "no-such-checkpoint"],
            &["local", "--target-sync", "polyak:3"],
            &["local", "--updates-per-transition", "-1"],
            &["local", "--n-step", "0"],
            &["local", "--average-share", "0.3", "--average-over", "none"],
            &["local", "--average-share", "1.5", "--average-over", "100"],
            &["local", "--phase-shares", "rally=0"],
            &["local", "--advantage-gap", "min"],
            &["local", "--advantage-gap", "online"],
            &["local", "--hidden-units", "63"],
            &["local", "--value-bound", "0"],
            &["local", "--value-bound", "wide"],
            &["local", "--hidden-units", "0"],
            &["local", "--hidden-units", "4096"],
            &["local", "--phase-shares", "volley=0.5"],
            &["local", "--phase-shares", "rally=0.25", "--n-step", "3"],
            &["local", "--inputs", "pixels"],
            &["local", "--inputs", "point"],
            &["local", "--inputs", "point-phase"],
            &["local", "--preset", "strategy", "--horizon", "match"],
            &["local", "--preset", "pacing", "--point-discount", "1"],
            &["local", "--preset", "pacing", "--point-discount", "0.9", "--horizon", "point"],
            &["local", "--point-discount", "0.9", "--n-step", "3"],
            &["local", "--fatigue-price", "inf"],
            &["local", "--tabular-bins", "20"],
            &["local", "--preset", "strategy", "--tabular-bins", "0"],
            &["local", "--preset", "strategy", "--tabular-bins", "101"],
            &["local", "--preset", "strategy", "--tabular-bins", "many"],
            &["local", "--start-fatigue", "tired"],
            &["local", "--start-fatigue", "uniform", "--no-fatigue"],
            &["local", "--algo", "double", "--inputs", "scaled"],
            &["local", "--reward", "goals"],
            &["local", "--resume", "--run-id", "never-made"],
            &["run", "--listen", "not-an-endpoint"],
        ],
    );
    all_refused(
        "tennis-actor",
        &[
            &["--run-id", "r", "--lockstep", "0", "--connect", "tcp/127.0.0.1:9"],
            &["--run-id", "r", "--skill", "1.5", "--connect", "tcp/127.0.0.1:9"],
            &["--run-id", "r", "--batch", "0", "--connect", "tcp/127.0.0.1:9"],
            &["--run-id", "r", "--threads", "0", "--connect", "tcp/127.0.0.1:9"],
            &["--run-id", "r", "--config", "no-such.json5"],
            &["--run-id", "r", "--connect", "not-an-endpoint"],
        ],
    );
    all_refused(
        "tennis-router",
        &[
            &["--config", "no-such.json5"],
            &["--config", "/etc/hostname"],
            &["--listen", "not-an-endpoint"],
            &["--listen", "tls/127.0.0.1:7447"],
        ],
    );
    all_refused(
        "tennis-evaluator",
        &[
            &["sweep", "--policy", "point-optimum", "--skills", "1.5"],
            &["sweep", "--policy", "point-optimum", "--matches", "0"],
            &["sweep", "--checkpoint", "no/such/checkpoint"],
            &["sweep", "--tabular", "no/such/tabular.msgpack"],
            &["sweep", "--tabular", "t", "--policy", "random"],
            &["judge", "--checkpoint", "no/such/checkpoint"],
            &["judge", "--checkpoint", "c", "--targets", "speed"],
            &["judge", "--checkpoint", "c", "--skills", "0.5"],
            &["judge", "--checkpoint", "c", "--label", "recipe"],
            &["judge", "--checkpoint", "c", "--training-seconds", "-3"],
            &["judge", "--table", "no-such.jsonl"],
            &["sweep", "--policy", "point-optimum", "--best-of", "5"],
            &["figures", "--sweep", "no-such.jsonl", "--out", "figures"],
            &["report", "no-such-run"],
            &["demo", "--policy", "point-optimum", "--skill", "-0.1"],
            &["demo", "--checkpoint", "no/such/checkpoint"],
            &["demo", "--policy", "random", "--opponent", "tiger"],
            &["demo", "--policy", "point-optimum", "--opponent", "baseliner"],
            &["predict", "--policy", "point-optimum", "--score", "50-30"],
            &["sweep", "--policy", "point-optimum", "--opponent", "baseliner"],
            &["sweep", "--policy", "random", "--opponent", "tiger"],
            &["sweep", "--policy", "optimum", "--skills", "0.9"],
            &["sweep", "--policy", "optimum", "--no-fatigue"],
            &[
                "sweep",
                "--policy",
                "point-optimum",
                "--skills",
                "0.9",
                "--matches",
                "10",
                "--read",
                "10",
            ],
            &["sweep", "--policy", "point-optimum", "--read", "10", "--no-fatigue"],
            &["sweep", "--policy", "point-optimum", "--read", "1"],
            &["sweep", "--policy", "point-optimum", "--price", "10"],
            &["sweep", "--policy", "point-optimum", "--read", "10", "--price", "20"],
            &["sweep", "--policy", "point-optimum", "--read", "10", "--price", "1"],
            &["report", "no-such-run", "--read", "4", "--price", "8"],
            &["predict", "--policy", "optimum", "--skill", "0.9"],
            &["demo", "--policy", "optimum", "--skill", "0.9"],
            &["demo", "--policy", "optimum", "--opponent", "baseliner"],
            &["standing", "--checkpoint", "no/such/checkpoint"],
            &["standing", "--skills", "2"],
            &["standing", "--fatigue", "-1"],
            &["standing", "--map", "adaptive", "--out", "maps"],
            &["standing", "--map", "baseliner"],
            &["standing", "--map", "baseliner", "--out", "maps"],
            &["report", "no-such-run", "--map-opponent", "tiger"],
            &["data-bound", "--epsilon", "1.5"],
            &["data-bound", "--matches", "0"],
            &["data-bound", "--probe-matches", "0"],
            &["data-bound", "--min-visits", "-1"],
            &["data-bound", "--skill", "nan"],
        ],
    );
    all_refused(
        "tennis-solve",
        &[
            &["bracket", "--skills", "1.5", "--out", "b.jsonl"],
            &["bracket", "--spacings", "0.3", "--out", "b.jsonl"],
            &["bracket", "--roundings", "sideways", "--out", "b.jsonl"],
            &["map", "--after", "WX"],
            &["map", "--rally", "1", "--net"],
            &["sample", "--skills", "nan", "--out", "s.jsonl"],
            &["sample", "--best-of", "2", "--out", "s.jsonl"],
            &["player", "--skills", "-1"],
            &["values", "--skills", "2"],
            &["values", "--skills", "0.9", "--best-of", "4"],
            &["read", "--policy", "random"],
            &["read", "--skill", "0.9"],
            &["read", "--matches", "1"],
        ],
    );
}
