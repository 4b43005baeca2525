//! Geometry in object coordinates: meshes, procedural shapes, bounds,
//! tangent frames.

pub mod bounds;
pub mod mesh;
pub mod procedural;
pub mod tangent;

pub use bounds::Aabb;
pub use mesh::Mesh;
