//! Loaders: [`load_scene`], the one entry point of every front end for every
//! format (scene files, glTF, OBJ + MTL, PLY, STL), and below it the model
//! files' readers into one mesh and its materials ([`load`]).
//!
//! Produced from files on disk; consumed by the front ends through
//! [`load_scene`] and by the scene-file builder, which places meshes in the
//! world. Each format module reads its format and
//! returns typed geometry ([`Model`]); this module picks the format by the
//! file's extension, enforces the common contract and validates the mesh, so
//! parsing never leaks into the scene.
//!
//! The contract every format meets, whatever the file:
//! - the mesh is validated ([`Mesh::validate`]): indices in range, finite
//!   coordinates, unit normals (smooth ones computed where the file has none);
//! - there is at least one material (`Material::default()` when the file
//!   names none) and every `material_ids` entry indexes `materials`;
//!   `material_ids` is empty when every triangle uses material 0;
//! - a file with nothing to draw (no triangle, line or point) is an error;
//!   points and lines (OBJ `p` and `l`, a PLY without faces) are returned
//!   in [`Model::primitives`], drawn by the point and line rasterizers as
//!   glTF's are;
//! - the limits below ([`MAX_FILE_BYTES`], [`MAX_VERTICES`],
//!   [`MAX_TRIANGLES`]) are checked before the memory they would cost is
//!   allocated: a header's counts are compared with the file's size first;
//! - a file that cannot be opened or read is [`Error::Io`] with its path; a
//!   malformed one is [`Error::Parse`] naming the file, the line where the
//!   format has lines, and what is wrong. No input makes a loader panic.
//!
//! Texture coordinates are stored as the files store them, with `v = 0` at
//! the bottom of the image (the OBJ and OpenGL convention; PLY and our
//! procedural shapes follow it too). Nothing is flipped on load: whoever
//! samples an image flips `v` once, where rows are addressed top-down.
//!
//! Things a library cannot print, such as a missing MTL file, are recorded
//! in [`Model::warnings`]: one per file and kind of oddity (text that is
//! UTF-16 or Latin-1, an empty material name, partial vertex colours, …).

pub mod environment;
pub mod gltf;
pub mod illum;
pub mod obj;
pub mod paths;
pub mod ply;
pub mod stl;
pub mod text;

use std::path::Path;

use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::Material;

/// The most triangles a model may have. 50 million triangles take about
/// 600 MB of indices plus up to three vertices each (positions, normals and
/// texture coordinates: 32 B a vertex), a few GB in all: beyond what a CPU
/// renderer can draw interactively, and a sign of a corrupt header when a
/// file claims more.
pub const MAX_TRIANGLES: usize = 50_000_000;

/// The most vertices a model may have (OBJ, PLY, STL, and the vertices of a
/// glTF scene's meshes): twice [`MAX_TRIANGLES`], as a closed mesh has about
/// half as many vertices as triangles and a point cloud none.
pub const MAX_VERTICES: usize = 100_000_000;

/// The largest model file read (2 GiB): beyond it a file is refused before
/// a byte of it is read. A glTF buffer is capped the same way.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// The file formats [`load`] understands, by extension (compared without
/// regard to case).
pub const SUPPORTED_EXTENSIONS: [&str; 3] = ["obj", "ply", "stl"];

/// A loaded model: one mesh, its materials and what the loader had to
/// overlook.
#[derive(Clone, Debug)]
pub struct Model {
    /// The geometry, validated, in the file's own coordinates.
    pub mesh: Mesh,
    /// The materials `mesh.material_ids` index; never empty.
    pub materials: Vec<Material>,
    /// Points and lines (OBJ `p` and `l`, the vertices of a PLY without
    /// faces), in the file's coordinates, validated; drawn unlit with white
    /// (times their vertex colours).
    pub primitives: Vec<crate::scene::PrimitiveMesh>,
    /// Problems that did not stop the load (a missing MTL file, faces with
    /// fewer than three vertices skipped, …), one sentence each, for the
    /// caller to show.
    pub warnings: Vec<String>,
}

/// The file formats [`load_scene`] understands: [`SUPPORTED_EXTENSIONS`]
/// and glTF 2.0.
pub const SCENE_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// A file loaded as a scene, with the cameras it defines and what the
/// loader overlooked.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The scene: a glTF file's node graph and lights, or a one-mesh
    /// format's model on one node under the root (no lights).
    pub scene: crate::scene::Scene,
    /// Named cameras from the file (glTF only), in world coordinates.
    pub cameras: Vec<(String, crate::camera::Camera)>,
    /// A scene file's cameras, as it describes them (eye and target may be
    /// left to framing); none for the other formats.
    pub file_cameras: Vec<crate::scene::file::FileCamera>,
    /// The index in `file_cameras` of a scene file's active camera.
    pub active_camera: Option<usize>,
    /// A scene file's `[render]` table (empty for the other formats), for
    /// the settings table (`render::settings::file_settings`).
    pub render: crate::scene::file::RenderTable,
    /// Problems that did not stop the load, one sentence each.
    pub warnings: Vec<String>,
}

