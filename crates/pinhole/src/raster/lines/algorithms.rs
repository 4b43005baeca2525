//! Scan conversion of lines: DDA, integer incremental, midpoint.
//!
//! Produces pixels for a caller's `plot` callback from two endpoint pixels
//! (window coordinates, after clipping in [`super::clip`]); consumed by
//! whatever draws wireframes and debug overlays into a framebuffer.
//!
//! The notes ("Scan Conversion of a Line") derive all three algorithms for
//! 0 ≤ slope ≤ 1 only. Here each algorithm runs in a *local frame*: the
//! **major axis** is the one with the larger |delta| (x when |dx| ≥ |dy|, so
//! the diagonal is x-major), stepped by `±1` once per pixel; the **minor
//! axis** is the other one, advanced by `±1` when the algorithm says so. In
//! that frame the line always has 0 ≤ slope ≤ 1, so the notes' derivation
//! applies verbatim; the frame maps back by choosing which of x/y is major
//! and the two step signs. That covers all eight octants, draws exactly
//! `max(|dx|, |dy|) + 1` pixels (one per major coordinate, so none twice),
//! starts and ends on the endpoints, and is 8-connected (the minor
//! coordinate moves by at most 1 per major step).
//!
//! # Rounding and the tie rule
//!
//! For each major coordinate the ideal line has an exact rational minor
//! coordinate `v`. Integer incremental and midpoint both plot
//! `floor(v + 1/2)`: the nearest pixel, with an exact tie (the line passes
//! through the midpoint between two pixels) going to the **larger** minor
//! coordinate (toward +∞ on the minor axis, whichever axis that is). This
//! matches [`point`]: with pixel `(i, j)` covering `[i, i+1) × [j, j+1)`,
//! the line's point at the major pixel centre then lies on the shared edge,
//! which belongs to the upper square. Because the rule refers to absolute
//! coordinates and not to the drawing direction, both algorithms draw the
//! same pixel set from either end (see the tests).
//!
//! In the local frame the rule means "at a tie take the minor step when the
//! minor step is +1, skip it when it is −1"; both algorithms implement that
//! by a bias of 0 or 1 in their integer start value.
//!
//! DDA rounds a floating-point accumulator with `f64::round` (half away from
//! zero), as the notes do. At an exact tie its accumulator, built from the
//! inexact `m = dy/dx`, lands on either side of the half, so DDA agrees
//! with the other two everywhere except, possibly, at exact ties, and it is
//! not symmetric under swapping endpoints there.
//!
//! # Limits
//!
//! Integer algorithms compute in `i64`, so any `i32` endpoints work (a line
//! between far-apart endpoints is just long). DDA's accumulator drifts by
//! at most about `k · ulp(|y|)` after `k` steps; that stays below the
//! `1 / (2 |dx|)` gap between a non-tie and a tie while coordinates and
//! lengths stay within ±2^16 pixels, so DDA is nearest-pixel there.

use glam::Vec2;

/// Which of the notes' line scan-conversion algorithms to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LineAlgorithm {
    /// The notes' "Incremental Algorithm" (DDA): `y += m`, plot `round(y)`.
    Dda,
    /// The notes' "Integer Incremental Algorithm" with the accumulator `sl`.
    Integer,
    /// The notes' "Mid point Line Algorithm" with the decision variable `d`.
    #[default]
    Midpoint,
}

crate::named_words!(
    LineAlgorithm,
    "line algorithm",
    [
        ("dda", LineAlgorithm::Dda),
        ("integer", LineAlgorithm::Integer),
        ("midpoint", LineAlgorithm::Midpoint),
    ]
);

/// Scan-converts a point: the pixel whose centre is nearest to `(x, y)`.
///
/// Pixel `(i, j)` covers `[i, i+1) × [j, j+1)` with its centre at
/// `(i + 0.5, j + 0.5)`, so "rounding to the nearest centre" (the notes'
/// "rounding off x & y") is `(floor(x), floor(y))`. A point exactly between
/// two centres (on a pixel edge) goes to the larger index, as the half-open
/// squares say. Out-of-range values saturate to `i32::MIN`/`i32::MAX` and
/// NaN maps to 0 (Rust's `as` cast); clip before converting.
pub fn point(x: f32, y: f32) -> (i32, i32) {
    (x.floor() as i32, y.floor() as i32)
}

