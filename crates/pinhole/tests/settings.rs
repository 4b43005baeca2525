//! The settings table is the one source of every render setting: the
//! README's flag table and `docs/SCENE-FORMAT.md`'s `[render]` table are
//! its Markdown, and a scene file's `[render]` keys reach exactly its
//! settings with the same values as the other front ends.

use std::path::Path;

use pinhole::render::settings::{file_settings, markdown_table, Kind, Naming, Value, SETTINGS};
use pinhole::render::RenderOptions;
use pinhole::scene::file;

/// The block between `<!-- settings-table:TAG -->` and the next
/// `<!-- /settings-table -->` in a file of the repository.
fn block(file: &str, tag: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let open = format!("<!-- settings-table:{tag} -->\n");
    let start = text
        .find(&open)
        .unwrap_or_else(|| panic!("{file}: no {open}"))
        + open.len();
    let end = start + text[start..].find("<!-- /settings-table -->").unwrap();
    text[start..end].to_string()
}

#[test]
fn the_docs_tables_are_the_settings_table() {
    assert_eq!(
        block("README.md", "flag"),
        markdown_table(Naming::Flag),
        "README.md: regenerate with `pinhole settings`"
    );
    assert_eq!(
        block("docs/SCENE-FORMAT.md", "key"),
        markdown_table(Naming::Key),
        "docs/SCENE-FORMAT.md: regenerate with `pinhole settings --names key`"
    );
}

/// A value of each setting other than its default, as scene-file TOML and
/// as the table's value.
fn other_value(kind: &Kind, default: &str) -> (String, Value) {
    match kind {
        Kind::Choice(_) => {
            let w = kind.words().into_iter().find(|w| *w != default).unwrap();
            (format!("\"{w}\""), Value::Text(w.into()))
        }
        Kind::Switch => {
            let on = default != "on";
            (on.to_string(), Value::Bool(on))
        }
        Kind::Count { min, .. } => ((min + 1).to_string(), Value::Int(*min as i64 + 1)),
        Kind::Number { min, .. } => ((min + 2.5).to_string(), Value::Real(*min as f64 + 2.5)),
        Kind::AutoCount { min, .. } => (min.to_string(), Value::Int(*min as i64)),
        Kind::Rect { .. } => ("[1, 2, 3, 4]".into(), Value::List(vec![1.0, 2.0, 3.0, 4.0])),
        Kind::Text => ("\"checker\"".into(), Value::Text("checker".into())),
    }
}

#[test]
fn every_setting_is_a_render_key_that_sets_what_the_table_sets() {
    for s in SETTINGS {
        let (toml, value) = other_value(&s.kind, s.default);
        let text = format!("[render]\n{} = {toml}\n", s.name);
        let f = file::parse(&text, Path::new("t.toml")).unwrap();
        let entries = file_settings(&f.render).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        assert_eq!(entries.len(), 1);
        assert_eq!(entries[0].0.name, s.name);
        let (mut by_file, mut by_table) = (RenderOptions::default(), RenderOptions::default());
        entries[0].0.apply(&mut by_file, &entries[0].1).unwrap();
        by_table.set(s.name, &value).unwrap();
        assert_eq!(by_file, by_table, "{}", s.name);
        assert_ne!(
            by_file,
            RenderOptions::default(),
            "{}: the value changed nothing",
            s.name
        );
    }
}

#[test]
fn a_refused_render_value_is_an_error_at_its_place_saying_what_is_accepted() {
    for s in SETTINGS.iter().filter(|s| !matches!(s.kind, Kind::Text)) {
        let text = format!("[render]\n{} = \"zzz\"\n", s.name);
        let f = file::parse(&text, Path::new("t.toml")).unwrap();
        let e = file_settings(&f.render).unwrap_err().to_string();
        let col = s.name.len() + 4;
        assert!(
            e.starts_with(&format!("t.toml:2:{col}: {}: ", s.name)),
            "{e}"
        );
        assert!(e.contains(&s.kind.describe()), "{e}");
    }
}
