//! Packets of coherent rays traced together (notes, "Beam tracing →
//! multiple rays treated at the same time").
//!
//! Consumes a [`Bvh`] and its [`Primitives`]; produces, for each ray, the
//! hit single-ray tracing gives, bit for bit. Up to [`PACKET`] rays (an
//! 8×8 pixel tile, say) walk the tree together: each node is fetched once
//! for the packet and tested against four rays at a time (SIMD lanes),
//! after a conservative interval test of the whole packet (Wald et al.
//! 2006's interval-arithmetic frustum: the packet's range of origins and
//! inverse directions) that rejects a node every ray misses in one test.
//! The packet descends while any ray may hit; at a leaf each ray still in
//! the packet runs the same watertight test with the same tie rule as a
//! single ray, and box culling is conservative in both, so the closest
//! hit of every ray is the same lexicographic minimum of (t, index).

use glam::{BVec4A, Vec4};

use crate::trace::accel::bvh::node::Node;
use crate::trace::accel::bvh::{traverse::STACK, Bvh};
use crate::trace::accel::Primitives;
use crate::trace::intersect::{PreparedRay, SLAB_SLACK};
use crate::trace::{Hit, Ray};

/// The most rays in one packet (one bit each in a `u64` mask).
pub const PACKET: usize = 64;
const GROUPS: usize = PACKET / 4;

/// Widens a SIMD slab interval by [`SLAB_SLACK`], as the single-ray test.
#[inline(always)]
fn widen4(lo: Vec4, hi: Vec4) -> (Vec4, Vec4) {
    let s = Vec4::splat(SLAB_SLACK);
    (
        lo * (Vec4::ONE - s * lo.signum()),
        hi * (Vec4::ONE + s * hi.signum()),
    )
}

/// Widens a scalar interval by [`SLAB_SLACK`].
#[inline(always)]
fn widen(lo: f32, hi: f32) -> (f32, f32) {
    (
        lo * (1.0 - SLAB_SLACK * lo.signum()),
        hi * (1.0 + SLAB_SLACK * hi.signum()),
    )
}

/// The packet's interval bounds for the frustum test, per axis: origins in
/// `[o_lo, o_hi]`, inverse directions in `[i_lo, i_hi]`, all of one sign.
#[derive(Clone, Copy)]
struct Interval {
    o_lo: [f32; 3],
    o_hi: [f32; 3],
    i_lo: [f32; 3],
    i_hi: [f32; 3],
    negative: [bool; 3],
}

impl Interval {
    /// The interval of the rays in `mask`, or `None` when their inverse
    /// directions are not all finite and of one sign per axis (then only
    /// the per-ray tests run).
    fn of(prepared: &[PreparedRay], mask: u64) -> Option<Interval> {
        let mut iv = Interval {
            o_lo: [f32::INFINITY; 3],
            o_hi: [f32::NEG_INFINITY; 3],
            i_lo: [f32::INFINITY; 3],
            i_hi: [f32::NEG_INFINITY; 3],
            negative: [false; 3],
        };
        let first = prepared[mask.trailing_zeros() as usize].inv_dir.to_array();
        iv.negative = first.map(|i| i < 0.0);
        for (r, p) in prepared.iter().enumerate() {
            if mask >> r & 1 == 0 {
                continue;
            }
            let o = p.ray.origin.to_array();
            let inv = p.inv_dir.to_array();
            for a in 0..3 {
                if !inv[a].is_finite()
                    || !o[a].is_finite()
                    || (inv[a] < 0.0) != iv.negative[a]
                    || inv[a] == 0.0
                {
                    return None;
                }
                iv.o_lo[a] = iv.o_lo[a].min(o[a]);
                iv.o_hi[a] = iv.o_hi[a].max(o[a]);
                iv.i_lo[a] = iv.i_lo[a].min(inv[a]);
                iv.i_hi[a] = iv.i_hi[a].max(inv[a]);
            }
        }
        Some(iv)
    }

