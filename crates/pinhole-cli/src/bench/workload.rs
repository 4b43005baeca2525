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
