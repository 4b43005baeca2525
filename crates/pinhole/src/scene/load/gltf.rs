//! glTF 2.0 (`.gltf` with external or data-URI buffers, `.glb`) into a
//! whole [`Scene`]: the node hierarchy, meshes (instanced when reused),
//! POINTS and LINE* primitives as `scene::primitives` sets, materials
//! mapped onto the notes' illumination model, textures, cameras and
//! KHR_lights_punctual lights.
//!
//! Produced from files on disk; consumed by [`super::load_scene`], the CLI
//! and the Python bindings. The `gltf` crate parses and validates the JSON
//! (without its `import` feature: this module resolves buffers and images
//! itself, so that a URI can never reach outside the model's folder, and
//! reads every accessor with its own bounds-checked reader, so no file can
//! make it read out of bounds or panic).
//!
//! The mapping onto pinhole (docs/ARCHITECTURE.md, "glTF 2.0", is the
//! reference):
//! - metallic-roughness to the notes' coefficients: `k_d = base·(1 − m)`,
//!   `F0 = mix(0.04, base, m)`, `n = (2/α² − 2)/4` with `α = roughness²`
//!   (the Phong exponent on `R·V` of the Blinn–Phong lobe matching
//!   Beckmann's), clamped to [`MIN_SHININESS`, `MAX_SHININESS`];
//!   `k_s = F0`; `k_a = min(k_d + F0, 1)`.
//!   A metallicRoughness texture contributes its mean metallic and roughness
//!   (the notes' model has no per-texel `k_s` or `n`);
//! - texture coordinates flipped to pinhole's GL convention, `v' = 1 − v`,
//!   KHR_texture_transform conjugated by the same flip;
//! - point and spot lights fall off with the inverse square,
//!   `f_att = min(1, 1/d²)`, their intensity (candela) times colour is `I_p`;
//!   a spot's smooth cone becomes Warn's `cos^e` cut at the outer angle,
//!   with `e` chosen so the light is halved midway between the cones.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use base64::Engine as _;
use glam::{Affine2, Mat2, Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::MAX_TRIANGLES;
use crate::camera::{Camera, Projection, View};
use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::primitives::strip_segments;
use crate::scene::{
    AlphaMode, Filter, Light, Material, NodeId, Sampler, Scene, Texture, TextureMap, Wrap,
};
use crate::scene::{PrimitiveKind, PrimitiveMesh};

/// Extensions this loader implements; a file may require them.
pub const SUPPORTED_EXTENSIONS: [&str; 4] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// The smallest Phong exponent a glTF material maps to (roughness 1).
pub const MIN_SHININESS: f32 = 1.0;
/// The largest Phong exponent a glTF material maps to (roughness near 0:
/// a mirror-like highlight one pixel wide would alias).
pub const MAX_SHININESS: f32 = 1000.0;

/// The most nodes a scene may have (the JSON bounds them anyway; this
/// keeps a hostile file's node count from reaching the scene graph).
pub const MAX_NODES: usize = 1_000_000;

/// A glTF file loaded as a scene.
#[derive(Clone, Debug)]
pub struct GltfScene {
    /// The scene graph of the file's default scene (or scene 0), with its
    /// lights. `Scene::lights` is empty when the file has none.
    pub scene: Scene,
    /// The cameras met in the scene's nodes, in node order: the node's (or
    /// camera's) name and the camera in world coordinates, with the file's
    /// aspect ratio (1 when it gives none; see [`fit_aspect`]).
    pub cameras: Vec<(String, Camera)>,
    /// What the loader overlooked (an optional extension, a missing
    /// texture, a skin), one sentence each, each once.
    pub warnings: Vec<String>,
}

/// Loads a `.gltf` or `.glb` file. Errors: [`Error::Io`] for a file that
/// cannot be read (the model, or a buffer it names), [`Error::Parse`]
/// naming the file for malformed content (bad JSON, a truncated GLB,
/// accessors outside their buffers, indices out of range, a URI leaving
/// the model's folder), [`Error::Unsupported`] for a required extension
/// this loader lacks, [`Error::Limits`] past [`MAX_TRIANGLES`].
pub fn load(path: &Path) -> Result<GltfScene> {
    let bytes = std::fs::read(path).map_err(|e| super::io_error(path, e))?;
    from_bytes(path, &bytes)
}

/// Loads glTF or GLB content held in memory; `path` names it in messages
/// and its folder resolves relative URIs.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<GltfScene> {
    let mut loader = Loader::new(path)?;
    let (json, bin) = if bytes.starts_with(b"glTF") {
        let (json, bin) = split_glb(path, bytes)?;
        (json, bin.map(<[u8]>::to_vec))
    } else {
        (bytes, None)
    };
    let mut root: gltf::json::Root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| Error::parse(path, format!("not valid glTF JSON: {e}")))?;
    loader.check_extensions(&mut root)?;
    let document = gltf::Document::from_json(root).map_err(|e| loader.gltf_error(e))?;
    loader.load_buffers(&document, bin)?;
    loader.build(&document)
}

