//! Single-ray traversal of the 8-wide layout ([`Wide`]), compiled three
//! times: for the portable baseline, for AVX2 and for AVX-512, chosen per
//! query by [`isa::active`].
//!
//! Consumes the wide nodes and leaf blocks of `bvh::wide` and, for lanes
//! that are not triangles, the [`Primitives`] set's own leaf tests
//! (`intersect_ids`, `occluded_ids`); produces the closest
//! hit and the any-hit answer for `Bvh`.
//!
//! One node is one vector slab test of its eight children (the near and
//! far planes picked once per ray by the direction's signs); the lanes hit
//! are visited nearest entry first, the others pushed with their entry
//! distances so a popped one already beyond the closest hit is skipped.
//! A leaf's triangles are tested four at a time with the watertight test,
//! lane for lane the same IEEE operations in the same order as
//! [`WatertightRay::intersect`](crate::trace::intersect::WatertightRay::intersect)
//! (no fused multiply-add), and a lane whose edge function is exactly 0
//! is redone by that scalar test (its double-precision fallback). So every
//! path returns the same hit, bit for bit, as brute force. Box tests are
//! widened by [`SLAB_SLACK`] as in the binary walk.

use std::mem::MaybeUninit;

use glam::{BVec4A, Vec4};

use super::wide::{Node8, Tri4, Wide, LEAF, LEAF_SHIFT, MAX_LEAF_BLOCKS};
use crate::math::isa::{self, Isa};
use crate::trace::accel::{closer, Primitives};
use crate::trace::intersect::{PreparedRay, SLAB_SLACK};
use crate::trace::Hit;

/// Stack entries: at most seven pushes per wide level, and there are no
/// more wide levels than binary ones.
const STACK8: usize = 7 * super::traverse::STACK;

/// The widening of the near and far slab distances as one product each,
/// used when `0 ≤ t_min` (the dispatcher sends other queries down the
/// `ROBUST` path). It takes the same decisions as `lo − s·|lo|`,
/// `hi + s·|hi|` (`s` = [`SLAB_SLACK`]): for `lo, hi ≥ 0` the values are
/// the same bits (`s` is a power of two, so `s·lo` is exact and both forms
/// round `lo·(1 − s)` once), a negative `lo` is raised to `t_min` either
/// way, and a negative `hi` misses either way. Both factors are exact in
/// `f32`.
const NEAR: f32 = 1.0 - SLAB_SLACK;
/// See [`NEAR`].
const FAR: f32 = 1.0 + SLAB_SLACK;

/// The ray as a node test uses it, computed once per ray.
#[derive(Clone, Copy)]
struct NodeRay {
    o: [f32; 3],
    inv: [f32; 3],
    /// Per axis, the float offset in a [`Node8`] of the planes the ray
    /// enters (min for a positive direction, max for a negative one) and
    /// of those it leaves.
    near: [usize; 3],
    far: [usize; 3],
    t_min: f32,
}

impl NodeRay {
    #[inline(always)]
    fn new(ray: &PreparedRay, t_min: f32) -> NodeRay {
        let (o, inv) = (ray.ray.origin.to_array(), ray.inv_dir.to_array());
        let neg = |a: usize| inv[a] < 0.0;
        let near = [0, 1, 2].map(|a| 8 * a + if neg(a) { Node8::MAX_OFFSET } else { 0 });
        let far = [0, 1, 2].map(|a| 8 * a + if neg(a) { 0 } else { Node8::MAX_OFFSET });
        NodeRay {
            o,
            inv,
            near,
            far,
            t_min,
        }
    }
}

/// The node test of one instruction set.
trait Kernel {
    /// The lanes of `w` whose widened slab interval meets
    /// `(t_min, t_max]` as a bit mask, and the widened entry distances.
    /// `ROBUST` handles rays with an infinite inverse direction component
    /// (`0 · ∞ = NaN` means "in the slab plane": unconstrained).
    ///
    /// # Safety
    /// The CPU must support the kernel's instruction set.
    unsafe fn node<const ROBUST: bool>(r: &NodeRay, w: &Node8, t_max: f32) -> (u32, [f32; 8]);
}

