//! Brute force: every ray against every primitive. The oracle the other
//! structures are tested against (notes, "Acceleration Techniques": what
//! pruning saves us from).
//!
//! Consumes any [`Primitives`]; produces the reference closest hits.

use super::{closer, Accel, Primitives};
use crate::trace::{Hit, Ray};

/// Tests every primitive, in index order. Holds nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct BruteForce;

impl BruteForce {
    /// The closest hit, generic over the primitive type. Uses only
    /// [`Primitives::intersect`], one primitive at a time in index order,
    /// so it is independent of any fast path a primitive set overrides.
    pub fn closest<P: Primitives + ?Sized>(
        prims: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for i in 0..prims.len() {
            let t_max = best.map_or(t_max, |b| b.t);
            if let Some((t, u, v)) = prims.intersect(i, ray, t_min, t_max) {
                let h = Hit {
                    t,
                    primitive: i as u32,
                    u,
                    v,
                };
                if closer(&h, &best) {
                    best = Some(h);
                }
            }
        }
        best
    }

    /// True when any primitive is hit, generic over the primitive type.
    pub fn any<P: Primitives + ?Sized>(prims: &P, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        (0..prims.len()).any(|i| prims.intersect(i, ray, t_min, t_max).is_some())
    }
}

impl Accel for BruteForce {
    fn intersect(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        Self::closest(prims, ray, t_min, t_max)
    }

    fn occluded(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        Self::any(prims, ray, t_min, t_max)
    }
}