impl LoadedScene {
    /// A file's scene with no cameras of its own.
    fn plain(scene: crate::scene::Scene, warnings: Vec<String>) -> LoadedScene {
        LoadedScene {
            scene,
            cameras: Vec::new(),
            file_cameras: Vec::new(),
            active_camera: None,
            render: Default::default(),
            warnings,
        }
    }

    /// A one-mesh format's model (from `path`) on one node under the root:
    /// its mesh as an object, its points and lines as primitive sets.
    pub fn from_model(path: &Path, model: Model) -> LoadedScene {
        let mut scene = crate::scene::Scene::default();
        let name = path.display().to_string();
        let node = scene.add_node(crate::scene::Scene::ROOT, &name, glam::Mat4::IDENTITY);
        add_model(
            &mut scene,
            node,
            &name,
            model.mesh,
            model.materials,
            model.primitives,
        );
        LoadedScene::plain(scene, model.warnings)
    }

    /// A scene file's active camera, if it has one.
    pub fn file_camera(&self) -> Option<&crate::scene::file::FileCamera> {
        self.active_camera.map(|i| &self.file_cameras[i])
    }
}

impl From<crate::scene::file::SceneFile> for LoadedScene {
    fn from(f: crate::scene::file::SceneFile) -> LoadedScene {
        LoadedScene {
            scene: f.scene,
            cameras: Vec::new(),
            file_cameras: f.cameras,
            active_camera: f.active_camera,
            render: f.render,
            warnings: f.warnings,
        }
    }
}

/// Loads any supported file as a scene, by extension: the one entry point
/// of every front end. A scene file (`.toml`) through
/// [`crate::scene::file::load`] (with its cameras and `[render]` table),
/// `.gltf` and `.glb` through [`gltf::load`],
/// the one-mesh formats through [`load`] wrapped in a one-node scene.
pub fn load_scene(path: &Path) -> Result<LoadedScene> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() == Some("toml") {
        return crate::scene::file::load(path).map(LoadedScene::from);
    }
    if matches!(ext.as_deref(), Some("gltf" | "glb")) {
        let g = gltf::load(path)?;
        return Ok(LoadedScene {
            cameras: g.cameras,
            ..LoadedScene::plain(g.scene, g.warnings)
        });
    }
    let model = load(path).map_err(|e| match e {
        Error::Unsupported(_) if !matches!(ext.as_deref(), Some("obj" | "ply" | "stl")) => {
            Error::Unsupported(format!(
                "model format {} of {} (supported: {}, and toml scene files)",
                ext.as_deref()
                    .map(|e| format!("'.{e}'"))
                    .unwrap_or_else(|| "without an extension".into()),
                path.display(),
                SCENE_EXTENSIONS.join(", ")
            ))
        }
        other => other,
    })?;
    Ok(LoadedScene::from_model(path, model))
}

/// Hangs a loaded model on `node`: its mesh as an object (when it has
/// triangles) and its points and lines as primitive sets, white.
pub fn add_model(
    scene: &mut crate::scene::Scene,
    node: crate::scene::NodeId,
    name: &str,
    mesh: Mesh,
    materials: Vec<Material>,
    primitives: Vec<crate::scene::PrimitiveMesh>,
) {
    if !mesh.triangles.is_empty() {
        scene.add_instance(node, name, std::sync::Arc::new(mesh), materials);
    }
    for p in primitives {
        let label = format!(
            "{name} ({})",
            match p.kind {
                crate::scene::PrimitiveKind::Points => "points",
                crate::scene::PrimitiveKind::Lines => "lines",
            }
        );
        scene.add_primitives(
            node,
            &label,
            std::sync::Arc::new(p),
            glam::Vec3::ONE,
            glam::Vec3::ZERO,
        );
    }
}

/// Loads a model file, choosing the format by extension, and returns the
/// validated mesh and its materials (never empty). See [`load`] for the
/// warnings too. A file of only points or lines is an error here (there is
/// no mesh to return).
pub fn load_model(path: &Path) -> Result<(Mesh, Vec<Material>)> {
    let model = load(path)?;
    if model.mesh.triangles.is_empty() {
        return Err(Error::parse(
            path,
            format!(
                "no triangles in {} (only points or lines, which need a scene)",
                path.display()
            ),
        ));
    }
    Ok((model.mesh, model.materials))
}

