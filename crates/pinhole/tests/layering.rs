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

/// The first path segment of each item of a use-group's body (`a::b,
/// c::{d, e}, f` gives a, c, f): commas split items only outside nested
/// braces.
fn group_heads(body: &str) -> Vec<String> {
    let (mut heads, mut depth, mut item) = (Vec::new(), 0, String::new());
    for ch in body.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                heads.push(word(item.trim()));
                item.clear();
                continue;
            }
            _ => {}
        }
        item.push(ch);
    }
    heads.push(word(item.trim()));
    heads.into_iter().filter(|w| !w.is_empty()).collect()
}

/// The identifier at the start of `s`.
fn word(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The body of the brace group `rest` starts just after (up to its
/// matching `}`).
fn group_body(rest: &str) -> &str {
    let mut depth = 1;
    for (i, ch) in rest.char_indices() {
        match ch {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return &rest[..i];
                }
            }
            _ => {}
        }
    }
    rest
}

/// The top-level modules `text` names after `root::` (`crate::scene::x`,
/// `crate::{scene, shade::{y, z}}`); `aliases` maps a name the crate root
/// re-exports (`crate::RenderOptions`) to the module it comes from.
fn uses(text: &str, root: &str, aliases: &BTreeMap<String, String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let needle = format!("{root}::");
    for (i, _) in text.match_indices(&needle) {
        // Not the tail of a longer path (`foo_crate::`).
        let before = text[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &text[i + needle.len()..];
        let heads = match rest.strip_prefix('{') {
            Some(group) => group_heads(group_body(group)),
            None => vec![word(rest)],
        };
        for h in heads.into_iter().filter(|h| !h.is_empty()) {
            out.insert(aliases.get(&h).cloned().unwrap_or(h));
        }
    }
    out
}

/// The names `lib.rs` re-exports at the crate root, each with the module
/// it comes from (`pub use render::{render, Frame}` gives render → render,
/// Frame → render).
fn root_aliases(lib: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for line in code(lib).lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let module = word(rest);
        let after = &rest[module.len()..];
        let names: Vec<String> = match after.find('{') {
            Some(b) => group_body(&after[b + 1..])
                .split(',')
                .map(|n| {
                    let n = n.trim();
                    // `load_scene as load` is re-exported as `load`.
                    n.rsplit(" as ").next().unwrap_or(n).trim().to_string()
                })
                .filter(|n| !n.is_empty())
                .collect(),
            None => vec![after
                .rsplit("::")
                .next()
                .unwrap_or("")
                .trim_end_matches(';')
                .rsplit(" as ")
                .next()
                .unwrap_or("")
                .trim()
                .to_string()],
        };
        for n in names {
            // A name that is also a module (`render`) stays that module.
            if n != module {
                out.insert(n, module.clone());
            }
        }
    }
    out
}

/// `super::` chains that climb out of a file's top-level module: a file
/// `depth` folders below `src/` whose code says `super::super::x` reaches
/// the crate root when the chain is as long as its depth (a `mod.rs`
/// counts one less). Returns the modules such chains name.
fn super_uses(text: &str, depth: usize) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    if depth == 0 {
        return out;
    }
    let chain = "super::".repeat(depth);
    for (i, _) in text.match_indices(&chain) {
        let rest = &text[i + chain.len()..];
        if rest.starts_with("super::") {
            continue;
        }
        match rest.strip_prefix('{') {
            Some(group) => out.extend(group_heads(group_body(group))),
            None => {
                let w = word(rest);
                if !w.is_empty() {
                    out.insert(w);
                }
            }
        }
    }
    out
}

#[test]
fn each_library_module_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let aliases = root_aliases(&src.join("lib.rs"));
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
        // How many `super::` reach the crate root from this file.
        let folders = rel.components().count() - 1;
        let is_mod = rel.file_name().is_some_and(|f| f == "mod.rs");
        let climb = if is_mod { folders } else { folders + 1 };
        let text = code(&path);
        let mut used_all = uses(&text, "crate", &aliases);
        used_all.extend(super_uses(&text, climb));
        for used in used_all {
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
    let text = code_of(
        "use crate::{error::Result, scene::{a, b}, raster::FrameBuffer};\n// crate::trace\nlet x = crate::render::render;\nlet o = crate::RenderOptions::default();",
    );
    let aliases: BTreeMap<String, String> =
        [("RenderOptions".to_string(), "render".to_string())].into();
    let found = uses(&text, "crate", &aliases);
    assert_eq!(
        found,
        ["error", "scene", "raster", "render"]
            .map(String::from)
            .into_iter()
            .collect()
    );
    // A file two folders down (`scene/file/x.rs`) reaches the root with
    // three `super::`.
    let up = code_of("use super::super::super::trace::Ray;\nuse super::super::Scene;");
    assert_eq!(
        super_uses(&up, 3),
        ["trace".to_string()].into_iter().collect()
    );
    // The crate root's re-exports map to their modules.
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs");
    let root = root_aliases(&lib);
    assert_eq!(
        root.get("RenderOptions").map(String::as_str),
        Some("render")
    );
    assert_eq!(root.get("FrameBuffer").map(String::as_str), Some("frame"));
    assert_eq!(root.get("load").map(String::as_str), Some("scene"));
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
        let used = uses(&code(&path), "crate", &BTreeMap::new());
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
