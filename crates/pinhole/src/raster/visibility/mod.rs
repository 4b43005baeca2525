//! Visible-surface algorithms other than the z-buffer (notes: "Pixel
//! Culling", "List Priority", "BSP Trees"), and the ordering of transparent
//! surfaces (notes: "Interpolated Transparency").
//!
//! Consumes the draw list and the view; produces a [`DrawOrder`]: pieces of
//! source triangles in back-to-front order. The pipeline scan converts the
//! pieces in that order with the depth test replaced by overwrite
//! (`rasterize::DepthTest::Always`), and shades the painted pixels exactly as
//! the z-buffer path does (deferred, from the source triangle's vertices).
//!
//! A piece is a source triangle cut by zero or more planes (a list priority
//! algorithm or the BSP tree split it). It is rasterized as its source
//! triangle, keeping only the fragments whose surface point lies on the
//! piece's side of every cutting plane ([`PieceFilter`]). Complementary
//! pieces evaluate the same expression at the same fragment, so every pixel
//! of the source goes to exactly one piece: splitting never opens cracks or
//! changes coverage, and an opaque scene drawn in a correct order is the
//! z-buffer's image pixel for pixel.
//!
//! - [`painter`]: the depth sort (farthest first, no splitting);
//! - [`newell`]: the list-priority algorithm with the Newell–Newell–Sancha
//!   tests, swapping and splitting;
//! - [`bsp`]: a BSP tree built once per scene, traversed back to front from
//!   each eye with back-face culling folded in;
//! - [`reference`]: the notes' object-precision and image-precision methods,
//!   slow references for tests on small scenes.

pub mod bsp;
pub mod newell;
pub mod painter;
pub mod reference;

use glam::{DMat4, DVec4, Mat4, Vec3, Vec4};

use super::settings::RasterView;
use super::setup::WindowMap;
use super::CullMode;
use crate::error::{Error, Result};
use crate::scene::material::{classify, AlphaClass};
use crate::scene::DrawList;

pub use super::settings::Visibility;
pub use bsp::{BspScene, BspTree};

/// Counters of the ordering algorithms for `--stats`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VisibilityStats {
    /// Polygons that entered the ordering (after conservative culling).
    pub polygons: u64,
    /// Pieces drawn, in order.
    pub pieces: u64,
    /// Polygons split in two (this frame for newell; at build for bsp).
    pub splits: u64,
    /// Newell: polygons moved to the head of the list.
    pub swaps: u64,
    /// Newell: polygons output with an order that could not be proved
    /// (the split budget ran out); 0 in every scene we know.
    pub unresolved: u64,
    /// BSP: nodes of the tree.
    pub nodes: u64,
    /// BSP: polygons stored in the tree (split pieces included).
    pub tree_polygons: u64,
    /// BSP: polygons skipped during traversal as back faces.
    pub back_faces: u64,
    /// Transparent pieces composited.
    pub transparent: u64,
}

/// One plane cut of a piece: it keeps the points with `plane · (p, 1) > 0`
/// when `positive`, the others (`≤ 0`) when not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// World plane coefficients (a, b, c, d), unit normal.
    pub plane: Vec4,
    /// Which side is kept.
    pub positive: bool,
}

/// Pieces of source triangles in drawing order (first drawn first).
#[derive(Clone, Debug, Default)]
pub struct DrawOrder {
    /// The source triangle (index into `DrawList::triangles`) of each piece.
    pub sources: Vec<u32>,
    /// Piece `i`'s cuts are `cuts[cut_start[i]..cut_start[i + 1]]`.
    pub cut_start: Vec<u32>,
    /// The cuts of all pieces.
    pub cuts: Vec<HalfSpace>,
}

impl DrawOrder {
    /// Empties the order.
    pub fn clear(&mut self) {
        self.sources.clear();
        self.cut_start.clear();
        self.cuts.clear();
    }

    /// Appends a piece.
    pub fn push(&mut self, source: u32, cuts: &[HalfSpace]) {
        if self.cut_start.is_empty() {
            self.cut_start.push(0);
        }
        self.sources.push(source);
        self.cuts.extend_from_slice(cuts);
        self.cut_start.push(self.cuts.len() as u32);
    }

    /// Number of pieces.
    pub fn len(&self) -> usize {
        self.sources.len()
    }

    /// True when there is no piece.
    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }

    /// The source triangles' vertex indices, in order (what setup consumes).
    pub fn triangles(&self, draw: &DrawList) -> Vec<[u32; 3]> {
        self.sources
            .iter()
            .map(|&s| draw.triangles[s as usize])
            .collect()
    }
}

