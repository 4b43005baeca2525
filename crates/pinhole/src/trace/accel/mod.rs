//! Acceleration structures: one interface, several implementations, each
//! tested against brute force (notes: "Acceleration Techniques").

use crate::geometry::Aabb;
use crate::trace::{Hit, Ray};

/// The primitives an acceleration structure is built over: it needs their
/// bounds to build and their intersection test to traverse.
pub trait Primitives: Sync {
    /// How many primitives there are.
    fn len(&self) -> usize;
    /// True when there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The world bounds of primitive `i` (unbounded primitives such as
    /// infinite planes are not given to an acceleration structure).
    fn bounds(&self, i: usize) -> Aabb;
    /// The intersection of `ray` with primitive `i` in `(t_min, t_max)`:
    /// its parameter and surface coordinates.
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)>;
}

/// An acceleration structure: the closest hit and the any-hit query.
pub trait Accel: Sync + Send {
    /// The closest hit in `(t_min, t_max)`, or `None`. Ties in `t` go to the
    /// lower primitive index, so every structure returns the same hit.
    fn intersect(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit>;
    /// True when anything is hit in `(t_min, t_max)` (shadow rays).
    fn occluded(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        self.intersect(prims, ray, t_min, t_max).is_some()
    }
}

pub mod common;
pub mod grid;
pub mod hgrid;
pub mod kdtree;
pub mod octree;
