//! Vector output (notes: "vector graphics is just a type of
//! representation"): the wireframe as line segments in window coordinates,
//! clipped, and written as SVG instead of being scan converted.
//!
//! Consumes a draw list and a view, as the rasterizer does; produces
//! [`Segment`]s and SVG text for [`crate::output`]'s callers. The same
//! stages as the raster wireframe ([`super::wireframe`]): the triangle's
//! facing from its clipped polygon, back-face culling, each edge clipped in
//! homogeneous space by Liang–Barsky ([`super::clip`]) before the
//! divide; then, instead of a line algorithm, the endpoints themselves, and
//! with a scissor a second, 2D Liang–Barsky against its rectangle.
//!
//! Hidden edges: back-face culling (the `cull` setting) removes the edges
//! of faces turned away, which for a convex object is exact hidden-line
//! removal; edges hidden behind other front faces are kept (removing them
//! needs an object-precision hidden-line algorithm, not done). An edge
//! shared by two drawn triangles is written once. The scene's own lines
//! and points follow the edges, clipped the same way.

use std::collections::HashSet;
use std::fmt::Write;

use glam::{Vec2, Vec3, Vec4};

use super::clip::{clip_segment_homogeneous, liang_barsky, ClipRect};
use super::wireframe::{classify, Facing};
use crate::camera::Viewport;
use crate::color::linear_to_srgb;
use crate::error::Result;
use crate::raster::settings::RasterSettings;
use crate::scene::DrawList;

/// A line segment in window coordinates (pixels, y down), with its colour
/// (linear RGB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Start point.
    pub a: Vec2,
    /// End point.
    pub b: Vec2,
    /// The material's base colour.
    pub color: Vec3,
}

/// Divides a clip-space point by w and maps it into `vp` (y down); z to
/// window depth [0, 1].
fn to_window(vp: &Viewport, c: Vec4) -> Vec3 {
    let n = c.truncate() / c.w;
    Vec3::new(
        vp.x + (n.x + 1.0) * 0.5 * vp.width,
        vp.y + (1.0 - n.y) * 0.5 * vp.height,
        (n.z + 1.0) * 0.5,
    )
}

/// The part of the clip-space segment `a → b` inside the view volume, in
/// window coordinates of `vp`, or `None`.
pub fn clip_edge_to_window(a: Vec4, b: Vec4, vp: &Viewport) -> Option<(Vec2, Vec2)> {
    let (ca, cb) = clip_segment_homogeneous(a, b)?;
    Some((to_window(vp, ca).truncate(), to_window(vp, cb).truncate()))
}

/// The clipped wireframe of `draw` seen through `clip_from_world`, as
/// segments in a `width × height` image: the edges of every triangle that
/// survives `settings.cull`, in draw order, each shared edge once; with
/// `settings.scissor`, cut to its rectangle. Errors for an invalid viewport
/// or scissor.
pub fn wireframe_segments(
    draw: &DrawList,
    clip_from_world: &glam::Mat4,
    settings: &RasterSettings,
    width: u32,
    height: u32,
) -> Result<Vec<Segment>> {
    let vp = settings.viewport.unwrap_or(Viewport::full(width, height));
    vp.validate()?;
    let scissor = match settings.scissor {
        Some(s) => {
            s.validate(width, height)?;
            Some(ClipRect::new(
                s.x as f32,
                s.y as f32,
                (s.x + s.width) as f32,
                (s.y + s.height) as f32,
            ))
        }
        None => None,
    };
    let clip: Vec<Vec4> = draw
        .positions
        .iter()
        .map(|p| *clip_from_world * p.extend(1.0))
        .collect();
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for (ti, tri) in draw.triangles.iter().enumerate() {
        let c = tri.map(|i| clip[i as usize]);
        if classify(c, settings.cull, |p| to_window(&vp, p)) != Facing::Drawn {
            continue;
        }
        let color = draw.materials[draw.triangle_material[ti] as usize].diffuse;
        for e in 0..3 {
            let (i, j) = (tri[e] as usize, tri[(e + 1) % 3] as usize);
            // One segment per edge, whichever way round and whichever of
            // the (material-split) vertex copies.
            let (ki, kj) = (key(draw.positions[i]), key(draw.positions[j]));
            if !seen.insert(if ki <= kj { (ki, kj) } else { (kj, ki) }) {
                continue;
            }
            let Some((a, b)) = clip_edge_to_window(clip[i], clip[j], &vp) else {
                continue;
            };
            let (a, b) = match &scissor {
                Some(r) => match liang_barsky(*r, a, b) {
                    Some(ab) => ab,
                    None => continue,
                },
                None => (a, b),
            };
            out.push(Segment { a, b, color });
        }
    }
    // The scene's own lines and points (`DrawList::primitives`), after the
    // triangles' edges, as the rasterizer draws them over the triangles:
    // a line clipped as an edge is, coloured the mean of its ends'
    // colours; a point inside the view volume as a segment of length zero
    // (a dot of the stroke's width, its cap round).
    let prims = &draw.primitives;
    let pclip = |i: u32| *clip_from_world * prims.positions[i as usize].extend(1.0);
    let cut = |a: Vec2, b: Vec2| match &scissor {
        Some(r) => liang_barsky(*r, a, b),
        None => Some((a, b)),
    };
    for l in &prims.lines {
        let Some((a, b)) = clip_edge_to_window(pclip(l[0]), pclip(l[1]), &vp) else {
            continue;
        };
        let color = (prims.colors[l[0] as usize] + prims.colors[l[1] as usize]) * 0.5;
        if let Some((a, b)) = cut(a, b) {
            out.push(Segment { a, b, color });
        }
    }
    for &p in &prims.points {
        let c = pclip(p);
        let inside = c.w > 0.0 && c.truncate().abs().cmple(Vec3::splat(c.w)).all();
        if !inside {
            continue;
        }
        let at = to_window(&vp, c).truncate();
        if let Some((a, b)) = cut(at, at) {
            out.push(Segment {
                a,
                b,
                color: prims.colors[p as usize],
            });
        }
    }
    Ok(out)
}

