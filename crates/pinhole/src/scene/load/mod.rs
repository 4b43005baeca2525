//! Loaders: model files into meshes and materials.
//!
//! Each loader reads one format and returns typed geometry; parsing never
//! leaks into the scene. Consumed by the CLI and the scene builders.

pub mod obj;
pub mod ply;
pub mod stl;
