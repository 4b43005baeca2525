//! Scan conversion of triangles (notes: "Scan Conversion"; "Computing z for
//! inner points"), two twins with identical coverage:
//!
//! - half-space: the three edge functions evaluated at every pixel centre
//!   of the bounding box, stepped incrementally;
//! - scanline: the notes' method, walking the left and right edges from
//!   scanline to scanline (exact integer stepping, like the integer
//!   incremental line algorithm) and filling the span between them, with z
//!   interpolated along the edges and then along the span.
//!
//! Both work on vertices snapped to [`SUBPIXEL_BITS`] of sub-pixel precision
//! and apply the top-left fill rule, so triangles that share an edge cover
//! each pixel exactly once. Consumed by `raster::rasterize`, which hands in
//! one setup triangle and a pixel rectangle (a tile) and receives the
//! covered pixels with their depth.

pub use crate::frame::PixelRect;

/// Sub-pixel precision of snapped vertex positions: 8 bits (1/256 pixel).
/// Window coordinates are limited to ±2^22 / 256 = ±16384 pixels so that
/// edge-function products (2 × 23 bits) stay far inside i64.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed point.
pub const SUBPIXEL_ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = SUBPIXEL_ONE / 2;

/// Which triangle scan converter to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TriangleAlgorithm {
    /// Edge functions over the bounding box.
    #[default]
    Halfspace,
    /// The notes' edge-walking scanline method.
    Scanline,
}

crate::named_words!(
    TriangleAlgorithm,
    "triangle algorithm",
    [
        ("halfspace", TriangleAlgorithm::Halfspace),
        ("scanline", TriangleAlgorithm::Scanline),
    ]
);

/// A triangle in snapped window coordinates (y down), positively oriented:
/// `(x1−x0)(y2−y0) − (x2−x0)(y1−y0) > 0`, with window depth per vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedTriangle {
    /// x in 1/256 pixel.
    pub x: [i32; 3],
    /// y in 1/256 pixel, downwards.
    pub y: [i32; 3],
    /// Window depth in [0, 1] (0 at the near plane).
    pub z: [f32; 3],
}

/// An edge function `E(X, Y) = A·X + B·Y + C` in fixed point, positive
/// inside, with the top-left rule folded into `bias`: a pixel centre is
/// covered when `E + bias > 0`... written as `E − bias_sub ≥ 0` below.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: i64,
    b: i64,
    c: i64,
    /// 0 for a top or left edge (a centre exactly on it is covered), 1
    /// otherwise (it is not): the top-left fill rule.
    bias: i64,
}

impl Edge {
    /// The edge from vertex `i` to vertex `j`; the opposite vertex sees
    /// `E > 0` for a positively oriented triangle.
    fn new(t: &FixedTriangle, i: usize, j: usize) -> Edge {
        let (xi, yi, xj, yj) = (t.x[i] as i64, t.y[i] as i64, t.x[j] as i64, t.y[j] as i64);
        // E(p) = (xj − xi)(py − yi) − (yj − yi)(px − xi)
        let a = yi - yj;
        let b = xj - xi;
        let c = -a * xi - b * yi;
        // With y down and positive orientation, a left edge has E growing
        // with x (a > 0) and a top edge is horizontal with E growing
        // downwards (a == 0, b > 0).
        let top_left = a > 0 || (a == 0 && b > 0);
        Edge {
            a,
            b,
            c,
            bias: if top_left { 0 } else { 1 },
        }
    }

    #[inline]
    fn at(&self, x: i64, y: i64) -> i64 {
        self.a * x + self.b * y + self.c - self.bias
    }
}

/// The fixed-point centre of pixel column or row `i`.
#[inline]
fn center(i: i32) -> i64 {
    ((i as i64) << SUBPIXEL_BITS) + HALF
}

