//! `docs/flags.md` is every binary's `--help`, generated from clap: this test fails when the file
//! differs from what the binaries print, so the flags documented are the flags there are. After
//! changing a flag: `UPDATE_FLAGS_DOC=1 cargo test --release -p tennis-e2e --test docs`.

use std::path::Path;
use std::process::Command;
use tennis_e2e::binary;

/// Every command a user runs, as (binary, subcommand).
const COMMANDS: [(&str, Option<&str>); 19] = [
    ("tennis-learner", Some("local")),
    ("tennis-learner", Some("run")),
    ("tennis-actor", None),
    ("tennis-evaluator", Some("sweep")),
    ("tennis-evaluator", Some("watch")),
    ("tennis-evaluator", Some("report")),
    ("tennis-evaluator", Some("figures")),
    ("tennis-evaluator", Some("predict")),
    ("tennis-evaluator", Some("demo")),
    ("tennis-evaluator", Some("standing")),
    ("tennis-evaluator", Some("data-bound")),
    ("tennis-evaluator", Some("judge")),
    ("tennis-router", None),
    ("tennis-learner", None),
    ("tennis-solve", Some("bracket")),
    ("tennis-solve", Some("map")),
    ("tennis-solve", Some("sample")),
    ("tennis-solve", Some("player")),
    ("tennis-solve", Some("price")),
];

fn help(name: &str, subcommand: Option<&str>) -> String {
    let output = Command::new(binary(name))
        .args(subcommand)
        .arg("--help")
        .env_remove("COLUMNS")
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{name} {subcommand:?} --help");
    String::from_utf8(output.stdout).expect("help is text")
}

fn flags_doc() -> String {
    let mut text = String::from(
        "# Every flag of every binary\n\n\
         Generated from each binary's `--help` (clap), and checked against it by\n\
         `tests/tests/docs.rs`: regenerate with\n\
         `UPDATE_FLAGS_DOC=1 cargo test --release -p tennis-e2e --test docs`.\n",
    );
    for (name, subcommand) in COMMANDS {
        let command = subcommand.map_or(name.to_string(), |s| format!("{name} {s}"));
        text.push_str(&format!("\n## `{command}`\n\n```\n{}```\n", help(name, subcommand)));
    }
    text
}

#[test]
fn the_flags_doc_is_what_the_binaries_print() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/flags.md");
    let expected = flags_doc();
    if std::env::var_os("UPDATE_FLAGS_DOC").is_some() {
        std::fs::write(&path, &expected).unwrap();
    }
    let written = std::fs::read_to_string(&path).unwrap_or_default();
    if written != expected {
        let differing = written
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .map_or(written.lines().count().min(expected.lines().count()), |line| line);
        panic!(
            "docs/flags.md differs from the binaries' --help from line {} on ({:?} there, {:?} printed): \
             regenerate it with UPDATE_FLAGS_DOC=1 cargo test --release -p tennis-e2e --test docs",
            differing + 1,
            written.lines().nth(differing).unwrap_or(""),
            expected.lines().nth(differing).unwrap_or("")
        );
    }
}