/// Reads a whole model file after checking its size against
/// [`MAX_FILE_BYTES`].
pub fn read_file(path: &Path) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| io_error(path, e))?;
    let size = file.metadata().map_err(|e| io_error(path, e))?.len();
    if size > MAX_FILE_BYTES {
        return Err(Error::Limits(format!(
            "{}: {size} bytes exceed the file size limit of {MAX_FILE_BYTES}",
            path.display()
        )));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    use std::io::Read;
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io_error(path, e))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Limits(format!(
            "{}: more than {MAX_FILE_BYTES} bytes exceed the file size limit",
            path.display()
        )));
    }
    Ok(bytes)
}

/// Loads a model file, choosing the format by extension (`obj`, `ply`,
/// `stl`, in any case), and checks the contract in the module
/// documentation.
pub fn load(path: &Path) -> Result<Model> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if matches!(ext.as_deref(), Some("obj" | "ply" | "stl")) {
        let bytes = read_file(path)?;
        return from_bytes(path, &bytes);
    }
    from_bytes(path, &[])
}

/// Reads a model held in memory, choosing the format by `path`'s extension
/// as [`load`] does; `path` names it in messages and its folder is where
/// an OBJ's MTL files and textures are looked for. The fuzz targets enter
/// here.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Model> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let mut model = match ext.as_deref() {
        Some("obj") => obj::from_bytes(path, bytes)?,
        Some("ply") => ply::from_bytes(path, bytes)?,
        Some("stl") => stl::from_bytes(path, bytes)?,
        Some(other) => {
            return Err(Error::Unsupported(format!(
                "model format '.{other}' of {} (supported: {})",
                path.display(),
                SUPPORTED_EXTENSIONS.join(", ")
            )))
        }
        None => {
            return Err(Error::Unsupported(format!(
                "{} has no extension to tell its model format (supported: {})",
                path.display(),
                SUPPORTED_EXTENSIONS.join(", ")
            )))
        }
    };
    finish(path, &mut model)?;
    Ok(model)
}

/// Enforces the common contract on what a format module returned.
fn finish(path: &Path, model: &mut Model) -> Result<()> {
    let mesh = &mut model.mesh;
    let what = path.display().to_string();
    for p in &model.primitives {
        p.validate(&what).map_err(|e| file_fault(path, &what, e))?;
    }
    model.primitives.retain(|p| !p.indices.is_empty());
    if mesh.triangles.is_empty() {
        if model.primitives.is_empty() {
            return Err(Error::parse(
                path,
                format!(
                    "nothing to draw: no triangles, lines or points in {}",
                    path.display()
                ),
            ));
        }
        // Points or lines alone: the mesh stays empty (and unvalidated).
        *mesh = Mesh::default();
        return Ok(());
    }
    check_triangle_limit(path, mesh.triangles.len())?;
    check_vertex_limit(path, mesh.positions.len())?;
    if model.materials.is_empty() {
        model.materials.push(Material::default());
    }
    debug_assert!(mesh
        .material_ids
        .iter()
        .all(|&m| (m as usize) < model.materials.len()));
    if mesh.material_ids.iter().all(|&m| m == 0) {
        mesh.material_ids.clear();
    }
    mesh.validate(&what).map_err(|e| file_fault(path, &what, e))
}

/// Bad geometry in a file is the file's fault: a validation error becomes a
/// parse error on that file, without repeating its name.
fn file_fault(path: &Path, what: &str, e: Error) -> Error {
    match e {
        Error::InvalidParameter(message) => {
            let message = message
                .strip_prefix(&format!("{what}: "))
                .map(str::to_string)
                .unwrap_or(message);
            Error::parse(path, message)
        }
        other => other,
    }
}

/// [`Error::Limits`] when `vertices` exceeds [`MAX_VERTICES`]; format
/// modules call it as soon as they know a count, before allocating.
pub(crate) fn check_vertex_limit(path: &Path, vertices: usize) -> Result<()> {
    if vertices > MAX_VERTICES {
        return Err(Error::Limits(format!(
            "{}: {vertices} vertices exceed the limit of {MAX_VERTICES}",
            path.display()
        )));
    }
    Ok(())
}

/// [`Error::Limits`] when `triangles` exceeds [`MAX_TRIANGLES`]; format
/// modules call it as soon as they know a count, before allocating.
pub(crate) fn check_triangle_limit(path: &Path, triangles: usize) -> Result<()> {
    if triangles > MAX_TRIANGLES {
        return Err(Error::Limits(format!(
            "{}: {triangles} triangles exceed the limit of {MAX_TRIANGLES}",
            path.display()
        )));
    }
    Ok(())
}

/// The [`Error::Io`] for `path`.
pub(crate) fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A parse error on `path` at 1-based `line`.
pub(crate) fn parse_error_at(path: &Path, line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        file: path.to_path_buf(),
        line: Some(line),
        message: message.into(),
    }
}