/// The node as 48 floats: `min[axis][lane]` then `max[axis][lane]`.
#[inline(always)]
fn flat(w: &Node8) -> *const f32 {
    w as *const Node8 as *const f32
}

/// Two groups of four lanes in 128-bit vectors (SSE2 on x86-64, NEON or
/// scalar elsewhere through glam).
struct Portable;

impl Kernel for Portable {
    #[inline(always)]
    unsafe fn node<const ROBUST: bool>(r: &NodeRay, w: &Node8, t_max: f32) -> (u32, [f32; 8]) {
        let f = flat(w);
        // SAFETY: every offset + 4 ≤ 48 floats of a `Node8`.
        let ld =
            |off: usize| unsafe { Vec4::from_array(std::ptr::read(f.add(off) as *const [f32; 4])) };
        let mut out = [0.0f32; 8];
        let mut mask = 0u32;
        for h in 0..2 {
            let (mut lo, mut hi) = (Vec4::NEG_INFINITY, Vec4::INFINITY);
            for a in 0..3 {
                let o = Vec4::splat(r.o[a]);
                let inv = Vec4::splat(r.inv[a]);
                if ROBUST {
                    let t1 = (ld(8 * a + 4 * h) - o) * inv;
                    let t2 = (ld(Node8::MAX_OFFSET + 8 * a + 4 * h) - o) * inv;
                    let nan: BVec4A = t1.is_nan_mask() | t2.is_nan_mask();
                    lo = lo.max(Vec4::select(nan, Vec4::NEG_INFINITY, t1.min(t2)));
                    hi = hi.min(Vec4::select(nan, Vec4::INFINITY, t1.max(t2)));
                } else {
                    lo = lo.max((ld(r.near[a] + 4 * h) - o) * inv);
                    hi = hi.min((ld(r.far[a] + 4 * h) - o) * inv);
                }
            }
            let (lo, hit) = if ROBUST {
                let s = Vec4::splat(SLAB_SLACK);
                let lo = lo - s * lo.abs();
                let hi = hi + s * hi.abs();
                let hit =
                    lo.cmple(hi) & lo.cmple(Vec4::splat(t_max)) & hi.cmpge(Vec4::splat(r.t_min));
                (lo, hit)
            } else {
                // 0 ≤ t_min: the widening as one product per side, and
                // the interval clipped to (t_min, t_max] (see `NEAR`).
                // (A NaN box lane stays NaN: `max`/`min` return their
                // second operand then, and NaN compares false.)
                let lo = Vec4::splat(r.t_min).max(lo * Vec4::splat(NEAR));
                let hi = Vec4::splat(t_max).min(hi * Vec4::splat(FAR));
                (lo, lo.cmple(hi))
            };
            mask |= hit.bitmask() << (4 * h);
            out[4 * h..4 * h + 4].copy_from_slice(&lo.to_array());
        }
        (mask & w.lanes, out)
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use super::{flat, Kernel, NodeRay, FAR, NEAR};
    use crate::trace::accel::bvh::wide::Node8;
    use crate::trace::intersect::SLAB_SLACK;

    /// The widened slab intervals of the eight lanes in 256-bit vectors;
    /// without `ROBUST`, already clipped to `(t_min, t_max]` (see `NEAR`).
    #[inline(always)]
    unsafe fn intervals<const ROBUST: bool>(
        r: &NodeRay,
        w: &Node8,
        t_max: f32,
    ) -> (__m256, __m256) {
        let f = flat(w);
        let (mut lo, mut hi) = (
            _mm256_set1_ps(f32::NEG_INFINITY),
            _mm256_set1_ps(f32::INFINITY),
        );
        for a in 0..3 {
            let o = _mm256_set1_ps(r.o[a]);
            let inv = _mm256_set1_ps(r.inv[a]);
            if ROBUST {
                let t1 = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(f.add(8 * a)), o), inv);
                let t2 = _mm256_mul_ps(
                    _mm256_sub_ps(_mm256_load_ps(f.add(Node8::MAX_OFFSET + 8 * a)), o),
                    inv,
                );
                let nan = _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_UNORD_Q>(t1, t1),
                    _mm256_cmp_ps::<_CMP_UNORD_Q>(t2, t2),
                );
                let l = _mm256_blendv_ps(
                    _mm256_min_ps(t1, t2),
                    _mm256_set1_ps(f32::NEG_INFINITY),
                    nan,
                );
                let h = _mm256_blendv_ps(_mm256_max_ps(t1, t2), _mm256_set1_ps(f32::INFINITY), nan);
                lo = _mm256_max_ps(lo, l);
                hi = _mm256_min_ps(hi, h);
            } else {
                let tn = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(f.add(r.near[a])), o), inv);
                let tf = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(f.add(r.far[a])), o), inv);
                lo = _mm256_max_ps(lo, tn);
                hi = _mm256_min_ps(hi, tf);
            }
        }
        if !ROBUST {
            // NaN lanes stay NaN (the second operand wins), so miss.
            let lo = _mm256_max_ps(
                _mm256_set1_ps(r.t_min),
                _mm256_mul_ps(lo, _mm256_set1_ps(NEAR)),
            );
            let hi = _mm256_min_ps(
                _mm256_set1_ps(t_max),
                _mm256_mul_ps(hi, _mm256_set1_ps(FAR)),
            );
            return (lo, hi);
        }
        let s = _mm256_set1_ps(SLAB_SLACK);
        let sign = _mm256_set1_ps(-0.0);
        let lo = _mm256_sub_ps(lo, _mm256_mul_ps(s, _mm256_andnot_ps(sign, lo)));
        let hi = _mm256_add_ps(hi, _mm256_mul_ps(s, _mm256_andnot_ps(sign, hi)));
        (lo, hi)
    }

    /// AVX2: one 256-bit vector per axis and plane, the mask by movemask.
    pub(super) struct Avx2;

    impl Kernel for Avx2 {
        #[inline(always)]
        unsafe fn node<const ROBUST: bool>(r: &NodeRay, w: &Node8, t_max: f32) -> (u32, [f32; 8]) {
            let (lo, hi) = intervals::<ROBUST>(r, w, t_max);
            let hit = if ROBUST {
                _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_LE_OQ>(lo, hi),
                        _mm256_cmp_ps::<_CMP_LE_OQ>(lo, _mm256_set1_ps(t_max)),
                    ),
                    _mm256_cmp_ps::<_CMP_GE_OQ>(hi, _mm256_set1_ps(r.t_min)),
                )
            } else {
                _mm256_cmp_ps::<_CMP_LE_OQ>(lo, hi)
            };
            let mut out = [0.0f32; 8];
            _mm256_storeu_ps(out.as_mut_ptr(), lo);
            (_mm256_movemask_ps(hit) as u32 & w.lanes, out)
        }
    }

    /// AVX-512 (VL): the same intervals, compared straight into a mask
    /// register, the lanes of `w` applied as the compare's mask.
    pub(super) struct Avx512;

    impl Kernel for Avx512 {
        #[inline(always)]
        unsafe fn node<const ROBUST: bool>(r: &NodeRay, w: &Node8, t_max: f32) -> (u32, [f32; 8]) {
            let (lo, hi) = intervals::<ROBUST>(r, w, t_max);
            let mut m = _mm256_mask_cmp_ps_mask::<_CMP_LE_OQ>(w.lanes as __mmask8, lo, hi);
            if ROBUST {
                m = _mm256_mask_cmp_ps_mask::<_CMP_LE_OQ>(m, lo, _mm256_set1_ps(t_max));
                m = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(m, hi, _mm256_set1_ps(r.t_min));
            }
            let mut out = [0.0f32; 8];
            _mm256_storeu_ps(out.as_mut_ptr(), lo);
            (u32::from(m), out)
        }
    }
}

