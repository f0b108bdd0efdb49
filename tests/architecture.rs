//! The claims of docs/ARCHITECTURE.md about the code's shape, checked on the sources: no
//! import cycle between the files (modules) of any crate, and no crate that points back up
//! the pipeline.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates of the workspace, in pipeline order (each may use only those before it).
const CRATES: [(&str, &str); 6] = [
    ("isoscatter-core", "isoscatter_core"),
    ("isoscatter-mesh", "isoscatter_mesh"),
    ("isoscatter-interp", "isoscatter_interp"),
    ("isoscatter-contour", "isoscatter_contour"),
    (".", "isoscatter"),
    ("isoscatter-cli", "isoscatter_cli"),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path below its crate's `src` (`a/b.rs` and `a/b/mod.rs` are `[a, b]`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut m: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        m.pop();
    }
    m
}

/// The code of a file without comments and without its unit-test module.
fn code(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(k) => &text[..k],
        None => &text[..],
    };
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths `crate::a::b…` and `super::a…` a file names, as module paths of its crate.
fn referenced_paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for kw in ["crate::", "super::"] {
        let mut rest = code;
        while let Some(k) = rest.find(kw) {
            let before = rest[..k].chars().next_back();
            let tail = &rest[k + kw.len()..];
            rest = tail;
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let path: Vec<String> = tail
                .split("::")
                .map(|s| {
                    s.chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect::<String>()
                })
                .take_while(|s| !s.is_empty())
                .collect();
            let mut base: Vec<String> = if kw == "crate::" {
                Vec::new()
            } else {
                module[..module.len().saturating_sub(1)].to_vec()
            };
            base.extend(path);
            out.push(base);
        }
    }
    out
}

/// The module-level dependency graph of one crate: file → files it names (not counting a
/// file's own ancestors, whose `mod.rs` only declares and re-exports it).
fn graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_of(src, f), f.clone()))
        .collect();
    let mut g = BTreeMap::new();
    for (m, f) in &modules {
        let mut deps = BTreeSet::new();
        for p in referenced_paths(&code(f), m) {
            let target = (0..=p.len())
                .rev()
                .map(|i| p[..i].to_vec())
                .find(|c| modules.contains_key(c));
            if let Some(t) = target {
                if !m.starts_with(&t) {
                    deps.insert(t);
                }
            }
        }
        g.insert(m.clone(), deps);
    }
    g
}

/// A cycle of `g`, if any (depth-first search with an explicit path).
fn find_cycle(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    #[derive(Clone, Copy, PartialEq)]
    enum State {
        Open,
        Done,
    }
    fn visit(
        v: &Vec<String>,
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, State>,
        path: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(v.clone(), State::Open);
        path.push(v.clone());
        for w in &g[v] {
            match state.get(w) {
                Some(State::Open) => {
                    let k = path.iter().position(|p| p == w).unwrap();
                    return Some(path[k..].to_vec());
                }
                Some(State::Done) => {}
                None => {
                    if let Some(c) = visit(w, g, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(v.clone(), State::Done);
        None
    }
    let mut state = BTreeMap::new();
    for v in g.keys() {
        if !state.contains_key(v) {
            if let Some(c) = visit(v, g, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn no_import_cycle_between_files() {
    for (dir, _) in CRATES {
        let g = graph(&root().join(dir).join("src"));
        assert!(g.len() > 5, "{dir}: the walk found the files");
        if let Some(c) = find_cycle(&g) {
            let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
            panic!("{dir}: import cycle {}", names.join(" -> "));
        }
    }
}

#[test]
fn the_cycle_check_sees_a_cycle() {
    let m = |s: &str| vec![s.to_string()];
    let code_a = "use crate::b::Thing;";
    let code_b = "fn f() { crate::a::g() }";
    let mut g = BTreeMap::new();
    let first = |code: &str, me: &str| -> BTreeSet<Vec<String>> {
        referenced_paths(code, &m(me))
            .into_iter()
            .map(|p| p[..1].to_vec())
            .collect()
    };
    g.insert(m("a"), first(code_a, "a"));
    g.insert(m("b"), first(code_b, "b"));
    let c = find_cycle(&g).expect("a -> b -> a");
    assert_eq!(c.len(), 2);
    g.insert(m("b"), BTreeSet::new());
    assert_eq!(find_cycle(&g), None);
}

#[test]
fn no_crate_points_back_up_the_pipeline() {
    for (k, (dir, _)) in CRATES.iter().enumerate() {
        let mut files = Vec::new();
        rust_files(&root().join(dir).join("src"), &mut files);
        for f in files {
            let c = code(&f);
            for (later, name) in &CRATES[k + 1..] {
                assert!(
                    !c.contains(&format!("{name}::")),
                    "{} names {name} (of {later}), a later stage",
                    f.display()
                );
            }
        }
    }
}
