//! Wavefront OBJ + MTL loader.
//!
//! Produced from `.obj` files (and the `.mtl` libraries they name); consumed
//! by [`super::load`], which validates the result. Geometry goes through
//! `tobj` with `single_index` (one index per vertex, so positions, normals
//! and texture coordinates line up) and `triangulate` (polygons of any size
//! become fans around their first vertex). Points and lines are read by
//! the checking pass below.
//!
//! Around `tobj`, and why:
//! - **A checking pass first.** Before `tobj` sees the file, a pass of
//!   ours reads it once (decoded by [`super::text::decode`]: UTF-16 with a
//!   byte-order mark and Latin-1 lines are read, with a warning) and checks
//!   every face: each index an integer, not 0, and referring to a vertex,
//!   texture coordinate or normal already defined (negative indices count
//!   back from the last one; forward references, which the OBJ format does
//!   not allow, are refused). `tobj` 4.0 would otherwise panic (an
//!   arithmetic overflow, in builds with overflow checks) on a relative
//!   texture or normal index that reaches before the first one, reports bad
//!   indices without a line, and takes a texture or normal index of 0 as
//!   "absent". The pass also counts vertices and triangles against the
//!   limits, and reads the points (`p`) and polylines (`l`) itself: they
//!   become [`Model::primitives`] (with the vertex colours `v x y z r g b`
//!   gives, taken as sRGB; vertices without one are white, with a warning).
//!   `tobj` is shown neither them nor the colours (it refuses colours on
//!   only some vertices).
//! - **Line numbers.** `tobj` reports errors without a line; it reads
//!   through a line-counting reader, so a syntax error (a coordinate that is
//!   not a number, too few coordinates) is reported at the line where `tobj`
//!   stopped.
//! - **Our own MTL parser.** `tobj` 4.0 panics on a colour with fewer than
//!   three numbers (`Kd 0.5 0.5`), so MTL files are read by
//!   [`parse_mtl_with_warnings`] and handed to `tobj` through its
//!   material-loader hook.
//! - **Numbers.** Rust's parser takes `.5`, `5.`, `+1e+3`, `nan`, `-nan`;
//!   MSVC's `1.#QNAN`, `1.#IND`, `1.#INF` are read as the values they stand
//!   for ([`super::text::normalize_number`]). A non-finite position is an
//!   error at its line; a non-finite normal is replaced by a smooth one
//!   (computed), a non-finite texture coordinate by `(0, 0)`, each kind
//!   with one warning.
//! - **Comments end lines.** A `#` that begins a word starts a comment
//!   running to the end of the line, in OBJ and MTL alike and after any
//!   statement (`Ka 0.63 0.065 0.05 # Red`, as McGuire's Cornell boxes
//!   write): our passes cut each line there, and `tobj` is given the OBJ
//!   text already cut ([`comment_start`]). A `#` inside a word is kept:
//!   a file name such as `wall#2.png` still loads, and MSVC's `1.#INF` or
//!   `1.#IND` is not cut to a silent `1.`. A name that has a `#` after a space
//!   (`map_Kd my #1.png`) is cut there; no file we have seen does that.
//!
//! Materials map as ambient = `Ka`, diffuse = `Kd`, specular = `Ks`,
//! shininess = `Ns`, emissive = `Ke`, opacity = `d` (or `1 − Tr`), index
//! of refraction = `Ni`, diffuse map = `map_Kd`, and `illum` with `Tf` as
//! the table of [`super::illum`] says (see [`parse_mtl_with_warnings`]); a value
//! the MTL leaves out keeps [`Material::default`]'s, except that a missing
//! `Ka` follows `Kd`. Faces with no `usemtl`, or one naming an unknown
//! material, use a default material placed after the file's materials. A
//! missing MTL file is not an error: the model loads with default materials
//! and says so in [`Model::warnings`]; an MTL file that exists but is
//! malformed is an error.
//!
//! Texture coordinates keep OBJ's convention, `v = 0` at the bottom of the
//! image. Several objects or groups in one file become one mesh, their
//! vertex indices offset. Normals the file lacks are computed smooth, per
//! object (so they are not averaged across objects or material changes).
//! An object without texture coordinates in a file that has them gets
//! `(0, 0)`.

use std::cell::RefCell;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::{check_triangle_limit, check_vertex_limit, io_error, parse_error_at, Model};
use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::{Material, PrimitiveKind, PrimitiveMesh, Texture, TextureMap, Wrap};

