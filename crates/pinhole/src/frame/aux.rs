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
/// A buffer the render was not asked for ([`AuxParts`]) is empty.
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

/// Which auxiliary buffers a render fills; the others are left empty
/// (length 0), which saves their memory and the work of filling them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AuxParts {
    /// [`AuxBuffers::instance_id`].
    pub instance_id: bool,
    /// [`AuxBuffers::triangle_id`].
    pub triangle_id: bool,
    /// [`AuxBuffers::normal`].
    pub normal: bool,
    /// [`AuxBuffers::albedo`].
    pub albedo: bool,
}

impl AuxParts {
    /// Every buffer.
    pub const ALL: AuxParts = AuxParts {
        instance_id: true,
        triangle_id: true,
        normal: true,
        albedo: true,
    };

    /// The buffers among `outputs` (names of [`OUTPUT_NAMES`]; the
    /// others, colour and depth, are the frame buffer's).
    pub fn from_outputs<S: AsRef<str>>(outputs: &[S]) -> AuxParts {
        let wants = |name: &str| outputs.iter().any(|o| o.as_ref() == name);
        AuxParts {
            instance_id: wants("instance_id"),
            triangle_id: wants("triangle_id"),
            normal: wants("normal"),
            albedo: wants("albedo"),
        }
    }

    /// Whether any buffer is asked for.
    pub fn any(&self) -> bool {
        self.instance_id || self.triangle_id || self.normal || self.albedo
    }
}

/// The outputs a front end may ask a render for, in order: the frame
/// buffer's `color` and `depth`, then the auxiliary buffers.
pub const OUTPUT_NAMES: [&str; 6] = [
    "color",
    "depth",
    "normal",
    "albedo",
    "instance_id",
    "triangle_id",
];

impl Default for AuxParts {
    /// Every buffer.
    fn default() -> Self {
        AuxParts::ALL
    }
}

impl AuxBuffers {
    /// Buffers of `width`×`height` for the `parts` wanted, the others
    /// empty: the arrays of `spare` where they have the size (holding an
    /// earlier frame's values, which a renderer overwrites pixel by pixel),
    /// new ones (holding the background's values) where not.
    pub(crate) fn reuse(
        spare: Option<AuxBuffers>,
        width: u32,
        height: u32,
        parts: AuxParts,
    ) -> AuxBuffers {
        let n = width as usize * height as usize;
        let spare = spare.unwrap_or(AuxBuffers {
            width,
            height,
            instance_id: Vec::new(),
            triangle_id: Vec::new(),
            normal: Vec::new(),
            albedo: Vec::new(),
        });
        fn pick<T: Clone>(v: Vec<T>, want: bool, n: usize, background: T) -> Vec<T> {
            match want {
                false => Vec::new(),
                true if v.len() == n => v,
                true => vec![background; n],
            }
        }
        AuxBuffers {
            width,
            height,
            instance_id: pick(spare.instance_id, parts.instance_id, n, -1),
            triangle_id: pick(spare.triangle_id, parts.triangle_id, n, -1),
            normal: pick(spare.normal, parts.normal, n, Vec3::ZERO),
            albedo: pick(spare.albedo, parts.albedo, n, Vec3::ZERO),
        }
    }

    /// Bytes the arrays hold.
    pub(crate) fn memory_bytes(&self) -> usize {
        (self.instance_id.capacity() + self.triangle_id.capacity()) * 4
            + (self.normal.capacity() + self.albedo.capacity()) * std::mem::size_of::<Vec3>()
    }
}

/// `v` in `count` chunks of `len` elements, as renderers write a buffer in
/// bands or rows; `count` empty chunks when `v` is empty (a buffer not
/// asked for).
pub(crate) fn chunks_or_empty<T>(v: &mut [T], len: usize, count: usize) -> Vec<&mut [T]> {
    if v.is_empty() {
        return (0..count).map(|_| <&mut [T]>::default()).collect();
    }
    v.chunks_mut(len).collect()
}

/// `chunk[k] = v` unless the chunk is empty (its buffer not asked for).
pub(crate) fn put<T>(chunk: &mut [T], k: usize, v: T) {
    if let Some(slot) = chunk.get_mut(k) {
        *slot = v;
    }
}