/// A cut mapped to the window: at fragment `v = (x, y, z, 1)` (pixel centre
/// and window depth), the surface point is `world_from_window · v` in
/// homogeneous coordinates, so its side is `sign(a · v) · sign(w · v)`.
#[derive(Clone, Copy, Debug)]
pub struct WindowHalfSpace {
    a: DVec4,
    w: DVec4,
    positive: bool,
}

impl WindowHalfSpace {
    /// Whether the fragment at pixel (x, y) with window depth z is kept.
    #[inline]
    pub fn keeps(&self, x: i32, y: i32, z: f32) -> bool {
        let v = DVec4::new(x as f64 + 0.5, y as f64 + 0.5, z as f64, 1.0);
        let s = self.a.dot(v) * self.w.dot(v).signum();
        (s > 0.0) == self.positive
    }
}

/// The cuts of a draw order mapped to the window of one frame, for the
/// back end: a fragment of piece `i` is drawn when every cut keeps it.
#[derive(Clone, Debug, Default)]
pub struct PieceFilter {
    start: Vec<u32>,
    cuts: Vec<WindowHalfSpace>,
}

impl PieceFilter {
    /// Maps `order`'s cuts through the window transform of `map`.
    pub fn new(order: &DrawOrder, view: &RasterView, map: &WindowMap) -> PieceFilter {
        if order.cuts.is_empty() {
            return PieceFilter::default();
        }
        let world_from_window = window_from_world(view, map).inverse();
        let w = world_from_window.row(3);
        let cuts = order
            .cuts
            .iter()
            .map(|c| {
                let plane = c.plane.as_dvec4();
                WindowHalfSpace {
                    a: DVec4::new(
                        plane.dot(world_from_window.col(0)),
                        plane.dot(world_from_window.col(1)),
                        plane.dot(world_from_window.col(2)),
                        plane.dot(world_from_window.col(3)),
                    ),
                    w,
                    positive: c.positive,
                }
            })
            .collect();
        PieceFilter {
            start: order.cut_start.clone(),
            cuts,
        }
    }