/// Draws the line from pixel `(x0, y0)` to pixel `(x1, y1)` with `algorithm`,
/// calling `plot` once per pixel in order from the first endpoint.
pub fn draw_line(
    algorithm: LineAlgorithm,
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
    plot: impl FnMut(i32, i32),
) {
    match algorithm {
        LineAlgorithm::Dda => dda_line(x0, y0, x1, y1, plot),
        LineAlgorithm::Integer => integer_line(x0, y0, x1, y1, plot),
        LineAlgorithm::Midpoint => midpoint_line(x0, y0, x1, y1, plot),
    }
}

/// Draws the line between two continuous window-coordinate points: each
/// endpoint goes to its pixel by [`point`], then [`draw_line`] runs.
pub fn draw_line_f(algorithm: LineAlgorithm, p0: Vec2, p1: Vec2, plot: impl FnMut(i32, i32)) {
    let (x0, y0) = point(p0.x, p0.y);
    let (x1, y1) = point(p1.x, p1.y);
    draw_line(algorithm, x0, y0, x1, y1, plot);
}

/// The local frame in which a line has 0 ≤ slope ≤ 1: `u` counts major
/// steps, `v` counts minor steps, both from the first endpoint.
struct Frame {
    x0: i64,
    y0: i64,
    /// True when y is the major axis (|dy| > |dx|).
    steep: bool,
    /// Direction of one major step, ±1.
    s_major: i64,
    /// Direction of one minor step, ±1 (+1 when the minor delta is 0).
    s_minor: i64,
    /// |delta| along the major axis (the notes' Δx).
    d_major: i64,
    /// |delta| along the minor axis (the notes' Δy), ≤ `d_major`.
    d_minor: i64,
}

impl Frame {
    fn new(x0: i32, y0: i32, x1: i32, y1: i32) -> Self {
        let (x0, y0, dx, dy) = (
            x0 as i64,
            y0 as i64,
            x1 as i64 - x0 as i64,
            y1 as i64 - y0 as i64,
        );
        let steep = dy.abs() > dx.abs();
        let (major, minor) = if steep { (dy, dx) } else { (dx, dy) };
        let sign = |d: i64| if d < 0 { -1 } else { 1 };
        Frame {
            x0,
            y0,
            steep,
            s_major: sign(major),
            s_minor: sign(minor),
            d_major: major.abs(),
            d_minor: minor.abs(),
        }
    }

    /// 1 when a tie must *not* take the minor step (the minor step points
    /// toward −∞), else 0; see the module's tie rule.
    fn tie_bias(&self) -> i64 {
        if self.s_minor < 0 {
            1
        } else {
            0
        }
    }

    /// Maps local steps `(u, v)` back to a pixel. The result lies between the
    /// two `i32` endpoints, so the narrowing cast cannot truncate.
    fn pixel(&self, u: i64, v: i64) -> (i32, i32) {
        let (du, dv) = (self.s_major * u, self.s_minor * v);
        let (x, y) = if self.steep {
            (self.x0 + dv, self.y0 + du)
        } else {
            (self.x0 + du, self.y0 + dv)
        };
        (x as i32, y as i32)
    }
}

/// The notes' incremental algorithm (DDA), in floating point.
///
/// Steps the major axis by ±1 and adds the signed slope `m` (|m| ≤ 1) to
/// the minor coordinate, plotting `round(minor)` as the notes do. The
/// accumulator is `f64` so that drift stays far below the rounding gap for
/// lines within ±2^16 pixels (see the module docs). Ties round half away
/// from zero in absolute coordinates, but the accumulator of an inexact `m`
/// reaches a tie slightly off it, so at exact ties the pixel may differ
/// from [`integer_line`]/[`midpoint_line`] and from the same line drawn
/// backwards.
pub fn dda_line(x0: i32, y0: i32, x1: i32, y1: i32, mut plot: impl FnMut(i32, i32)) {
    let f = Frame::new(x0, y0, x1, y1);
    if f.d_major == 0 {
        plot(x0, y0);
        return;
    }
    let (major0, minor0) = if f.steep { (f.y0, f.x0) } else { (f.x0, f.y0) };
    let m = (f.s_minor * f.d_minor) as f64 / f.d_major as f64;
    let mut minor = minor0 as f64;
    for k in 0..=f.d_major {
        let (major, minor_px) = (major0 + f.s_major * k, minor.round() as i64);
        let (x, y) = if f.steep {
            (minor_px, major)
        } else {
            (major, minor_px)
        };
        plot(x as i32, y as i32);
        minor += m; // The notes' y ← y + m; floating point, hence "slow".
    }
}

