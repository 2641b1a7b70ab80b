//! The module layout of the core and of validation has no import circle: no module uses
//! one that uses it back, directly or through others (docs/ARCHITECTURE.md). A module
//! uses another where its code (not its comments) names `crate::<module>` or an item the
//! crate root re-exports from it (`crate::Workspace` is `workspace`'s).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let end = s.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(s.len());
    &s[..end]
}

/// `crate::a::{b, c}` and `crate::a` references of the code of one file, as the first
/// segment after `crate::` and, inside braces right after `crate::{`, each segment.
fn references(code: &str) -> Vec<String> {
    let mut out = vec![];
    for line in code.lines().map(str::trim).filter(|l| !l.starts_with("//")) {
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            if let Some(inner) = rest.strip_prefix('{') {
                let close = inner.find('}').unwrap_or(inner.len());
                out.extend(inner[..close].split(',').map(|s| ident(s.trim()).to_string()));
            } else {
                out.push(ident(rest).to_string());
            }
        }
    }
    out
}

/// Module → item names the crate root re-exports from it (`pub use m::{A, B};`).
fn reexports(lib: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let flat = lib.replace('\n', " ");
    for stmt in flat.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else { continue };
        let Some((module, items)) = rest.split_once("::") else { continue };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',').map(|s| ident(s.trim())).filter(|s| !s.is_empty()) {
            out.insert(item.to_string(), module.trim().to_string());
        }
    }
    out
}

/// The use graph of the modules of the crate whose sources are in `dir` (one file a
/// module; the root `lib.rs` is left out: it declares every module).
fn graph(dir: &Path) -> Graph {
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let exports = reexports(&read(&dir.join("lib.rs")));
    let mut modules = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if path.extension().is_some_and(|e| e == "rs") && name != "lib" {
            modules.insert(name, read(&path));
        }
    }
    let mut g = Graph::new();
    for (name, code) in &modules {
        let uses = references(code)
            .into_iter()
            .filter_map(|r| if modules.contains_key(&r) { Some(r) } else { exports.get(&r).cloned() })
            .filter(|m| m != name)
            .collect();
        g.insert(name.clone(), uses);
    }
    g
}

/// A circle of `g` as the modules along it, if there is one.
fn circle(g: &Graph) -> Option<Vec<String>> {
    fn visit(g: &Graph, m: &str, path: &mut Vec<String>, done: &mut BTreeSet<String>) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == m) {
            let mut c = path[i..].to_vec();
            c.push(m.to_string());
            return Some(c);
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for next in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(g, next, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    g.keys().find_map(|m| visit(g, m, &mut vec![], &mut done))
}

fn check(dir: &str, expected_edge: (&str, &str)) {
    let g = graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join(dir));
    // The scan sees the uses it should (a scan that finds nothing proves nothing).
    assert!(
        g[expected_edge.0].contains(expected_edge.1),
        "{dir}: {} does not use {}: {g:?}",
        expected_edge.0,
        expected_edge.1
    );
    if let Some(c) = circle(&g) {
        panic!("{dir}: import circle {}", c.join(" → "));
    }
}

#[test]
fn the_core_has_no_import_circle() {
    check("crates/mbd/src", ("eval", "model"));
}

#[test]
fn validation_has_no_import_circle() {
    check("validation/src", ("checks", "runs"));
}

/// Negative control: the detector finds a circle through three modules, and the scan
/// reads a re-exported name as its module's.
#[test]
fn a_circle_is_found() {
    let mut g = Graph::new();
    for (a, b) in [("a", "b"), ("b", "c"), ("c", "a"), ("d", "a")] {
        g.entry(a.into()).or_default().insert(b.into());
    }
    let c = circle(&g).expect("a circle");
    assert_eq!(c.first(), c.last());
    assert_eq!(c.len(), 4, "{c:?}");
    g.get_mut("c").unwrap().clear();
    assert!(circle(&g).is_none());
    let refs = references("use crate::model::{Model, Term};\nuse crate::{eval, Workspace};\n// crate::ignored");
    assert_eq!(refs, ["model", "eval", "Workspace"]);
    assert_eq!(reexports("pub use workspace::Workspace;\npub use law::{Law,\n LawEval};")["LawEval"], "law");
}