    /// The window cuts of piece `i` (empty for a whole triangle).
    #[inline]
    pub fn of(&self, i: u32) -> &[WindowHalfSpace] {
        if self.cuts.is_empty() {
            return &[];
        }
        let i = i as usize;
        &self.cuts[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// `window_from_clip · clip_from_world` in f64 (window x, y in pixels with y
/// down, z in [0, 1], before the divide by w).
pub(crate) fn window_from_world(view: &RasterView, map: &WindowMap) -> DMat4 {
    let (hw, hh) = (map.width as f64 * 0.5, map.height as f64 * 0.5);
    let window_from_clip = DMat4::from_cols(
        DVec4::new(hw, 0.0, 0.0, 0.0),
        DVec4::new(0.0, -hh, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.5, 0.0),
        DVec4::new(map.x as f64 + hw, map.y as f64 + hh, 0.5, 1.0),
    );
    window_from_clip * view.clip_from_world.as_dmat4()
}

/// The centre of projection in homogeneous world coordinates: `(eye, 1)`
/// for a perspective view, `(direction towards the viewer, 0)` (unit) for
/// a parallel one, oblique included. It is the point that the projection
/// sends to clip `x = y = w = 0`; the sign is fixed so that moving towards
/// it brings points nearer.
pub fn eye_point(clip_from_world: &Mat4) -> DVec4 {
    let m = clip_from_world.as_dmat4();
    let e = m.inverse() * DVec4::new(0.0, 0.0, 1.0, 0.0);
    let scale = e.truncate().length().max(e.w.abs());
    if e.w.abs() > 1e-9 * scale {
        e / e.w
    } else {
        let d = e.truncate().normalize_or_zero();
        let towards = if (m * d.extend(0.0)).z < 0.0 {
            1.0
        } else {
            -1.0
        };
        (d * towards).extend(0.0)
    }
}

/// `plane · eye`: the eye's signed distance to a unit plane (perspective),
/// or the cosine between the normal and the direction to the viewer
/// (parallel).
#[inline]
pub(crate) fn eye_side(plane: Vec4, eye: DVec4) -> f64 {
    plane.as_dvec4().dot(eye)
}

/// Conservative back-face culling for the list algorithms: true only when
/// the polygon faces away from the eye by more than about 3°, so that the
/// front end (which culls by the sign of the snapped screen area) would
/// cull it too. Nearly edge-on polygons are left to the front end.
#[inline]
pub(crate) fn clearly_culled(cull: CullMode, facing: f64, distance: f64) -> bool {
    let margin = 0.05 * distance;
    match cull {
        CullMode::Back => facing < -margin,
        CullMode::Front => facing > margin,
        CullMode::None => false,
    }
}

/// How far the eye is from a point, for [`clearly_culled`] (1 for parallel
/// views, whose `facing` is a cosine).
#[inline]
pub(crate) fn eye_distance(eye: DVec4, p: Vec3, radius: f32) -> f64 {
    if eye.w == 0.0 {
        1.0
    } else {
        (eye.truncate() - p.as_dvec3()).length() + radius as f64
    }
}

/// The triangles of each class, in draw order.
pub fn partition(draw: &DrawList) -> (Vec<u32>, Vec<u32>) {
    let class: Vec<AlphaClass> = draw.materials.iter().map(classify).collect();
    let (mut opaque, mut transparent) = (Vec::new(), Vec::new());
    for (t, &m) in draw.triangle_material.iter().enumerate() {
        match class[m as usize] {
            AlphaClass::Opaque => opaque.push(t as u32),
            AlphaClass::Transparent => transparent.push(t as u32),
            AlphaClass::Hidden => {}
        }
    }
    (opaque, transparent)
}

/// The most pieces an ordering may produce: setup indexes chunks of
/// pieces with 16 bits, as it does triangles.
pub const MAX_PIECES: usize = crate::geometry::procedural::MAX_TRIANGLES;

pub(crate) fn check_pieces(n: usize) -> Result<()> {
    if n > MAX_PIECES {
        return Err(Error::Limits(format!(
            "visibility ordering produced {n} pieces, beyond the limit of {MAX_PIECES}"
        )));
    }
    Ok(())
}

/// A convex world polygon: a piece of a source triangle during ordering.
#[derive(Clone, Debug)]
pub(crate) struct Polygon {
    /// The source triangle.
    pub source: u32,
    /// Vertices, counter-clockwise from the front (as the source).
    pub verts: Vec<Vec3>,
    /// The source triangle's unit plane.
    pub plane: Vec4,
    /// The cuts made so far.
    pub cuts: Vec<HalfSpace>,
}

impl Polygon {
    /// The polygon of source triangle `t`, or `None` for a degenerate one
    /// (it covers no pixel).
    pub fn of_triangle(draw: &DrawList, t: u32) -> Option<Polygon> {
        let verts: Vec<Vec3> = draw.triangles[t as usize]
            .iter()
            .map(|&v| draw.positions[v as usize])
            .collect();
        let n = (verts[1] - verts[0])
            .cross(verts[2] - verts[0])
            .try_normalize()?;
        Some(Polygon {
            source: t,
            plane: n.extend(-n.dot(verts[0])),
            verts,
            cuts: Vec::new(),
        })
    }

    /// The centroid of the vertices.
    pub fn centroid(&self) -> Vec3 {
        self.verts.iter().copied().sum::<Vec3>() / self.verts.len() as f32
    }

    /// The largest distance from the centroid to a vertex.
    pub fn radius(&self) -> f32 {
        let c = self.centroid();
        self.verts.iter().map(|v| v.distance(c)).fold(0.0, f32::max)
    }
}

/// Where a polygon lies with respect to a plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    Front,
    Back,
    Coplanar,
    Spanning,
}

#[inline]
pub(crate) fn distance(plane: Vec4, p: Vec3) -> f32 {
    plane.truncate().dot(p) + plane.w
}

/// The tolerance of plane tests on `verts`: 10⁻⁵ of the coordinates'
/// magnitude (the rounding of a plane distance grows with it).
#[inline]
pub(crate) fn epsilon(verts: &[Vec3], plane: Vec4) -> f32 {
    let m = verts
        .iter()
        .fold(plane.w.abs(), |m, v| m.max(v.abs().max_element()));
    1e-5 * m.max(1e-3)
}

/// Classifies `verts` against `plane`, points within [`epsilon`] counting
/// as on it.
pub(crate) fn classify_polygon(verts: &[Vec3], plane: Vec4) -> Side {
    let eps = epsilon(verts, plane);
    let (mut front, mut back) = (false, false);
    for &v in verts {
        let d = distance(plane, v);
        front |= d > eps;
        back |= d < -eps;
    }
    match (front, back) {
        (true, true) => Side::Spanning,
        (true, false) => Side::Front,
        (false, true) => Side::Back,
        (false, false) => Side::Coplanar,
    }
}

/// Splits a spanning polygon by `plane` into its front and back parts,
/// each keeping the winding and gaining the cut. Points within
/// [`epsilon`] of the plane go to both parts.
pub(crate) fn split(poly: &Polygon, plane: Vec4) -> (Polygon, Polygon) {
    let eps = epsilon(&poly.verts, plane);
    let n = poly.verts.len();
    let d: Vec<f32> = poly.verts.iter().map(|&v| distance(plane, v)).collect();
    let (mut front, mut back) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b) = (poly.verts[i], poly.verts[j]);
        let (da, db) = (d[i], d[j]);
        if da >= -eps {
            front.push(a);
        }
        if da <= eps {
            back.push(a);
        }
        if (da > eps && db < -eps) || (da < -eps && db > eps) {
            // The crossing, computed from the same end whichever way the
            // edge is walked, so neighbours that share it agree.
            let (p, q, dp, dq) = if da > 0.0 {
                (a, b, da, db)
            } else {
                (b, a, db, da)
            };
            let x = p + (q - p) * (dp / (dp - dq));
            front.push(x);
            back.push(x);
        }
    }
    let part = |verts: Vec<Vec3>, positive: bool| {
        let mut cuts = poly.cuts.clone();
        cuts.push(HalfSpace { plane, positive });
        Polygon {
            source: poly.source,
            verts,
            plane: poly.plane,
            cuts,
        }
    };
    (part(front, true), part(back, false))
}