/// The notes' integer incremental algorithm, with the accumulator `sl`.
///
/// The notes' loop (`sl ← sl + Δy; if sl ≥ Δx { y ← y + 1; sl ← sl − Δx }`)
/// leaves `sl`'s start unstated; from 0 it plots `floor` of the ideal `y`,
/// a pixel too low half the time. Starting `sl` at `Δx / 2` makes the test
/// `sl ≥ Δx` mean "ideal offset ≥ 1/2", i.e. round to nearest with ties
/// taking the step; starting at `(Δx − 1) / 2` (integer division) makes a
/// tie skip it, which is what the absolute tie rule needs when the minor
/// step is −1 (for odd Δx no tie is possible and both starts agree). The
/// notes also forget to draw the first endpoint before the loop.
pub fn integer_line(x0: i32, y0: i32, x1: i32, y1: i32, mut plot: impl FnMut(i32, i32)) {
    let f = Frame::new(x0, y0, x1, y1);
    let (dx, dy) = (f.d_major, f.d_minor); // The notes' Δx, Δy in the local frame.
    let mut sl = (dx - f.tie_bias()) / 2;
    let (mut u, mut v) = (0, 0);
    plot(x0, y0);
    while u < dx {
        u += 1;
        sl += dy;
        if sl >= dx {
            v += 1;
            sl -= dx;
        }
        let (x, y) = f.pixel(u, v);
        plot(x, y);
    }
}

