//! Stanford PLY loader: ASCII, binary little-endian and binary big-endian.
//!
//! Produced from `.ply` files (range scans such as the Stanford bunny,
//! dragon and armadillo); consumed by [`super::load`], which validates the
//! result. The header and the payload are read by `ply-rs-bw`, which returns
//! errors (never panics) on truncated or garbled input and caps what it
//! preallocates from header counts; we read each element into a small typed
//! row instead of its generic map of properties.
//!
//! What is read:
//! - `vertex`: `x y z` (any numeric type; double is narrowed to f32),
//!   optional `nx ny nz`, optional texture coordinates named `u v`, `s t`,
//!   `texture_u texture_v` or `texture_s texture_t` (kept with `v = 0` at
//!   the bottom of the image, as MeshLab writes them); other properties
//!   (confidence, intensity, colour) are skipped;
//! - `face`: the list `vertex_indices` (or `vertex_index`) with any integer
//!   count and index types; polygons are split into fans around their first
//!   vertex; faces with fewer than three vertices are skipped with a
//!   warning; other face properties are skipped;
//! - any other element is read past and ignored.
//!
//! Errors name the file, and for ASCII files the line: truncated data, a
//! field that is not a number, a negative or out-of-range index, a
//! non-finite coordinate, a missing `vertex` element or `x y z` property.
//! Binary files have no lines; their errors name the element and its number.
//!
//! Limits, before any payload is read: every element's count times the
//! fewest bytes one of its rows can take (binary: its scalars and list
//! counts; ASCII: one character and a separator per property) must fit in
//! what follows the header, and the vertex and face counts must be within
//! [`super::MAX_VERTICES`] and [`super::MAX_TRIANGLES`]; so a header
//! claiming 4·10⁹ vertices is refused without allocating for them.
//!
//! Liberal, each with one warning per file:
//! - a header line that is none of PLY's statements (free text some tools
//!   write without `comment`) is skipped;
//! - in an ASCII file, a face list whose counts or indices do not fit the
//!   types the header declares (a count over 255 in a `uchar`, an index
//!   written `3.0`) is read again with wide types; float index types are
//!   read when every index is a whole number;
//! - a file without faces (a point cloud) is its vertices as points
//!   ([`Model::primitives`]), with their colours (`red green blue`, bytes
//!   or 0..1 floats, taken as sRGB) where it has them.

use std::io::ErrorKind;
use std::path::Path;

use glam::{Vec2, Vec3};
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::{check_triangle_limit, io_error, parse_error_at, Model};
use crate::error::{Error, Result};
use crate::geometry::Mesh;

/// The property names of texture coordinates, in order of preference.
const UV_NAMES: [(&str, &str); 4] = [
    ("u", "v"),
    ("s", "t"),
    ("texture_u", "texture_v"),
    ("texture_s", "texture_t"),
];

/// The names of the face list of vertex indices.
const INDEX_NAMES: [&str; 2] = ["vertex_indices", "vertex_index"];

/// Reads a PLY file into one mesh (not yet validated: [`super::load`] does
/// that) with no materials.
pub fn load(path: &Path) -> Result<Model> {
    let bytes = super::read_file(path)?;
    from_bytes(path, &bytes)
}

/// Reads PLY content held in memory; `path` names it in messages.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Model> {
    let mut warnings = Vec::new();
    let filtered = filter_header(path, bytes, &mut warnings);
    let bytes = filtered.as_deref().unwrap_or(bytes);
    let mut model = match read(path, bytes, false) {
        Err(e @ Error::Parse { .. }) if bytes_are_ascii_ply(bytes) => {
            // Read the faces again with wide list types; keep the first
            // error when that does not help either.
            match read(path, bytes, true) {
                Ok(mut m) => {
                    m.warnings.insert(
                        0,
                        format!(
                            "{}: the face list does not fit the types its header declares \
                             ({e}): read with wider types",
                            path.display()
                        ),
                    );
                    m
                }
                Err(_) => return Err(e),
            }
        }
        other => other?,
    };
    warnings.append(&mut model.warnings);
    model.warnings = warnings;
    Ok(model)
}