/// Reads an OBJ file and the MTL libraries it names into one mesh (not yet
/// validated: [`super::load`] does that) and its materials.
pub fn load(path: &Path) -> Result<Model> {
    let bytes = super::read_file(path)?;
    from_bytes(path, &bytes)
}

/// Reads OBJ content held in memory; `path` names it in messages and its
/// folder is where MTL libraries and textures are looked for.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Model> {
    let mut warnings = Vec::new();
    let text = super::text::decode(path, bytes, &mut warnings);
    let pass = scan(path, &text, &mut warnings)?;
    let mut reader = LineCounter::new(std::io::Cursor::new(pass.filtered.into_bytes()));
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let libs = RefCell::new(MaterialLibs::default());
    let loaded = tobj::load_obj_buf(&mut reader, &options, |name| {
        libs.borrow_mut().load(&dir, name)
    });
    let mut libs = libs.into_inner();
    if let Some(e) = libs.error.take() {
        return Err(e);
    }
    let models = match loaded {
        Ok((models, _)) => models,
        Err(e) => return Err(tobj_error(path, e, reader.line())),
    };

    let mut model = merge(path, models, libs.materials)?;
    warnings.append(&mut model.warnings);
    warnings.extend(libs.warnings);
    model.warnings = warnings;
    model.primitives = pass.primitives;
    Ok(model)
}

/// What the checking pass found besides errors: the text `tobj` is to
/// read, and the points and lines.
struct Pass {
    filtered: String,
    primitives: Vec<PrimitiveMesh>,
}

