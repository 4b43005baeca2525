//! STL loader, binary and ASCII, with a reader of our own.
//!
//! Produced from `.stl` files (3D-printing and CAD exports); consumed by
//! [`super::load`], which validates the result.
//!
//! Why not `stl_io` (0.8): it decides between ASCII and binary by whether
//! the first line starts with `"solid "`, so a valid ASCII file whose first
//! line is a bare `solid` is read as binary and fails, and a binary file
//! whose 80-byte header happens to start with `solid ` is read as ASCII; its
//! ASCII errors carry no line number. Both formats are small enough to read
//! here:
//! - **binary** when the file is exactly `84 + 50 · n` bytes for the count
//!   `n` in bytes 80..84 (little-endian), whatever the header says; a file
//!   that starts with `solid` and does not have that size is ASCII; any
//!   other size is a truncated (or padded) binary file, an error;
//! - **ASCII**: `solid [name]`, then per facet `facet normal nx ny nz`,
//!   `outer loop`, three `vertex x y z`, `endloop`, `endfacet`, and finally
//!   `endsolid [name]`; several solids in one file are joined; keywords in
//!   any case; each error names its line.
//!
//! STL stores every triangle's three corners; identical corners (bit for
//! bit, with −0 taken as +0) are welded into one vertex, so the mesh is
//! connected. The facet normals are not used (exporters often write zeros):
//! [`super::load`] computes smooth, area-weighted vertex normals from the
//! welded mesh. Non-finite coordinates are errors. STL has no materials and
//! no texture coordinates; the corner order is kept (counter-clockwise seen
//! from outside, by the format's right-hand rule).

use std::collections::HashMap;
use std::io::{BufRead, Read, Seek, SeekFrom};
use std::path::Path;

use glam::Vec3;

use super::{check_triangle_limit, io_error, parse_error_at, Model};
use crate::error::{Error, Result};
use crate::geometry::Mesh;

/// The binary header (80 bytes) and triangle count (4 bytes).
const BINARY_HEADER: u64 = 84;
/// One binary triangle: normal and three corners (12 f32), attribute (u16).
const BINARY_TRIANGLE: u64 = 50;

/// Reads an STL file into one welded mesh (not yet validated: [`super::load`]
/// does that, and computes its normals), with no materials.
pub fn load(path: &Path) -> Result<Model> {
    let bytes = super::read_file(path)?;
    from_bytes(path, &bytes)
}

/// Reads STL content held in memory; `path` names it in messages.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Model> {
    let size = bytes.len() as u64;
    let mut reader = std::io::Cursor::new(bytes);
    let mut head = Vec::with_capacity(BINARY_HEADER as usize);
    (&mut reader)
        .take(BINARY_HEADER)
        .read_to_end(&mut head)
        .map_err(|e| io_error(path, e))?;

    let starts_solid = {
        let text = head.trim_ascii_start();
        text.len() >= 5 && text[..5].eq_ignore_ascii_case(b"solid")
    };
    let count = (head.len() == BINARY_HEADER as usize)
        .then(|| u64::from(u32::from_le_bytes([head[80], head[81], head[82], head[83]])));
    let mesh = match count {
        Some(n) if size == BINARY_HEADER + BINARY_TRIANGLE * n => {
            read_binary(path, &mut reader, n as usize)?
        }
        _ if starts_solid => {
            reader
                .seek(SeekFrom::Start(0))
                .map_err(|e| io_error(path, e))?;
            read_ascii(path, reader)?
        }
        Some(n) => {
            let need = BINARY_HEADER + BINARY_TRIANGLE * n;
            let what = if size < need { "truncated" } else { "too long" };
            return Err(Error::parse(
                path,
                format!(
                    "binary STL is {what}: its header announces {n} triangles \
                     ({need} bytes) but the file has {size} bytes"
                ),
            ));
        }
        None => {
            return Err(Error::parse(
                path,
                format!(
                    "not an STL file: {size} bytes is too short for binary STL \
                     and the text does not start with 'solid'"
                ),
            ))
        }
    };
    Ok(Model {
        mesh,
        materials: Vec::new(),
        primitives: Vec::new(),
        warnings: Vec::new(),
    })
}

/// Welds identical corners into shared vertices as triangles arrive.
#[derive(Default)]
struct Welder {
    mesh: Mesh,
    index: HashMap<[u32; 3], u32>,
}

impl Welder {
    fn push(&mut self, corners: [Vec3; 3]) {
        let tri = corners.map(|p| {
            // +0.0 turns −0 into +0, so the two zeros weld.
            let key = (p + Vec3::ZERO).to_array().map(f32::to_bits);
            let next = self.mesh.positions.len() as u32;
            *self.index.entry(key).or_insert_with(|| {
                self.mesh.positions.push(p);
                next
            })
        });
        self.mesh.triangles.push(tri);
    }
}