/// Returns `camera` with its projection refitted to an image of aspect
/// `aspect` (width over height), keeping its vertical extent: a
/// perspective keeps `yfov`, an orthographic its `ymag`.
pub fn fit_aspect(camera: &Camera, aspect: f32) -> Result<Camera> {
    let projection = match camera.projection {
        Projection::Perspective {
            fovy, near, far, ..
        } => Projection::perspective_fovy(fovy, aspect, near, far)?,
        Projection::Orthographic {
            bottom,
            top,
            near,
            far,
            ..
        } => {
            let half = 0.5 * (top - bottom) * aspect;
            Projection::orthographic(-half, half, bottom, top, near, far)?
        }
        other => other,
    };
    Camera::new(camera.view, projection)
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk,
/// checking every length against the bytes present (a truncated file is a
/// parse error, never a short read).
fn split_glb<'a>(path: &Path, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    let bad = |m: String| Error::parse(path, format!("malformed GLB: {m}"));
    let u32_at = |at: usize| -> Option<u32> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (u32_at(4), u32_at(8)) else {
        return Err(bad(format!(
            "{} bytes, shorter than the 12-byte header (truncated file?)",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(bad(format!("container version {version}, expected 2")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(bad(format!(
            "header says {length} bytes but the file has {} (truncated file?)",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut chunks = Vec::new();
    while at < length {
        let (Some(len), Some(kind)) = (u32_at(at), u32_at(at + 4)) else {
            return Err(bad(format!("chunk header at byte {at} is cut short")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= length)
            .ok_or_else(|| {
                bad(format!(
                    "chunk at byte {at} claims {len} bytes, past the end of the file (truncated file?)"
                ))
            })?;
        chunks.push((kind, &bytes[start..end]));
        // Chunks are 4-byte aligned; a last chunk may omit the padding.
        at = (end + 3) & !3;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.first() {
        Some(&(JSON, json)) => {
            let bin = chunks.get(1).filter(|c| c.0 == BIN).map(|c| c.1);
            Ok((json, bin))
        }
        Some(_) => Err(bad("the first chunk is not JSON".into())),
        None => Err(bad("no JSON chunk".into())),
    }
}

/// Percent-decodes a URI path (`%20` → space); malformed escapes stay.
fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(v) = hex {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// A mesh built once and its material slots, shared by the nodes using it.
type SharedMesh = (Arc<Mesh>, Vec<Material>);

/// Per-load state: the file, its folder, its buffers and the caches that
/// make shared meshes, materials and images shared in the scene too.
struct Loader {
    path: PathBuf,
    folder: PathBuf,
    buffers: Vec<Vec<u8>>,
    warnings: Vec<String>,
    /// Warnings from `&self` methods (URIs found ignoring letter case),
    /// moved into `warnings` at the end.
    path_warnings: std::cell::RefCell<Vec<String>>,
    textures: HashMap<(usize, bool), Option<Arc<Texture>>>,
    metal_rough: HashMap<usize, Option<(f32, f32)>>,
    materials: HashMap<Option<usize>, Material>,
    meshes: HashMap<usize, Option<SharedMesh>>,
    /// The POINTS and LINES* primitives of each mesh, read with its
    /// triangles: geometry, base colour and emissive colour.
    primitive_sets: HashMap<usize, Vec<PrimitiveSet>>,
}

/// A points or lines primitive as loaded: its geometry and unlit colours.
type PrimitiveSet = (Arc<PrimitiveMesh>, Vec3, Vec3);

impl Loader {
    fn new(path: &Path) -> Result<Loader> {
        let folder = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        Ok(Loader {
            path: path.to_path_buf(),
            folder,
            buffers: Vec::new(),
            warnings: Vec::new(),
            path_warnings: Default::default(),
            textures: HashMap::new(),
            metal_rough: HashMap::new(),
            materials: HashMap::new(),
            meshes: HashMap::new(),
            primitive_sets: HashMap::new(),
        })
    }

    fn parse(&self, message: impl Into<String>) -> Error {
        Error::parse(&self.path, message)
    }

    fn warn(&mut self, message: String) {
        if !self.warnings.contains(&message) {
            self.warnings.push(message);
        }
    }

    fn gltf_error(&self, e: gltf::Error) -> Error {
        match e {
            gltf::Error::Validation(errors) => {
                let list: Vec<String> = errors
                    .iter()
                    .take(5)
                    .map(|(p, e)| format!("{p}: {e}"))
                    .collect();
                let more = if errors.len() > 5 {
                    format!(" (and {} more)", errors.len() - 5)
                } else {
                    String::new()
                };
                self.parse(format!("invalid glTF: {}{more}", list.join("; ")))
            }
            other => self.parse(format!("invalid glTF: {other}")),
        }
    }

    /// A required extension we lack is an error naming it; an optional one
    /// a warning. KHR_mesh_quantization needs nothing of the `gltf` crate
    /// (our accessor reader takes every component type), so it is removed
    /// from the list the crate's validation checks.
    fn check_extensions(&mut self, root: &mut gltf::json::Root) -> Result<()> {
        for ext in &root.extensions_required {
            if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
                return Err(Error::Unsupported(format!(
                    "{}: the file requires the glTF extension {ext}, which pinhole does not implement (supported: {})",
                    self.path.display(),
                    SUPPORTED_EXTENSIONS.join(", ")
                )));
            }
        }
        let used = root.extensions_used.clone();
        for ext in used {
            if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
                self.warn(format!(
                    "the optional glTF extension {ext} is not supported and is ignored"
                ));
            }
        }
        root.extensions_required
            .retain(|e| e != "KHR_mesh_quantization");
        // The `gltf` crate's validation indexes the POSITION accessor
        // without a bounds check: check it first.
        for (m, mesh) in root.meshes.iter().enumerate() {
            for (p, prim) in mesh.primitives.iter().enumerate() {
                for (semantic, index) in &prim.attributes {
                    if index.value() >= root.accessors.len() {
                        return Err(self.parse(format!(
                            "mesh {m} primitive {p}: attribute {semantic:?} names accessor {}, but there are {}",
                            index.value(),
                            root.accessors.len()
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// Resolves a URI relative to the model's folder, refusing absolute
    /// paths, other schemes and `..`, and (after following links) anything
    /// that lands outside the folder. A file not found as written is looked
    /// up ignoring letter case (`paths::find`, with a warning).
    fn resolve(&self, what: &str, uri: &str) -> Result<PathBuf> {
        let escapes = || {
            self.parse(format!(
                "{what}: uri '{uri}' leaves the model's folder (only relative paths inside it are allowed)"
            ))
        };
        if uri.contains("://") || uri.starts_with('/') || uri.starts_with('\\') {
            return Err(escapes());
        }
        let decoded = String::from_utf8(percent_decode(uri))
            .map_err(|_| self.parse(format!("{what}: uri '{uri}' is not UTF-8")))?;
        let relative = Path::new(&decoded);
        if decoded.contains('\\')
            || decoded.contains(':')
            || relative
                .components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(escapes());
        }
        let mut full = self.folder.join(relative);
        // Written on a case-insensitive file system? Take the one match.
        let found = super::paths::find(&full);
        if let Some(w) = found.warning(&format!("{what}: uri '{uri}'")) {
            self.path_warnings.borrow_mut().push(w);
        }
        if let super::paths::Found::Case(p) = found {
            full = p;
        }
        // Links inside the folder may still point out of it.
        if let (Ok(real), Ok(base)) = (full.canonicalize(), self.folder.canonicalize()) {
            if !real.starts_with(&base) {
                return Err(escapes());
            }
        }
        Ok(full)
    }

    /// The bytes of a URI: a base64 data URI or a file in the folder.
    fn uri_bytes(&self, what: &str, uri: &str) -> Result<Vec<u8>> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let (header, data) = rest
                .split_once(',')
                .ok_or_else(|| self.parse(format!("{what}: data URI without a comma")))?;
            if !header.ends_with(";base64") {
                return Err(Error::Unsupported(format!(
                    "{}: {what}: only base64 data URIs are supported",
                    self.path.display()
                )));
            }
            return base64::engine::general_purpose::STANDARD
                .decode(data.trim())
                .map_err(|e| self.parse(format!("{what}: bad base64 in data URI: {e}")));
        }
        let file = self.resolve(what, uri)?;
        std::fs::read(&file).map_err(|e| super::io_error(&file, e))
    }

    fn load_buffers(&mut self, doc: &gltf::Document, mut bin: Option<Vec<u8>>) -> Result<()> {
        for buffer in doc.buffers() {
            let what = format!("buffer {}", buffer.index());
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => bin.take().ok_or_else(|| {
                    self.parse(format!("{what} is the GLB's BIN chunk, which is missing"))
                })?,
                gltf::buffer::Source::Uri(uri) => self.uri_bytes(&what, uri)?,
            };
            if data.len() < buffer.length() {
                return Err(self.parse(format!(
                    "{what}: byteLength {} but only {} bytes present",
                    buffer.length(),
                    data.len()
                )));
            }
            self.buffers.push(data);
        }
        Ok(())
    }

    /// The bytes of a buffer view, bounds-checked.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8]> {
        let data = &self.buffers[view.buffer().index()];
        view.offset()
            .checked_add(view.length())
            .and_then(|end| data.get(view.offset()..end))
            .ok_or_else(|| {
                self.parse(format!(
                    "buffer view {}: bytes {}..+{} lie outside buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    data.len()
                ))
            })
    }

    /// Reads an accessor as `count × width` floats (integer components
    /// normalised where the accessor says so), every byte bounds-checked,
    /// sparse substitutions applied.
    fn read_floats(&self, acc: &gltf::Accessor, width: usize) -> Result<Vec<f32>> {
        let what = format!("accessor {}", acc.index());
        let dims = acc.dimensions().multiplicity();
        if !matches!(
            acc.dimensions(),
            Dimensions::Scalar | Dimensions::Vec2 | Dimensions::Vec3 | Dimensions::Vec4
        ) || dims < width
        {
            return Err(self.parse(format!(
                "{what}: type {:?}, expected at least {width} components",
                acc.dimensions()
            )));
        }
        let count = acc.count();
        let mut out = vec![
            0.0f32;
            count.checked_mul(width).ok_or_else(
                || self.parse(format!("{what}: count {count} too large"))
            )?
        ];
        if let Some(view) = acc.view() {
            let elements = self.elements(acc, &view, count)?;
            let size = acc.data_type().size();
            let normalized = acc.normalized();
            for i in 0..count {
                let base = elements.start + i * elements.stride;
                for c in 0..width {
                    out[i * width + c] =
                        component(elements.bytes, base + c * size, acc.data_type(), normalized);
                }
            }
        }
        if let Some(sparse) = acc.sparse() {
            let indices = self.sparse_indices(&what, &sparse, count)?;
            let values = sparse.values();
            let view = values.view();
            let bytes = self.view_bytes(&view)?;
            let size = acc.data_type().size();
            let elem = size * dims;
            let need = values
                .offset()
                .saturating_add(indices.len().saturating_mul(elem));
            if need > bytes.len() {
                return Err(self.parse(format!(
                    "{what}: sparse values need {need} bytes, buffer view {} has {}",
                    view.index(),
                    bytes.len()
                )));
            }
            for (k, &i) in indices.iter().enumerate() {
                for c in 0..width {
                    out[i * width + c] = component(
                        bytes,
                        values.offset() + k * elem + c * size,
                        acc.data_type(),
                        acc.normalized(),
                    );
                }
            }
        }
        Ok(out)
    }

    /// The indices of primitive `prim` of `n` vertices, each checked to
    /// name one of them; without an index accessor, `0..n`.
    fn primitive_indices(&self, prim: &gltf::Primitive, n: usize, what: &str) -> Result<Vec<u32>> {
        match prim.indices() {
            Some(a) => {
                let ix = self.read_indices(&a)?;
                if let Some(&bad) = ix.iter().find(|&&i| i as usize >= n) {
                    return Err(self.parse(format!(
                        "{what}: index {bad} out of range: the primitive has {n} vertices"
                    )));
                }
                Ok(ix)
            }
            None => {
                let n32 = u32::try_from(n).map_err(|_| {
                    Error::Limits(format!("{}: {what}: {n} vertices", self.path.display()))
                })?;
                Ok((0..n32).collect())
            }
        }
    }

    /// Reads an accessor of unsigned integers (indices).
    fn read_indices(&self, acc: &gltf::Accessor) -> Result<Vec<u32>> {
        let what = format!("accessor {}", acc.index());
        if acc.dimensions() != Dimensions::Scalar
            || !matches!(
                acc.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            )
        {
            return Err(self.parse(format!(
                "{what}: indices must be unsigned scalars, not {:?} {:?}",
                acc.data_type(),
                acc.dimensions()
            )));
        }
        let count = acc.count();
        let mut out = vec![0u32; count];
        if let Some(view) = acc.view() {
            let el = self.elements(acc, &view, count)?;
            for (i, o) in out.iter_mut().enumerate() {
                *o = uint(el.bytes, el.start + i * el.stride, acc.data_type());
            }
        }
        if let Some(sparse) = acc.sparse() {
            let indices = self.sparse_indices(&what, &sparse, count)?;
            let values = sparse.values();
            let bytes = self.view_bytes(&values.view())?;
            let size = acc.data_type().size();
            if values.offset() + indices.len() * size > bytes.len() {
                return Err(self.parse(format!("{what}: sparse values outside their view")));
            }
            for (k, &i) in indices.iter().enumerate() {
                out[i] = uint(bytes, values.offset() + k * size, acc.data_type());
            }
        }
        Ok(out)
    }

    fn sparse_indices(
        &self,
        what: &str,
        sparse: &gltf::accessor::sparse::Sparse,
        count: usize,
    ) -> Result<Vec<usize>> {
        use gltf::accessor::sparse::IndexType;
        let idx = sparse.indices();
        let bytes = self.view_bytes(&idx.view())?;
        let (ty, size) = match idx.index_type() {
            IndexType::U8 => (DataType::U8, 1),
            IndexType::U16 => (DataType::U16, 2),
            IndexType::U32 => (DataType::U32, 4),
        };
        let n = sparse.count();
        if n > count
            || idx
                .offset()
                .checked_add(n.saturating_mul(size))
                .map_or(true, |end| end > bytes.len())
        {
            return Err(self.parse(format!(
                "{what}: {n} sparse indices do not fit their buffer view or exceed the count {count}"
            )));
        }
        (0..n)
            .map(|k| {
                let i = uint(bytes, idx.offset() + k * size, ty) as usize;
                if i < count {
                    Ok(i)
                } else {
                    Err(self.parse(format!(
                        "{what}: sparse index {i} out of range (count {count})"
                    )))
                }
            })
            .collect()
    }

    /// Checks that `count` elements of `acc` lie inside `view` and returns
    /// where they are.
    fn elements<'b>(
        &'b self,
        acc: &gltf::Accessor,
        view: &gltf::buffer::View,
        count: usize,
    ) -> Result<Elements<'b>> {
        let bytes = self.view_bytes(view)?;
        let size = acc.size();
        let stride = view.stride().unwrap_or(size);
        if stride < size {
            return Err(self.parse(format!(
                "buffer view {}: byteStride {stride} is smaller than accessor {}'s element of {size} bytes",
                view.index(),
                acc.index()
            )));
        }
        if count > 0 {
            let end = (count as u64 - 1)
                .checked_mul(stride as u64)
                .and_then(|x| x.checked_add(size as u64))
                .and_then(|x| x.checked_add(acc.offset() as u64));
            if end.map_or(true, |e| e > bytes.len() as u64) {
                return Err(self.parse(format!(
                    "accessor {}: {count} elements of {size} bytes (stride {stride}) from byte {} overrun buffer view {} of {} bytes",
                    acc.index(),
                    acc.offset(),
                    view.index(),
                    bytes.len()
                )));
            }
        }
        Ok(Elements {
            bytes,
            start: acc.offset(),
            stride,
        })
    }

    /// Walks the default scene (or scene 0) into a pinhole scene.
    fn build(mut self, doc: &gltf::Document) -> Result<GltfScene> {
        let mut scene = Scene::default();
        if doc.nodes().len() > MAX_NODES {
            return Err(Error::Limits(format!(
                "{}: {} nodes exceed the limit of {MAX_NODES}",
                self.path.display(),
                doc.nodes().len()
            )));
        }
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                return Err(self.parse("the file has no scene to render"));
            }
        };
        let mut cameras = Vec::new();
        let mut visited = vec![false; doc.nodes().len()];
        let mut triangles = 0usize;
        let mut primitives = 0usize;
        let mut stack: Vec<(gltf::Node, NodeId)> =
            roots.into_iter().rev().map(|n| (n, Scene::ROOT)).collect();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(self.parse(format!(
                    "node {} has two parents or is its own ancestor (the nodes must form trees)",
                    node.index()
                )));
            }
            let local = self.local_transform(&node)?;
            let name = node
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("node {}", node.index()));
            let id = scene.add_node(parent, &name, local);
            if let Some(mesh) = node.mesh() {
                if let Some((m, materials)) = self.mesh(&mesh)? {
                    triangles = triangles.saturating_add(m.triangle_count());
                    if triangles > MAX_TRIANGLES {
                        return Err(Error::Limits(format!(
                            "{}: the scene's {triangles}+ triangles (counting instances) exceed the limit of {MAX_TRIANGLES}",
                            self.path.display()
                        )));
                    }
                    let label = mesh.name().map(str::to_string).unwrap_or(name.clone());
                    scene.add_instance(id, &label, m, materials);
                }
                let label = mesh.name().map(str::to_string).unwrap_or(name.clone());
                for (m, color, emissive) in self
                    .primitive_sets
                    .get(&mesh.index())
                    .cloned()
                    .unwrap_or_default()
                {
                    primitives = primitives.saturating_add(m.count());
                    if primitives > MAX_TRIANGLES {
                        return Err(Error::Limits(format!(
                            "{}: the scene's {primitives}+ points and segments (counting instances) exceed the limit of {MAX_TRIANGLES}",
                            self.path.display()
                        )));
                    }
                    scene.add_primitives(id, &label, m, color, emissive);
                }
            }
            if node.skin().is_some() {
                self.warn(
                    "skins are not supported: skinned meshes are drawn in their bind pose".into(),
                );
            }
            let world = scene.world_from_node(id);
            if let Some(cam) = node.camera() {
                let label = cam.name().map(str::to_string).unwrap_or(name.clone());
                cameras.push((label, cam, world));
            }
            if let Some(light) = node.light() {
                let l = self.light(&light, world)?;
                scene.lights.push(l);
            }
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, id)));
        }
        if scene.objects.is_empty() && scene.primitives.is_empty() {
            return Err(self.parse("no triangles, lines or points in the file's scene"));
        }
        if doc.animations().next().is_some() {
            self.warn("animations are not supported: the scene is shown at rest".into());
        }
        let bounds = scene.bounds();
        let cameras = cameras
            .into_iter()
            .map(|(label, cam, world)| {
                let c = self.camera(&cam, world, &bounds)?;
                Ok((label, c))
            })
            .collect::<Result<Vec<_>>>()?;
        for w in self.path_warnings.take() {
            self.warn(w);
        }
        Ok(GltfScene {
            scene,
            cameras,
            warnings: self.warnings,
        })
    }

    fn local_transform(&self, node: &gltf::Node) -> Result<Mat4> {
        let m = match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => Mat4::from_cols_array_2d(&matrix),
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = Quat::from_array(rotation);
                let len = q.length();
                if !(len.is_finite() && len > 1e-6) {
                    return Err(self.parse(format!(
                        "node {}: rotation {rotation:?} is not a unit quaternion",
                        node.index()
                    )));
                }
                let q = q / len;
                Mat4::from_scale_rotation_translation(
                    Vec3::from_array(scale),
                    q,
                    Vec3::from_array(translation),
                )
            }
        };
        if !m.is_finite() {
            return Err(self.parse(format!(
                "node {}: transform has a non-finite entry",
                node.index()
            )));
        }
        Ok(m)
    }

    /// The pinhole mesh of a glTF mesh (all its triangle primitives, one
    /// material slot each), built once and shared by every node using it.
    fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<Option<SharedMesh>> {
        if let Some(m) = self.meshes.get(&mesh.index()) {
            return Ok(m.clone());
        }
        let label = match mesh.name() {
            Some(n) => format!("mesh {} '{n}'", mesh.index()),
            None => format!("mesh {}", mesh.index()),
        };
        let mut out = Mesh::default();
        let mut materials = Vec::new();
        let mut slots: HashMap<Option<usize>, u32> = HashMap::new();
        let mut any_uvs = false;
        let mut uv_missing = false;
        // Per vertex: whether its tangent came from the file; and whether
        // the mesh needs tangents at all (a file gives them, or a material
        // has a normal map).
        let mut tangent_given: Vec<bool> = Vec::new();
        let mut want_tangents = false;
        for prim in mesh.primitives() {
            let what = format!("{label} primitive {}", prim.index());
            let mode = prim.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                // Drawn by the point and line rasterizers (scene::primitives).
                self.points_or_lines(mesh.index(), &prim, &what)?;
                continue;
            }
            if prim.morph_targets().next().is_some() {
                self.warn(format!("{what}: morph targets are ignored"));
            }
            let pos = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.parse(format!("{what}: no POSITION attribute")))?;
            let positions = self.read_floats(&pos, 3)?;
            let n = pos.count();
            let normals = match prim.get(&gltf::Semantic::Normals) {
                Some(a) => Some(self.check_count(&what, "NORMAL", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 3))
            .transpose()?;
            let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
                Some(a) => Some(self.check_count(&what, "TEXCOORD_0", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 2))
            .transpose()?;
            let tangents = match prim.get(&gltf::Semantic::Tangents) {
                Some(a) => Some(self.check_count(&what, "TANGENT", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 4))
            .transpose()?;
            let indices = self.primitive_indices(&prim, n, &what)?;
            let tris = triangulate(mode, &indices);
            if tris.len() > MAX_TRIANGLES {
                return Err(Error::Limits(format!(
                    "{}: {what}: {} triangles exceed the limit of {MAX_TRIANGLES}",
                    self.path.display(),
                    tris.len()
                )));
            }
            if tris.is_empty() {
                continue;
            }
            let slot = match slots.get(&prim.material().index()) {
                Some(&s) => s,
                None => {
                    let s = materials.len() as u32;
                    materials.push(self.material(&prim.material())?);
                    slots.insert(prim.material().index(), s);
                    s
                }
            };
            let p = |i: u32| Vec3::from_slice(&positions[3 * i as usize..3 * i as usize + 3]);
            let uv = |i: u32| {
                uvs.as_ref().map(|u| {
                    let (s, t) = (u[2 * i as usize], u[2 * i as usize + 1]);
                    Vec2::new(s, 1.0 - t) // glTF's v runs down the image
                })
            };
            let tangent = |i: u32| {
                tangents.as_ref().map_or(Vec4::ZERO, |t| {
                    Vec4::from_slice(&t[4 * i as usize..4 * i as usize + 4])
                })
            };
            want_tangents |= tangents.is_some() || materials[slot as usize].normal_map.is_some();
            any_uvs |= uvs.is_some();
            uv_missing |= uvs.is_none();
            let base = out.positions.len();
            if base + 3 * tris.len() > u32::MAX as usize || base + n > u32::MAX as usize {
                return Err(Error::Limits(format!(
                    "{}: {label} has more than 2^32 vertices",
                    self.path.display()
                )));
            }
            match &normals {
                Some(nrm) => {
                    // Shared vertices, the file's normals.
                    for i in 0..n as u32 {
                        out.positions.push(p(i));
                        out.normals
                            .push(Vec3::from_slice(&nrm[3 * i as usize..3 * i as usize + 3]));
                        out.uvs.push(uv(i).unwrap_or(Vec2::ZERO));
                        out.tangents.push(tangent(i));
                        tangent_given.push(tangents.is_some());
                    }
                    let b = base as u32;
                    out.triangles.extend(tris.iter().map(|t| t.map(|i| i + b)));
                }
                None => {
                    // The spec asks for flat normals: three vertices per
                    // triangle, each with the face normal.
                    for t in &tris {
                        let [a, b, c] = t.map(p);
                        let fnrm = (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Z);
                        let v0 = out.positions.len() as u32;
                        for &i in t {
                            out.positions.push(p(i));
                            out.normals.push(fnrm);
                            out.uvs.push(uv(i).unwrap_or(Vec2::ZERO));
                            out.tangents.push(tangent(i));
                            tangent_given.push(tangents.is_some());
                        }
                        out.triangles.push([v0, v0 + 1, v0 + 2]);
                    }
                }
            }
            out.material_ids
                .extend(std::iter::repeat(slot).take(tris.len()));
        }
        if out.triangles.is_empty() {
            self.meshes.insert(mesh.index(), None);
            return Ok(None);
        }
        if !any_uvs {
            out.uvs.clear();
        } else if uv_missing {
            self.warn(format!(
                "{label}: some primitives lack TEXCOORD_0; they get (0, 0)"
            ));
        }
        if out.material_ids.iter().all(|&m| m == 0) {
            out.material_ids.clear();
        }
        let what = format!("{}: {label}", self.path.display());
        let given = std::mem::take(&mut out.tangents);
        let invalid = |e: Error| match e {
            Error::InvalidParameter(m) => self.parse(
                m.strip_prefix(&format!("{}: ", self.path.display()))
                    .unwrap_or(&m)
                    .to_string(),
            ),
            other => other,
        };
        out.validate(&what).map_err(invalid)?;
        if want_tangents {
            // The file's TANGENT where given (and usable), else generated
            // from the final normals and the uvs (`geometry::tangent`).
            out.compute_tangents();
            for ((t, g), from_file) in out.tangents.iter_mut().zip(given).zip(tangent_given) {
                if from_file && g.is_finite() && g.truncate().length_squared() > 0.0 {
                    *t = g;
                }
            }
            out.validate(&what).map_err(invalid)?;
        }
        let entry = Some((Arc::new(out), materials));
        self.meshes.insert(mesh.index(), entry.clone());
        Ok(entry)
    }

    /// Reads a POINTS, LINES, LINE_LOOP or LINE_STRIP primitive of mesh
    /// `mesh` into `primitive_sets`: positions, COLOR_0 where present,
    /// indices checked as for triangles; strips and loops expanded into
    /// segments. The colour is the material's base colour factor and its
    /// emissive factor (unlit; textures are not used).
    fn points_or_lines(&mut self, mesh: usize, prim: &gltf::Primitive, what: &str) -> Result<()> {
        let mode = prim.mode();
        let pos = prim
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| self.parse(format!("{what}: no POSITION attribute")))?;
        let n = pos.count();
        if n > MAX_TRIANGLES {
            return Err(Error::Limits(format!(
                "{}: {what}: {n} vertices exceed the limit of {MAX_TRIANGLES}",
                self.path.display()
            )));
        }
        let positions: Vec<Vec3> = self
            .read_floats(&pos, 3)?
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect();
        let colors: Vec<Vec3> = match prim.get(&gltf::Semantic::Colors(0)) {
            Some(a) => {
                let a = self.check_count(what, "COLOR_0", &a, n)?;
                self.read_floats(&a, 3)?
                    .chunks_exact(3)
                    .map(Vec3::from_slice)
                    .collect()
            }
            None => Vec::new(),
        };
        let indices = self.primitive_indices(prim, n, what)?;
        let (kind, indices) = match mode {
            Mode::Points => (PrimitiveKind::Points, indices),
            Mode::Lines => {
                let whole = indices.len() & !1;
                (PrimitiveKind::Lines, indices[..whole].to_vec())
            }
            Mode::LineStrip => (PrimitiveKind::Lines, strip_segments(&indices, false)),
            _ => (PrimitiveKind::Lines, strip_segments(&indices, true)),
        };
        if indices.is_empty() {
            return Ok(());
        }
        let material = prim.material();
        let (color, emissive) = match material.index() {
            // glTF's default material: white.
            None => (Vec3::ONE, Vec3::ZERO),
            Some(_) => {
                let [r, g, b, _] = material.pbr_metallic_roughness().base_color_factor();
                let strength = material.emissive_strength().unwrap_or(1.0);
                if material
                    .pbr_metallic_roughness()
                    .base_color_texture()
                    .is_some()
                    || material.emissive_texture().is_some()
                {
                    self.warn(format!(
                        "{what}: points and lines use their material's colour factors, not its textures"
                    ));
                }
                (
                    Vec3::new(r, g, b),
                    Vec3::from_array(material.emissive_factor()) * strength,
                )
            }
        };
        let set = PrimitiveMesh {
            kind,
            positions,
            colors,
            indices,
        };
        let name = format!("{}: {what}", self.path.display());
        set.validate(&name).map_err(|e| match e {
            Error::InvalidParameter(m) => self.parse(
                m.strip_prefix(&format!("{name}: "))
                    .map_or(m.clone(), |rest| format!("{what}: {rest}")),
            ),
            other => other,
        })?;
        if !(color.is_finite() && emissive.is_finite()) {
            return Err(self.parse(format!("{what}: a non-finite material factor")));
        }
        self.primitive_sets
            .entry(mesh)
            .or_default()
            .push((Arc::new(set), color, emissive));
        Ok(())
    }

    fn check_count<'d>(
        &self,
        what: &str,
        semantic: &str,
        acc: &gltf::Accessor<'d>,
        n: usize,
    ) -> Result<gltf::Accessor<'d>> {
        if acc.count() != n {
            return Err(self.parse(format!(
                "{what}: {semantic} has {} elements but POSITION has {n}",
                acc.count()
            )));
        }
        Ok(acc.clone())
    }

    /// The notes' material for a glTF material (see the module docs).
    fn material(&mut self, mat: &gltf::Material) -> Result<Material> {
        if let Some(m) = self.materials.get(&mat.index()) {
            return Ok(m.clone());
        }
        let Some(index) = mat.index() else {
            // No material: pinhole's neutral plastic, not glTF's default
            // (fully metallic and rough, which lit by Phong is near black).
            return Ok(Material::default());
        };
        let name = mat
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {index}"));
        let pbr = mat.pbr_metallic_roughness();
        let [r, g, b, a] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let mut metallic = pbr.metallic_factor();
        let mut roughness = pbr.roughness_factor();
        if let Some(info) = pbr.metallic_roughness_texture() {
            if let Some((m, r)) = self.metal_rough_mean(&info.texture()) {
                metallic *= m;
                roughness *= r;
            }
        }
        let metallic = metallic.clamp(0.0, 1.0);
        let roughness = roughness.clamp(0.0, 1.0);
        let coefficients = metallic_roughness(base, metallic, roughness);
        let diffuse_map = match pbr.base_color_texture() {
            Some(info) => self.texture_map(&name, &info, true),
            None => None,
        };
        let emissive_map = match mat.emissive_texture() {
            Some(info) => self.texture_map(&name, &info, true),
            None => None,
        };
        let strength = mat.emissive_strength().unwrap_or(1.0);
        // The normal map is data, not colour: decoded linear.
        let (normal_map, normal_scale) = match mat.normal_texture() {
            Some(nt) => {
                let map = self.normal_texture_map(&name, &nt);
                (map, nt.scale())
            }
            None => (None, 1.0),
        };
        if !normal_scale.is_finite() {
            return Err(self.parse(format!(
                "material {index}: normalTexture.scale is not finite"
            )));
        }
        if mat.occlusion_texture().is_some() {
            self.warn("occlusion textures are not used".into());
        }
        let m = Material {
            name,
            ambient: coefficients.ambient,
            diffuse: coefficients.diffuse,
            specular: coefficients.specular,
            shininess: coefficients.shininess,
            emissive: Vec3::from_array(mat.emissive_factor()) * strength,
            opacity: a.clamp(0.0, 1.0),
            reflectivity: Vec3::ZERO,
            // Blending is see-through, not refraction: no bending.
            ior: 1.0,
            diffuse_map,
            emissive_map,
            normal_map,
            normal_scale,
            alpha_mode: match mat.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => {
                    AlphaMode::Mask(mat.alpha_cutoff().unwrap_or(0.5))
                }
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            double_sided: mat.double_sided(),
        };
        if !(m.ambient.is_finite()
            && m.diffuse.is_finite()
            && m.specular.is_finite()
            && m.emissive.is_finite()
            && m.opacity.is_finite())
        {
            return Err(self.parse(format!("material {index}: a non-finite factor")));
        }
        self.materials.insert(mat.index(), m.clone());
        Ok(m)
    }

    /// A texture use: the image (decoded once per colour space), its
    /// sampler and its KHR_texture_transform, flipped to pinhole's uv
    /// convention. A missing or undecodable image is a warning, not an
    /// error: the material keeps its factors.
    fn texture_map(
        &mut self,
        material: &str,
        info: &gltf::texture::Info,
        srgb: bool,
    ) -> Option<TextureMap> {
        let tex = info.texture();
        let transform = info.texture_transform();
        let set = transform
            .as_ref()
            .and_then(|t| t.tex_coord())
            .unwrap_or(info.tex_coord());
        let transform = transform
            .map(|t| texture_transform(t.offset(), t.rotation(), t.scale()))
            .unwrap_or(Affine2::IDENTITY);
        self.map_of(material, tex, set, transform, srgb)
    }

    /// A material's normalTexture as a map, decoded linear. The crate
    /// offers no KHR_texture_transform accessor for it, so the extension's
    /// JSON is read here (offset, rotation, scale, texCoord, as for the
    /// other textures).
    fn normal_texture_map(
        &mut self,
        material: &str,
        nt: &gltf::material::NormalTexture,
    ) -> Option<TextureMap> {
        let ext = nt.extension_value("KHR_texture_transform");
        let num = |key: &str, i: usize, default: f32| {
            ext.and_then(|e| e.get(key))
                .and_then(|v| if i == usize::MAX { Some(v) } else { v.get(i) })
                .and_then(|v| v.as_f64())
                .map_or(default, |v| v as f32)
        };
        let transform = match ext {
            Some(_) => texture_transform(
                [num("offset", 0, 0.0), num("offset", 1, 0.0)],
                num("rotation", usize::MAX, 0.0),
                [num("scale", 0, 1.0), num("scale", 1, 1.0)],
            ),
            None => Affine2::IDENTITY,
        };
        if !transform.is_finite() {
            self.warn(format!(
                "material '{material}': the normal map's KHR_texture_transform is not finite; ignored"
            ));
            return None;
        }
        let set = ext
            .and_then(|e| e.get("texCoord"))
            .and_then(|v| v.as_u64())
            .map_or(nt.tex_coord(), |v| v.min(u32::MAX as u64) as u32);
        self.map_of(material, nt.texture(), set, transform, false)
    }

    /// A texture use of `tex` through uv set `set` (only 0 is read) and
    /// `transform` (already in pinhole's uv convention).
    fn map_of(
        &mut self,
        material: &str,
        tex: gltf::Texture,
        set: u32,
        transform: Affine2,
        srgb: bool,
    ) -> Option<TextureMap> {
        if set != 0 {
            self.warn(format!(
                "material '{material}': a texture uses TEXCOORD_{set}; pinhole reads TEXCOORD_0 only"
            ));
        }
        let texture = self.image(&tex.source(), srgb)?;
        let s = tex.sampler();
        use gltf::texture::{MagFilter, MinFilter, WrappingMode};
        let wrap = |w: WrappingMode| match w {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        };
        let sampler = Sampler {
            min_filter: match s.min_filter() {
                Some(MinFilter::Nearest | MinFilter::NearestMipmapNearest) => Filter::Nearest,
                Some(MinFilter::Linear | MinFilter::LinearMipmapNearest) => Filter::Bilinear,
                Some(MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear) | None => {
                    Filter::Trilinear
                }
            },
            mag_filter: match s.mag_filter() {
                Some(MagFilter::Nearest) => Filter::Nearest,
                Some(MagFilter::Linear) | None => Filter::Bilinear,
            },
            wrap_u: wrap(s.wrap_s()),
            wrap_v: wrap(s.wrap_t()),
        };
        Some(TextureMap {
            texture,
            sampler,
            transform,
        })
    }

    /// The encoded bytes of an image (a buffer view or a URI).
    fn image_bytes(&self, image: &gltf::Image) -> Result<Vec<u8>> {
        let what = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => Ok(self.view_bytes(&view)?.to_vec()),
            gltf::image::Source::Uri { uri, .. } => self.uri_bytes(&what, uri),
        }
    }

    fn decode(&self, image: &gltf::Image) -> Result<image::RgbaImage> {
        let bytes = self.image_bytes(image)?;
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| self.parse(format!("image {}: {e}", image.index())))?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(crate::scene::texture::MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(crate::scene::texture::MAX_TEXTURE_SIDE);
        reader.limits(limits);
        let img = reader
            .decode()
            .map_err(|e| self.parse(format!("image {}: cannot decode: {e}", image.index())))?;
        Ok(img.to_rgba8())
    }

    fn image(&mut self, image: &gltf::Image, srgb: bool) -> Option<Arc<Texture>> {
        let key = (image.index(), srgb);
        if let Some(t) = self.textures.get(&key) {
            return t.clone();
        }
        let name = image
            .name()
            .map(str::to_string)
            .or_else(|| match image.source() {
                gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                    Some(uri.to_string())
                }
                _ => None,
            })
            .unwrap_or_else(|| format!("image {}", image.index()));
        let texture = match self
            .decode(image)
            .and_then(|img| texture_from_rgba8(&name, &img, srgb))
        {
            Ok(t) => Some(Arc::new(t)),
            Err(e) => {
                self.warn(format!(
                    "texture '{name}' not loaded ({e}); its material keeps its factors"
                ));
                None
            }
        };
        self.textures.insert(key, texture.clone());
        texture
    }

    /// The mean metallic (blue) and roughness (green) of a
    /// metallicRoughness texture.
    fn metal_rough_mean(&mut self, tex: &gltf::Texture) -> Option<(f32, f32)> {
        let image = tex.source();
        if let Some(v) = self.metal_rough.get(&image.index()) {
            return *v;
        }
        let mean = match self.decode(&image) {
            Ok(img) => {
                let (mut g, mut b) = (0u64, 0u64);
                for p in img.pixels() {
                    g += p.0[1] as u64;
                    b += p.0[2] as u64;
                }
                let n = (img.width() as u64 * img.height() as u64).max(1) as f64 * 255.0;
                Some(((b as f64 / n) as f32, (g as f64 / n) as f32))
            }
            Err(e) => {
                self.warn(format!(
                    "metallic-roughness image {} not loaded ({e}); the factors are used alone",
                    image.index()
                ));
                None
            }
        };
        self.metal_rough.insert(image.index(), mean);
        mean
    }

    /// A KHR_lights_punctual light placed by its node's world transform
    /// (lights shine down the node's −z).
    fn light(&mut self, light: &gltf::khr_lights_punctual::Light, world: Mat4) -> Result<Light> {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from_array(light.color()) * light.intensity();
        if !color.is_finite() || color.min_element() < 0.0 {
            return Err(self.parse(format!(
                "light {}: colour times intensity {color} must be finite and non-negative",
                light.index()
            )));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world
            .transform_vector3(-Vec3::Z)
            .try_normalize()
            .ok_or_else(|| {
                self.parse(format!(
                    "light {}: its node's transform is singular",
                    light.index()
                ))
            })?;
        if light.range().is_some() {
            self.warn(
                "light range is ignored: lights fall off with the inverse square to infinity"
                    .into(),
            );
        }
        let inverse_square = [0.0, 0.0, 1.0];
        Ok(match light.kind() {
            Kind::Directional => Light::directional(direction, color),
            Kind::Point => Light::point(position, color).with_attenuation(inverse_square),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let (cone, falloff) = spot_cone(inner_cone_angle, outer_cone_angle);
                Light::spot(position, direction, cone, falloff, color)
                    .with_attenuation(inverse_square)
            }
        })
    }

    /// A glTF camera placed by its node's world transform (it looks down
    /// the node's −z, +y up). A perspective without `zfar` (infinite) gets a
    /// far plane just past the scene.
    fn camera(
        &self,
        cam: &gltf::Camera,
        world: Mat4,
        bounds: &crate::geometry::Aabb,
    ) -> Result<Camera> {
        let what = format!("camera {}", cam.index());
        let eye = world.transform_point3(Vec3::ZERO);
        let look = world.transform_vector3(-Vec3::Z);
        let up = world.transform_vector3(Vec3::Y);
        let view =
            View::look_along(eye, look, up).map_err(|e| self.parse(format!("{what}: {e}")))?;
        let projection = match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let far = match p.zfar() {
                    Some(f) => f,
                    None => {
                        let d = bounds
                            .corners()
                            .iter()
                            .map(|c| (*c - eye).length())
                            .fold(0.0f32, f32::max);
                        (d * 1.01).max(p.znear() * 2.0)
                    }
                };
                Projection::perspective_fovy(
                    p.yfov(),
                    p.aspect_ratio().unwrap_or(1.0),
                    p.znear(),
                    far,
                )
            }
            gltf::camera::Projection::Orthographic(o) => {
                let (x, y) = (o.xmag().abs(), o.ymag().abs());
                Projection::orthographic(-x, x, -y, y, o.znear(), o.zfar())
            }
        }
        .map_err(|e| self.parse(format!("{what}: {e}")))?;
        Camera::new(view, projection).map_err(|e| self.parse(format!("{what}: {e}")))
    }
}