/// Whether the header says `format ascii`.
fn bytes_are_ascii_ply(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    head.split(|&b| b == b'\n')
        .take_while(|l| !l.starts_with(b"end_header"))
        .any(|l| l.starts_with(b"format ascii"))
}

/// The PLY statements a header line may start with.
const HEADER_KEYWORDS: [&str; 7] = [
    "ply",
    "format",
    "element",
    "property",
    "comment",
    "obj_info",
    "end_header",
];

/// The file with the header lines that are no PLY statement removed (and
/// one warning), or `None` when there are none (or no header end).
fn filter_header(path: &Path, bytes: &[u8], warnings: &mut Vec<String>) -> Option<Vec<u8>> {
    let mut end = None;
    let mut dropped = Vec::new();
    let mut at = 0;
    for (i, line) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        let start = at;
        at += line.len();
        let text = String::from_utf8_lossy(line);
        let word = text.split_whitespace().next().unwrap_or_default();
        if word == "end_header" {
            end = Some(at);
            break;
        }
        if i > 0 && !HEADER_KEYWORDS.contains(&word) {
            dropped.push((i + 1, start..at));
        }
        if at > 1 << 20 {
            return None;
        }
    }
    let end = end?;
    let (first, _) = dropped.first()?.clone();
    let mut out = Vec::with_capacity(bytes.len());
    let mut from = 0;
    for (_, range) in &dropped {
        out.extend_from_slice(&bytes[from..range.start]);
        from = range.end;
    }
    out.extend_from_slice(&bytes[from..end]);
    out.extend_from_slice(&bytes[end..]);
    warnings.push(format!(
        "{}:{first}: {} header lines are not PLY statements (free text without 'comment'): skipped",
        path.display(),
        dropped.len()
    ));
    Some(out)
}

