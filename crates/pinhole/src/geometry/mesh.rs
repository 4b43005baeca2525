//! Triangle meshes in object coordinates (the notes' ORC).
//!
//! Produced by the loaders (`scene::load`) and by `geometry::procedural`;
//! consumed by the scene, which places them in the world, and by the
//! renderers through the flattened draw list.

use glam::{Vec2, Vec3, Vec4};

use super::bounds::Aabb;
use crate::error::{Error, Result};

/// An indexed triangle mesh. Front faces are counter-clockwise.
///
/// Every per-vertex array has either one entry per position or none at all
/// (`normals` is always filled once a mesh is validated).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions in object coordinates.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position, or empty.
    pub uvs: Vec<Vec2>,
    /// Vertex indices of each triangle, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle index into the owning object's materials, or empty for
    /// material 0 everywhere.
    pub material_ids: Vec<u32>,
    /// Tangents for normal mapping, one per position, or empty: `xyz` the
    /// unit direction of increasing `u`, perpendicular to the normal, `w =
    /// ±1` the bitangent's sign, `B = w · (N × T)` (see
    /// `geometry::tangent`).
    pub tangents: Vec<Vec4>,
}

impl Mesh {
    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The box around all positions.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter())
    }

    /// Replaces the normals by area-weighted averages of the face normals of
    /// the triangles around each vertex (smooth shading for meshes without
    /// normals). A vertex no triangle uses, or only degenerate ones, gets +z.
    pub fn compute_smooth_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            // The cross product's length is twice the area: area weighting for free.
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
            .collect();
    }

    /// Checks the invariants the renderers rely on: indices in range, finite
    /// coordinates, per-vertex arrays of the right length. Fills in normals
    /// when absent. `what` names the mesh in error messages.
    pub fn validate(&mut self, what: &str) -> Result<()> {
        let n = self.positions.len();
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::invalid(format!(
                "{what}: vertex {i} has a non-finite coordinate {:?}",
                self.positions[i]
            )));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(Error::invalid(format!(
                    "{what}: triangle {t} uses vertex index {i}, but there are only {n} vertices"
                )));
            }
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return Err(Error::invalid(format!(
                "{what}: {} texture coordinates for {n} vertices",
                self.uvs.len()
            )));
        }
        if !self.tangents.is_empty() && self.tangents.len() != n {
            return Err(Error::invalid(format!(
                "{what}: {} tangents for {n} vertices",
                self.tangents.len()
            )));
        }
        if let Some(i) = self
            .tangents
            .iter()
            .position(|t| !t.is_finite() || t.truncate().length_squared() == 0.0)
        {
            return Err(Error::invalid(format!(
                "{what}: tangent {i} {:?} is zero or not finite",
                self.tangents[i]
            )));
        }
        if !self.material_ids.is_empty() && self.material_ids.len() != self.triangles.len() {
            return Err(Error::invalid(format!(
                "{what}: {} material ids for {} triangles",
                self.material_ids.len(),
                self.triangles.len()
            )));
        }
        if self.normals.len() != n {
            self.compute_smooth_normals();
        } else if self.normals.iter().any(|v| v.try_normalize().is_none()) {
            // A file's zero or NaN normals (tools write them for unused or
            // degenerate vertices) are replaced by smooth ones; the rest kept.
            let given = std::mem::take(&mut self.normals);
            self.compute_smooth_normals();
            for (smooth, g) in self.normals.iter_mut().zip(given) {
                if let Some(g) = g.try_normalize() {
                    *smooth = g;
                }
            }
        } else {
            for v in &mut self.normals {
                *v = v.normalize();
            }
        }
        // Tangents: perpendicular to the (final) normals, unit, w = ±1.
        for (t, &n) in self.tangents.iter_mut().zip(&self.normals) {
            let w = if t.w < 0.0 { -1.0 } else { 1.0 };
            let x = t.truncate();
            *t = super::tangent::orthonormal(n, x, n.cross(x) * w);
        }
        Ok(())
    }

    /// Fills `tangents` from the normals and texture coordinates
    /// ([`super::tangent::generate`]); call after the normals are final.
    pub fn compute_tangents(&mut self) {
        self.tangents =
            super::tangent::generate(&self.positions, &self.normals, &self.uvs, &self.triangles);
    }
}
