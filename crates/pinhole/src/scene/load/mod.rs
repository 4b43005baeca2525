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
//! - a file with no triangles is an error, as is one with more than
//!   [`MAX_TRIANGLES`];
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
//! in [`Model::warnings`].

pub mod environment;
pub mod gltf;
pub mod illum;
pub mod obj;
pub mod paths;
pub mod ply;
pub mod stl;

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
    let mut scene = crate::scene::Scene::default();
    let name = path.display().to_string();
    let node = scene.add_node(crate::scene::Scene::ROOT, &name, glam::Mat4::IDENTITY);
    scene.add_instance(
        node,
        &name,
        std::sync::Arc::new(model.mesh),
        model.materials,
    );
    Ok(LoadedScene::plain(scene, model.warnings))
}

/// Loads a model file, choosing the format by extension, and returns the
/// validated mesh and its materials (never empty). See [`load`] for the
/// warnings too.
pub fn load_model(path: &Path) -> Result<(Mesh, Vec<Material>)> {
    let model = load(path)?;
    Ok((model.mesh, model.materials))
}

/// Loads a model file, choosing the format by extension (`obj`, `ply`,
/// `stl`, in any case), and checks the contract in the module
/// documentation.
pub fn load(path: &Path) -> Result<Model> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let mut model = match ext.as_deref() {
        Some("obj") => obj::load(path)?,
        Some("ply") => ply::load(path)?,
        Some("stl") => stl::load(path)?,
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
    if mesh.triangles.is_empty() {
        return Err(Error::parse(
            path,
            format!("no triangles in {}", path.display()),
        ));
    }
    check_triangle_limit(path, mesh.triangles.len())?;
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
    let what = path.display().to_string();
    mesh.validate(&what).map_err(|e| match e {
        // Bad geometry in a file is the file's fault: report it as a parse
        // error on that file, without repeating its name.
        Error::InvalidParameter(message) => {
            let message = message
                .strip_prefix(&format!("{what}: "))
                .map(str::to_string)
                .unwrap_or(message);
            Error::parse(path, message)
        }
        other => other,
    })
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