/// The checking pass (see the module documentation): face indices, the
/// triangle limit and non-finite numbers, each error with its line; it
/// also gathers the points (`p`) and lines (`l`), which `tobj` is not
/// shown, and writes the text `tobj` reads: comments cut, MSVC's number
/// spellings normalised, vertex colours dropped (they are only used by
/// points and lines), bad normals and texture coordinates zeroed.
fn scan(path: &Path, text: &str, warnings: &mut Vec<String>) -> Result<Pass> {
    // Vertices, texture coordinates and normals defined so far.
    let mut counts = [0i64; 3];
    let mut triangles = 0usize;
    let mut filtered = String::with_capacity(text.len() + 64);
    let mut positions: Vec<Vec3> = Vec::new();
    // Colours of the vertices so far, once one has a colour (white before).
    let mut colors: Vec<Vec3> = Vec::new();
    let mut uncoloured = 0usize;
    let (mut points, mut segments) = (Vec::new(), Vec::new());
    let (mut bad_normals, mut bad_uvs, mut short_lines) = (0usize, 0usize, 0usize);
    let mut first_line = [0usize; 3];
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let line_no = i + 1;
        let at = |message: String| parse_error_at(path, line_no, message);
        let body = strip_comment(line);
        let ending = &line[line.trim_end_matches(['\r', '\n']).len()..];
        let mut words = body.split_whitespace();
        let key = words.next();
        let numbers: Vec<std::borrow::Cow<str>> = match key {
            Some("v" | "vt" | "vn") => words.clone().map(super::text::normalize_number).collect(),
            _ => Vec::new(),
        };
        let parsed: Vec<f32> = numbers.iter().map_while(|w| w.parse().ok()).collect();
        match key {
            Some("v") => {
                counts[0] += 1;
                check_vertex_limit(path, counts[0] as usize)?;
                let mut p = Vec3::ZERO;
                let mut c = None;
                if parsed.len() == numbers.len() && parsed.len() >= 3 {
                    p = Vec3::new(parsed[0], parsed[1], parsed[2]);
                    match parsed.len() {
                        4 => p /= parsed[3],
                        6 => c = Some(Vec3::new(parsed[3], parsed[4], parsed[5])),
                        _ => {}
                    }
                    if !p.is_finite() && (parsed.len() != 4 || parsed[3] != 0.0) {
                        return Err(at(format!(
                            "vertex position has a non-finite coordinate (nan or inf): '{}'",
                            body.trim()
                        )));
                    }
                }
                positions.push(p);
                match c {
                    Some(c) => {
                        if colors.is_empty() {
                            colors.resize(positions.len() - 1, Vec3::ONE);
                        }
                        colors.push(c.map(|x| crate::color::srgb_to_linear(x.clamp(0.0, 1.0))));
                    }
                    None => {
                        uncoloured += 1;
                        if !colors.is_empty() {
                            colors.push(Vec3::ONE);
                        }
                    }
                }
                let keep = if numbers.len() == 6 { 3 } else { numbers.len() };
                filtered.push('v');
                for w in &numbers[..keep] {
                    filtered.push(' ');
                    filtered.push_str(w);
                }
            }
            Some(kind @ ("vt" | "vn")) => {
                let (k, bad) = if kind == "vt" {
                    (1, &mut bad_uvs)
                } else {
                    (2, &mut bad_normals)
                };
                counts[k] += 1;
                let finite = parsed.len() == numbers.len() && parsed.iter().all(|x| x.is_finite());
                filtered.push_str(kind);
                if !finite && parsed.len() == numbers.len() && parsed.len() >= 2 {
                    // A number that is nan or inf: understood, but unusable.
                    *bad += 1;
                    if *bad == 1 {
                        first_line[k] = line_no;
                    }
                    // A zero normal is replaced by a smooth one in validation.
                    filtered.push_str(if kind == "vt" { " 0 0" } else { " 0 0 0" });
                } else {
                    for w in &numbers {
                        filtered.push(' ');
                        filtered.push_str(w);
                    }
                }
            }
            Some("f") => {
                let mut corners = 0;
                for word in words {
                    check_face_corner(word, &counts).map_err(at)?;
                    corners += 1;
                }
                if corners < 3 {
                    return Err(at(format!(
                        "a face needs at least 3 vertices, this one has {corners}"
                    )));
                }
                triangles += corners - 2;
                check_triangle_limit(path, triangles)?;
                filtered.push_str(body);
            }
            Some(kind @ ("p" | "l")) => {
                // Points and lines are not shown to tobj (kept as a comment
                // so the line numbers stay).
                filtered.push('#');
                let mut ids = Vec::new();
                for word in words {
                    let v = word.split('/').next().unwrap_or_default();
                    if kind == "p" && word.contains('/') {
                        return Err(at(format!("point '{word}' is not a vertex index")));
                    }
                    check_face_corner(word, &counts).map_err(at)?;
                    let index: i64 = v
                        .parse()
                        .map_err(|_| at(format!("'{v}' is not an index")))?;
                    let index = if index > 0 {
                        index - 1
                    } else {
                        counts[0] + index
                    };
                    ids.push(index as u32);
                }
                if kind == "p" {
                    points.extend(ids);
                } else if ids.len() < 2 {
                    short_lines += 1;
                    if short_lines == 1 {
                        first_line[0] = line_no;
                    }
                } else {
                    for pair in ids.windows(2) {
                        segments.extend_from_slice(pair);
                    }
                }
                if points.len() + segments.len() / 2 > super::MAX_TRIANGLES {
                    return Err(Error::Limits(format!(
                        "{}: more than {} points and lines",
                        path.display(),
                        super::MAX_TRIANGLES
                    )));
                }
            }
            _ => filtered.push_str(body),
        }
        filtered.push_str(ending);
    }
    let what = path.display();
    if !colors.is_empty() && uncoloured > 0 {
        warnings.push(format!(
            "{what}: {uncoloured} of {} vertices have no colour: they are white",
            positions.len()
        ));
    }
    if bad_normals > 0 {
        warnings.push(format!(
            "{what}:{}: {bad_normals} normals are not finite (nan or inf): smooth normals are computed for their vertices",
            first_line[2]
        ));
    }
    if bad_uvs > 0 {
        warnings.push(format!(
            "{what}:{}: {bad_uvs} texture coordinates are not finite (nan or inf): they are (0, 0)",
            first_line[1]
        ));
    }
    if short_lines > 0 {
        warnings.push(format!(
            "{what}:{}: {short_lines} lines ('l') with fewer than 2 vertices were skipped",
            first_line[0]
        ));
    }
    let mut primitives = Vec::new();
    for (kind, indices) in [
        (PrimitiveKind::Points, points),
        (PrimitiveKind::Lines, segments),
    ] {
        if !indices.is_empty() {
            primitives.push(PrimitiveMesh {
                kind,
                positions: positions.clone(),
                colors: colors.clone(),
                indices,
            });
        }
    }
    Ok(Pass {
        filtered,
        primitives,
    })
}