/// Reads the (filtered) file; `wide`: the face list's types widened, for
/// an ASCII file whose face list does not fit its declared types.
fn read(path: &Path, bytes: &[u8], wide: bool) -> Result<Model> {
    let mut reader = Reader::new(std::io::Cursor::new(bytes));
    let mut header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| ply_error(path, "header", e, true))?;
    let ascii = header.encoding == Encoding::Ascii;
    let header_bytes = reader.get_ref().position() as usize;
    check_sizes(path, &header, bytes.len().saturating_sub(header_bytes))?;
    if wide {
        if let Some(face) = header.elements.get_mut("face") {
            for p in face.properties.values_mut() {
                if INDEX_NAMES.contains(&p.name.as_str()) {
                    p.data_type = PropertyType::List(ScalarType::UInt, ScalarType::Double);
                }
            }
        }
    }

    // Check the header before reading any data.
    let vertex_def = header
        .elements
        .get("vertex")
        .ok_or_else(|| Error::parse(path, "no 'vertex' element in the header"))?;
    for axis in ["x", "y", "z"] {
        match vertex_def.properties.get(axis).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(_)) => {}
            Some(PropertyType::List(..)) => {
                return Err(Error::parse(
                    path,
                    format!("vertex property '{axis}' is a list, not a number"),
                ))
            }
            None => {
                return Err(Error::parse(
                    path,
                    format!("the vertex element has no '{axis}' property"),
                ))
            }
        }
    }
    super::check_vertex_limit(path, vertex_def.count)?;
    let scalar = |name: &str| {
        matches!(
            vertex_def.properties.get(name).map(|p| &p.data_type),
            Some(PropertyType::Scalar(_))
        )
    };
    let has_normals = ["nx", "ny", "nz"].iter().all(|n| scalar(n));
    let has_uvs = UV_NAMES.iter().any(|(u, v)| scalar(u) && scalar(v));
    let has_colors = ["red", "green", "blue"].iter().all(|n| scalar(n));
    let mut warnings = Vec::new();
    if let Some(face_def) = header.elements.get("face") {
        if check_face_def(path, face_def)? && !wide {
            warnings.push(format!(
                "{}: the face list's indices are declared as floats: read as whole numbers",
                path.display()
            ));
        }
        check_triangle_limit(path, face_def.count)?;
    }

    // Read the payload, element by element, in the file's order.
    let mut vertices: Vec<VertexRow> = Vec::new();
    let mut faces: Vec<FaceRow> = Vec::new();
    let (mut vertex_line, mut face_line) = (0, 0);
    for (name, def) in &header.elements {
        let first_line = reader.line();
        let what = format!("element '{name}'");
        match name.as_str() {
            "vertex" => {
                vertex_line = first_line;
                vertices = Parser::<VertexRow>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| ply_error(path, &what, e, ascii))?;
            }
            "face" => {
                face_line = first_line;
                faces = Parser::<FaceRow>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| ply_error(path, &what, e, ascii))?;
            }
            // A binary element without properties occupies no bytes: skip
            // it without looping over a count a corrupt header may inflate.
            _ if !ascii && def.properties.is_empty() => {}
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(|e| ply_error(path, &what, e, ascii))?;
            }
        }
    }
    // Where an ASCII file says what, for messages about element `i`.
    let at = |first_line: usize, i: usize, message: String| {
        if ascii {
            parse_error_at(path, first_line + i, message)
        } else {
            Error::parse(path, message)
        }
    };

    let mut mesh = Mesh {
        positions: Vec::with_capacity(vertices.len()),
        ..Mesh::default()
    };
    let mut colors = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        if has_colors {
            colors
                .push(Vec3::from_array(v.rgb.map(|c| {
                    crate::color::srgb_to_linear((c as f32).clamp(0.0, 1.0))
                })));
        }
        let p = Vec3::new(v.p[0] as f32, v.p[1] as f32, v.p[2] as f32);
        let n = Vec3::new(v.n[0] as f32, v.n[1] as f32, v.n[2] as f32);
        let t = Vec2::new(v.uv[0] as f32, v.uv[1] as f32);
        let bad = if !p.is_finite() {
            Some(("position", p.to_array().to_vec()))
        } else if has_uvs && !t.is_finite() {
            Some(("texture coordinate", t.to_array().to_vec()))
        } else {
            None
        };
        if let Some((kind, values)) = bad {
            return Err(at(
                vertex_line,
                i,
                format!("vertex {i} has a non-finite {kind} {values:?}"),
            ));
        }
        mesh.positions.push(p);
        if has_normals {
            mesh.normals.push(n);
        }
        if has_uvs {
            mesh.uvs.push(t);
        }
    }

    let count = vertices.len();
    let mut skipped = 0usize;
    let mut corners = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        corners.clear();
        if face.fractional {
            return Err(at(
                face_line,
                f,
                format!("face {f} has a vertex index that is not a whole number"),
            ));
        }
        for &i in &face.indices {
            if i < 0 {
                return Err(at(
                    face_line,
                    f,
                    format!("face {f} has a negative vertex index {i}"),
                ));
            }
            if i >= count as i64 {
                return Err(at(
                    face_line,
                    f,
                    format!("face {f} uses vertex index {i}, but there are only {count} vertices"),
                ));
            }
            corners.push(i as u32);
        }
        if corners.len() < 3 {
            skipped += 1;
            continue;
        }
        for k in 1..corners.len() - 1 {
            mesh.triangles
                .push([corners[0], corners[k], corners[k + 1]]);
        }
        check_triangle_limit(path, mesh.triangles.len())?;
    }

    if skipped > 0 {
        warnings.push(format!(
            "{skipped} faces with fewer than 3 vertices were skipped"
        ));
    }
    let mut primitives = Vec::new();
    if faces.is_empty() && !mesh.positions.is_empty() {
        // A point cloud: its vertices are the points.
        primitives.push(crate::scene::PrimitiveMesh {
            kind: crate::scene::PrimitiveKind::Points,
            indices: (0..mesh.positions.len() as u32).collect(),
            positions: std::mem::take(&mut mesh.positions),
            colors,
        });
        mesh = Mesh::default();
    }
    Ok(Model {
        mesh,
        materials: Vec::new(),
        primitives,
        warnings,
    })
}

