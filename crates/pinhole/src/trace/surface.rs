//! Surface interpolation: what the ray tracer knows at a hit — position,
//! shading and geometric normals turned to the ray's side, the material,
//! the mesh triangle's vertices and weights, and texture coordinates with
//! their footprint (from ray differentials) for filtered lookups.
//!
//! Reads a [`TraceScene`]'s primitives; consumed by the Whitted recursion
//! (`trace::whitted`), the cut-out tests (`trace::scene`) and the normal
//! AOV (`trace::aov`).

use glam::{Vec2, Vec3};

use super::differentials::{footprint, triangle_uv};
use super::scene::TraceScene;
use super::{Hit, Ray};
use crate::scene::{Material, UvFootprint};

/// The surface at a hit, as [`TraceScene::surface`] interpolates it.
pub(super) struct Surface<'a> {
    /// The hit point.
    pub(super) p: Vec3,
    /// The unit shading normal (interpolated), facing the ray's side.
    pub(super) ns: Vec3,
    /// The unit geometric normal, facing the ray's side.
    pub(super) ng: Vec3,
    /// The primitive's material.
    pub(super) material: &'a Material,
    /// Whether the ray enters the surface (meets its front side).
    pub(super) entering: bool,
    /// A mesh triangle's source vertices and the hit's barycentric weights.
    pub(super) corners: Option<([u32; 3], Vec3)>,
    /// The primitive hit (for its texture coordinates).
    pub(super) primitive: usize,
}

impl TraceScene<'_> {
    /// The unit shading normal at a hit, turned to the side the ray comes
    /// from (what `Normals` shading shows), and the diffuse colour there
    /// times the diffuse map's texel at the finest level (the albedo
    /// output, `frame::AuxBuffers`); each zero when not `wanted`.
    pub(crate) fn normal_albedo(&self, ray: &Ray, hit: &Hit, wanted: (bool, bool)) -> (Vec3, Vec3) {
        if wanted == (false, false) {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let s = self.surface(ray, hit);
        let albedo = match (wanted.1, &s.material.diffuse_map) {
            (false, _) => Vec3::ZERO,
            (true, None) => s.material.diffuse,
            (true, Some(_)) => {
                let at = UvFootprint {
                    uv: self.uv_at(s.primitive, s.p, s.corners.map(|c| c.1)),
                    ..UvFootprint::default()
                };
                s.material.diffuse * s.material.diffuse_texel(&at).truncate()
            }
        };
        (if wanted.0 { s.ns } else { Vec3::ZERO }, albedo)
    }

    /// The surface at a hit: position, shading and geometric normals (both
    /// facing the ray's side), material, and the triangle's source vertices
    /// with their weights when it is a mesh triangle.
    pub(super) fn surface(&self, ray: &Ray, hit: &Hit) -> Surface<'_> {
        let p = ray.at(hit.t);
        let ntri = self.prims.triangles.len();
        let nsph = self.prims.spheres.len();
        let i = hit.primitive as usize;
        let (ns, ng, corners) = if i < ntri {
            let tri = self.prims.triangles[i];
            let [a, b, c] = tri.map(|v| self.draw.positions[v as usize]);
            let ng = (b - a).cross(c - a).normalize_or(Vec3::Z);
            let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
            let n = tri.map(|v| self.draw.normals[v as usize]);
            let ns = (n[0] * w.x + n[1] * w.y + n[2] * w.z).normalize_or(ng);
            (ns, ng, Some((tri, w)))
        } else if i < ntri + nsph {
            let s = &self.prims.spheres[i - ntri];
            let n = ((p - s.center) / s.radius).normalize_or(Vec3::Z);
            (n, n, None)
        } else {
            let pl = &self.planes[i - ntri - nsph];
            let n = pl.normal.normalize_or(Vec3::Y);
            (n, n, None)
        };
        let material = self.material_of(i);
        // Two-sided: turn both normals to the side the ray comes from, and
        // remember whether the ray enters (for refraction).
        let entering = ng.dot(ray.direction) < 0.0;
        let s = if entering { 1.0 } else { -1.0 };
        Surface {
            p,
            ns: ns * s,
            ng: ng * s,
            material,
            entering,
            corners,
            primitive: i,
        }
    }

    /// The texture coordinates of primitive `i` at point `p` (on or near
    /// it): a triangle's interpolated uvs (barycentric `weights` when `p`
    /// is the hit itself), a sphere's longitude and latitude, a plane's
    /// tangent-frame coordinates.
    pub(super) fn uv_at(&self, i: usize, p: Vec3, weights: Option<Vec3>) -> Vec2 {
        let ntri = self.prims.triangles.len();
        let nsph = self.prims.spheres.len();
        if i < ntri {
            let tri = self.prims.triangles[i];
            let uvs = tri.map(|v| self.draw.uvs[v as usize]);
            match weights {
                Some(w) => uvs[0] * w.x + uvs[1] * w.y + uvs[2] * w.z,
                None => triangle_uv(tri.map(|v| self.draw.positions[v as usize]), uvs, p),
            }
        } else if i < ntri + nsph {
            self.prims.spheres[i - ntri].uv_at(p)
        } else {
            self.planes[i - ntri - nsph].uv_at(p)
        }
    }

    /// The uv footprint of a surface point seen through ray differentials
    /// `diff` met at `at` (see `trace::differentials`); zero derivatives
    /// (the finest level) without them.
    pub(super) fn footprint(&self, s: &Surface<'_>, at: Option<(Vec3, Vec3)>) -> UvFootprint {
        let uv = self.uv_at(s.primitive, s.p, s.corners.map(|c| c.1));
        let Some((px, py)) = at else {
            return UvFootprint {
                uv,
                ..UvFootprint::default()
            };
        };
        let sphere = (self.prims.triangles.len()
            ..self.prims.triangles.len() + self.prims.spheres.len())
            .contains(&s.primitive);
        footprint(
            uv,
            self.uv_at(s.primitive, px, None),
            self.uv_at(s.primitive, py, None),
            sphere,
        )
    }
}
