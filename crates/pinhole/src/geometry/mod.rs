//! Geometry in object coordinates: meshes, procedural shapes, bounds.

pub mod bounds;
pub mod mesh;
pub mod procedural;

pub use bounds::Aabb;
pub use mesh::Mesh;