/// Joins `tobj`'s models into one mesh. A default material is appended when
/// some faces have none.
fn merge(path: &Path, models: Vec<tobj::Model>, mut materials: Vec<Material>) -> Result<Model> {
    let mut mesh = Mesh::default();
    let mut warnings = Vec::new();
    let any_normals = models.iter().any(|m| !m.mesh.normals.is_empty());
    let any_uvs = models.iter().any(|m| !m.mesh.texcoords.is_empty());
    let default_id = materials.len() as u32;
    let mut uses_default = false;

    for m in &models {
        let t = &m.mesh;
        let base = mesh.positions.len();
        let n = t.positions.len() / 3;
        if base + n > u32::MAX as usize {
            return Err(Error::Limits(format!(
                "{}: more than {} vertices",
                path.display(),
                u32::MAX
            )));
        }
        let mut part = Mesh {
            positions: t
                .positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect(),
            triangles: t
                .indices
                .chunks_exact(3)
                .map(|i| [i[0], i[1], i[2]])
                .collect(),
            ..Mesh::default()
        };
        // With single_index, tobj gives one normal per vertex only when every
        // face of the object names normals; a mix leaves them misaligned.
        if t.normals.len() == 3 * n {
            part.normals = t
                .normals
                .chunks_exact(3)
                .map(|v| Vec3::new(v[0], v[1], v[2]))
                .collect();
        } else if !t.normals.is_empty() {
            warnings.push(format!(
                "object '{}' gives normals for some faces only; all its normals are computed",
                m.name
            ));
        }
        if any_normals && part.normals.is_empty() {
            part.compute_smooth_normals();
        }
        if t.texcoords.len() == 2 * n {
            part.uvs = t
                .texcoords
                .chunks_exact(2)
                .map(|v| Vec2::new(v[0], v[1]))
                .collect();
        } else if !t.texcoords.is_empty() {
            warnings.push(format!(
                "object '{}' gives texture coordinates for some faces only; they are dropped",
                m.name
            ));
        }
        if any_uvs && part.uvs.is_empty() {
            part.uvs = vec![Vec2::ZERO; n];
        }

        let material = match t.material_id {
            Some(i) if i < materials.len() => i as u32,
            _ => {
                uses_default = true;
                default_id
            }
        };
        let base = base as u32;
        mesh.positions.extend(part.positions);
        mesh.normals.extend(part.normals);
        mesh.uvs.extend(part.uvs);
        mesh.material_ids
            .resize(mesh.material_ids.len() + part.triangles.len(), material);
        mesh.triangles
            .extend(part.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    if uses_default && !materials.is_empty() {
        materials.push(Material::default());
    }

    let finite = mesh.positions.iter().all(|p| p.is_finite())
        && mesh.normals.iter().all(|n| n.is_finite())
        && mesh.uvs.iter().all(|t| t.is_finite());
    if !finite {
        return Err(Error::parse(
            path,
            "a vertex has a non-finite coordinate (nan or inf)",
        ));
    }
    Ok(Model {
        mesh,
        materials,
        primitives: Vec::new(),
        warnings,
    })
}

/// Checks one `v`, `v/vt`, `v//vn` or `v/vt/vn` corner of a face against the
/// numbers of vertices, texture coordinates and normals defined so far.
fn check_face_corner(word: &str, counts: &[i64; 3]) -> std::result::Result<(), String> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    let parts: Vec<&str> = word.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err(format!(
            "face corner '{word}' is not v, v/vt, v//vn or v/vt/vn"
        ));
    }
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        let kind = KINDS[k];
        let index: i64 = part
            .parse()
            .map_err(|_| format!("face {kind} index '{part}' is not an integer"))?;
        let defined = counts[k];
        if index == 0 {
            return Err(format!(
                "face {kind} index 0 is invalid (OBJ indices start at 1)"
            ));
        }
        if index > defined || index < -defined {
            return Err(format!(
                "face {kind} index {index} is out of range: {defined} defined so far"
            ));
        }
    }
    Ok(())
}

/// Turns a `tobj` error into ours. Syntax errors stop `tobj` at the line
/// just read; index errors surface only when an object ends, so no line is
/// given for them (the checking pass should have caught them first).
fn tobj_error(path: &Path, e: tobj::LoadError, line: usize) -> Error {
    use tobj::LoadError as L;
    let message = match e {
        L::PositionParseError => "a vertex position needs 3 numbers (x y z, optional w or r g b)",
        L::NormalParseError => "a normal needs 3 numbers",
        L::TexcoordParseError => "a texture coordinate needs at least 2 numbers",
        L::FaceParseError => "malformed face",
        L::ScalingByZeroError => "a vertex has w = 0",
        L::ColorParseError => "a vertex colour needs 3 numbers",
        L::MaterialParseError => "malformed material statement (usemtl needs a name)",
        L::InvalidObjectName => "invalid object name",
        L::ReadError => "the file could not be read as text",
        L::InvalidPolygon => "invalid polygon",
        L::FaceVertexOutOfBounds
        | L::FaceTexCoordOutOfBounds
        | L::FaceNormalOutOfBounds
        | L::FaceColorOutOfBounds => {
            return Error::parse(path, format!("a face index is out of range ({e})"));
        }
        _ => return Error::parse(path, e.to_string()),
    };
    parse_error_at(path, line, message)
}

