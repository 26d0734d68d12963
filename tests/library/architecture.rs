//! The shape of the source, checked so that it stays as designed: in the library (`src/`) and
//! in the app (`src/bin/cinder/`), no module imports a sibling that imports it back, directly or
//! round a longer cycle; every module file says what it owns; and no function in `src/` runs
//! longer than [`MAX_FN_LINES`] lines.
//!
//! Imports are read from the code's paths: `crate::a::b`, `super::x` (also inside
//! `use super::{x, y}`) and `self::x`. An import between a module and one of its ancestors is
//! the usual parent-and-children shape (the parent declares and re-exports, the children use its
//! types) and is not an edge; an import between two modules is an edge between the two
//! siblings that hold them under their nearest common ancestor, so that
//! `render::scene → render::pendulum → render::scene` and `cli → render::x → cli` are both
//! cycles.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest function allowed, signature to closing brace.
const MAX_FN_LINES: usize = 80;

/// A module's path inside its crate: `["envs", "pendulum"]`; the crate root is `[]`.
type ModPath = Vec<String>;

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

/// The crates of the tree: (root folder, files of that crate). The library owns `src/` but
/// `src/bin/`; each folder of `src/bin/` is a binary crate.
fn crates() -> Vec<(PathBuf, Vec<PathBuf>)> {
    let mut all = Vec::new();
    rust_files(&src(), &mut all);
    let bin = src().join("bin");
    let mut crates = vec![(src(), all.iter().filter(|f| !f.starts_with(&bin)).cloned().collect())];
    for entry in std::fs::read_dir(&bin).unwrap() {
        let root = entry.unwrap().path();
        let files = all.iter().filter(|f| f.starts_with(&root)).cloned().collect();
        crates.push((root, files));
    }
    crates
}

/// The module a file is: `src/envs/mod.rs` → `envs`, `src/envs/pendulum.rs` → `envs::pendulum`,
/// the crate roots (`lib.rs`, `main.rs`) → `[]`.
fn module_of(root: &Path, file: &Path) -> ModPath {
    let rel = file.strip_prefix(root).unwrap();
    let mut parts: ModPath =
        rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !["mod", "lib", "main"].contains(&stem) {
        parts.push(stem.to_string());
    }
    parts
}

fn ident_at(text: &str) -> String {
    text.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
}

/// The first path segments named after `prefix` in `rest`: `x` of `x::y`, or `x` and `y` of
/// `{x::a, y}`.
fn names_after(rest: &str) -> Vec<String> {
    match rest.strip_prefix('{') {
        Some(group) => {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            group.split(',').map(|part| ident_at(part.trim())).filter(|n| !n.is_empty()).collect()
        }
        None => vec![ident_at(rest)].into_iter().filter(|n| !n.is_empty()).collect(),
    }
}

/// `line` with the contents of its string literals left out: a path in a string (a test's
/// expected output, a message) is no import.
fn without_strings(line: &str) -> String {
    let (mut out, mut in_string, mut escaped) = (String::new(), false, false);
    // A quote as a char literal opens no string.
    for c in line.replace("'\"'", "' '").chars() {
        match (in_string, escaped, c) {
            (true, false, '\\') => escaped = true,
            (true, true, _) => escaped = false,
            (_, _, '"') => {
                in_string = !in_string;
                out.push(c);
            }
            (false, _, _) => out.push(c),
            (true, false, _) => {}
        }
    }
    out
}

/// The modules a file's code names, each as the longest known module path its import reaches.
fn imports(module: &ModPath, text: &str, known: &BTreeSet<ModPath>) -> BTreeSet<ModPath> {
    let mut found = BTreeSet::new();
    // An inline `mod tests { use super::*; }` sits one level below the file: its `super` is
    // the file itself. Inline modules are taken to run to the end of the file, as tests do.
    let mut depth = 0usize;
    for line in text.lines().map(str::trim_start).filter(|l| !l.starts_with("//")) {
        let is_inline_mod = (line.starts_with("mod ") || line.starts_with("pub mod "))
            && line.trim_end().ends_with('{');
        if is_inline_mod {
            depth += 1;
        }
        let code = without_strings(line);
        let mut rest = code.as_str();
        while let Some(i) = rest.find("crate::").into_iter().chain(rest.find("super::")).min() {
            let mut base: ModPath;
            let mut tail = &rest[i..];
            if let Some(t) = tail.strip_prefix("crate::") {
                base = Vec::new();
                tail = t;
            } else {
                base = module.clone();
                // The first `super` of an inline module's code is the file itself.
                let mut skip = depth;
                while let Some(t) = tail.strip_prefix("super::") {
                    if skip > 0 {
                        skip -= 1;
                    } else {
                        base.pop();
                    }
                    tail = t;
                }
            }
            let previous = rest[..i].chars().last();
            rest = &tail[tail.len().min(1)..];
            if previous.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue; // part of a longer name, e.g. `my_crate::`
            }
            for name in names_after(tail) {
                let mut target = base.clone();
                target.push(name);
                // The longest prefix that is a module: `crate::envs::Env` is `envs`.
                while !target.is_empty() && !known.contains(&target) {
                    target.pop();
                }
                found.insert(target);
            }
            found.insert(base);
        }
    }
    found
}