/// One pass of a frame that draws a list instead of the whole draw list.
pub(crate) struct ListPass {
    /// The pieces in drawing order.
    pub order: DrawOrder,
    /// Their source triangles' vertices, for setup.
    pub triangles: Vec<[u32; 3]>,
    /// Their cuts in the window.
    pub filter: PieceFilter,
}

impl ListPass {
    fn new(order: DrawOrder, draw: &DrawList, view: &RasterView, map: &WindowMap) -> ListPass {
        ListPass {
            triangles: order.triangles(draw),
            filter: PieceFilter::new(&order, view, map),
            order,
        }
    }
}

/// How a frame is drawn: the opaque pass (`None`: the whole draw list in
/// draw order with the z-buffer, the path with no ordering at all), its
/// depth test, and the transparent pass if any.
pub(crate) struct Passes {
    pub opaque: Option<ListPass>,
    pub test: super::rasterize::DepthTest,
    pub transparent: Option<ListPass>,
    pub stats: VisibilityStats,
}

/// Plans the passes of one frame. Transparent surfaces are composited in
/// the lit shading modes; the data modes (normals, depth) show the nearest
/// opaque surface, as `--depth-out` does.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    draw: &DrawList,
    view: &RasterView,
    visibility: Visibility,
    cull: CullMode,
    shading: crate::shade::ShadingMode,
    map: &WindowMap,
    clip: &[Vec4],
    bsp: Option<&BspScene>,
) -> Result<Passes> {
    use super::rasterize::DepthTest;
    use crate::shade::ShadingMode;
    let mixed = draw
        .materials
        .iter()
        .any(|m| classify(m) != AlphaClass::Opaque);
    if visibility == Visibility::ZBuffer && !mixed {
        return Ok(Passes {
            opaque: None,
            test: DepthTest::Less,
            transparent: None,
            stats: VisibilityStats::default(),
        });
    }
    let (opaque, transparent) = partition(draw);
    let built;
    let bsp = match (visibility, bsp) {
        (Visibility::Bsp, Some(b)) => Some(b),
        (Visibility::Bsp, None) => {
            built = BspScene::build(draw)?;
            Some(&built)
        }
        _ => None,
    };
    let mut order = DrawOrder::default();
    let (mut stats, test) = match visibility {
        Visibility::ZBuffer => {
            for &t in &opaque {
                order.push(t, &[]);
            }
            (VisibilityStats::default(), DepthTest::Less)
        }
        Visibility::Painter => (
            painter::order(draw, &opaque, view, clip, cull, &mut order),
            DepthTest::Always,
        ),
        Visibility::Newell => (
            newell::order(draw, &opaque, view, map, clip, cull, &mut order)?,
            DepthTest::Always,
        ),
        Visibility::Bsp => (
            bsp.expect("built above")
                .opaque
                .order(view, cull, &mut order),
            DepthTest::Always,
        ),
    };
    let lit = matches!(
        shading,
        ShadingMode::Phong | ShadingMode::Gouraud | ShadingMode::Flat | ShadingMode::Unlit
    );
    let transparent = if lit && !transparent.is_empty() {
        let mut t = DrawOrder::default();
        match bsp {
            Some(b) => {
                b.transparent.order(view, cull, &mut t);
            }
            None => {
                painter::order(draw, &transparent, view, clip, cull, &mut t);
            }
        }
        stats.transparent = t.len() as u64;
        Some(ListPass::new(t, draw, view, map))
    } else {
        None
    };
    Ok(Passes {
        opaque: Some(ListPass::new(order, draw, view, map)),
        test,
        transparent,
        stats,
    })
}
