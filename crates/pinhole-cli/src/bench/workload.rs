//! The peers' workload files (`NAME.workload.json`, written by
//! `shared/peers/workload.py`): the mesh, image size, camera, light,
//! material and ray files the raster and trace benches reproduce.

use std::path::{Path, PathBuf};

use pinhole::{Error, Result};
use serde::Deserialize;

#[derive(Deserialize)]
pub struct Workload {
    pub mesh: PathBuf,
    pub triangles: usize,
    pub width: u32,
    pub height: u32,
    pub camera: WorkCamera,
    pub light: WorkLight,
    pub material: WorkMaterial,
    pub cull: String,
    pub rays: Option<WorkRays>,
}

#[derive(Deserialize)]
pub struct WorkRays {
    pub incoherent: WorkRayFiles,
}

#[derive(Deserialize)]
pub struct WorkRayFiles {
    pub origins: PathBuf,
    pub directions: PathBuf,
    pub count: usize,
}

#[derive(Deserialize)]
pub struct WorkCamera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fovy_deg: f32,
    pub near: f32,
    pub far: f32,
}

#[derive(Deserialize)]
pub struct WorkLight {
    pub position: [f32; 3],
}

#[derive(Deserialize)]
pub struct WorkMaterial {
    pub albedo: [f32; 3],
    pub ambient: f32,
    pub specular: f32,
    pub shininess: f32,
}

pub fn read_workload(path: &Path) -> Result<Workload> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Parse {
        file: path.to_path_buf(),
        line: Some(e.line()),
        message: e.to_string(),
    })
}

/// The workload's scene (its mesh with the workload's Phong material, one
/// point light, ambient 1, black background) and camera, the triangle
/// count checked against the file's.
pub fn scene_and_camera(
    w: &Workload,
    path: &Path,
) -> Result<(pinhole::scene::Scene, pinhole::camera::Camera)> {
    use glam::Vec3;
    use pinhole::scene::{Light, Material, Scene};
    let (mesh, _) = pinhole::scene::load::load_model(&w.mesh)?;
    let albedo = Vec3::from(w.material.albedo);
    // The workload's colour = ambient·albedo + max(N·L, 0)·albedo +
    // specular·max(R·V, 0)^shininess: I_a = 1, k_a O_a = ambient·albedo.
    let material = Material {
        name: "workload".into(),
        ambient: albedo * w.material.ambient,
        diffuse: albedo,
        specular: Vec3::splat(w.material.specular),
        shininess: w.material.shininess,
        ..Material::default()
    };
    let mut scene = Scene {
        ambient: Vec3::ONE,
        background: Vec3::ZERO,
        ..Scene::default()
    };
    scene.add("workload", mesh, glam::Mat4::IDENTITY, material);
    scene
        .lights
        .push(Light::point(Vec3::from(w.light.position), Vec3::ONE));
    if scene.triangle_count() != w.triangles {
        return Err(Error::parse(
            path,
            format!(
                "the workload says {} triangles, the mesh has {}",
                w.triangles,
                scene.triangle_count()
            ),
        ));
    }
    let c = &w.camera;
    let camera = pinhole::camera::Camera::from_parts(
        c.eye.into(),
        c.target.into(),
        c.up.into(),
        pinhole::camera::ProjectionKind::Perspective,
        c.fovy_deg.to_radians(),
        w.width as f32 / w.height as f32,
        c.near,
        c.far,
    )?;
    Ok((scene, camera))
}
