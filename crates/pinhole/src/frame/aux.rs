//! The auxiliary buffers (AOVs) both renderers fill beside colour and
//! depth: per pixel, which object and which of its triangles is visible,
//! and the world-space normal there.
//!
//! Definitions, the same for both renderers:
//! - `instance_id` is the index of the visible object in `Scene::objects`;
//!   analytic spheres follow the objects (`objects.len() + k` for sphere
//!   `k`), then planes (`objects.len() + spheres.len() + k`); −1 where
//!   nothing is visible (exactly where the depth is +inf).
//! - `triangle_id` is the index of the visible triangle in that object's
//!   mesh (`Mesh::triangles`); 0 for a sphere or plane, which are one
//!   primitive each (the rasterizer's tessellation is not exposed); −1 for
//!   background.
//! - `normal` is the unit shading normal (interpolated vertex normals,
//!   world space) turned to the side the surface is seen from, as `normals`
//!   shading shows it; zero for background.
//! - `albedo` is the diffuse colour `k_d O_d` of the visible surface,
//!   times its diffuse map's texel (at the finest level, bilinear, at the
//!   pixel's texture coordinates), linear RGB; zero for background, points
//!   and lines.
//! - Points and lines (`scene::primitives`, drawn over the triangles by
//!   both renderers): `instance_id` is `objects + spheres + planes + k` for
//!   set `k` of `Scene::primitives`; `triangle_id` is the index of the
//!   segment (LINE_STRIP segment `i` joins vertices `i` and `i + 1`, a
//!   loop's closing segment is last) or point within its set; `normal` is
//!   zero (a line has none).
//!
//! Both take the pixel centre of the first sample: for the ray tracer with
//! several samples or a lens, that sample's ray, the one its depth comes
//! from, so the ids agree with the depth map pixel for pixel.

use glam::Vec3;

/// Per-pixel ids and normals of one frame, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct AuxBuffers {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The visible object (see the module docs), −1 for background.
    pub instance_id: Vec<i32>,
    /// The visible triangle of that object's mesh, −1 for background.
    pub triangle_id: Vec<i32>,
    /// The unit world normal facing the viewer, zero for background.
    pub normal: Vec<Vec3>,
    /// The visible surface's diffuse colour (linear), zero for background.
    pub albedo: Vec<Vec3>,
}

impl AuxBuffers {
    pub(crate) fn new(width: u32, height: u32) -> AuxBuffers {
        let n = width as usize * height as usize;
        AuxBuffers {
            width,
            height,
            instance_id: vec![-1; n],
            triangle_id: vec![-1; n],
            normal: vec![Vec3::ZERO; n],
            albedo: vec![Vec3::ZERO; n],
        }
    }
}
