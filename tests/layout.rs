//! The module layout of every crate has no import circle: no module uses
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

/// The use graph of the top-level modules of the crate whose sources are in `dir`: a
/// file `m.rs` is module `m`, and every file under a folder `m/` belongs to module `m`
/// (the root `lib.rs` and `main.rs` are left out: they declare every module).
fn graph(dir: &Path) -> Graph {
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let lib = dir.join("lib.rs");
    let exports = if lib.exists() { reexports(&read(&lib)) } else { BTreeMap::new() };
    let mut modules: BTreeMap<String, String> = BTreeMap::new();
    fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut all = vec![];
    files(dir, &mut all);
    for path in all {
        let rel = path.strip_prefix(dir).unwrap();
        let top = rel.components().next().unwrap().as_os_str().to_string_lossy().to_string();
        let name = top.trim_end_matches(".rs").to_string();
        if rel.components().count() == 1 && (name == "lib" || name == "main") {
            continue;
        }
        modules.entry(name).or_default().push_str(&read(&path));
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

/// Every crate of the workspace (and the Python extension), each with one use its
/// scan must see; a crate added without a row here fails the first assertion.
#[test]
fn no_crate_has_an_import_circle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rows = [
        ("crates/case/src", ("", "")),
        ("crates/cli/src", ("commands", "args")),
        ("crates/figures/src", ("study", "render")),
        ("crates/fmu/src", ("ffi", "instance")),
        ("crates/io/src", ("", "")),
        ("crates/jit/src", ("", "")),
        ("crates/linear/src", ("equivalent", "")),
        ("crates/mbd/src", ("eval", "model")),
        ("crates/optimize/src", ("nsga2", "pareto")),
        ("crates/ride/src", ("spectral", "run")),
        ("crates/roads/src", ("iso8608", "")),
        ("crates/solvers/src", ("rk4", "")),
        ("crates/study/src", ("run", "spec")),
        ("crates/testkit/src", ("", "")),
        ("crates/vehicles/src", ("assembly", "spec")),
        ("validation/src", ("checks", "runs")),
        ("python/src", ("", "")),
    ];
    let mut listed: Vec<String> = rows.iter().map(|r| r.0.to_string()).collect();
    listed.sort();
    let mut present: Vec<String> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| format!("crates/{}/src", e.unwrap().file_name().to_string_lossy()))
        .chain(["validation/src".to_string(), "python/src".to_string()])
        .collect();
    present.sort();
    assert_eq!(listed, present, "every crate has a row");
    for (dir, edge) in rows {
        let g = graph(&root.join(dir));
        if !edge.0.is_empty() && !edge.1.is_empty() {
            assert!(g[edge.0].contains(edge.1), "{dir}: {} does not use {}: {g:?}", edge.0, edge.1);
        }
        if let Some(c) = circle(&g) {
            panic!("{dir}: import circle {}", c.join(" → "));
        }
    }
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

/// Analysis is not a check: the ride metrics and the figures are built without the
/// validation crate (the linearisation is `jounce-linear`'s, the force balance of a
/// trace `jounce-solvers`'), in their dependencies and dev-dependencies alike. The
/// negative control: the CLI, which runs `jounce validate`, does name it.
#[test]
fn ride_and_figures_do_not_depend_on_validation() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let names = |krate: &str| {
        let text = std::fs::read_to_string(root.join(krate).join("Cargo.toml")).unwrap();
        text.lines().any(|l| l.trim_start().starts_with("jounce-validation"))
    };
    assert!(!names("crates/ride") && !names("crates/figures") && !names("crates/linear"));
    assert!(names("crates/cli"));
}