/// The ray as the four-lane watertight test uses it: the origin by
/// permuted axis and the shear constants, splatted.
struct TriRay {
    k: [usize; 3],
    o: [Vec4; 3],
    s: [Vec4; 3],
}

impl TriRay {
    #[inline(always)]
    fn new(ray: &PreparedRay) -> TriRay {
        let w = &ray.watertight;
        let o = w.origin.to_array();
        TriRay {
            k: w.k,
            o: w.k.map(|a| Vec4::splat(o[a])),
            s: [
                Vec4::splat(w.shear.x),
                Vec4::splat(w.shear.y),
                Vec4::splat(w.shear.z),
            ],
        }
    }
}

/// The result of one block test: lanes hit in `(t_min, t_max]`, lanes to
/// redo with the scalar test, and per lane `t`, `u`, `v`.
struct Tri4Hits {
    hit: u32,
    redo: u32,
    t: [f32; 4],
    u: [f32; 4],
    v: [f32; 4],
}

/// The watertight test of four triangles at once: the operations of
/// `WatertightRay::intersect`, lane by lane.
#[inline(always)]
fn tri4(r: &TriRay, b: &Tri4, t_min: f32, t_max: f32) -> Tri4Hits {
    let [kx, ky, kz] = r.k;
    let [sx, sy, sz] = r.s;
    let ld = |v: usize, a: usize| Vec4::from_array(b.v[v][a]);
    // Translate to the ray origin, in the permuted axes.
    let (a_x, a_y, a_z) = (ld(0, kx) - r.o[0], ld(0, ky) - r.o[1], ld(0, kz) - r.o[2]);
    let (b_x, b_y, b_z) = (ld(1, kx) - r.o[0], ld(1, ky) - r.o[1], ld(1, kz) - r.o[2]);
    let (c_x, c_y, c_z) = (ld(2, kx) - r.o[0], ld(2, ky) - r.o[1], ld(2, kz) - r.o[2]);
    // Shear so the ray runs along +z.
    let ax = a_x - sx * a_z;
    let ay = a_y - sy * a_z;
    let bx = b_x - sx * b_z;
    let by = b_y - sy * b_z;
    let cx = c_x - sx * c_z;
    let cy = c_y - sy * c_z;
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    let zero = Vec4::ZERO;
    let redo = u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero);
    let inside = (u.cmpge(zero) & v.cmpge(zero) & w.cmpge(zero))
        | (u.cmple(zero) & v.cmple(zero) & w.cmple(zero));
    let det = u + v + w;
    let big_t = u * (sz * a_z) + v * (sz * b_z) + w * (sz * c_z);
    let behind = (big_t.cmplt(zero) ^ det.cmplt(zero)) & big_t.cmpne(zero);
    let rcp = Vec4::ONE / det;
    let t = big_t * rcp;
    let in_interval = t.cmpgt(Vec4::splat(t_min)) & t.cmpge(zero) & t.cmple(Vec4::splat(t_max));
    let ok = inside & det.cmpne(zero) & in_interval;
    let (ok, behind, redo) = (ok.bitmask(), behind.bitmask(), redo.bitmask());
    Tri4Hits {
        hit: ok & !behind & !redo,
        redo,
        t: t.to_array(),
        u: (v * rcp).to_array(),
        v: (w * rcp).to_array(),
    }
}