fn read_binary(path: &Path, reader: &mut impl Read, count: usize) -> Result<Mesh> {
    check_triangle_limit(path, count)?;
    let mut welder = Welder::default();
    welder.mesh.triangles.reserve(count);
    let mut record = [0u8; BINARY_TRIANGLE as usize];
    for t in 0..count {
        // The size was checked, so a short read means the file changed.
        reader
            .read_exact(&mut record)
            .map_err(|e| io_error(path, e))?;
        let f = |k: usize| {
            let b = &record[4 * k..4 * k + 4];
            f32::from_le_bytes([b[0], b[1], b[2], b[3]])
        };
        // Floats 0..3 are the facet normal, which we do not use.
        let corners = [0, 1, 2].map(|c| Vec3::new(f(3 + 3 * c), f(4 + 3 * c), f(5 + 3 * c)));
        if let Some(p) = corners.iter().find(|p| !p.is_finite()) {
            return Err(Error::parse(
                path,
                format!("triangle {t} has a non-finite vertex {p}"),
            ));
        }
        welder.push(corners);
    }
    Ok(welder.mesh)
}

/// Where the ASCII reader is in the grammar.
#[derive(Clone, Copy, PartialEq, Debug)]
enum State {
    /// Before `solid` or after `endsolid`.
    Outside,
    /// Inside a solid, between facets.
    Solid,
    /// After `facet normal …`.
    Facet,
    /// After `outer loop`, with this many vertices read.
    Loop(usize),
    /// After `endloop`.
    EndLoop,
}

fn read_ascii(path: &Path, mut reader: impl BufRead) -> Result<Mesh> {
    let mut welder = Welder::default();
    let mut state = State::Outside;
    let mut corners = [Vec3::ZERO; 3];
    let mut bytes = Vec::new();
    let mut line_no = 0;
    loop {
        bytes.clear();
        if reader
            .read_until(b'\n', &mut bytes)
            .map_err(|e| io_error(path, e))?
            == 0
        {
            break;
        }
        line_no += 1;
        let at = |message: String| parse_error_at(path, line_no, message);
        let line =
            std::str::from_utf8(&bytes).map_err(|_| at("the line is not text".to_string()))?;
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else {
            continue;
        };
        let key = key.to_ascii_lowercase();
        let expect = |wanted: &str| at(format!("expected {wanted}, found '{}'", line.trim()));
        state = match (key.as_str(), state) {
            ("solid", State::Outside) => State::Solid,
            ("endsolid", State::Solid) => State::Outside,
            ("facet", State::Solid) => {
                let normal = words.next().map(str::to_ascii_lowercase);
                if normal.as_deref() != Some("normal") {
                    return Err(expect("'facet normal nx ny nz'"));
                }
                // The normal is not used, but must be well-formed.
                numbers(&mut words).map_err(|m| at(format!("facet normal: {m}")))?;
                State::Facet
            }
            ("outer", State::Facet) => {
                let word = words.next().map(str::to_ascii_lowercase);
                if word.as_deref() != Some("loop") || words.next().is_some() {
                    return Err(expect("'outer loop'"));
                }
                State::Loop(0)
            }
            ("vertex", State::Loop(n)) => {
                if n == 3 {
                    return Err(at("a facet has more than 3 vertices".to_string()));
                }
                let v = numbers(&mut words).map_err(|m| at(format!("vertex: {m}")))?;
                if !v.is_finite() {
                    return Err(at(format!("vertex {v} is not finite")));
                }
                corners[n] = v;
                State::Loop(n + 1)
            }
            ("endloop", State::Loop(n)) => {
                if n != 3 {
                    return Err(at(format!("a facet needs 3 vertices, this one has {n}")));
                }
                State::EndLoop
            }
            ("endfacet", State::EndLoop) => {
                welder.push(corners);
                check_triangle_limit(path, welder.mesh.triangles.len())?;
                State::Solid
            }
            (_, state) => {
                let wanted = match state {
                    State::Outside => "'solid'",
                    State::Solid => "'facet' or 'endsolid'",
                    State::Facet => "'outer loop'",
                    State::Loop(_) => "'vertex' or 'endloop'",
                    State::EndLoop => "'endfacet'",
                };
                return Err(expect(wanted));
            }
        };
    }
    if state != State::Outside {
        return Err(Error::parse(
            path,
            format!("the file ends inside a solid at line {line_no} (truncated? no 'endsolid')"),
        ));
    }
    Ok(welder.mesh)
}

/// Exactly three numbers, the rest of a `vertex` or `facet normal` line.
fn numbers<'a>(words: &mut impl Iterator<Item = &'a str>) -> std::result::Result<Vec3, String> {
    let mut v = [0.0f32; 3];
    for (k, slot) in v.iter_mut().enumerate() {
        let word = words
            .next()
            .ok_or_else(|| format!("expected 3 numbers, found {k}"))?;
        *slot = word
            .parse()
            .map_err(|_| format!("'{word}' is not a number"))?;
    }
    if words.next().is_some() {
        return Err("expected 3 numbers, found more".to_string());
    }
    Ok(Vec3::from_array(v))
}