/// Checks the vertex and face counts against the limits ([`Error::Limits`])
/// and each element's count against the bytes after the header (a parse
/// error: the file is truncated), before anything is allocated for them.
fn check_sizes(path: &Path, header: &ply_rs_bw::ply::Header, payload: usize) -> Result<()> {
    let ascii = header.encoding == Encoding::Ascii;
    // The limits first (a count beyond them is refused as such), then the
    // payload (a count it cannot hold is a truncated file).
    if let Some(v) = header.elements.get("vertex") {
        super::check_vertex_limit(path, v.count)?;
    }
    if let Some(f) = header.elements.get("face") {
        check_triangle_limit(path, f.count)?;
    }
    let mut need: u128 = 0;
    for (name, def) in &header.elements {
        let row: u128 = if ascii {
            // One character and one separator (or line end) per property;
            // a line end alone for an element without properties.
            (2 * def.properties.len()).max(1) as u128
        } else {
            def.properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(t) | PropertyType::List(t, _) => scalar_bytes(t),
                })
                .sum()
        };
        need += row * def.count as u128;
        // The last line of an ASCII file may lack its line end.
        if need > payload as u128 + 1 {
            return Err(Error::parse(
                path,
                format!(
                    "the header announces {} '{name}' elements, more than the {payload} bytes \
                     after it can hold (the file is truncated)",
                    def.count
                ),
            ));
        }
    }
    Ok(())
}

/// The size of a binary scalar.
fn scalar_bytes(t: &ScalarType) -> u128 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Checks that the face element has a list of vertex indices; `true` when
/// they are declared as floats (read when whole numbers).
fn check_face_def(path: &Path, def: &ElementDef) -> Result<bool> {
    let list = INDEX_NAMES
        .iter()
        .find_map(|name| def.properties.get(*name))
        .ok_or_else(|| {
            Error::parse(
                path,
                "the face element has no 'vertex_indices' (or 'vertex_index') list",
            )
        })?;
    match &list.data_type {
        PropertyType::List(_, ScalarType::Float | ScalarType::Double) => Ok(true),
        PropertyType::List(..) => Ok(false),
        PropertyType::Scalar(_) => Err(Error::parse(
            path,
            format!("face property '{}' is a number, not a list", list.name),
        )),
    }
}

/// Turns a `ply-rs-bw` error into ours: a failure of the file itself (not
/// found mid-read, permission) stays [`Error::Io`]; malformed content is a
/// parse error, with the line for ASCII (and header) errors.
fn ply_error(path: &Path, what: &str, e: ParseError, has_lines: bool) -> Error {
    let line = e.line().filter(|_| has_lines);
    let message = format!("{what}: {}", one_line(&e));
    match e.kind() {
        ErrorKind::UnexpectedEof => Error::Parse {
            file: path.to_path_buf(),
            line,
            message: format!("{message} (the file is truncated)"),
        },
        ErrorKind::InvalidInput | ErrorKind::InvalidData => Error::Parse {
            file: path.to_path_buf(),
            line,
            message,
        },
        kind => io_error(path, std::io::Error::new(kind, message)),
    }
}

/// Folds `ply-rs-bw`'s multi-line message ("summary / String: '…' / Error:
/// … / Error: detail") into one line: the offending text and the innermost
/// detail, without the line number (the error carries it).
fn one_line(e: &ParseError) -> String {
    let text = e.to_string();
    let text = match e.line() {
        Some(l) => text.strip_prefix(&format!("Line {l}: ")).unwrap_or(&text),
        None => &text,
    };
    let quoted = text.split_once("String: '").map(|(_, rest)| {
        // The quoted line keeps its own line break; stop at the quote after it.
        let end = rest
            .find("'\n")
            .or_else(|| rest.rfind('\''))
            .unwrap_or(rest.len());
        rest[..end].trim()
    });
    let detail = text
        .rsplit_once("Error: ")
        .map(|(_, d)| d.trim().trim_end_matches(',').trim())
        .map(|d| {
            // The grammars' own messages list the characters they expected:
            // say what they mean instead.
            let summary = text.lines().next().unwrap_or_default().trim();
            if d.starts_with("error at") {
                "a field is not a number".to_string()
            } else if d.starts_with("ParseError") {
                match summary {
                    "Couldn't parse line." => "not a valid header line".to_string(),
                    other => other.to_string(),
                }
            } else {
                d.replace("ParseIntError { kind: InvalidDigit }", "not an integer")
                    .replace("ParseFloatError { kind: Invalid }", "not a number")
            }
        });
    match (quoted, detail) {
        (Some(q), Some(d)) => format!("cannot read '{q}': {d}"),
        _ => text.split_whitespace().collect::<Vec<_>>().join(" "),
    }
}

