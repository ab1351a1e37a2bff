//! The layout's promises, checked on the source: within every crate no module imports another
//! that imports it back (directly or around a longer circle), and the evaluator does not depend on
//! the actor crate. Run with `--nocapture` to see each crate's module graph.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const CRATES: [&str; 11] = [
    "sim",
    "dqn",
    "protocol",
    "process",
    "transport",
    "runlog",
    "actor",
    "learner",
    "evaluator",
    "router",
    "tests",
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A crate's top-level modules and the modules of the same crate each names as `crate::NAME`
/// (its own files and, for a module directory, every file in it).
fn module_graph(crate_dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let source = crate_dir.join("src");
    let mut texts: BTreeMap<String, String> = BTreeMap::new();
    for entry in std::fs::read_dir(&source).unwrap().map(Result::unwrap) {
        let path = entry.path();
        let (name, files) = if path.is_dir() {
            let files = std::fs::read_dir(&path).unwrap().map(|e| e.unwrap().path()).collect();
            (entry.file_name().to_string_lossy().into_owned(), files)
        } else if path.extension().is_some_and(|e| e == "rs") {
            (path.file_stem().unwrap().to_string_lossy().into_owned(), vec![path])
        } else {
            continue;
        };
        if name == "lib" || name == "main" {
            continue;
        }
        let text: String = files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "rs"))
            .map(|f| std::fs::read_to_string(f).unwrap())
            .flat_map(|t| {
                t.lines().map(|l| l.split("//").next().unwrap().to_string()).collect::<Vec<_>>()
            })
            .collect::<Vec<_>>()
            .join("\n");
        texts.insert(name, text);
    }
    let names: BTreeSet<String> = texts.keys().cloned().collect();
    texts
        .iter()
        .map(|(module, text)| {
            let mut uses = BTreeSet::new();
            for (i, _) in text.match_indices("crate::") {
                let rest = &text[i + "crate::".len()..];
                let words: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                    let group = &group[..group.find('}').unwrap_or(group.len())];
                    group.split(',').map(|w| w.trim().split("::").next().unwrap()).collect()
                } else {
                    vec![rest.split(|c: char| !c.is_alphanumeric() && c != '_').next().unwrap()]
                };
                uses.extend(
                    words
                        .into_iter()
                        .filter(|w| names.contains(*w) && w != module)
                        .map(String::from),
                );
            }
            (module.clone(), uses)
        })
        .collect()
}

/// A circle of imports, if the graph has one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|n| n == node) {
            return Some(path[start..].to_vec());
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in &graph[node] {
            if let Some(found) = visit(next, graph, path, done) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph.keys().find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    for name in CRATES {
        let graph = module_graph(&workspace().join(name));
        println!("{name}:");
        for (module, uses) in &graph {
            println!("  {module} -> {}", uses.iter().cloned().collect::<Vec<_>>().join(", "));
        }
        assert!(circle(&graph).is_none(), "{name}: import circle {:?}", circle(&graph));
    }
    // The check finds a circle where there is one.
    let planted: BTreeMap<String, BTreeSet<String>> = [("a", "b"), ("b", "c"), ("c", "a")]
        .into_iter()
        .map(|(m, u)| (m.to_string(), BTreeSet::from([u.to_string()])))
        .collect();
    assert_eq!(circle(&planted).map(|c| c.len()), Some(3));
}

#[test]
fn the_evaluator_does_not_depend_on_the_actor() {
    let manifest = std::fs::read_to_string(workspace().join("evaluator/Cargo.toml")).unwrap();
    assert!(manifest.contains("tennis-dqn") && !manifest.contains("tennis-actor"), "{manifest}");
}
