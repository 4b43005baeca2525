//! The ray tracer (notes: "Ray Tracing", "To find intersections",
//! "Acceleration Techniques"): rays, intersection tests, and the
//! acceleration structures that find the closest hit.
//!
//! Consumes world-space primitives (the draw list's triangles, analytic
//! spheres and planes); produces closest hits and occlusion answers for the
//! Whitted renderer.

pub mod accel;
pub mod aov;
pub mod camera;
pub mod differentials;
pub mod intersect;
pub mod packet;
pub mod ray;
pub mod triangles;
pub mod whitted;

pub use ray::{Hit, Ray};