/// The MTL libraries read while `tobj` parses the OBJ, in the order `tobj`
/// asked for them, so `tobj`'s material ids index `materials`.
#[derive(Default)]
struct MaterialLibs {
    materials: Vec<Material>,
    warnings: Vec<String>,
    /// The first hard error; `tobj` only learns that loading failed.
    error: Option<Error>,
}

impl MaterialLibs {
    /// The material-loader hook for `tobj`: reads `name` (relative to the
    /// OBJ's folder) with [`parse_mtl_with_warnings`].
    fn load(&mut self, dir: &Path, name: &Path) -> tobj::MTLLoadResult {
        let full = dir.join(name);
        // tobj passes the whole rest of an `mtllib` line, which may list
        // several files: try it whole (names may contain spaces), then split.
        let files: Vec<PathBuf> = if full.exists() {
            vec![full]
        } else {
            let text = name.to_string_lossy();
            let parts: Vec<PathBuf> = text.split_whitespace().map(|p| dir.join(p)).collect();
            if parts.len() > 1 {
                parts
            } else {
                vec![full]
            }
        };
        let mut names = Vec::new();
        for file in files {
            let parsed = match File::open(&file) {
                Ok(f) => parse_mtl_with_warnings(&file, BufReader::new(f), &mut self.warnings),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    self.warnings.push(format!(
                        "material library {} not found; its materials are replaced by the default",
                        file.display()
                    ));
                    continue;
                }
                Err(e) => Err(io_error(&file, e)),
            };
            match parsed {
                Ok(mats) => {
                    for m in mats {
                        names.push(tobj::Material {
                            name: m.name.clone(),
                            ..Default::default()
                        });
                        self.materials.push(m);
                    }
                }
                Err(e) => {
                    self.error.get_or_insert(e);
                    return Err(tobj::LoadError::MaterialParseError);
                }
            }
        }
        // tobj's name map is its own hash map type: fill it through the
        // result type rather than naming it. A later duplicate name wins,
        // as in tobj.
        let mut result: tobj::MTLLoadResult = Ok((Vec::new(), Default::default()));
        if let Ok((list, map)) = &mut result {
            for (i, m) in names.iter().enumerate() {
                map.insert(m.name.clone(), i);
            }
            *list = names;
        }
        result
    }
}

