//! The docs checked against what they describe. `docs/flags.md` is every binary's `--help`,
//! generated from clap: this test fails when the file differs from what the binaries print, so
//! the flags documented are the flags there are (after changing a flag: `UPDATE_FLAGS_DOC=1
//! cargo test --release -p tennis-e2e --test docs`); the results pages quote the tables their
//! files give; every link resolves.

use std::path::Path;
use std::process::Command;
use tennis_e2e::binary;

/// Every command a user runs, as (binary, subcommand).
const COMMANDS: [(&str, Option<&str>); 21] = [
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
    ("tennis-solve", Some("values")),
    ("tennis-solve", Some("read")),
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

fn repository() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// `program` with `args`.
fn command(program: impl AsRef<std::ffi::OsStr>, args: &[&str]) -> Command {
    let mut c = Command::new(program);
    c.args(args);
    c
}

/// The result tables the pages quote, each with the command that makes it from the result files:
/// every table row the command prints must be in the page, so that a figure changed in the files
/// or in the page (and not by the command) fails here. After new results: rerun the command and
/// paste its tables.
#[test]
fn the_results_pages_quote_what_their_files_give() {
    let (evaluator, learner) = (binary("tennis-evaluator"), binary("tennis-learner"));
    let judge_table = |verdicts: &str| command(&evaluator, &["judge", "--table", verdicts]);
    let quoted = [
        ("docs/results/game-optimum.md", command("python3", &["studies/game_optimum_summary.py"])),
        (
            "docs/results/pacing-protocol/causes/README.md",
            command("python3", &["studies/remedy_screens.py"]),
        ),
        (
            "docs/results/pacing-protocol/table.md",
            judge_table("docs/results/pacing-protocol/verdicts.jsonl"),
        ),
        (
            "docs/results/pacing-protocol/screens.md",
            judge_table("docs/results/pacing-protocol/screens.jsonl"),
        ),
        ("docs/results/strategy.md", command(&learner, &["config", "--preset", "strategy"])),
        ("docs/results/strategy.md", judge_table("docs/results/game-optimum/read/verdicts.jsonl")),
    ];
    for (page, mut command) in quoted {
        let output = command.current_dir(repository()).output().expect("the command runs");
        assert!(output.status.success(), "{page}: {}", String::from_utf8_lossy(&output.stderr));
        let printed = String::from_utf8(output.stdout).expect("tables are text");
        let text = std::fs::read_to_string(repository().join(page)).expect("the page is there");
        let rows: Vec<&str> = printed.lines().filter(|l| l.starts_with("| ")).collect();
        assert!(!rows.is_empty(), "{page}: the command printed no table");
        for row in rows {
            assert!(text.lines().any(|l| l == row), "{page} does not quote {row:?}");
        }
    }
}

/// Every relative link of the README and the docs names a file or folder that is there, and a
/// heading of it where the link names one (`page.md#anchor`, as GitHub makes a heading's anchor).
#[test]
fn every_link_of_the_docs_resolves() {
    let mut pages = vec![repository().join("README.md")];
    let mut folders = vec![repository().join("docs")];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap().map(Result::unwrap) {
            let path = entry.path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                pages.push(path);
            }
        }
    }
    let mut broken = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for (at, _) in text.match_indices("](") {
            let rest = &text[at + 2..];
            let Some(end) = rest.find(')') else { continue };
            let (target, anchor) = rest[..end].split_once('#').unwrap_or((&rest[..end], ""));
            if target.contains("://") || target.contains(' ') || rest[..end].is_empty() {
                continue;
            }
            let file = match target.is_empty() {
                true => page.clone(),
                false => page.parent().unwrap().join(target),
            };
            if !file.exists() {
                broken.push(format!("{}: {target}", page.display()));
            } else if !anchor.is_empty() && file.extension().is_some_and(|e| e == "md") {
                let page_text = std::fs::read_to_string(&file).unwrap();
                if !heading_anchors(&page_text).iter().any(|a| a == anchor) {
                    broken.push(format!("{}: {target}#{anchor}", page.display()));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
}

/// The anchors of a page's headings as GitHub makes them: lower case, spaces to hyphens, every
/// other character but letters, digits, `-` and `_` dropped, a repeated one numbered from 1.
fn heading_anchors(page: &str) -> Vec<String> {
    let mut anchors = Vec::new();
    let mut seen = std::collections::HashMap::<String, usize>::new();
    let mut in_code = false;
    for line in page.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
        }
        let heading = line.trim_start_matches('#');
        if in_code || heading.len() == line.len() || !heading.starts_with(' ') {
            continue;
        }
        let slug: String = heading
            .trim()
            .to_lowercase()
            .chars()
            .filter_map(|c| match c {
                ' ' => Some('-'),
                c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                _ => None,
            })
            .collect();
        let repeats = seen.entry(slug.clone()).or_default();
        *repeats += 1;
        anchors.push(match *repeats - 1 {
            0 => slug,
            n => format!("{slug}-{n}"),
        });
    }
    anchors
}

#[test]
fn heading_anchors_are_githubs() {
    let page = "# The sweep (`tennis-evaluator sweep`)\n```\n# not a heading\n```\n## Seeds 1-3, again\n## Seeds 1-3, again\n#hashtag\n";
    assert_eq!(
        heading_anchors(page),
        ["the-sweep-tennis-evaluator-sweep", "seeds-1-3-again", "seeds-1-3-again-1"]
    );
}
