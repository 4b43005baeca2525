//! The scene and camera of `pinhole render`: the model loaded, a
//! procedural shape or a built-in scene built, the camera from the flags
//! or framed on the scene. Called by `render::run`.

use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::scene::{builtin, Material, Scene};
use pinhole::Result;

use super::flags::RenderArgs;

/// Loads the model (or builds the built-in scene) with the file's lights
/// and cameras; prints the loader's warnings.
pub fn build_scene(args: &RenderArgs) -> Result<(Scene, Vec<(String, Camera)>)> {
    if let Some(name) = &args.shape {
        let mesh = pinhole::geometry::procedural::named_shape(name)?;
        let mut scene = Scene::default();
        let colour = Vec3::new(0.85, 0.45, 0.2);
        // The object's name: the shape's, capitalised ("Cube").
        let mut title = name.clone();
        title[..1].make_ascii_uppercase();
        scene.add(
            &title,
            mesh,
            glam::Mat4::IDENTITY,
            Material::plastic(colour),
        );
        return Ok((scene, Vec::new()));
    }
    let Some(path) = &args.model else {
        let scene = builtin::builtin(args.builtin.as_deref().unwrap_or("default"))?;
        return Ok((scene, Vec::new()));
    };
    let loaded = pinhole::scene::load::load_scene(path)?;
    let name = path.display().to_string();
    for w in &loaded.warnings {
        // A warning that names its place (`FILE:LINE: …`) is printed as is.
        if w.starts_with(&name) {
            eprintln!("warning: {w}");
        } else {
            eprintln!("warning: {name}: {w}");
        }
    }
    Ok((loaded.scene, loaded.cameras))
}

/// The camera from the flags (`projection`: the setting's, perspective
/// when unset), or framed on the scene's bounding sphere.
pub fn build_camera(
    args: &RenderArgs,
    projection: Option<ProjectionKind>,
    scene: &Scene,
    aspect: f32,
) -> Result<Camera> {
    let spec = pinhole::render::CameraSpec {
        eye: args.eye,
        target: args.target,
        up: args.up,
        fov_degrees: args.fov,
        fovx_degrees: args.fovx,
        frustum: args.frustum,
        near: args.near,
        far: args.far,
        projection: projection.unwrap_or_default(),
    };
    spec.resolve(scene, aspect)
}
