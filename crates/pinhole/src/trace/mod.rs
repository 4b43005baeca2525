//! The ray tracer (notes: "Ray Tracing", "To find intersections",
//! "Acceleration Techniques", "Shading with Ray Tracing"): rays,
//! intersection tests, the acceleration structures that find the closest
//! hit, the scene queries over them, the surface at a hit, the Whitted
//! recursion and the frame loop that casts the primary rays.
//!
//! Consumes world-space primitives (the draw list's triangles, analytic
//! spheres and planes), a camera and [`TraceSettings`]; produces closest
//! hits, occlusion answers and a traced frame buffer.

pub mod accel;
pub(crate) mod aov;
pub mod camera;
pub(crate) mod differentials;
mod frame;
pub mod intersect;
mod lights;
pub mod packet;
pub mod ray;
mod scene;
mod settings;
mod surface;
pub mod triangles;
pub mod whitted;

pub use ray::{Hit, Ray};
pub use scene::{SceneAccel, ScenePrimitives, TraceScene};
pub use settings::{AccelReport, TraceSettings, TraceStats};
pub use whitted::Tracer;