/// Parses an MTL library: `newmtl`, `Ka`, `Kd`, `Ks`, `Ke`, `Tf` (r g b,
/// or one grey value), `Ns`, `Ni` (index of refraction), `d`, `Tr`,
/// `illum` (0..=10, mapped by [`super::illum::apply_illum`] once the
/// material is complete) and `map_Kd`; other statements (other maps, …)
/// are skipped. `#` starts a
/// comment anywhere on a line. Errors name the line. Problems that do
/// not stop the load (a `map_Kd` file that does not exist, extra numbers)
/// are recorded in `warnings`.
///
/// Numbers: `Ns`, `Ni`, `d` and `Tr` take one, a colour three (or one).
/// Real files carry more (McGuire's teapot has `Tr 0  0`): further numbers
/// are accepted and the first used, with one warning per file and
/// statement kind (at its first such line), not one per line. Anything
/// that is not a finite number, and too few numbers, stay errors.
///
/// `map_Kd [options] file`: the image (PNG or JPEG, sRGB) relative to the
/// MTL file's folder, shared by every material naming the same file; a
/// name that does not exist as written is looked up ignoring letter case
/// ([`super::paths::find`], with a warning). Of
/// the options, `-s u v` (scale) and `-o u v` (offset) become the map's
/// transform `uv' = s · uv + o`, and `-clamp on` clamp wrapping; the
/// others (`-blendu`, `-bm`, `-mm`, `-t`, …) are read and ignored. A file
/// that exists but is not a readable image is an error naming it.
pub fn parse_mtl_with_warnings(
    path: &Path,
    reader: impl BufRead,
    warnings: &mut Vec<String>,
) -> Result<Vec<Material>> {
    let mut textures: std::collections::HashMap<PathBuf, std::sync::Arc<Texture>> =
        std::collections::HashMap::new();
    struct Partial {
        m: Material,
        ambient: bool,
        dissolve: bool,
        illum: u32,
        tf: Vec3,
    }
    let mut out: Vec<Partial> = Vec::new();
    // The statement kinds already warned about for extra numbers.
    let mut warned_extra: Vec<String> = Vec::new();
    // The oddities already warned about (an empty name, `Ni 0`, a
    // non-finite number), each once per file.
    let mut warned: Vec<&str> = Vec::new();
    let mut once = |kind: &'static str, message: String, warnings: &mut Vec<String>| {
        if !warned.contains(&kind) {
            warned.push(kind);
            warnings.push(message);
        }
    };
    let mut reader = reader;
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| io_error(path, e))?;
    let text = super::text::decode(path, &bytes, warnings);
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let at = |message: String| parse_error_at(path, line_no, message);
        let line = strip_comment(line).trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else {
            continue;
        };
        if key == "newmtl" {
            let name = line[key.len()..].trim();
            if name.is_empty() {
                once(
                    "name",
                    format!(
                        "{}:{line_no}: newmtl without a name: the material is called ''",
                        path.display()
                    ),
                    warnings,
                );
            }
            out.push(Partial {
                m: Material::default().named(name),
                ambient: false,
                dissolve: false,
                illum: 2,
                tf: Vec3::ONE,
            });
            continue;
        }
        let known = matches!(
            key,
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" | "Ns" | "Ni" | "d" | "Tr" | "illum" | "map_Kd"
        );
        if !known {
            continue;
        }
        let Some(cur) = out.last_mut() else {
            return Err(at(format!("'{key}' before any 'newmtl'")));
        };
        let normalized: Vec<std::borrow::Cow<str>> =
            words.map(super::text::normalize_number).collect();
        let args: Vec<&str> = normalized.iter().map(|w| w.as_ref()).collect();
        if key != "map_Kd"
            && args
                .iter()
                .any(|a| a.parse::<f32>().is_ok_and(|v| !v.is_finite()))
        {
            // `nan`, `1.#QNAN`: understood, but no value to use.
            once(
                "finite",
                format!(
                    "{}:{line_no}: {key} has a non-finite number (nan or inf): the statement is \
                     ignored (here and on any later such line of this file)",
                    path.display()
                ),
                warnings,
            );
            continue;
        }
        // Says once per statement kind that numbers beyond `takes` were
        // left unused.
        let mut extra = |takes: &str, found: usize| {
            if !warned_extra.iter().any(|k| k == key) {
                warned_extra.push(key.to_string());
                warnings.push(format!(
                    "{}:{line_no}: {key} takes {takes}, found {found}: the first {} used \
                     (here and on any later {key} line of this file)",
                    path.display(),
                    if takes == "1 number" {
                        "is"
                    } else {
                        "three are"
                    }
                ));
            }
        };
        match key {
            "Tf" if args
                .first()
                .is_some_and(|a| *a == "spectral" || *a == "xyz") =>
            {
                return Err(at(format!(
                    "Tf: only r g b is supported, not '{}'",
                    args[0]
                )));
            }
            "illum" => {
                let v = number(&args, &mut extra).map_err(|m| at(format!("illum: {m}")))?;
                if v.fract() != 0.0 || !(0.0..=super::illum::MAX_ILLUM as f32).contains(&v) {
                    return Err(at(format!(
                        "illum: {v} is not an illumination model (0..={})",
                        super::illum::MAX_ILLUM
                    )));
                }
                cur.illum = v as u32;
            }
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" => {
                let (c, found) = colour(&args).map_err(|m| at(format!("{key}: {m}")))?;
                if found > 3 {
                    extra("3 numbers (r g b) or 1", found);
                }
                match key {
                    "Ka" => {
                        cur.m.ambient = c;
                        cur.ambient = true;
                    }
                    "Kd" => {
                        cur.m.diffuse = c;
                        if !cur.ambient {
                            cur.m.ambient = c;
                        }
                    }
                    "Ks" => cur.m.specular = c,
                    "Tf" => cur.tf = c,
                    _ => cur.m.emissive = c,
                }
            }
            "map_Kd" => {
                let (file, map) = map_statement(&args).map_err(|m| at(format!("map_Kd: {m}")))?;
                let dir = path.parent().unwrap_or(Path::new(""));
                let mut full = dir.join(&file);
                if !full.exists() && file.contains('\\') {
                    // Exporters on Windows write backslashes.
                    full = dir.join(file.replace('\\', "/"));
                }
                let texture = match textures.get(&full) {
                    Some(t) => Some(t.clone()),
                    None => match Texture::load(&case_resolved(path, line_no, &full, warnings)) {
                        Ok(t) => {
                            let t = std::sync::Arc::new(t);
                            textures.insert(full.clone(), t.clone());
                            Some(t)
                        }
                        Err(Error::Io { source, .. })
                            if source.kind() == std::io::ErrorKind::NotFound =>
                        {
                            warnings.push(format!(
                                "{}:{line_no}: texture {} not found; material '{}' is drawn without it",
                                path.display(),
                                full.display(),
                                cur.m.name
                            ));
                            None
                        }
                        Err(e) => return Err(e),
                    },
                };
                cur.m.diffuse_map = texture.map(|texture| TextureMap { texture, ..map });
            }
            "Ns" => {
                let v = number(&args, &mut extra).map_err(|m| at(format!("Ns: {m}")))?;
                cur.m.shininess = v.max(0.0);
            }
            "Ni" => {
                let mut v = number(&args, &mut extra).map_err(|m| at(format!("Ni: {m}")))?;
                if v <= 0.0 {
                    // Exporters write `Ni 0` for "not refractive".
                    once(
                        "ior",
                        format!(
                            "{}:{line_no}: Ni {v} is not an index of refraction: taken as 1 \
                             (here and on any later such line of this file)",
                            path.display()
                        ),
                        warnings,
                    );
                    v = 1.0;
                }
                cur.m.ior = v;
            }
            "d" => {
                // `d -halo 0.5` (orientation-dependent dissolve) keeps the value.
                let args: Vec<&str> = args.into_iter().filter(|a| *a != "-halo").collect();
                let v = number(&args, &mut extra).map_err(|m| at(format!("d: {m}")))?;
                cur.m.opacity = v.clamp(0.0, 1.0);
                cur.dissolve = true;
            }
            _ => {
                let v = number(&args, &mut extra).map_err(|m| at(format!("Tr: {m}")))?;
                if !cur.dissolve {
                    cur.m.opacity = (1.0 - v).clamp(0.0, 1.0);
                }
            }
        }
    }
    Ok(out
        .into_iter()
        .map(|mut p| {
            super::illum::apply_illum(&mut p.m, p.illum, p.tf);
            p.m
        })
        .collect())
}