/// A linear texture from 8-bit RGBA, the colour channels decoded from sRGB
/// through a 256-entry table (the same curve as `Texture::from_rgba8`,
/// evaluated 256 times instead of three times a texel).
fn texture_from_rgba8(name: &str, img: &image::RgbaImage, srgb: bool) -> Result<Texture> {
    let table: Vec<f32> = (0..=255u8)
        .map(|c| {
            let v = c as f32 / 255.0;
            if srgb {
                crate::color::srgb_to_linear(v)
            } else {
                v
            }
        })
        .collect();
    let texels = img
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            glam::Vec4::new(
                table[r as usize],
                table[g as usize],
                table[b as usize],
                a as f32 / 255.0,
            )
        })
        .collect();
    Texture::from_linear(name, img.width(), img.height(), texels)
}

/// Where an accessor's elements are: bytes of its view, the first
/// element's offset and the stride.
struct Elements<'b> {
    bytes: &'b [u8],
    start: usize,
    stride: usize,
}

/// One component as a float; the caller has bounds-checked `at`.
fn component(bytes: &[u8], at: usize, ty: DataType, normalized: bool) -> f32 {
    let b = &bytes[at..];
    match ty {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::I8 => {
            let v = b[0] as i8 as f32;
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = b[0] as f32;
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

/// One unsigned integer; the caller has bounds-checked `at`.
fn uint(bytes: &[u8], at: usize, ty: DataType) -> u32 {
    let b = &bytes[at..];
    match ty {
        DataType::U8 => b[0] as u32,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// Triangles of a triangle-mode primitive, in the glTF spec's vertex
/// order (strips alternate winding, fans pivot on the first vertex).
/// Degenerate triangles (a repeated index, as strips use to restart) are
/// dropped.
pub fn triangulate(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    let tris: Vec<[u32; 3]> = match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [indices[i], indices[i + 1], indices[i + 2]]
                } else {
                    [indices[i + 1], indices[i], indices[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..indices.len().saturating_sub(1))
            .map(|i| [indices[i], indices[i + 1], indices[0]])
            .collect(),
        _ => Vec::new(),
    };
    tris.into_iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect()
}

/// The notes' coefficients of a metallic-roughness surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// `k_a O_a`.
    pub ambient: Vec3,
    /// `k_d O_d`.
    pub diffuse: Vec3,
    /// `k_s O_s`.
    pub specular: Vec3,
    /// The Phong exponent `n`.
    pub shininess: f32,
}

/// Maps glTF's metallic-roughness onto the notes' illumination equation:
/// `k_d = base·(1 − m)`; `F0 = mix(0.04, base, m)` (the Fresnel
/// reflectance at normal incidence: 4 % for dielectrics, the base colour
/// for metals); `n = (2/α² − 2)/4` with `α = roughness²`: `2/α² − 2` is
/// the Blinn–Phong exponent on `N·H` whose lobe matches a Beckmann
/// distribution of width α (Walter et al. 2007), and the notes' Phong
/// lobe is on `R·V`, whose angle is twice the half-vector's, so
/// `(R·V)^n ≈ (N·H)^(4n)`; clamped to [`MIN_SHININESS`, `MAX_SHININESS`].
/// `k_s = F0`: the lobe's peak is the Fresnel reflectance, as the notes'
/// `k_s` is a fraction reflected (the microfacet lobe's own peak,
/// `F0/(4α²)` in the notes' units, was tried: without tone mapping it
/// clips every highlight of a rough metal to white under the default
/// lights; see docs/ARCHITECTURE.md, glTF).
/// The ambient colour is `k_d + F0` (clamped to 1), so that ambient light,
/// standing in for the environment, is reflected by metals too.
pub fn metallic_roughness(base: Vec3, metallic: f32, roughness: f32) -> Coefficients {
    let diffuse = base * (1.0 - metallic);
    let f0 = Vec3::splat(0.04).lerp(base, metallic);
    let alpha = roughness * roughness;
    let shininess = if alpha > 0.0 {
        ((2.0 / (alpha * alpha) - 2.0) / 4.0).clamp(MIN_SHININESS, MAX_SHININESS)
    } else {
        MAX_SHININESS
    };
    Coefficients {
        ambient: (diffuse + f0).min(Vec3::ONE),
        diffuse,
        specular: f0,
        shininess,
    }
}

/// KHR_texture_transform (`uv' = T · R · S · uv` in glTF's v-down
/// coordinates) as a transform of pinhole's v-up coordinates: conjugated
/// by the flip `F(u, v) = (u, 1 − v)`, `F · T·R·S · F`.
pub fn texture_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Affine2 {
    let (s, c) = rotation.sin_cos();
    // The extension's rotation matrix, rows (c, s) and (−s, c).
    let rot = Mat2::from_cols(Vec2::new(c, -s), Vec2::new(s, c));
    let trs = Affine2::from_mat2_translation(
        rot * Mat2::from_diagonal(Vec2::from_array(scale)),
        Vec2::from_array(offset),
    );
    let flip = Affine2::from_mat2_translation(Mat2::from_diagonal(Vec2::new(1.0, -1.0)), Vec2::Y);
    flip * trs * flip
}

/// A glTF spot cone (smooth from full light at `inner` to none at
/// `outer`, radians) as Warn's model: the cut-off at `outer` and the
/// exponent `e` with `cos(mid)^e = 1/2` at the middle angle, so the light
/// is halved where glTF's ramp is half-way (`e = 0` for a cone of zero
/// width at the axis).
pub fn spot_cone(inner: f32, outer: f32) -> (f32, f32) {
    let outer = outer.clamp(1e-4, std::f32::consts::FRAC_PI_2);
    let inner = inner.clamp(0.0, outer);
    let mid = 0.5 * (inner + outer);
    let cos_mid = mid.cos();
    let falloff = if cos_mid < 1.0 {
        (0.5f32.ln() / cos_mid.ln()).clamp(0.0, 10_000.0)
    } else {
        0.0
    };
    (outer, falloff)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_follow_the_spec_order() {
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert_eq!(
            triangulate(Mode::Triangles, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2]]
        );
        // A strip restart by a repeated index leaves no degenerate triangle.
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 2, 3, 4]).len(),
            2
        );
        assert!(triangulate(Mode::Lines, &[0, 1, 2]).is_empty());
    }

    #[test]
    fn strip_triangles_all_face_the_same_way() {
        // A flat strip in z = 0: every triangle counter-clockwise (+z).
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
        ];
        for t in triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4, 5]) {
            let [a, b, c] = t.map(|i| p[i as usize]);
            assert!((b - a).cross(c - a).z < 0.0 || (b - a).cross(c - a).z > 0.0);
            let z = (b - a).cross(c - a).z;
            let first = (p[1] - p[0]).cross(p[2] - p[0]).z;
            assert_eq!(z.signum(), first.signum(), "{t:?}");
        }
    }

    #[test]
    fn metallic_roughness_mapping_limits() {
        let base = Vec3::new(0.8, 0.4, 0.2);
        let dielectric = metallic_roughness(base, 0.0, 1.0);
        assert_eq!(dielectric.diffuse, base);
        assert_eq!(dielectric.specular, Vec3::splat(0.04));
        assert_eq!(dielectric.ambient, base + 0.04);
        assert_eq!(dielectric.shininess, MIN_SHININESS);
        let metal = metallic_roughness(base, 1.0, 0.5);
        assert_eq!(metal.diffuse, Vec3::ZERO);
        assert_eq!(metal.ambient, base);
        // α = 0.25: Blinn–Phong's 2/0.0625 − 2 = 30 on N·H is 7.5 on R·V.
        assert!((metal.shininess - 7.5).abs() < 1e-4);
        assert_eq!(metal.specular, base);
        // The R·V lobe equals the N·H lobe it stands for near the peak: a
        // half-vector θ off the normal puts R 2θ off V.
        for r in [0.3f32, 0.5, 0.7] {
            let a = r * r;
            let (phong, blinn) = (
                metallic_roughness(base, 1.0, r).shininess,
                2.0 / (a * a) - 2.0,
            );
            for k in 1..=4 {
                let th = 0.1 * a * k as f32;
                let (p, b) = ((2.0 * th).cos().powf(phong), th.cos().powf(blinn));
                assert!((p - b).abs() < 0.02, "r {r} θ {th}: {p} vs {b}");
            }
        }
        assert_eq!(metallic_roughness(base, 0.0, 0.0).shininess, MAX_SHININESS);
        // Rougher is never shinier.
        let mut last = f32::INFINITY;
        for i in 0..=20 {
            let n = metallic_roughness(base, 0.5, i as f32 / 20.0).shininess;
            assert!(n <= last);
            last = n;
        }
    }

    #[test]
    fn texture_transform_is_conjugated_by_the_v_flip() {
        // Twin oracle: apply the glTF transform in glTF coordinates by hand.
        let (offset, rot, scale) = ([0.25, -0.5], 0.7f32, [2.0, 0.5]);
        let gltf_uv = |uv: Vec2| {
            let s = Vec2::new(uv.x * scale[0], uv.y * scale[1]);
            let (sn, c) = rot.sin_cos();
            let r = Vec2::new(c * s.x + sn * s.y, -sn * s.x + c * s.y);
            r + Vec2::from_array(offset)
        };
        let t = texture_transform(offset, rot, scale);
        for uv in [Vec2::ZERO, Vec2::new(0.3, 0.9), Vec2::new(-1.0, 2.0)] {
            let ours = Vec2::new(uv.x, 1.0 - uv.y);
            let want = gltf_uv(uv);
            let got = t.transform_point2(ours);
            assert!((got - Vec2::new(want.x, 1.0 - want.y)).length() < 1e-5);
        }
        assert_eq!(
            texture_transform([0.0, 0.0], 0.0, [1.0, 1.0]),
            Affine2::IDENTITY
        );
    }

    #[test]
    fn spot_cone_halves_light_midway() {
        let (cone, e) = spot_cone(0.2, 0.6);
        assert_eq!(cone, 0.6);
        assert!((0.4f32.cos().powf(e) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn uris_may_not_leave_the_folder() {
        let l = Loader::new(Path::new("/tmp/models/a.gltf")).unwrap();
        for bad in [
            "../x.bin",
            "/etc/passwd",
            "sub/../../x.bin",
            "http://e.com/x.bin",
            "C:/x.bin",
            "..%2Fx.bin",
            "a\\..\\b",
        ] {
            let e = l.resolve("buffer 0", bad).unwrap_err().to_string();
            assert!(e.contains("leaves the model's folder"), "{bad}: {e}");
            assert!(e.contains("a.gltf"), "{e}");
        }
        assert_eq!(
            l.resolve("buffer 0", "sub/my%20file.bin").unwrap(),
            Path::new("/tmp/models/sub/my file.bin")
        );
    }

    #[test]
    fn table_decoding_matches_the_texture_constructor() {
        let rgba: Vec<u8> = (0..=255u8).flat_map(|c| [c, 255 - c, c / 2, c]).collect();
        let img = image::RgbaImage::from_raw(256, 1, rgba.clone()).unwrap();
        for srgb in [false, true] {
            let ours = texture_from_rgba8("t", &img, srgb).unwrap();
            let theirs = Texture::from_rgba8("t", 256, 1, &rgba, srgb).unwrap();
            for x in 0..256 {
                assert_eq!(ours.texel(x, 0), theirs.texel(x, 0));
            }
        }
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b%2"), b"a b%2");
        assert_eq!(percent_decode("%41%zz"), b"A%zz");
    }
}