    /// False only when every ray of the packet misses the box in
    /// `[t_min, t_max]` (rounding is monotone, so the bounds computed at the
    /// interval's ends bound every ray's computed slab values).
    #[inline(always)]
    fn may_hit(&self, n: &Node, t_min: f32, t_max: f32) -> bool {
        let (bmin, bmax) = (n.min.to_array(), n.max.to_array());
        let mut entry = f32::NEG_INFINITY;
        let mut exit = f32::INFINITY;
        for a in 0..3 {
            let (lo, hi) = if !self.negative[a] {
                // Entry (bmin − o)·inv, smallest; exit (bmax − o)·inv, largest.
                let d = bmin[a] - self.o_hi[a];
                let e = bmax[a] - self.o_lo[a];
                (
                    d * if d >= 0.0 { self.i_lo[a] } else { self.i_hi[a] },
                    e * if e >= 0.0 { self.i_hi[a] } else { self.i_lo[a] },
                )
            } else {
                // inv < 0: entry (bmax − o)·inv, exit (bmin − o)·inv.
                let d = bmax[a] - self.o_lo[a];
                let e = bmin[a] - self.o_hi[a];
                (
                    d * if d >= 0.0 { self.i_lo[a] } else { self.i_hi[a] },
                    e * if e < 0.0 { self.i_lo[a] } else { self.i_hi[a] },
                )
            };
            entry = entry.max(lo);
            exit = exit.min(hi);
        }
        let (entry, exit) = widen(entry, exit);
        entry.max(t_min) <= exit.min(t_max)
    }
}

/// Structure-of-arrays copy of a packet's rays for the SIMD slab test.
struct Soa {
    o: [[Vec4; GROUPS]; 3],
    inv: [[Vec4; GROUPS]; 3],
}

impl Soa {
    fn new(prepared: &[PreparedRay]) -> Soa {
        let mut s = Soa {
            o: [[Vec4::ZERO; GROUPS]; 3],
            inv: [[Vec4::ZERO; GROUPS]; 3],
        };
        for (r, p) in prepared.iter().enumerate() {
            let (g, l) = (r / 4, r % 4);
            let o = p.ray.origin.to_array();
            let inv = p.inv_dir.to_array();
            for a in 0..3 {
                s.o[a][g][l] = o[a];
                s.inv[a][g][l] = inv[a];
            }
        }
        s
    }

    /// The rays of `mask` whose (widened) slab interval in the node's box
    /// meets `(t_min, t_best[r]]`: the same test as a single ray, four
    /// lanes at a time.
    #[inline(always)]
    fn box_mask(&self, n: &Node, mask: u64, t_min: f32, t_best: &[f32; PACKET]) -> u64 {
        let (bmin, bmax) = (n.min.to_array(), n.max.to_array());
        let mut out = 0u64;
        for g in 0..GROUPS {
            let nib = (mask >> (4 * g)) & 0xF;
            if nib == 0 {
                continue;
            }
            let mut lo = Vec4::NEG_INFINITY;
            let mut hi = Vec4::INFINITY;
            for a in 0..3 {
                let t1 = (Vec4::splat(bmin[a]) - self.o[a][g]) * self.inv[a][g];
                let t2 = (Vec4::splat(bmax[a]) - self.o[a][g]) * self.inv[a][g];
                // 0 · ∞ = NaN: the ray runs in a slab plane, unconstrained.
                let nan: BVec4A = t1.is_nan_mask() | t2.is_nan_mask();
                lo = lo.max(Vec4::select(nan, Vec4::NEG_INFINITY, t1.min(t2)));
                hi = hi.min(Vec4::select(nan, Vec4::INFINITY, t1.max(t2)));
            }
            let (lo, hi) = widen4(lo, hi);
            let tb = Vec4::from_slice(&t_best[4 * g..4 * g + 4]);
            let hit = lo.max(Vec4::splat(t_min)).cmple(hi.min(tb));
            out |= (u64::from(hit.bitmask()) & nib) << (4 * g);
        }
        out
    }
}