/// `full`, or when it does not exist the one file that matches it ignoring
/// letter case (MTL files written on Windows name `VRATA_KO.JPG` for
/// `vrata_ko.JPG`), saying so in `warnings`; two such files are refused
/// with a warning naming both (and `full` is returned, to be not found).
fn case_resolved(mtl: &Path, line_no: usize, full: &Path, warnings: &mut Vec<String>) -> PathBuf {
    let found = super::paths::find(full);
    let what = format!("{}:{line_no}: texture {}", mtl.display(), full.display());
    if let Some(w) = found.warning(&what) {
        if !warnings.contains(&w) {
            warnings.push(w);
        }
    }
    found.path().unwrap_or(full).to_path_buf()
}

/// The options and file name of a `map_…` statement: the file and a map
/// (with a placeholder texture) carrying the transform and wrapping.
fn map_statement(args: &[&str]) -> std::result::Result<(String, TextureMap), String> {
    let mut map = TextureMap::new(std::sync::Arc::new(
        Texture::from_linear("placeholder", 1, 1, vec![glam::Vec4::ONE])
            .map_err(|e| e.to_string())?,
    ));
    let (mut scale, mut offset) = (glam::Vec2::ONE, glam::Vec2::ZERO);
    let mut i = 0;
    while i < args.len() {
        let opt = args[i];
        // Numbers following an option (at most `max`).
        let numbers = |from: usize, max: usize| -> Vec<f32> {
            args[from..]
                .iter()
                .take(max)
                .map_while(|a| a.parse::<f32>().ok().filter(|v| v.is_finite()))
                .collect()
        };
        match opt {
            "-s" | "-o" | "-t" => {
                let v = numbers(i + 1, 3);
                if v.is_empty() {
                    return Err(format!("{opt} needs 1 to 3 numbers"));
                }
                let uv = glam::Vec2::new(
                    v[0],
                    v.get(1)
                        .copied()
                        .unwrap_or(if opt == "-s" { 1.0 } else { 0.0 }),
                );
                match opt {
                    "-s" => scale = uv,
                    "-o" => offset = uv,
                    _ => {}
                }
                i += 1 + v.len();
            }
            "-clamp" => {
                match args.get(i + 1).copied() {
                    Some("on") => {
                        map.sampler.wrap_u = Wrap::Clamp;
                        map.sampler.wrap_v = Wrap::Clamp;
                    }
                    Some("off") => {}
                    _ => return Err("-clamp needs on or off".to_string()),
                }
                i += 2;
            }
            "-blendu" | "-blendv" | "-cc" | "-bm" | "-boost" | "-texres" | "-imfchan" => i += 2,
            "-mm" => i += 3,
            _ => break,
        }
    }
    if i >= args.len() {
        return Err("no texture file named".to_string());
    }
    map.transform = glam::Affine2::from_mat2_translation(glam::Mat2::from_diagonal(scale), offset);
    Ok((args[i..].join(" "), map))
}