/// The notes' midpoint line algorithm, integers only.
///
/// In the local frame the line through the first endpoint is
/// `F(u, v) = a·u + b·v + c = 0` with `a = Δv = d_minor > 0`,
/// `b = −Δu = −d_major` and `c = 0` (the notes write the line `ax + by = c`
/// but then evaluate `ax + by + c`; the latter form is used). `F > 0` below
/// the line. After plotting `(u, v)` the decision variable is
/// `d = 2F(u + 1, v + 1/2)` (the notes' `d = 2ax + 2by + 2c`, doubled so
/// the half stays an integer; the notes' "x+y+1/2" means this midpoint). At
/// the start `d = 2a + b`. If the midpoint is below the line (`d > 0`) step
/// NE and add `2(a + b)`, else step E and add `2a` — the notes' "d+ab" is a
/// garbled `d + a + b` (undoubled). At `d = 0` (exact tie) the module's rule
/// chooses: NE when the minor step is +1, E when it is −1, implemented by
/// starting `d` lower by the tie bias and testing `d ≥ 0`. That makes the
/// NE/E choices identical to [`integer_line`]'s, pixel for pixel.
pub fn midpoint_line(x0: i32, y0: i32, x1: i32, y1: i32, mut plot: impl FnMut(i32, i32)) {
    let f = Frame::new(x0, y0, x1, y1);
    let (a, b) = (f.d_minor, -f.d_major);
    let mut d = 2 * a + b - f.tie_bias();
    let (inc_e, inc_ne) = (2 * a, 2 * (a + b));
    let (mut u, mut v) = (0, 0);
    plot(x0, y0);
    while u < f.d_major {
        u += 1;
        if d >= 0 {
            v += 1; // NE: the midpoint lies below (or, by the tie rule, on) the line.
            d += inc_ne;
        } else {
            d += inc_e; // E: the midpoint lies above the line.
        }
        let (x, y) = f.pixel(u, v);
        plot(x, y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::HashSet;

    type Px = (i32, i32);

    fn collect(alg: LineAlgorithm, x0: i32, y0: i32, x1: i32, y1: i32) -> Vec<Px> {
        let mut out = Vec::new();
        draw_line(alg, x0, y0, x1, y1, |x, y| out.push((x, y)));
        out
    }

    /// Twice the signed minor-axis distance from pixel `p` to the ideal line,
    /// times the major delta (exact integers), and the major delta itself.
    /// |result.0| ≤ result.1 means "within 0.5 pixel on the minor axis".
    fn minor_error(x0: i32, y0: i32, x1: i32, y1: i32, p: Px) -> (i64, i64) {
        let (dx, dy) = (x1 as i64 - x0 as i64, y1 as i64 - y0 as i64);
        let (px, py) = (p.0 as i64 - x0 as i64, p.1 as i64 - y0 as i64);
        if dx.abs() >= dy.abs() {
            // y - (y0 + px·dy/dx), scaled by 2·dx.
            ((2 * (py * dx - px * dy)) * dx.signum(), dx.abs())
        } else {
            ((2 * (px * dy - py * dx)) * dy.signum(), dy.abs())
        }
    }

    /// Is the ideal line exactly halfway between two pixels at the major
    /// coordinate of `p`?
    fn is_tie(x0: i32, y0: i32, x1: i32, y1: i32, p: Px) -> bool {
        let (dx, dy) = (x1 as i64 - x0 as i64, y1 as i64 - y0 as i64);
        let (k, d_major, d_minor) = if dx.abs() >= dy.abs() {
            ((p.0 as i64 - x0 as i64).abs(), dx.abs(), dy.abs())
        } else {
            ((p.1 as i64 - y0 as i64).abs(), dy.abs(), dx.abs())
        };
        d_major > 0 && (2 * k * d_minor) % (2 * d_major) == d_major
    }

    fn check_contract(alg: LineAlgorithm, x0: i32, y0: i32, x1: i32, y1: i32) {
        let px = collect(alg, x0, y0, x1, y1);
        let n = (x1 - x0).abs().max((y1 - y0).abs()) as usize + 1;
        assert_eq!(px.len(), n, "{alg}: pixel count");
        assert_eq!(px.first(), Some(&(x0, y0)), "{alg}: first endpoint");
        assert_eq!(px.last(), Some(&(x1, y1)), "{alg}: last endpoint");
        for w in px.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!(
                (a.0 - b.0).abs() <= 1 && (a.1 - b.1).abs() <= 1 && a != b,
                "{alg}: {a:?} -> {b:?} not 8-connected"
            );
        }
        let unique: HashSet<Px> = px.iter().copied().collect();
        assert_eq!(unique.len(), px.len(), "{alg}: a pixel drawn twice");
        for &p in &px {
            let (err, bound) = minor_error(x0, y0, x1, y1, p);
            assert!(
                err.abs() <= bound,
                "{alg}: {p:?} more than 0.5 px off the line"
            );
        }
    }

    fn coord() -> impl Strategy<Value = i32> {
        -300i32..=300
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn every_algorithm_meets_the_contract(x0 in coord(), y0 in coord(), x1 in coord(), y1 in coord()) {
            for alg in LineAlgorithm::ALL {
                check_contract(alg, x0, y0, x1, y1);
            }
        }

        #[test]
        fn midpoint_equals_integer_incremental(x0 in coord(), y0 in coord(), x1 in coord(), y1 in coord()) {
            prop_assert_eq!(
                collect(LineAlgorithm::Midpoint, x0, y0, x1, y1),
                collect(LineAlgorithm::Integer, x0, y0, x1, y1)
            );
        }

        #[test]
        fn integer_and_midpoint_are_symmetric(x0 in coord(), y0 in coord(), x1 in coord(), y1 in coord()) {
            for alg in [LineAlgorithm::Integer, LineAlgorithm::Midpoint] {
                let forward = collect(alg, x0, y0, x1, y1);
                let mut backward = collect(alg, x1, y1, x0, y0);
                backward.reverse();
                prop_assert_eq!(&forward, &backward, "{}", alg);
            }
        }

        #[test]
        fn dda_differs_from_integer_only_at_ties(x0 in coord(), y0 in coord(), x1 in coord(), y1 in coord()) {
            let dda = collect(LineAlgorithm::Dda, x0, y0, x1, y1);
            let int = collect(LineAlgorithm::Integer, x0, y0, x1, y1);
            for (p, q) in dda.iter().zip(&int) {
                if p != q {
                    prop_assert!(is_tie(x0, y0, x1, y1, *q), "{:?} vs {:?} not at a tie", p, q);
                }
            }
        }

        // Wide coordinates: the i64 internals must not overflow and the
        // integer algorithms stay exact (checked on a short line far out).
        #[test]
        fn far_from_origin(x0 in -2_000_000_000i32..2_000_000_000, y0 in -2_000_000_000i32..2_000_000_000,
                           dx in -50i32..=50, dy in -50i32..=50) {
            for alg in [LineAlgorithm::Integer, LineAlgorithm::Midpoint] {
                check_contract(alg, x0, y0, x0 + dx, y0 + dy);
            }
        }
    }

    fn gcd(a: i32, b: i32) -> i32 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }

    #[test]
    fn dda_tie_disagreements_are_counted() {
        // Over every line from the origin to the 41×41 square of endpoints,
        // count exact ties and DDA's disagreements with integer incremental.
        let (mut ties, mut disagreements) = (0, 0);
        for x1 in -20..=20 {
            for y1 in -20..=20 {
                let dda = collect(LineAlgorithm::Dda, 0, 0, x1, y1);
                let int = collect(LineAlgorithm::Integer, 0, 0, x1, y1);
                for (p, q) in dda.iter().zip(&int) {
                    let tie = is_tie(0, 0, x1, y1, *q);
                    ties += tie as usize;
                    if p != q {
                        assert!(tie, "0,0 -> {x1},{y1}: {p:?} vs {q:?}");
                        disagreements += 1;
                    }
                }
            }
        }
        // The ties derived independently: with g = gcd(M, m) of the major
        // and minor deltas, 2·k·m ≡ M (mod 2M) has a solution only when
        // M/g is even and m/g odd, and then exactly g of them in 0..=M
        // (k = (M/2g)·t for odd t < 2g).
        let derived: usize = (-20i32..=20)
            .flat_map(|x1| (-20i32..=20).map(move |y1| (x1.abs(), y1.abs())))
            .map(|(a, b)| {
                let (major, minor) = (a.max(b), a.min(b));
                let g = gcd(major, minor);
                if major > 0 && (major / g) % 2 == 0 && (minor / g) % 2 == 1 {
                    g as usize
                } else {
                    0
                }
            })
            .sum();
        assert_eq!(ties, derived);
        // DDA rounds ties away from zero or misses them by float error, so
        // it disagrees at some, not all, ties. How many is a change detector,
        // not a derivation: measured, exactly half of them here (IEEE f64
        // makes the count deterministic).
        assert!(0 < disagreements && disagreements < ties);
        assert_eq!((disagreements, ties), (612, 1224), "change detector");
    }

    #[test]
    fn dda_is_not_symmetric_at_ties() {
        // Documented limitation: the float accumulator reaches a tie from a
        // different side when walking backwards. Find such a line among
        // short ones and check the difference is a tie.
        let mut found = false;
        for x1 in 1..=40 {
            for y1 in 0..=x1 {
                let forward = collect(LineAlgorithm::Dda, 0, 0, x1, y1);
                let mut backward = collect(LineAlgorithm::Dda, x1, y1, 0, 0);
                backward.reverse();
                for (p, q) in forward.iter().zip(&backward) {
                    if p != q {
                        assert!(is_tie(0, 0, x1, y1, *p));
                        found = true;
                    }
                }
            }
        }
        assert!(found, "expected at least one asymmetric DDA line");
    }

    #[test]
    fn hand_checked_examples() {
        // Slope 2/5: ideal y = 0.4k → 0, 0.4, 0.8, 1.2, 1.6, 2.0.
        let shallow = vec![(0, 0), (1, 0), (2, 1), (3, 1), (4, 2), (5, 2)];
        // Steep, third quadrant: ideal x = −0.4k.
        let steep = vec![(0, 0), (0, -1), (-1, -2), (-1, -3), (-2, -4), (-2, -5)];
        for alg in LineAlgorithm::ALL {
            assert_eq!(collect(alg, 0, 0, 5, 2), shallow, "{alg}");
            assert_eq!(collect(alg, 0, 0, -2, -5), steep, "{alg}");
            let mut back = collect(alg, 5, 2, 0, 0);
            back.reverse();
            assert_eq!(back, shallow, "{alg} backwards");
        }
    }

    #[test]
    fn ties_go_to_the_larger_minor_coordinate() {
        for alg in [LineAlgorithm::Integer, LineAlgorithm::Midpoint] {
            // Ideal y at x = 1 is 0.5: tie → y = 1, from either end.
            assert_eq!(collect(alg, 0, 0, 2, 1), vec![(0, 0), (1, 1), (2, 1)]);
            assert_eq!(collect(alg, 2, 1, 0, 0), vec![(2, 1), (1, 1), (0, 0)]);
            // Ideal y at x = 1 is −0.5: tie → y = 0.
            assert_eq!(collect(alg, 0, 0, 2, -1), vec![(0, 0), (1, 0), (2, -1)]);
            assert_eq!(collect(alg, 2, -1, 0, 0), vec![(2, -1), (1, 0), (0, 0)]);
            // Steep: ideal x at y = 1 is −0.5: tie → x = 0.
            assert_eq!(collect(alg, 0, 0, -1, 2), vec![(0, 0), (0, 1), (-1, 2)]);
        }
        // DDA with an exact m = −1/4: y reaches −0.5 exactly and round()
        // goes away from zero, to −1, unlike the other two.
        assert_eq!(
            collect(LineAlgorithm::Dda, 0, 0, 4, -1),
            vec![(0, 0), (1, 0), (2, -1), (3, -1), (4, -1)]
        );
        assert_eq!(
            collect(LineAlgorithm::Integer, 0, 0, 4, -1),
            vec![(0, 0), (1, 0), (2, 0), (3, -1), (4, -1)]
        );
    }

    #[test]
    fn special_lines() {
        for alg in LineAlgorithm::ALL {
            assert_eq!(collect(alg, 3, 4, 3, 4), vec![(3, 4)], "{alg} zero length");
            assert_eq!(
                collect(alg, 2, 5, -1, 5),
                vec![(2, 5), (1, 5), (0, 5), (-1, 5)],
                "{alg} horizontal"
            );
            assert_eq!(
                collect(alg, 0, -1, 0, 2),
                vec![(0, -1), (0, 0), (0, 1), (0, 2)],
                "{alg} vertical"
            );
            assert_eq!(
                collect(alg, 0, 0, 3, 3),
                vec![(0, 0), (1, 1), (2, 2), (3, 3)],
                "{alg} diagonal"
            );
            assert_eq!(
                collect(alg, 1, 1, -2, 4),
                vec![(1, 1), (0, 2), (-1, 3), (-2, 4)],
                "{alg} anti-diagonal"
            );
        }
    }

    #[test]
    fn dispatch_runs_the_named_algorithm() {
        let mut a = Vec::new();
        let mut b = Vec::new();
        // (0,0)→(4,−1) is where DDA and integer differ, so a wrong dispatch shows.
        dda_line(0, 0, 4, -1, |x, y| a.push((x, y)));
        integer_line(0, 0, 4, -1, |x, y| b.push((x, y)));
        assert_ne!(a, b);
        assert_eq!(collect(LineAlgorithm::Dda, 0, 0, 4, -1), a);
        assert_eq!(collect(LineAlgorithm::Integer, 0, 0, 4, -1), b);
        let mut c = Vec::new();
        midpoint_line(0, 0, 4, -1, |x, y| c.push((x, y)));
        assert_eq!(collect(LineAlgorithm::Midpoint, 0, 0, 4, -1), c);
    }

    #[test]
    fn point_rounds_to_nearest_centre() {
        assert_eq!(point(0.5, 0.5), (0, 0)); // a pixel centre
        assert_eq!(point(0.999, 0.0), (0, 0));
        assert_eq!(point(1.0, 2.0), (1, 2)); // on an edge: the larger index
        assert_eq!(point(-0.1, -1.5), (-1, -2));
        assert_eq!(
            point(f32::INFINITY, f32::NEG_INFINITY),
            (i32::MAX, i32::MIN)
        );
    }

    #[test]
    fn draw_line_f_converts_endpoints_with_point() {
        let mut px = Vec::new();
        draw_line_f(
            LineAlgorithm::Midpoint,
            Vec2::new(0.9, 0.1),
            Vec2::new(5.2, 2.7),
            |x, y| px.push((x, y)),
        );
        assert_eq!(px, collect(LineAlgorithm::Midpoint, 0, 0, 5, 2));
    }

    #[test]
    fn names_round_trip() {
        assert_eq!(LineAlgorithm::default(), LineAlgorithm::Midpoint);
        for alg in LineAlgorithm::ALL {
            assert_eq!(alg.to_string().parse::<LineAlgorithm>(), Ok(alg));
        }
        assert_eq!("dda".parse(), Ok(LineAlgorithm::Dda));
        let err = "bresenham".parse::<LineAlgorithm>().unwrap_err();
        for name in ["bresenham", "dda", "integer", "midpoint"] {
            assert!(err.contains(name), "{err}");
        }
    }
}
