//! Scene description files (`.toml`): cameras, lights, materials, meshes
//! (model files or procedural shapes) on a tree of nodes with the notes'
//! modelling transforms, analytic spheres and planes, and render settings.
//! The format is documented, key by key, in `docs/SCENE-FORMAT.md`.
//!
//! Produced from text (a file, or the built-in scene [`DEFAULT_SCENE`]
//! compiled into the library); consumed by the CLI (`pinhole render
//! scene.toml`), which takes the file's camera and settings as defaults its
//! flags override, and by `scene::default::scene`.
//!
//! Parsing is serde over the `toml` crate with every structure closed
//! (`deny_unknown_fields`): an unknown key is an error that names it and the
//! keys allowed there. Values the types cannot check (ranges, references to
//! materials and meshes, files) are checked after deserialization at the
//! value's span. Every error is [`Error::ParseAt`]: the file, the 1-based
//! line and column (in characters), and one line of text.
//!
//! A node's `transform` is a list of operations applied to the node's
//! geometry in the order written: `[A, B, C]` is the matrix `C · B · A`
//! (column vectors, so `A` acts first). Nodes nest (`children`), so the
//! world transform of a node is its ancestors' transforms times its own,
//! root first.
//!
//! This file holds the API ([`SceneFile`], [`load`], [`parse`]) and the
//! parse context that turns spans into errors. The rest, in the order the
//! data flows: `values` (self-checking value types), `schema` (the `Raw*`
//! tables), `transform` (the operations and their matrix), `build` (the
//! raw tables to a [`Scene`]: meshes, nodes, spheres, planes) with its
//! helpers `material`, `light` and `camera`, and `render` (the `[render]`
//! table and its [`Settings`]).

use std::ops::Range;
use std::path::{Path, PathBuf};

mod build;
mod camera;
mod light;
mod material;
mod render;
mod schema;
mod transform;
mod values;

pub use camera::FileCamera;
pub use render::{RawValue, RenderEntry, RenderTable};

use crate::error::{Error, Result};
use crate::scene::Scene;
use build::Builder;
use schema::RawFile;

/// The built-in scene, as a scene file (`pinhole scene --print-default`).
pub const DEFAULT_SCENE: &str = include_str!("../default.toml");

/// The name the built-in scene's messages give as its file.
pub const DEFAULT_SCENE_NAME: &str = "<built-in scene>";

/// The most triangles all mesh instances of a file may add up to (an
/// instance counts its mesh again): the loaders' limit, since the renderers
/// flatten instances into world-space arrays.
pub const MAX_TRIANGLES: usize = crate::scene::load::MAX_TRIANGLES;

/// A parsed scene file: the scene, its cameras and its render settings.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The scene graph, lights, ambient and background.
    pub scene: Scene,
    /// The cameras, in file order.
    pub cameras: Vec<FileCamera>,
    /// The index in `cameras` of the active camera (`active_camera`, else
    /// the first); `None` when the file has no camera.
    pub active_camera: Option<usize>,
    /// The `[render]` table, for the settings table to check and apply.
    pub render: RenderTable,
    /// The file's path, as its errors name it.
    pub path: std::path::PathBuf,
    /// Problems that did not stop the load (from model files), one sentence
    /// each, for the caller to show.
    pub warnings: Vec<String>,
}

impl SceneFile {
    /// The active camera, if the file has one.
    pub fn camera(&self) -> Option<&FileCamera> {
        self.active_camera.map(|i| &self.cameras[i])
    }
}

/// Reads and parses a scene file; relative paths inside it (model files,
/// textures) are relative to the file's folder.
pub fn load(path: &Path) -> Result<SceneFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Parses scene-file text; `file` names it in errors and its folder is
/// where relative paths start.
pub fn parse(text: &str, file: &Path) -> Result<SceneFile> {
    let ctx = Ctx {
        file,
        text,
        dir: file.parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    if let Some((at, message)) = nesting_error(text) {
        return Err(ctx.err(at..at, message));
    }
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        ctx.err(span, e.message().trim_end().replace('\n', "; "))
    })?;
    Builder::new(&ctx).build(raw)
}

/// The deepest a scene file's values may nest (arrays and inline tables
/// in one another, or the parts of one dotted key): far beyond what a
/// scene needs, and checked before the TOML parser, whose deserializer
/// recurses, sees the text.
pub const MAX_NESTING: usize = 64;

/// Where and why the text nests deeper than [`MAX_NESTING`]: brackets and
/// braces outside strings and comments, and the dots of a line outside
/// strings that are not a number's decimal point.
fn nesting_error(text: &str) -> Option<(usize, String)> {
    let b = text.as_bytes();
    let (mut depth, mut dots, mut i) = (0usize, 0usize, 0usize);
    while i < b.len() {
        match b[i] {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'\n' => dots = 0,
            q @ (b'"' | b'\'') => {
                let triple = b[i..].starts_with(if q == b'"' { b"\"\"\"" } else { b"'''" });
                i += if triple { 3 } else { 1 };
                while i < b.len() {
                    if q == b'"' && b[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if b[i] == q && (!triple || b[i..].starts_with(&[q, q, q])) {
                        i += if triple { 3 } else { 1 };
                        break;
                    }
                    if b[i] == b'\n' && !triple {
                        break;
                    }
                    i += 1;
                }
                continue;
            }
            b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some((
                        i,
                        format!("values nest deeper than the limit of {MAX_NESTING}"),
                    ));
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            b'.' => {
                let digit = |j: Option<&u8>| j.is_some_and(u8::is_ascii_digit);
                if !(i > 0 && digit(b.get(i - 1)) && digit(b.get(i + 1))) {
                    dots += 1;
                    if dots > MAX_NESTING {
                        return Some((
                            i,
                            format!("a dotted key nests deeper than the limit of {MAX_NESTING}"),
                        ));
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// The built-in scene file, parsed.
pub fn default_scene_file() -> SceneFile {
    parse(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME))
        .expect("the built-in scene file parses (tested)")
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

pub(super) struct Ctx<'a> {
    file: &'a Path,
    text: &'a str,
    dir: PathBuf,
}

impl Ctx<'_> {
    pub(super) fn err(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        let (line, column) = line_column(self.text, span.start);
        Error::ParseAt {
            file: self.file.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }

    /// A library error (an invalid parameter, a bad file) as a parse error
    /// at `span`, prefixed with what was being built.
    pub(super) fn wrap(&self, span: Range<usize>, what: &str, e: Error) -> Error {
        self.err(span, format!("{what}: {e}"))
    }

    pub(super) fn path(&self, relative: &str) -> PathBuf {
        let p = Path::new(relative);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }
}

/// `'a', 'b'` for the names, or `none`: the known names a message lists.
pub(super) fn list<'s>(names: impl Iterator<Item = &'s str>) -> String {
    let v: Vec<_> = names.map(|n| format!("'{n}'")).collect();
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_lines_and_characters_from_one() {
        let text = "ab\né€x\n\ny";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 2), (1, 3));
        assert_eq!(line_column(text, 3), (2, 1));
        // 'x' follows two multi-byte characters: byte 3 + 2 + 3.
        assert_eq!(line_column(text, 8), (2, 3));
        // Inside a character: its start. Past the end: the end.
        assert_eq!(line_column(text, 4), (2, 1));
        assert_eq!(line_column(text, 99), (4, 2));
    }
}
