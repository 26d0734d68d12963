//! The shape of the source, checked so that it stays as designed: the library's top-level
//! modules import each other without cycles, and no function in `src/` runs longer than
//! [`MAX_FN_LINES`] lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest function allowed, signature to closing brace.
const MAX_FN_LINES: usize = 80;

/// Files of the binary (declared by `src/main.rs`, not by the library).
const BINARY: [&str; 7] = ["main.rs", "cli.rs", "bench", "report.rs", "plot.rs", "render", "sweep"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The top-level module a file of `src/` belongs to (`agents` for `src/agents/ppo.rs`).
fn module_of(path: &Path) -> String {
    let rel = path.strip_prefix(src()).unwrap();
    let first = rel.components().next().unwrap().as_os_str().to_string_lossy().into_owned();
    first.trim_end_matches(".rs").to_string()
}

#[test]
fn library_modules_have_no_import_cycles() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let rel = file.strip_prefix(src()).unwrap().to_string_lossy().into_owned();
        if BINARY.iter().any(|b| rel == *b || rel.starts_with(&format!("{b}/"))) || rel == "lib.rs"
        {
            continue;
        }
        let module = module_of(file);
        let text = std::fs::read_to_string(file).unwrap();
        let uses = edges.entry(module.clone()).or_default();
        // Code only: a doc link to another module is no dependency.
        let code = text.lines().filter(|l| !l.trim_start().starts_with("//"));
        for line in code {
            for (i, _) in line.match_indices("crate::") {
                let rest = &line[i + "crate::".len()..];
                let name: String =
                    rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if !name.is_empty() && name != module {
                    uses.insert(name);
                }
            }
        }
    }
    // Depth-first search for a back edge.
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(node) {
            return;
        }
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut cycle = path[start..].to_vec();
            cycle.push(node.to_string());
            panic!("import cycle: {}", cycle.join(" → "));
        }
        path.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            visit(next, edges, path, done);
        }
        path.pop();
        done.insert(node.to_string());
    }
    let mut done = BTreeSet::new();
    for node in edges.keys() {
        visit(node, &edges, &mut Vec::new(), &mut done);
    }
    assert!(edges.len() >= 10, "modules found: {:?}", edges.keys());
}

#[test]
fn no_function_is_longer_than_the_limit() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut long = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let trimmed = line.trim_start();
            let is_fn = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn ", "const fn "]
                .iter()
                .any(|p| trimmed.starts_with(p));
            if !is_fn {
                continue;
            }
            let indent = &line[..line.len() - trimmed.len()];
            // A declaration without a body ends with `;` before any `{`.
            let header_end = lines[i..].iter().position(|l| l.contains('{') || l.ends_with(';'));
            if header_end.is_none_or(|k| !lines[i + k].contains('{')) {
                continue;
            }
            if lines[i + header_end.unwrap()].trim_end().ends_with('}') {
                continue; // one-line body
            }
            let close = format!("{indent}}}");
            let end = lines[i + 1..].iter().position(|l| *l == close).map(|k| i + 1 + k);
            let length = end.map_or(0, |e| e - i + 1);
            if length > MAX_FN_LINES {
                let rel = file.strip_prefix(src()).unwrap().display().to_string();
                long.push(format!("src/{rel}:{} ({length} lines)", i + 1));
            }
        }
    }
    assert!(long.is_empty(), "functions over {MAX_FN_LINES} lines: {long:#?}");
}
