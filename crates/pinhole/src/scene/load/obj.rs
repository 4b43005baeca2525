//! Wavefront OBJ + MTL loader.
//!
//! Produced from `.obj` files (and the `.mtl` libraries they name); consumed
//! by [`super::load`], which validates the result. Geometry goes through
//! `tobj` with `single_index` (one index per vertex, so positions, normals
//! and texture coordinates line up) and `triangulate` (polygons of any size
//! become fans around their first vertex). Points and lines are ignored.
//!
//! Around `tobj`, and why:
//! - **A checking pass first.** Before `tobj` sees the file, a pass of
//!   ours reads it once and checks every face: each index an integer, not
//!   0, and referring to a vertex, texture coordinate or normal already
//!   defined (negative indices count back from the last one; forward
//!   references, which the OBJ format does not allow, are refused). `tobj`
//!   4.0 would otherwise panic (an arithmetic overflow, in builds with
//!   overflow checks) on a relative texture or normal index that reaches
//!   before the first one, reports bad indices without a line, and takes a
//!   texture or normal index of 0 as "absent". The pass also counts
//!   triangles against [`MAX_TRIANGLES`](super::MAX_TRIANGLES) and rejects
//!   text that is not UTF-8.
//! - **Line numbers.** `tobj` reports errors without a line; it reads
//!   through a line-counting reader, so a syntax error (a coordinate that is
//!   not a number, too few coordinates) is reported at the line where `tobj`
//!   stopped.
//! - **Our own MTL parser.** `tobj` 4.0 panics on a colour with fewer than
//!   three numbers (`Kd 0.5 0.5`), so MTL files are read by
//!   [`parse_mtl_with_warnings`] and handed to `tobj` through its
//!   material-loader hook.
//! - **Finite numbers.** `tobj` parses `nan` and `inf` like Rust does; any
//!   non-finite position, normal or texture coordinate is an error, at the
//!   line that holds it.
//! - **Comments end lines.** A `#` that begins a word starts a comment
//!   running to the end of the line, in OBJ and MTL alike and after any
//!   statement (`Ka 0.63 0.065 0.05 # Red`, as McGuire's Cornell boxes
//!   write): our passes cut each line there, and `tobj` is given the OBJ
//!   text already cut ([`comment_start`]). A `#` inside a word is kept:
//!   a file name such as `wall#2.png` still loads, and MSVC's `1.#INF` or
//!   `1.#IND` stays a number that does not parse (an error) instead of
//!   being cut to a silent `1.`. A name that has a `#` after a space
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

use super::{check_triangle_limit, io_error, parse_error_at, Model};
use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::{Material, Texture, TextureMap, Wrap};

/// Reads an OBJ file and the MTL libraries it names into one mesh (not yet
/// validated: [`super::load`] does that) and its materials.
pub fn load(path: &Path) -> Result<Model> {
    scan(path)?;

    // tobj 4 reads polylines (`l a b c …`) as polygons and triangulates
    // them; an `l` statement draws no surface, so it is turned into a
    // comment here (keeping the line numbers of everything after it).
    let mut text = Vec::new();
    File::open(path)
        .and_then(|mut f| f.read_to_end(&mut text))
        .map_err(|e| io_error(path, e))?;
    // Trailing comments are cut too, the line ends kept, since `tobj` reads
    // `usemtl red # wall` as the material "red # wall".
    let mut filtered = Vec::with_capacity(text.len() + 64);
    for line in text.split_inclusive(|&b| b == b'\n') {
        let body = line.trim_ascii_start();
        if body.first() == Some(&b'l') && body.get(1).is_some_and(|b| b.is_ascii_whitespace()) {
            filtered.push(b'#');
        }
        match comment_start(line) {
            Some(hash) => {
                filtered.extend_from_slice(&line[..hash]);
                let ending = if line.ends_with(b"\r\n") {
                    &b"\r\n"[..]
                } else if line.ends_with(b"\n") {
                    &b"\n"[..]
                } else {
                    &[]
                };
                filtered.extend_from_slice(ending);
            }
            None => filtered.extend_from_slice(line),
        }
    }
    let mut reader = LineCounter::new(std::io::Cursor::new(filtered));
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
    model.warnings.extend(libs.warnings);
    Ok(model)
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
        return Err(non_finite_error(path));
    }
    Ok(Model {
        mesh,
        materials,
        warnings,
    })
}

/// The checking pass (see the module documentation): face indices, text
/// encoding and the triangle limit, each error with its line.
fn scan(path: &Path) -> Result<()> {
    let file = File::open(path).map_err(|e| io_error(path, e))?;
    let mut reader = BufReader::new(file);
    let mut bytes = Vec::new();
    // Vertices, texture coordinates and normals defined so far.
    let mut counts = [0i64; 3];
    let mut triangles = 0usize;
    let mut line_no = 0;
    loop {
        bytes.clear();
        if reader
            .read_until(b'\n', &mut bytes)
            .map_err(|e| io_error(path, e))?
            == 0
        {
            return Ok(());
        }
        line_no += 1;
        let at = |message: String| parse_error_at(path, line_no, message);
        let line = std::str::from_utf8(&bytes)
            .map_err(|_| at("the line is not UTF-8 text".to_string()))?;
        let mut words = strip_comment(line).split_whitespace();
        match words.next() {
            Some("v") => counts[0] += 1,
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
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
            }
            _ => {}
        }
    }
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

/// Finds the first `v`, `vt` or `vn` line with a non-finite number (a `w`
/// that makes the position infinite counts) and reports it. Only called once
/// the loaded mesh is known to hold one.
fn non_finite_error(path: &Path) -> Error {
    let fallback = || Error::parse(path, "a vertex has a non-finite coordinate (nan or inf)");
    let Ok(file) = File::open(path) else {
        return fallback();
    };
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let Ok(line) = line else {
            return fallback();
        };
        let mut words = strip_comment(&line).split_whitespace();
        let kind = match words.next() {
            Some("v") => "vertex position",
            Some("vt") => "texture coordinate",
            Some("vn") => "normal",
            _ => continue,
        };
        let nums: Vec<f32> = words.filter_map(|w| w.parse().ok()).collect();
        let mut bad = nums.iter().any(|x| !x.is_finite());
        if kind == "vertex position" && nums.len() == 4 {
            bad |= nums[..3].iter().any(|x| !(x / nums[3]).is_finite());
        }
        if bad {
            return parse_error_at(
                path,
                i + 1,
                format!(
                    "{kind} has a non-finite coordinate (nan or inf): '{}'",
                    line.trim()
                ),
            );
        }
    }
    fallback()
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
    for (i, line) in reader.lines().enumerate() {
        let line_no = i + 1;
        let at = |message: String| parse_error_at(path, line_no, message);
        let line = line.map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => at("the line is not UTF-8 text".to_string()),
            _ => io_error(path, e),
        })?;
        let line = strip_comment(&line).trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else {
            continue;
        };
        if key == "newmtl" {
            let name = line[key.len()..].trim();
            if name.is_empty() {
                return Err(at("newmtl needs a material name".to_string()));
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
        let args: Vec<&str> = words.collect();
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
                let v = number(&args, &mut extra).map_err(|m| at(format!("Ni: {m}")))?;
                if v <= 0.0 {
                    return Err(at(format!("Ni: index of refraction {v} must be positive")));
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