/// The blocks of leaf reference `r`.
#[inline(always)]
fn blocks(wide: &Wide, r: u32) -> &[Tri4] {
    let first = ((r & !LEAF) >> LEAF_SHIFT) as usize;
    let n = (r & (MAX_LEAF_BLOCKS as u32 - 1)) as usize + 1;
    &wide.tris[first..first + n]
}

/// Iterates the set bits of `m`, lowest first.
#[inline(always)]
fn bits(mut m: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let l = m.trailing_zeros() as usize;
            m &= m - 1;
            l
        })
    })
}

/// Asks for the cache lines of child reference `c` (a node or a leaf's
/// first block) before they are read.
#[inline(always)]
fn prefetch_child(wide: &Wide, c: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let (p, lines) = if c & LEAF != 0 {
            let first = ((c & !LEAF) >> LEAF_SHIFT) as usize;
            (wide.tris.as_ptr().wrapping_add(first) as *const i8, 3)
        } else {
            (wide.nodes.as_ptr().wrapping_add(c as usize) as *const i8, 4)
        };
        for k in 0..lines {
            // SAFETY: a prefetch never faults, whatever the address.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * k)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (wide, c);
}

/// Keeps `h` in `best` when it is closer under the tie rule.
#[inline(always)]
fn keep(h: Hit, best: &mut Option<Hit>, t_best: &mut f32) {
    if closer(&h, best) {
        *best = Some(h);
        *t_best = h.t;
    }
}

/// Tests the leaf `r` for the closest hit, updating `best` and `t_best`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn leaf_closest<P: Primitives + ?Sized>(
    wide: &Wide,
    r: u32,
    prims: &P,
    ray: &PreparedRay,
    tr: &TriRay,
    t_min: f32,
    best: &mut Option<Hit>,
    t_best: &mut f32,
) {
    for b in blocks(wide, r) {
        let h = tri4(tr, b, t_min, *t_best);
        for l in bits(h.hit) {
            let hit = Hit {
                t: h.t[l],
                primitive: b.id[l],
                u: h.u[l],
                v: h.v[l],
            };
            keep(hit, best, t_best);
        }
        for l in bits(h.redo & !b.generic) {
            let [p, q, s] = b.vertices(l);
            if let Some((t, u, v)) = ray.watertight.intersect(p, q, s, t_min, *t_best) {
                let primitive = b.id[l];
                keep(Hit { t, primitive, u, v }, best, t_best);
            }
        }
        if b.generic != 0 {
            // Through the set's own leaf test, which may name its hits
            // differently (the instance level names mesh triangles).
            for l in bits(b.generic) {
                prims.intersect_ids(&b.id[l..l + 1], ray, t_min, *t_best, best);
            }
            if let Some(h) = best {
                *t_best = h.t;
            }
        }
    }
}

