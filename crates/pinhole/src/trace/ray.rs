//! Rays and hits.

use glam::Vec3;

/// A ray `P(t) = origin + t · direction`, `t ≥ 0` (the notes' ray equation).
/// The direction need not be unit length; `t` is measured in its units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Where it goes.
    pub direction: Vec3,
}

impl Ray {
    /// A ray from `origin` along `direction`.
    pub fn new(origin: Vec3, direction: Vec3) -> Ray {
        Ray { origin, direction }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.direction * t
    }
}

/// The closest intersection found: parameter, primitive and the hit's
/// barycentric (or surface) coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the primitive hit.
    pub primitive: u32,
    /// First surface coordinate (barycentric weight of vertex 1 for triangles).
    pub u: f32,
    /// Second surface coordinate (barycentric weight of vertex 2 for triangles).
    pub v: f32,
}