/// Traces `rays` as packets of up to [`PACKET`] and writes each ray's
/// closest hit with `t_min < t ≤ t_max` to `out` (the same hit, bit for
/// bit, as [`Bvh::intersect_with`]). Rays are paired with `out` entries in
/// order; if the lengths differ, the extra entries of the longer one are
/// left alone. Coherent rays (a pixel tile, a shared origin) profit most;
/// any rays give correct results.
pub fn intersect_packet<P: Primitives + ?Sized>(
    bvh: &Bvh,
    prims: &P,
    rays: &[Ray],
    t_min: f32,
    t_max: f32,
    out: &mut [Option<Hit>],
) {
    for (rs, os) in rays.chunks(PACKET).zip(out.chunks_mut(PACKET)) {
        let n = rs.len().min(os.len());
        trace_one(bvh, prims, &rs[..n], t_min, t_max, &mut os[..n]);
    }
}

fn trace_one<P: Primitives + ?Sized>(
    bvh: &Bvh,
    prims: &P,
    rays: &[Ray],
    t_min: f32,
    t_max: f32,
    out: &mut [Option<Hit>],
) {
    let n = rays.len();
    out.iter_mut().for_each(|h| *h = None);
    let nodes = bvh.nodes();
    let indices = bvh.indices();
    if n == 0 || nodes.is_empty() {
        return;
    }
    let prepared: Vec<PreparedRay> = rays.iter().map(PreparedRay::new).collect();
    let all = if n == PACKET {
        u64::MAX
    } else {
        (1u64 << n) - 1
    };
    let Some(interval) = Interval::of(&prepared, all) else {
        // Direction signs differ within the packet (incoherent rays): the
        // rays would part at the first nodes and the packet would pay for
        // masks nobody shares, so trace them one by one (the same hits by
        // definition).
        for (p, o) in prepared.iter().zip(out.iter_mut()) {
            *o = bvh.intersect_prepared(prims, p, t_min, t_max);
        }
        return;
    };
    let soa = Soa::new(&prepared);
    let interval = Some(interval);
    let mut t_best = [t_max; PACKET];
    // The farthest closest hit so far: the frustum test's t_max.
    let mut t_far = t_max;
    let mut stack = [(0u32, 0u64); STACK];
    let mut sp = 0usize;
    let (mut node, mut mask) = (0usize, all);
    loop {
        let nd = &nodes[node];
        let m = if interval.is_none_or_hits(nd, t_min, t_far) {
            soa.box_mask(nd, mask, t_min, &t_best)
        } else {
            0
        };
        if m != 0 {
            if nd.is_leaf() {
                let first = nd.first() as usize;
                let ids = &indices[first..first + nd.count() as usize];
                let mut bits = m;
                while bits != 0 {
                    let r = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    prims.intersect_ids(ids, &prepared[r], t_min, t_best[r], &mut out[r]);
                    if let Some(h) = out[r] {
                        t_best[r] = h.t;
                    }
                }
                t_far = t_best[..n]
                    .iter()
                    .copied()
                    .fold(f32::NEG_INFINITY, f32::max);
            } else {
                let (mut near, mut far) = (node + 1, nd.second_child() as usize);
                let lead = &prepared[m.trailing_zeros() as usize];
                if lead.ray.direction.to_array()[nd.axis()] < 0.0 {
                    std::mem::swap(&mut near, &mut far);
                }
                stack[sp] = (far as u32, m);
                sp += 1;
                node = near;
                mask = m;
                continue;
            }
        }
        if sp == 0 {
            return;
        }
        sp -= 1;
        (node, mask) = (stack[sp].0 as usize, stack[sp].1);
    }
}

trait MaybeInterval {
    fn is_none_or_hits(&self, n: &Node, t_min: f32, t_max: f32) -> bool;
}

impl MaybeInterval for Option<Interval> {
    #[inline(always)]
    fn is_none_or_hits(&self, n: &Node, t_min: f32, t_max: f32) -> bool {
        match self {
            None => true,
            Some(iv) => iv.may_hit(n, t_min, t_max),
        }
    }
}