/// True when anything in leaf `r` is hit in `(t_min, t_max]`.
#[inline(always)]
fn leaf_any<P: Primitives + ?Sized>(
    wide: &Wide,
    r: u32,
    prims: &P,
    ray: &PreparedRay,
    tr: &TriRay,
    t_min: f32,
    t_max: f32,
) -> bool {
    blocks(wide, r).iter().any(|b| {
        let h = tri4(tr, b, t_min, t_max);
        h.hit != 0
            || bits(h.redo & !b.generic).any(|l| {
                let [p, q, s] = b.vertices(l);
                ray.watertight.intersect(p, q, s, t_min, t_max).is_some()
            })
            || bits(b.generic).any(|l| prims.occluded_ids(&b.id[l..l + 1], ray, t_min, t_max))
    })
}

#[inline(always)]
fn closest_impl<K: Kernel, P: Primitives + ?Sized, const ROBUST: bool>(
    wide: &Wide,
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> Option<Hit> {
    let nr = NodeRay::new(ray, t_min);
    let tr = TriRay::new(ray);
    let mut best: Option<Hit> = None;
    let mut t_best = t_max;
    let mut stack = [MaybeUninit::<(u32, f32)>::uninit(); STACK8];
    let mut sp = 0usize;
    let mut cur = 0u32;
    loop {
        if cur & LEAF != 0 {
            leaf_closest(wide, cur, prims, ray, &tr, t_min, &mut best, &mut t_best);
        } else {
            let w = &wide.nodes[cur as usize];
            // SAFETY: the dispatcher runs this kernel only on CPUs with its
            // instruction set.
            let (mut mask, lo) = unsafe { K::node::<ROBUST>(&nr, w, t_best) };
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    cur = w.child[first];
                    continue;
                }
                // Two or more: push all but the nearest, farthest first.
                let mut hits = [(0u32, 0.0f32); 8];
                // Two or more children: ask for all their lines now, so
                // the misses overlap (incoherent rays wait on memory).
                hits[0] = (w.child[first], lo[first]);
                prefetch_child(wide, w.child[first]);
                let mut k = 1;
                for l in bits(mask) {
                    let e = (w.child[l], lo[l]);
                    prefetch_child(wide, e.0);
                    let mut j = k;
                    while j > 0 && hits[j - 1].1 < e.1 {
                        hits[j] = hits[j - 1];
                        j -= 1;
                    }
                    hits[j] = e;
                    k += 1;
                }
                for h in &hits[..k - 1] {
                    stack[sp] = MaybeUninit::new(*h);
                    sp += 1;
                }
                cur = hits[k - 1].0;
                continue;
            }
        }
        // Pop the next child that may still hold a closer hit.
        loop {
            if sp == 0 {
                return best;
            }
            sp -= 1;
            // SAFETY: entries below `sp` were written.
            let (c, entry) = unsafe { stack[sp].assume_init() };
            if entry <= t_best {
                cur = c;
                break;
            }
        }
    }
}