/// The sibling-to-sibling edge an import from `from` to `to` makes, if neither is inside the
/// other: the children of their nearest common ancestor that hold each.
fn sibling_edge(from: &ModPath, to: &ModPath) -> Option<(ModPath, ModPath)> {
    let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
    if common == from.len() || common == to.len() {
        return None;
    }
    Some((from[..=common].to_vec(), to[..=common].to_vec()))
}

/// The sibling import graph of one crate.
fn sibling_graph(root: &Path, files: &[PathBuf]) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    let known: BTreeSet<ModPath> = files.iter().map(|f| module_of(root, f)).collect();
    let mut edges: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    for file in files {
        let module = module_of(root, file);
        edges.entry(module.clone()).or_default();
        let text = std::fs::read_to_string(file).unwrap();
        for target in imports(&module, &text, &known) {
            if let Some((a, b)) = sibling_edge(&module, &target) {
                edges.entry(a).or_default().insert(b);
            }
        }
    }
    edges
}

/// A cycle in `edges`, as its modules in order, if there is one.
fn find_cycle(edges: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Option<Vec<String>> {
    fn visit(
        node: &ModPath,
        edges: &BTreeMap<ModPath, BTreeSet<ModPath>>,
        path: &mut Vec<ModPath>,
        done: &mut BTreeSet<ModPath>,
    ) -> Option<Vec<String>> {
        if done.contains(node) {
            return None;
        }
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut cycle: Vec<String> = path[start..].iter().map(|m| m.join("::")).collect();
            cycle.push(node.join("::"));
            return Some(cycle);
        }
        path.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, edges, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.clone());
        None
    }
    let mut done = BTreeSet::new();
    edges.keys().find_map(|node| visit(node, edges, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_imports_a_sibling_that_imports_it_back() {
    let crates = crates();
    let roots: Vec<&PathBuf> = crates.iter().map(|(root, _)| root).collect();
    assert_eq!(roots, [&src(), &src().join("bin/cinder")], "the library and the cinder app");
    for (root, files) in &crates {
        let edges = sibling_graph(root, files);
        if let Some(cycle) = find_cycle(&edges) {
            panic!("import cycle in {}: {}", root.display(), cycle.join(" → "));
        }
    }
}

#[test]
fn the_cycle_check_finds_cycles_between_siblings_and_across_levels() {
    let known: BTreeSet<ModPath> =
        [vec![], vec!["a".to_string()], vec!["b".into(), "c".into()]].into_iter().collect();
    let a: ModPath = vec!["a".into()];
    let bc: ModPath = vec!["b".into(), "c".into()];
    assert_eq!(
        imports(&bc, "use crate::a::Thing;\nfn f() { super::super::a::g() }", &known),
        [vec![], a.clone()].into_iter().collect()
    );
    assert_eq!(imports(&a, "let s = \"crate::b::c\";", &known), BTreeSet::new(), "a string");
    // A test module's `super` is its own file.
    assert_eq!(imports(&a, "mod tests {\n    use super::*;\n}", &known), [a.clone()].into());
    assert_eq!(sibling_edge(&bc, &a), Some((vec!["b".into()], a.clone())));
    assert_eq!(sibling_edge(&bc, &vec!["b".to_string()]), None, "child to parent");
    let mut edges = BTreeMap::new();
    edges.insert(a.clone(), BTreeSet::from([vec!["b".to_string()]]));
    edges.insert(vec!["b".to_string()], BTreeSet::from([a.clone()]));
    assert_eq!(find_cycle(&edges), Some(vec!["a".into(), "b".into(), "a".into()]));
}

#[test]
fn every_module_file_says_what_it_owns() {
    let mut silent = Vec::new();
    for (_, files) in crates() {
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            if !text.trim_start().starts_with("//!") {
                silent.push(file.strip_prefix(src()).unwrap().display().to_string());
            }
        }
    }
    assert!(silent.is_empty(), "files without a `//!` comment saying what they own: {silent:?}");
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