/// A linear colour as `#rrggbb` (sRGB 8-bit).
fn hex(c: Vec3) -> String {
    let b = |v: f32| (linear_to_srgb(v) * 255.0 + 0.5) as u8;
    format!("#{:02x}{:02x}{:02x}", b(c.x), b(c.y), b(c.z))
}

/// A coordinate with three decimals, without a negative zero.
fn coord(v: f32) -> String {
    let s = format!("{v:.3}");
    if s == "-0.000" {
        "0.000".to_string()
    } else {
        s
    }
}

/// SVG 1.1 text of the segments over a `width × height` background: one
/// `<line>` per segment, 1 pixel wide, coordinates with three decimals.
/// Deterministic: the same segments give the same bytes.
pub fn svg(segments: &[Segment], width: u32, height: u32, background: Vec3) -> String {
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{width}" height="{height}" fill="{}"/>"#,
        hex(background)
    );
    let _ = writeln!(
        s,
        r#"<g fill="none" stroke-width="1" stroke-linecap="round">"#
    );
    for seg in segments {
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>"#,
            coord(seg.a.x),
            coord(seg.a.y),
            coord(seg.b.x),
            coord(seg.b.y),
            hex(seg.color)
        );
    }
    s.push_str("</g>\n</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene's lines and points are in the SVG, clipped: a line half
    /// outside is cut at the edge, a point inside is a dot where it
    /// projects, one outside is left out; with a scissor, cut to it.
    #[test]
    fn scene_lines_and_points_are_written_clipped() {
        let mut draw = DrawList::default();
        let p = &mut draw.primitives;
        p.positions = vec![
            Vec3::new(-2.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
        ];
        p.colors = vec![Vec3::X, Vec3::Z, Vec3::Y, Vec3::ONE];
        p.lines = vec![[0, 1]];
        p.points = vec![2, 3];
        // World coordinates are clip coordinates.
        let m = glam::Mat4::IDENTITY;
        let settings = RasterSettings::default();
        let segs = wireframe_segments(&draw, &m, &settings, 100, 100).unwrap();
        assert_eq!(
            segs,
            [
                Segment {
                    a: Vec2::new(0.0, 50.0),
                    b: Vec2::new(50.0, 50.0),
                    color: Vec3::new(0.5, 0.0, 0.5),
                },
                Segment {
                    a: Vec2::new(75.0, 25.0),
                    b: Vec2::new(75.0, 25.0),
                    color: Vec3::Y,
                },
            ]
        );
        let scissored = RasterSettings {
            scissor: Some(crate::frame::Scissor {
                x: 10,
                y: 40,
                width: 20,
                height: 20,
            }),
            ..RasterSettings::default()
        };
        let segs = wireframe_segments(&draw, &m, &scissored, 100, 100).unwrap();
        assert_eq!(segs.len(), 1, "{segs:?}");
        assert!(
            segs[0].a.abs_diff_eq(Vec2::new(10.0, 50.0), 1e-4)
                && segs[0].b.abs_diff_eq(Vec2::new(30.0, 50.0), 1e-4),
            "{segs:?}"
        );
    }

    #[test]
    fn a_line_crossing_the_left_edge_is_cut_there() {
        let vp = Viewport::full(100, 100);
        // NDC (−2, 0) to (0, 0): the left half is outside.
        let (a, b) = clip_edge_to_window(
            Vec4::new(-2.0, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.0, 1.0),
            &vp,
        )
        .unwrap();
        assert_eq!((a, b), (Vec2::new(0.0, 50.0), Vec2::new(50.0, 50.0)));
        // Homogeneous: the same line with w = 2 everywhere is the same line.
        let (a2, b2) = clip_edge_to_window(
            Vec4::new(-4.0, 0.0, 0.0, 2.0),
            Vec4::new(0.0, 0.0, 0.0, 2.0),
            &vp,
        )
        .unwrap();
        assert_eq!((a2, b2), (a, b));
        // A diagonal from the centre out through the top-right corner region,
        // NDC (0, 0) → (2, 1): leaves through x = 1 at y = 0.5, i.e. window
        // (100, 25).
        let (a, b) = clip_edge_to_window(
            Vec4::new(0.0, 0.0, 0.0, 1.0),
            Vec4::new(2.0, 1.0, 0.0, 1.0),
            &vp,
        )
        .unwrap();
        assert_eq!(a, Vec2::new(50.0, 50.0));
        assert!((b - Vec2::new(100.0, 25.0)).length() < 1e-4, "{b}");
        // Wholly outside, and behind the eye (w < 0).
        assert!(clip_edge_to_window(
            Vec4::new(2.0, 0.0, 0.0, 1.0),
            Vec4::new(3.0, 0.5, 0.0, 1.0),
            &vp
        )
        .is_none());
        assert!(clip_edge_to_window(
            Vec4::new(0.0, 0.0, 0.0, -1.0),
            Vec4::new(0.1, 0.0, 0.0, -1.0),
            &vp
        )
        .is_none());
    }

    #[test]
    fn coordinates_and_colours_are_formatted_exactly() {
        assert_eq!(coord(-0.0001), "0.000");
        assert_eq!(coord(12.3456), "12.346");
        let half = crate::color::srgb_to_linear(128.0 / 255.0);
        assert_eq!(hex(Vec3::new(1.0, 0.0, half)), "#ff0080");
    }
}