#[inline(always)]
fn occluded_impl<K: Kernel, P: Primitives + ?Sized, const ROBUST: bool>(
    wide: &Wide,
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> bool {
    let nr = NodeRay::new(ray, t_min);
    let tr = TriRay::new(ray);
    let mut stack = [MaybeUninit::<u32>::uninit(); STACK8];
    let mut sp = 0usize;
    let mut cur = 0u32;
    loop {
        if cur & LEAF != 0 {
            if leaf_any(wide, cur, prims, ray, &tr, t_min, t_max) {
                return true;
            }
        } else {
            let w = &wide.nodes[cur as usize];
            // SAFETY: as in `closest_impl`.
            let (mask, _) = unsafe { K::node::<ROBUST>(&nr, w, t_max) };
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                for l in bits(mask & (mask - 1)) {
                    stack[sp] = MaybeUninit::new(w.child[l]);
                    sp += 1;
                }
                cur = w.child[first];
                continue;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        // SAFETY: entries below `sp` were written.
        cur = unsafe { stack[sp].assume_init() };
    }
}

/// Instantiates a query for every kernel: the portable one, and on x86-64
/// an AVX2 and an AVX-512 entry compiled with those features, and the
/// dispatcher over [`isa::active`].
macro_rules! dispatch {
    ($name:ident, $imp:ident, $out:ty) => {
        /// The query on `wide` (non-empty) with the active instruction set.
        #[inline]
        pub(super) fn $name<P: Primitives + ?Sized>(
            wide: &Wide,
            prims: &P,
            ray: &PreparedRay,
            t_min: f32,
            t_max: f32,
        ) -> $out {
            // The exact widening for axis-parallel rays and for a
            // negative t_min (see `NEAR`).
            let robust = !ray.inv_dir.is_finite() || t_min.is_nan() || t_min < 0.0;
            match isa::active() {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `active` names only levels the CPU supports.
                Isa::Avx512 => unsafe { avx512::$name(wide, prims, ray, t_min, t_max, robust) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: as above.
                Isa::Avx2 => unsafe { avx2::$name(wide, prims, ray, t_min, t_max, robust) },
                _ if robust => $imp::<Portable, P, true>(wide, prims, ray, t_min, t_max),
                _ => $imp::<Portable, P, false>(wide, prims, ray, t_min, t_max),
            }
        }
    };
}

/// Entries compiled for one instruction set.
macro_rules! entries {
    ($module:ident, $kernel:ty, $features:literal) => {
        #[cfg(target_arch = "x86_64")]
        mod $module {
            use super::*;

            #[target_feature(enable = $features)]
            pub(super) unsafe fn closest<P: Primitives + ?Sized>(
                wide: &Wide,
                prims: &P,
                ray: &PreparedRay,
                t_min: f32,
                t_max: f32,
                robust: bool,
            ) -> Option<Hit> {
                if robust {
                    closest_impl::<$kernel, P, true>(wide, prims, ray, t_min, t_max)
                } else {
                    closest_impl::<$kernel, P, false>(wide, prims, ray, t_min, t_max)
                }
            }

            #[target_feature(enable = $features)]
            pub(super) unsafe fn occluded<P: Primitives + ?Sized>(
                wide: &Wide,
                prims: &P,
                ray: &PreparedRay,
                t_min: f32,
                t_max: f32,
                robust: bool,
            ) -> bool {
                if robust {
                    occluded_impl::<$kernel, P, true>(wide, prims, ray, t_min, t_max)
                } else {
                    occluded_impl::<$kernel, P, false>(wide, prims, ray, t_min, t_max)
                }
            }
        }
    };
}

entries!(avx2, x86::Avx2, "avx2,fma,bmi1,bmi2,lzcnt,popcnt");
entries!(
    avx512,
    x86::Avx512,
    "avx512f,avx512vl,avx2,fma,bmi1,bmi2,lzcnt,popcnt"
);
dispatch!(closest, closest_impl, Option<Hit>);
dispatch!(occluded, occluded_impl, bool);