/// An MTL colour: `r g b`, or one value for grey; and how many numbers
/// there were (more than 3 is accepted, the rest unused: the caller warns).
fn colour(args: &[&str]) -> std::result::Result<(Vec3, usize), String> {
    let v = args
        .iter()
        .map(|a| finite(a))
        .collect::<std::result::Result<Vec<f32>, String>>()?;
    match v.len() {
        1 => Ok((Vec3::splat(v[0]), 1)),
        n @ 3.. => Ok((Vec3::new(v[0], v[1], v[2]), n)),
        n => Err(format!("expected 3 numbers (r g b) or 1, found {n}")),
    }
}

/// The first of one or more finite numbers; when there are more (each must
/// still be a finite number), `extra` is told how many there were.
fn number(args: &[&str], extra: impl FnOnce(&str, usize)) -> std::result::Result<f32, String> {
    let Some((first, rest)) = args.split_first() else {
        return Err("expected 1 number, found 0".to_string());
    };
    let v = finite(first)?;
    for a in rest {
        finite(a)?;
    }
    if !rest.is_empty() {
        extra("1 number", args.len());
    }
    Ok(v)
}

/// Where the comment of an OBJ or MTL line starts: at the first `#` that
/// begins a word (at the start or after white space; see the module
/// documentation). Works on bytes: `#` is one byte that no other UTF-8
/// character contains.
fn comment_start(line: &[u8]) -> Option<usize> {
    (0..line.len()).find(|&i| line[i] == b'#' && (i == 0 || line[i - 1].is_ascii_whitespace()))
}

/// The part of an OBJ or MTL line before its comment ([`comment_start`]).
fn strip_comment(line: &str) -> &str {
    comment_start(line.as_bytes()).map_or(line, |i| &line[..i])
}

fn finite(word: &str) -> std::result::Result<f32, String> {
    match word.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{word}' is not finite")),
        Err(_) => Err(format!("'{word}' is not a number")),
    }
}

/// A `BufRead` that counts the lines consumed through it, so an error from a
/// line-by-line parser that reads through it can name the line it stopped at.
struct LineCounter<R> {
    inner: R,
    newlines: usize,
    /// Whether the last byte consumed ended a line.
    at_line_start: bool,
}

impl<R: BufRead> LineCounter<R> {
    fn new(inner: R) -> Self {
        LineCounter {
            inner,
            newlines: 0,
            at_line_start: true,
        }
    }

    /// The 1-based number of the last line read (whole or in part).
    fn line(&self) -> usize {
        if self.at_line_start {
            self.newlines.max(1)
        } else {
            self.newlines + 1
        }
    }

    fn count(&mut self, bytes: &[u8]) {
        if let Some(&last) = bytes.last() {
            self.newlines += bytes.iter().filter(|&&b| b == b'\n').count();
            self.at_line_start = last == b'\n';
        }
    }
}

impl<R: BufRead> Read for LineCounter<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count(&buf[..n]);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for LineCounter<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }

    fn consume(&mut self, amt: usize) {
        // The bytes being consumed are the front of the buffer the last
        // `fill_buf` returned; asking again does no I/O while it is not empty.
        if amt > 0 {
            if let Ok(buf) = self.inner.fill_buf() {
                let take = amt.min(buf.len());
                let (newlines, last) = (
                    buf[..take].iter().filter(|&&b| b == b'\n').count(),
                    buf[..take].last().copied(),
                );
                self.newlines += newlines;
                if let Some(last) = last {
                    self.at_line_start = last == b'\n';
                }
            }
        }
        self.inner.consume(amt);
    }
}
