//! The shape of the house: the library's top-level modules form layers,
//! lowest first, and a module uses only the modules before it; the two
//! renderers never use each other; the CLI's modules import each other in
//! no cycle. Reads the source files, so the shape cannot decay unseen.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's layers, lowest first; modules in one layer may not use
/// each other (`raster` and `trace`).
const LAYERS: [&[&str]; 11] = [
    &["error"],
    &["math"],
    &["color"],
    &["geometry"],
    &["camera"],
    &["scene"],
    &["shade"],
    &["frame"],
    &["raster", "trace"],
    &["output"],
    &["render"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}

/// The top-level module a source file belongs to: its first path
/// component, `.rs` dropped (`scene/file/mod.rs` → `scene`).
fn top_module(rel: &Path) -> String {
    rel.components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches(".rs")
        .to_string()
}

/// The code of a file without its comments (doc links name modules the
/// code does not use).
fn code(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules `text` names after `root::` (`crate::scene::x`,
/// `crate::{scene, shade::y}`).
fn uses(text: &str, root: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let word = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let needle = format!("{root}::");
    for (i, _) in text.match_indices(&needle) {
        // Not the tail of a longer path (`foo_crate::`).
        let before = text[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &text[i + needle.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let w = word(item.trim());
                if !w.is_empty() {
                    out.insert(w);
                }
            }
        } else {
            let w = word(rest);
            if !w.is_empty() {
                out.insert(w);
            }
        }
    }
    out
}

#[test]
fn each_library_module_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut wrong = Vec::new();
    let mut seen = BTreeSet::new();
    for path in sources(&src) {
        let rel = path.strip_prefix(&src).unwrap();
        let top = top_module(rel);
        if top == "lib" {
            continue;
        }
        let own = layer_of(&top).unwrap_or_else(|| panic!("{top}: a module in no layer"));
        seen.insert(top.clone());
        for used in uses(&code(&path), "crate") {
            if used == top {
                continue;
            }
            match layer_of(&used) {
                Some(l) if l < own => {}
                Some(_) => wrong.push(format!("{}: {top} uses {used}", rel.display())),
                // Not a module (a macro, `crate::Result`).
                None => {}
            }
        }
    }
    // Every layer exists, so a renamed module cannot slip out of the rules.
    for m in LAYERS.iter().flat_map(|l| l.iter()) {
        assert!(seen.contains(*m), "no module {m}");
    }
    assert!(
        wrong.is_empty(),
        "uses against the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_checker_sees_a_use_against_the_layers() {
    // The checker itself: a group import, a path, a comment that is no use.
    let text = code_of("use crate::{error::Result, raster::FrameBuffer};\n// crate::trace\nlet x = crate::render::render;");
    let found = uses(&text, "crate");
    assert_eq!(
        found,
        ["error", "raster", "render"]
            .map(String::from)
            .into_iter()
            .collect()
    );
}

/// `code` for text rather than a file.
fn code_of(text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("pinhole-layering-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("x.rs");
    std::fs::write(&p, text).unwrap();
    code(&p)
}

#[test]
fn the_cli_modules_import_each_other_in_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../pinhole-cli/src");
    // The graph between the CLI's top-level modules (main excluded: it
    // uses every command).
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for path in sources(&src) {
        let rel = path.strip_prefix(&src).unwrap();
        let top = top_module(rel);
        if top == "main" {
            continue;
        }
        let used = uses(&code(&path), "crate");
        graph
            .entry(top.clone())
            .or_default()
            .extend(used.into_iter().filter(|u| *u != top));
    }
    assert!(graph.len() >= 5, "the CLI's modules: {:?}", graph.keys());
    // Depth-first search for a back edge.
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match state.get(n) {
            Some(1) => {
                path.push(n.to_string());
                return Some(path.clone());
            }
            Some(_) => return None,
            None => {}
        }
        state.insert(n.to_string(), 1);
        path.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            if graph.contains_key(m) {
                if let Some(c) = visit(m, graph, state, path) {
                    return Some(c);
                }
            }
        }
        path.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if let Some(cycle) = visit(n, &graph, &mut state, &mut Vec::new()) {
            panic!(
                "the CLI's modules import in a cycle: {}",
                cycle.join(" -> ")
            );
        }
    }
}