/// Twice the signed area in fixed point squared (positive for the
/// orientation [`FixedTriangle`] requires).
pub fn doubled_area(t: &FixedTriangle) -> i64 {
    let (x, y) = (t.x.map(|v| v as i64), t.y.map(|v| v as i64));
    (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
}

/// The rectangle of pixels whose centres can lie inside the triangle,
/// clipped to `clip`; `None` when no pixel centre can be covered.
pub fn pixel_bounds(t: &FixedTriangle, clip: PixelRect) -> Option<PixelRect> {
    sample_bounds(t, clip, 0)
}

/// The rectangle of pixels with a point within `reach` (1/256 pixel, along
/// x and y) of their centre inside the triangle's bounding box, clipped to
/// `clip` (a multisampled triangle's pixels; [`pixel_bounds`] for 0).
#[inline]
pub fn sample_bounds(t: &FixedTriangle, clip: PixelRect, reach: i32) -> Option<PixelRect> {
    let reach = reach as i64;
    let minx = *t.x.iter().min().unwrap() as i64;
    let maxx = *t.x.iter().max().unwrap() as i64;
    let miny = *t.y.iter().min().unwrap() as i64;
    let maxy = *t.y.iter().max().unwrap() as i64;
    // First centre ≥ min: ceil((min − half) / one); last centre ≤ max.
    let first = |m: i64| (m - reach - HALF + SUBPIXEL_ONE - 1).div_euclid(SUBPIXEL_ONE) as i32;
    let last = |m: i64| (m + reach - HALF).div_euclid(SUBPIXEL_ONE) as i32;
    let r = PixelRect {
        x0: first(minx).max(clip.x0),
        y0: first(miny).max(clip.y0),
        x1: (last(maxx) + 1).min(clip.x1),
        y1: (last(maxy) + 1).min(clip.y1),
    };
    (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
}

/// Depth as a plane over the window: `z = z0 + dzdx (x − x0) + dzdy (y − y0)`
/// in pixels, the half-space twin's interpolation.
#[derive(Clone, Copy, Debug)]
struct DepthPlane {
    z0: f32,
    dzdx: f32,
    dzdy: f32,
    x0: f32,
    y0: f32,
}

impl DepthPlane {
    fn new(t: &FixedTriangle, area: i64) -> DepthPlane {
        let s = 1.0 / SUBPIXEL_ONE as f64;
        let (x, y) = (t.x.map(|v| v as f64 * s), t.y.map(|v| v as f64 * s));
        let z = t.z.map(|v| v as f64);
        let inv = 1.0 / (area as f64 * s * s);
        let dzdx = ((z[1] - z[0]) * (y[2] - y[0]) - (z[2] - z[0]) * (y[1] - y[0])) * inv;
        let dzdy = ((z[2] - z[0]) * (x[1] - x[0]) - (z[1] - z[0]) * (x[2] - x[0])) * inv;
        DepthPlane {
            z0: t.z[0],
            dzdx: dzdx as f32,
            dzdy: dzdy as f32,
            x0: x[0] as f32,
            y0: y[0] as f32,
        }
    }
}

/// What both half-space loops start from: the clipped pixel bounds, the
/// edge functions at the first pixel centre and their steps per column and
/// per row, and the depth plane.
struct HalfspaceStart {
    r: PixelRect,
    row: [i64; 3],
    step_x: [i64; 3],
    step_y: [i64; 3],
    dz: DepthPlane,
}

impl HalfspaceStart {
    #[inline]
    fn new(t: &FixedTriangle, clip: PixelRect) -> Option<HalfspaceStart> {
        let area = doubled_area(t);
        debug_assert!(
            area > 0,
            "triangles are oriented and non-degenerate in setup"
        );
        let r = pixel_bounds(t, clip)?;
        let e = [Edge::new(t, 1, 2), Edge::new(t, 2, 0), Edge::new(t, 0, 1)];
        // Evaluate the edge functions at the first pixel centre; then step
        // by A per column and B per row: no multiplication in the loop.
        let (cx, cy) = (center(r.x0), center(r.y0));
        Some(HalfspaceStart {
            r,
            row: [e[0].at(cx, cy), e[1].at(cx, cy), e[2].at(cx, cy)],
            step_x: e.map(|e| e.a * SUBPIXEL_ONE),
            step_y: e.map(|e| e.b * SUBPIXEL_ONE),
            dz: DepthPlane::new(t, area),
        })
    }
}

/// Half-space scan conversion: calls `frag(x, y, z)` for every covered pixel
/// of `rect` in raster order (row by row, left to right).
#[inline]
pub fn halfspace(t: &FixedTriangle, clip: PixelRect, mut frag: impl FnMut(i32, i32, f32)) {
    let Some(start) = HalfspaceStart::new(t, clip) else {
        return;
    };
    let HalfspaceStart {
        r,
        mut row,
        step_x,
        step_y,
        dz,
    } = start;
    for y in r.y0..r.y1 {
        let mut w = row;
        let zy = dz.z0 + dz.dzdy * (y as f32 + 0.5 - dz.y0);
        for x in r.x0..r.x1 {
            // A negative edge function: the centre is outside that edge.
            if (w[0] | w[1] | w[2]) >= 0 {
                frag(x, y, zy + dz.dzdx * (x as f32 + 0.5 - dz.x0));
            }
            w[0] += step_x[0];
            w[1] += step_x[1];
            w[2] += step_x[2];
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

/// [`halfspace`] a row at a time: calls `span(y, x_begin, x_end, depth)`
/// for each row of `clip` the triangle covers, with the covered pixels
/// `x_begin..x_end` (the very pixels whose centres `halfspace` finds
/// inside: each edge's bound is solved exactly in integers instead of
/// being tested pixel by pixel) and the row's depth, `depth.at(x)` being
/// what `halfspace` passes for pixel `x`. For wide triangles, whose
/// bounding boxes hold many pixels outside them and whose rows a caller
/// can fill several pixels at a time.
#[inline]
pub fn halfspace_spans(
    t: &FixedTriangle,
    clip: PixelRect,
    mut span: impl FnMut(i32, i32, i32, RowDepth),
) {
    let Some(start) = HalfspaceStart::new(t, clip) else {
        return;
    };
    let HalfspaceStart {
        r,
        mut row,
        step_x,
        step_y,
        dz,
    } = start;
    let width = (r.x1 - r.x0) as i64;
    for y in r.y0..r.y1 {
        // Edge i covers column k (from r.x0) where row_i + k·step_i ≥ 0.
        let (mut lo, mut hi) = (0i64, width);
        for i in 0..3 {
            let (w, s) = (row[i], step_x[i]);
            if s > 0 {
                lo = lo.max(ceil_div(-w, s));
            } else if s < 0 {
                hi = hi.min(w.div_euclid(-s) + 1);
            } else if w < 0 {
                hi = lo;
            }
        }
        if lo < hi {
            let zy = dz.z0 + dz.dzdy * (y as f32 + 0.5 - dz.y0);
            span(
                y,
                r.x0 + lo as i32,
                r.x0 + hi as i32,
                RowDepth {
                    zy,
                    dzdx: dz.dzdx,
                    x0: dz.x0,
                },
            );
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

/// The most samples a pixel has ([`halfspace_samples`]).
pub const MAX_SAMPLES: usize = 8;

/// Multisampled half-space scan conversion: the edge functions evaluated
/// at each of a pixel's sample points `offsets` (from the centre, in
/// 1/256 pixel: exact in the fixed-point grid, so the top-left rule holds
/// per sample and shared edges cover each sample exactly once). Calls
/// `frag(x, y, mask, z)` in raster order for every pixel of `clip` with a
/// covered sample: `mask` has bit `s` set when sample `s` is covered, and
/// `z[s]` is that sample's window depth (the depth plane at its point,
/// computed as [`halfspace`] computes a centre's; unset for uncovered
/// samples). With the one offset (0, 0) it calls `frag` for exactly the
/// pixels, and with exactly the depths, that [`halfspace`] finds.
#[inline]
pub fn halfspace_samples(
    t: &FixedTriangle,
    clip: PixelRect,
    offsets: &[(i32, i32)],
    mut frag: impl FnMut(i32, i32, u32, &[f32; MAX_SAMPLES]),
) {
    debug_assert!(offsets.len() <= MAX_SAMPLES && !offsets.is_empty());
    let area = doubled_area(t);
    debug_assert!(area > 0);
    // Pixels whose sample points can lie inside: the bounding box grown by
    // the farthest offset.
    let reach = offsets
        .iter()
        .map(|&(x, y)| x.abs().max(y.abs()))
        .max()
        .unwrap_or(0);
    let Some(r) = sample_bounds(t, clip, reach) else {
        return;
    };
    let e = [Edge::new(t, 1, 2), Edge::new(t, 2, 0), Edge::new(t, 0, 1)];
    let (cx, cy) = (center(r.x0), center(r.y0));
    let mut row = [e[0].at(cx, cy), e[1].at(cx, cy), e[2].at(cx, cy)];
    let step_x = e.map(|e| e.a * SUBPIXEL_ONE);
    let step_y = e.map(|e| e.b * SUBPIXEL_ONE);
    // Each sample's edge values relative to the centre's.
    let mut delta = [[0i64; 3]; MAX_SAMPLES];
    let mut off = [(0f32, 0f32); MAX_SAMPLES];
    let s = 1.0 / SUBPIXEL_ONE as f32;
    for (k, &(ox, oy)) in offsets.iter().enumerate() {
        delta[k] = e.map(|e| e.a * ox as i64 + e.b * oy as i64);
        off[k] = (ox as f32 * s, oy as f32 * s);
    }
    let n = offsets.len();
    let dz = DepthPlane::new(t, area);
    let mut z = [0f32; MAX_SAMPLES];
    for y in r.y0..r.y1 {
        let mut w = row;
        for x in r.x0..r.x1 {
            let mut mask = 0u32;
            for (k, d) in delta[..n].iter().enumerate() {
                let covered = ((w[0] + d[0]) | (w[1] + d[1]) | (w[2] + d[2])) >= 0;
                mask |= (covered as u32) << k;
            }
            if mask != 0 {
                for k in 0..n {
                    let zy = dz.z0 + dz.dzdy * (y as f32 + 0.5 + off[k].1 - dz.y0);
                    z[k] = zy + dz.dzdx * (x as f32 + 0.5 + off[k].0 - dz.x0);
                }
                frag(x, y, mask, &z);
            }
            w[0] += step_x[0];
            w[1] += step_x[1];
            w[2] += step_x[2];
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

/// The depth along one row of a triangle (see [`halfspace_spans`]).
#[derive(Clone, Copy, Debug)]
pub struct RowDepth {
    /// Depth at the row's `x = x0 − 0.5`.
    pub zy: f32,
    /// Change per pixel.
    pub dzdx: f32,
    /// The plane's reference x.
    pub x0: f32,
}

impl RowDepth {
    /// The depth at pixel `x`'s centre, as [`halfspace`] computes it.
    #[inline]
    pub fn at(&self, x: i32) -> f32 {
        self.zy + self.dzdx * (x as f32 + 0.5 - self.x0)
    }
}

/// `ceil(n / d)` for `d > 0`.
#[inline]
fn ceil_div(n: i64, d: i64) -> i64 {
    -((-n).div_euclid(d))
}

/// One edge walked down the scanlines: the first (for a left edge) or last
/// (for a right edge) covered pixel column on each row, found by exact
/// integer stepping of the crossing `X(y)` with quotient and remainder, as
/// the notes' integer incremental line algorithm steps y.
struct EdgeWalk {
    /// Current bound in fixed-point x (inclusive), as quotient + remainder/den.
    q: i64,
    r: i64,
    dq: i64,
    dr: i64,
    den: i64,
    left: bool,
    /// For the notes' z interpolation along the edge.
    za: f32,
    dza: f32,
    /// The crossing's exact x in pixels, for the span's z interpolation.
    xa: f64,
    dxa: f64,
}

impl EdgeWalk {
    /// The walk of edge `e` starting at the row whose centre is `y`.
    fn new(e: &Edge, y: i64, z_at: (f64, f64, f32, f32)) -> EdgeWalk {
        // Covered: a·X + b·y + c − bias ≥ 0. For a > 0 (left edge):
        // X ≥ ceil((bias − b·y − c) / a); for a < 0 (right): X ≤ floor(...).
        let left = e.a > 0;
        let den = e.a.abs();
        // Write the bound as (num / den) with num stepping by ∓b·ONE per row;
        // keep it as floor-quotient + remainder and correct at use.
        let (num, dnum) = if left {
            (e.bias - e.b * y - e.c, -e.b * SUBPIXEL_ONE)
        } else {
            (e.b * y + e.c - e.bias, e.b * SUBPIXEL_ONE)
        };
        let (y0, x0, za, dzdy) = z_at;
        let slope = -(e.b as f64) / e.a as f64; // dX/dY along the edge
        let ypix = y as f64 / SUBPIXEL_ONE as f64;
        EdgeWalk {
            q: num.div_euclid(den),
            r: num.rem_euclid(den),
            dq: dnum.div_euclid(den),
            dr: dnum.rem_euclid(den),
            den,
            left,
            za: za + dzdy * (ypix - y0) as f32,
            dza: dzdy,
            xa: x0 + slope * (ypix - y0),
            dxa: slope,
        }
    }

    /// The pixel bound on the current row: first covered column for a left
    /// edge, last covered column for a right edge.
    #[inline]
    fn column(&self) -> i64 {
        if self.left {
            // X ≥ ceil(q + r/den); columns with centre ≥ that.
            let xmin = self.q + (self.r != 0) as i64;
            ceil_div(xmin - HALF, SUBPIXEL_ONE)
        } else {
            // X ≤ floor(q + r/den) = q.
            (self.q - HALF).div_euclid(SUBPIXEL_ONE)
        }
    }

    #[inline]
    fn step(&mut self) {
        self.q += self.dq;
        self.r += self.dr;
        if self.r >= self.den {
            self.r -= self.den;
            self.q += 1;
        }
        self.za += self.dza;
        self.xa += self.dxa;
    }
}

/// Scanline scan conversion, the half-space twin: same coverage, z from the
/// notes' edge-then-span interpolation. Calls `frag(x, y, z)` in raster order.
pub fn scanline(t: &FixedTriangle, clip: PixelRect, mut frag: impl FnMut(i32, i32, f32)) {
    let area = doubled_area(t);
    debug_assert!(area > 0);
    let Some(r) = pixel_bounds(t, clip) else {
        return;
    };
    let edges = [(1, 2), (2, 0), (0, 1)];
    let s = 1.0 / SUBPIXEL_ONE as f64;
    let y_first = center(r.y0);
    // Horizontal edges bound rows only (their rows are decided whole).
    let mut rows_ok = [true; 3];
    let mut walks: Vec<EdgeWalk> = Vec::with_capacity(3);
    for (k, &(i, j)) in edges.iter().enumerate() {
        let e = Edge::new(t, i, j);
        if e.a == 0 {
            rows_ok[k] = false;
            continue;
        }
        // The notes' z_a: linear in y along the edge from vertex i to j.
        let (yi, yj) = (t.y[i] as f64 * s, t.y[j] as f64 * s);
        let dzdy = ((t.z[j] - t.z[i]) as f64 / (yj - yi)) as f32;
        walks.push(EdgeWalk::new(
            &e,
            y_first,
            (yi, t.x[i] as f64 * s, t.z[i], dzdy),
        ));
    }
    let horizontal: Vec<Edge> = edges
        .iter()
        .zip(rows_ok)
        .filter(|(_, ok)| !ok)
        .map(|(&(i, j), _)| Edge::new(t, i, j))
        .collect();
    for y in r.y0..r.y1 {
        let cy = center(y);
        let row_in = horizontal.iter().all(|e| e.b * cy + e.c - e.bias >= 0);
        if row_in {
            // The span: right of every left edge, left of every right edge;
            // z_a and z_b come from the edges that bound it.
            let (mut x0, mut x1) = (r.x0 as i64, r.x1 as i64 - 1);
            let (mut za, mut xa, mut zb, mut xb) = (0.0f32, f64::MIN, 0.0f32, f64::MAX);
            for w in &walks {
                let c = w.column();
                if w.left {
                    x0 = x0.max(c);
                    if w.xa > xa {
                        (xa, za) = (w.xa, w.za);
                    }
                } else {
                    x1 = x1.min(c);
                    if w.xa < xb {
                        (xb, zb) = (w.xa, w.za);
                    }
                }
            }
            if xa == f64::MIN {
                (xa, za) = (xb, zb);
            }
            if xb == f64::MAX {
                (xb, zb) = (xa, za);
            }
            // The notes' z_p = z_a + (x_p − x_a)/(x_b − x_a) · (z_b − z_a).
            let dzdx = if xb > xa {
                ((zb - za) as f64 / (xb - xa)) as f32
            } else {
                0.0
            };
            for x in x0..=x1 {
                let xp = x as f64 + 0.5;
                frag(x as i32, y, za + dzdx * (xp - xa) as f32);
            }
        }
        for w in &mut walks {
            w.step();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [(f32, f32); 3]) -> FixedTriangle {
        let mut t = FixedTriangle {
            x: p.map(|v| (v.0 * 256.0).round() as i32),
            y: p.map(|v| (v.1 * 256.0).round() as i32),
            z: [0.5; 3],
        };
        if doubled_area(&t) < 0 {
            t.x.swap(1, 2);
            t.y.swap(1, 2);
        }
        t
    }

    const CLIP: PixelRect = PixelRect {
        x0: 0,
        y0: 0,
        x1: 64,
        y1: 64,
    };

    #[test]
    fn spans_are_the_halfspace_pixels_and_depths() {
        // Random triangles, some wider than the clip rectangle, some slivers,
        // with sloped depth; clipped to a window off the origin.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut f = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let clip = PixelRect {
            x0: 3,
            y0: 5,
            x1: 61,
            y1: 50,
        };
        let mut nonempty = 0;
        for _ in 0..500 {
            let mut t = tri([
                (f() * 90.0 - 13.0, f() * 90.0 - 13.0),
                (f() * 90.0 - 13.0, f() * 90.0 - 13.0),
                (f() * 90.0 - 13.0, f() * 90.0 - 13.0),
            ]);
            if doubled_area(&t) == 0 {
                continue;
            }
            t.z = [f(), f(), f()];
            let mut pixels = Vec::new();
            halfspace(&t, clip, |x, y, z| pixels.push((x, y, z.to_bits())));
            let mut spans = Vec::new();
            halfspace_spans(&t, clip, |y, xb, xe, z| {
                assert!(xb < xe);
                spans.extend((xb..xe).map(|x| (x, y, z.at(x).to_bits())));
            });
            assert_eq!(pixels, spans, "{t:?}");
            nonempty += !pixels.is_empty() as usize;
        }
        assert!(nonempty > 100);
    }

    fn coverage(t: &FixedTriangle, alg: TriangleAlgorithm) -> Vec<(i32, i32)> {
        let mut v = Vec::new();
        match alg {
            TriangleAlgorithm::Halfspace => halfspace(t, CLIP, |x, y, _| v.push((x, y))),
            TriangleAlgorithm::Scanline => scanline(t, CLIP, |x, y, _| v.push((x, y))),
        }
        v
    }

    #[test]
    fn a_square_of_two_triangles_covers_each_pixel_once() {
        let a = tri([(2.0, 2.0), (10.0, 2.0), (10.0, 10.0)]);
        let b = tri([(2.0, 2.0), (10.0, 10.0), (2.0, 10.0)]);
        for alg in [TriangleAlgorithm::Halfspace, TriangleAlgorithm::Scanline] {
            let mut count = vec![0u8; 64 * 64];
            for t in [a, b] {
                for (x, y) in coverage(&t, alg) {
                    count[(y * 64 + x) as usize] += 1;
                }
            }
            for y in 0..64 {
                for x in 0..64 {
                    let want = (2..10).contains(&x) && (2..10).contains(&y);
                    assert_eq!(count[(y * 64 + x) as usize], want as u8, "{alg} ({x},{y})");
                }
            }
        }
    }

    #[test]
    fn top_left_rule_on_exact_centres() {
        // Vertices on pixel centres: the left column and top row are in, the
        // right column and bottom row out.
        let t = tri([(0.5, 0.5), (4.5, 0.5), (0.5, 4.5)]);
        let c = coverage(&t, TriangleAlgorithm::Halfspace);
        assert!(c.contains(&(0, 0)));
        assert!(c.contains(&(3, 0)));
        assert!(!c.contains(&(4, 0)));
        assert!(c.contains(&(0, 3)));
        assert!(!c.contains(&(0, 4)));
        assert_eq!(c, coverage(&t, TriangleAlgorithm::Scanline));
    }

    #[test]
    fn depth_plane_reproduces_vertex_depths() {
        let mut t = tri([(0.5, 0.5), (40.5, 0.5), (0.5, 40.5)]);
        t.z = [0.1, 0.5, 0.9];
        let mut at = std::collections::HashMap::new();
        halfspace(&t, CLIP, |x, y, z| {
            at.insert((x, y), z);
        });
        assert!((at[&(0, 0)] - 0.1).abs() < 1e-6);
        assert!((at[&(20, 0)] - 0.3).abs() < 1e-5);
        assert!((at[&(0, 20)] - 0.5).abs() < 1e-5);
        let mut sc = std::collections::HashMap::new();
        scanline(&t, CLIP, |x, y, z| {
            sc.insert((x, y), z);
        });
        for (k, z) in &at {
            assert!((sc[k] - z).abs() < 1e-5, "{k:?}");
        }
    }

    use proptest::prelude::*;

    fn fixed(x: [i32; 3], y: [i32; 3]) -> Option<FixedTriangle> {
        let mut t = FixedTriangle { x, y, z: [0.0; 3] };
        let a = doubled_area(&t);
        if a == 0 {
            return None;
        }
        if a < 0 {
            t.x.swap(1, 2);
            t.y.swap(1, 2);
        }
        Some(t)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn halfspace_and_scanline_cover_the_same_pixels(
            x in prop::array::uniform3(-2000i32..18000),
            y in prop::array::uniform3(-2000i32..18000),
        ) {
            if let Some(t) = fixed(x, y) {
                prop_assert_eq!(
                    coverage(&t, TriangleAlgorithm::Halfspace),
                    coverage(&t, TriangleAlgorithm::Scanline)
                );
            }
        }

        #[test]
        fn each_sample_covers_what_the_shifted_triangle_covers_at_centres(
            x in prop::array::uniform3(-2000i32..18000),
            y in prop::array::uniform3(-2000i32..18000),
            z in prop::array::uniform3(0.0f32..1.0),
        ) {
            // The 8× standard pattern in 1/256 pixel: sample k of pixel
            // (x, y) is the centre of (x, y) for the triangle moved by
            // minus its offset (exact in fixed point, same edge kinds).
            let offsets: Vec<(i32, i32)> = [(1, -3), (-1, 3), (5, 1), (-3, -5), (-5, 5), (-7, -1), (3, 7), (7, -7)]
                .iter()
                .map(|&(a, b)| (a * 16, b * 16))
                .collect();
            if let Some(mut t) = fixed(x, y) {
                t.z = z;
                let mut got = vec![Vec::new(); 8];
                halfspace_samples(&t, CLIP, &offsets, |px, py, mask, _| {
                    for (k, g) in got.iter_mut().enumerate() {
                        if mask & (1 << k) != 0 {
                            g.push((px, py));
                        }
                    }
                });
                for (k, &(ox, oy)) in offsets.iter().enumerate() {
                    let moved = FixedTriangle { x: t.x.map(|v| v - ox), y: t.y.map(|v| v - oy), z: t.z };
                    prop_assert_eq!(&got[k], &coverage(&moved, TriangleAlgorithm::Halfspace), "sample {}", k);
                }
                // One sample at the centre is the plain scan, depths included.
                let mut one = Vec::new();
                halfspace_samples(&t, CLIP, &[(0, 0)], |px, py, mask, z| {
                    assert_eq!(mask, 1);
                    one.push((px, py, z[0].to_bits()));
                });
                let mut plain = Vec::new();
                halfspace(&t, CLIP, |px, py, z| plain.push((px, py, z.to_bits())));
                prop_assert_eq!(one, plain);
            }
        }

        #[test]
        fn a_jittered_grid_mesh_covers_every_pixel_exactly_once(
            jitter in prop::collection::vec((-90i32..90, -90i32..90), 81),
            alg in prop_oneof![Just(TriangleAlgorithm::Halfspace), Just(TriangleAlgorithm::Scanline)],
        ) {
            // An 8×8 grid of cells of 7 pixels, vertices moved by up to
            // ±90/256 px, two triangles per cell.
            let cell = 7 * 256;
            let v = |i: usize, j: usize| {
                let (jx, jy) = jitter[j * 9 + i];
                (i as i32 * cell + 512 + jx, j as i32 * cell + 512 + jy)
            };
            let mut count = vec![0u8; 64 * 64];
            for j in 0..8 {
                for i in 0..8 {
                    let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
                    for [p, q, r] in [[a, b, c], [a, c, d]] {
                        if let Some(t) = fixed([p.0, q.0, r.0], [p.1, q.1, r.1]) {
                            for (x, y) in coverage(&t, alg) {
                                count[(y * 64 + x) as usize] += 1;
                            }
                        }
                    }
                }
            }
            // No pixel twice anywhere; every pixel well inside the grid once.
            prop_assert!(count.iter().all(|&c| c <= 1));
            for y in 3..58 {
                for x in 3..58 {
                    prop_assert_eq!(count[y * 64 + x], 1, "pixel ({}, {})", x, y);
                }
            }
        }
    }
}