/// One vertex as read: the properties we use, at full precision until the
/// finiteness check.
#[derive(Default)]
struct VertexRow {
    p: [f64; 3],
    n: [f64; 3],
    uv: [f64; 2],
    /// `red green blue` in 0..1.
    rgb: [f64; 3],
}

impl VertexRow {
    fn set(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        let slot = match name {
            "red" => &mut self.rgb[0],
            "green" => &mut self.rgb[1],
            "blue" => &mut self.rgb[2],
            "x" => &mut self.p[0],
            "y" => &mut self.p[1],
            "z" => &mut self.p[2],
            "nx" => &mut self.n[0],
            "ny" => &mut self.n[1],
            "nz" => &mut self.n[2],
            "u" | "s" | "texture_u" | "texture_s" => &mut self.uv[0],
            "v" | "t" | "texture_v" | "texture_t" => &mut self.uv[1],
            _ => return PropertyAccessResult::Ignored,
        };
        *slot = value;
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for VertexRow {
    fn new() -> Self {
        VertexRow::default()
    }
    fn set_char(&mut self, name: &str, value: i8) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        // Colours as bytes are 0..=255.
        let scale = if matches!(name, "red" | "green" | "blue") {
            1.0 / 255.0
        } else {
            1.0
        };
        self.set(name, f64::from(value) * scale)
    }
    fn set_short(&mut self, name: &str, value: i16) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_ushort(&mut self, name: &str, value: u16) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_int(&mut self, name: &str, value: i32) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_uint(&mut self, name: &str, value: u32) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_float(&mut self, name: &str, value: f32) -> PropertyAccessResult {
        self.set(name, value.into())
    }
    fn set_double(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        self.set(name, value)
    }
}

/// One face as read: its vertex indices, widened so that negative ones can
/// be reported rather than wrapped.
#[derive(Default)]
struct FaceRow {
    indices: Vec<i64>,
    /// An index read as a float was not a whole number.
    fractional: bool,
}

impl FaceRow {
    fn set<T: Into<i64>>(&mut self, name: &str, values: Vec<T>) -> PropertyAccessResult {
        if INDEX_NAMES.contains(&name) {
            self.indices = values.into_iter().map(Into::into).collect();
            PropertyAccessResult::Set
        } else {
            PropertyAccessResult::Ignored
        }
    }
}

impl PropertyAccess for FaceRow {
    fn new() -> Self {
        FaceRow::default()
    }
    fn set_list_char(&mut self, name: &str, values: Vec<i8>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_uchar(&mut self, name: &str, values: Vec<u8>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_short(&mut self, name: &str, values: Vec<i16>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_ushort(&mut self, name: &str, values: Vec<u16>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_int(&mut self, name: &str, values: Vec<i32>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_uint(&mut self, name: &str, values: Vec<u32>) -> PropertyAccessResult {
        self.set(name, values)
    }
    fn set_list_float(&mut self, name: &str, values: Vec<f32>) -> PropertyAccessResult {
        self.set_list_double(name, values.into_iter().map(f64::from).collect())
    }
    fn set_list_double(&mut self, name: &str, values: Vec<f64>) -> PropertyAccessResult {
        if !INDEX_NAMES.contains(&name) {
            return PropertyAccessResult::Ignored;
        }
        // Whole numbers within i64 (±2⁵³ is exact); anything else is marked.
        self.fractional = values
            .iter()
            .any(|v| v.fract() != 0.0 || !v.is_finite() || v.abs() > 9.0e15);
        self.indices = values
            .into_iter()
            .map(|v| if v.is_finite() { v as i64 } else { -1 })
            .collect();
        PropertyAccessResult::Set
    }
}

/// An element we read past: every property ignored.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}
