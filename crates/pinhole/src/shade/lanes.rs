//! The illumination equation eight pixels at a time: the twin of
//! [`illuminate`](super::illumination::illuminate) for the rasterizer's
//! shading pass, in SIMD lanes (`wide::f32x8`), tested against it.
//!
//! Same equation, same branches (as lane masks): ambient, emission, and per
//! light `f_att · spot · I_p [k_d O_d (N·L) + k_s O_s (R·V)^n]`, no light
//! where `N·L ≤ 0`, no specular where `R·V ≤ 0`. Results agree with the
//! scalar equation to float rounding (a few ulps), not bit for bit.

use glam::Vec3;
use std::ops::{Add, Mul, Sub};

use wide::f32x8;

use super::illumination::phong_power;
use crate::scene::{Light, LightKind, Material};

/// Eight lanes of a 3-vector, one component per register.
#[derive(Clone, Copy, Debug)]
pub struct V3x8 {
    /// x of each lane.
    pub x: f32x8,
    /// y of each lane.
    pub y: f32x8,
    /// z of each lane.
    pub z: f32x8,
}

impl V3x8 {
    /// Every lane the same vector.
    #[inline]
    pub fn splat(v: Vec3) -> V3x8 {
        V3x8 {
            x: f32x8::splat(v.x),
            y: f32x8::splat(v.y),
            z: f32x8::splat(v.z),
        }
    }

    /// From per-lane vectors.
    #[inline]
    pub fn from_lanes(v: &[Vec3; 8]) -> V3x8 {
        V3x8 {
            x: f32x8::new(v.map(|p| p.x)),
            y: f32x8::new(v.map(|p| p.y)),
            z: f32x8::new(v.map(|p| p.z)),
        }
    }

    /// Lane `i` as a vector.
    #[inline]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(
            self.x.as_array()[i],
            self.y.as_array()[i],
            self.z.as_array()[i],
        )
    }

    /// Lane-wise dot product.
    #[inline]
    pub fn dot(self, o: V3x8) -> f32x8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Lane-wise `self · s`.
    #[inline]
    pub fn scale(self, s: f32x8) -> V3x8 {
        V3x8 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Unit vectors (a zero vector stays zero) and the lengths.
    #[inline]
    pub fn normalize_with_length(self) -> (V3x8, f32x8) {
        let len = self.dot(self).sqrt();
        let inv = f32x8::ONE / len.max(f32x8::splat(f32::MIN_POSITIVE));
        (self.scale(inv), len)
    }

    /// Keeps lanes of `self` where `mask` is set, `other` elsewhere.
    #[inline]
    pub fn select(mask: f32x8, a: V3x8, b: V3x8) -> V3x8 {
        V3x8 {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            z: mask.select(a.z, b.z),
        }
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for V3x8 {
            type Output = V3x8;
            #[inline]
            fn $f(self, o: V3x8) -> V3x8 {
                V3x8 {
                    x: self.x $op o.x,
                    y: self.y $op o.y,
                    z: self.z $op o.z,
                }
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

/// The material coefficients of eight lanes.
#[derive(Clone, Copy, Debug)]
pub struct Materials8 {
    /// `k_a O_a`.
    pub ambient: V3x8,
    /// `k_d O_d`.
    pub diffuse: V3x8,
    /// `k_s O_s`.
    pub specular: V3x8,
    /// Emission.
    pub emissive: V3x8,
    /// Phong exponents.
    pub shininess: [f32; 8],
}

impl Materials8 {
    /// One material in every lane.
    #[inline]
    pub fn splat(m: &Material) -> Materials8 {
        Materials8 {
            ambient: V3x8::splat(m.ambient),
            diffuse: V3x8::splat(m.diffuse),
            specular: V3x8::splat(m.specular),
            emissive: V3x8::splat(m.emissive),
            shininess: [m.shininess; 8],
        }
    }

    /// Gathers the lanes' materials.
    #[inline]
    pub fn gather(m: [&Material; 8]) -> Materials8 {
        Materials8 {
            ambient: V3x8::from_lanes(&m.map(|m| m.ambient)),
            diffuse: V3x8::from_lanes(&m.map(|m| m.diffuse)),
            specular: V3x8::from_lanes(&m.map(|m| m.specular)),
            emissive: V3x8::from_lanes(&m.map(|m| m.emissive)),
            shininess: m.map(|m| m.shininess),
        }
    }
}

/// `x^n` lane by lane for the Phong exponent: when every lane has the same
/// whole exponent, by repeated squaring in SIMD (the same products as the
/// scalar `powi`); otherwise lane by lane with the scalar rule.
#[inline]
fn power8(x: f32x8, n: &[f32; 8]) -> f32x8 {
    let n0 = n[0];
    if n.iter().all(|&e| e == n0) && (0.0..=4096.0).contains(&n0) && n0 == (n0 as i32) as f32 {
        let mut e = n0 as u32;
        let (mut base, mut acc) = (x, f32x8::ONE);
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        acc
    } else {
        let xs = x.to_array();
        f32x8::new(std::array::from_fn(|i| phong_power(xs[i], n[i])))
    }
}

/// The total illumination equation at eight surface points (positions `p`,
/// unit normals `n`, unit vectors to the eye `v`), without shadows (the
/// tests' reference for the lanes).
#[cfg(test)]
#[inline]
pub fn illuminate8(
    m: &Materials8,
    ambient: Vec3,
    lights: &[Light],
    p: V3x8,
    n: V3x8,
    v: V3x8,
) -> V3x8 {
    illuminate8_shadowed(m, ambient, lights, p, n, v, |_, _, _| f32x8::ONE)
}

/// The total illumination equation at eight surface points (positions `p`,
/// unit normals `n`, unit vectors to the eye `v`) with the shadow term: `shadow(i, lit, l)` gives `S_i`
/// per lane for light `i`, where `lit` masks the lanes the light reaches
/// (only those need an answer) and `l` holds the unit directions to it.
/// It is not called for a light that reaches no lane.
#[inline]
pub fn illuminate8_shadowed(
    m: &Materials8,
    ambient: Vec3,
    lights: &[Light],
    p: V3x8,
    n: V3x8,
    v: V3x8,
    mut shadow: impl FnMut(usize, f32x8, V3x8) -> f32x8,
) -> V3x8 {
    let zero = f32x8::ZERO;
    let mut c = V3x8::splat(ambient).mul(m.ambient).add(m.emissive);
    for (li, light) in lights.iter().enumerate() {
        // Direction to the light, distance, spot factor.
        let (l, dist, spot) = match light.kind {
            LightKind::Directional { direction } => (
                V3x8::splat(-direction),
                f32x8::splat(f32::INFINITY),
                f32x8::ONE,
            ),
            LightKind::Point { position } => {
                let (l, d) = V3x8::splat(position).sub(p).normalize_with_length();
                (l, d, f32x8::ONE)
            }
            LightKind::Spot {
                position,
                direction,
                cone_angle,
                falloff,
            } => {
                let (l, d) = V3x8::splat(position).sub(p).normalize_with_length();
                let cos_axis = -l.dot(V3x8::splat(direction));
                let inside = cos_axis.simd_ge(f32x8::splat(cone_angle.cos()));
                let ca = cos_axis.max(zero).to_array();
                let s = f32x8::new(ca.map(|c| c.powf(falloff)));
                (l, d, inside.select(s, zero))
            }
        };
        let n_dot_l = n.dot(l);
        let lit = n_dot_l.simd_gt(zero) & spot.simd_gt(zero);
        if !lit.any() {
            continue;
        }
        let diffuse = m.diffuse.scale(n_dot_l);
        let r = n.scale(n_dot_l + n_dot_l).sub(l);
        let r_dot_v = r.dot(v);
        let shiny = r_dot_v.simd_gt(zero);
        let pw = power8(r_dot_v.max(zero), &m.shininess);
        let no_spec =
            f32x8::new(m.shininess.map(|s| if s > 0.0 { 0.0 } else { 1.0 })).simd_gt(zero);
        let specular = m.specular.scale((shiny & !no_spec).select(pw, zero));
        // f_att = min(1, 1 / (a1 + a2 d + a3 d²)), 1 at infinite distance.
        let [a1, a2, a3] = light.attenuation.map(f32x8::splat);
        let denom = a1 + a2 * dist + a3 * dist * dist;
        let finite = dist.simd_le(f32x8::splat(f32::MAX));
        let att = (finite & denom.simd_gt(f32x8::ONE)).select(f32x8::ONE / denom, f32x8::ONE);
        let f = att * spot * shadow(li, lit, l);
        let term = diffuse.add(specular).mul(V3x8::splat(light.color)).scale(f);
        c = c.add(V3x8::select(lit, term, V3x8::splat(Vec3::ZERO)));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shade::illumination::{illuminate, SurfacePoint};
    use proptest::prelude::*;

    fn v3() -> impl Strategy<Value = Vec3> {
        (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn lanes_agree_with_the_scalar_equation(
            ps in prop::array::uniform8(v3()),
            ns in prop::array::uniform8(v3()),
            eye in v3(),
            shin in prop::array::uniform8(prop_oneof![Just(32.0f32), Just(7.5), Just(0.0), Just(1.0)]),
            uniform in any::<bool>(),
        ) {
            let lights = [
                Light::point(Vec3::new(1.0, 4.0, 2.0), Vec3::new(1.0, 0.9, 0.8)).with_attenuation([1.0, 0.1, 0.02]),
                Light::directional(Vec3::new(-0.3, -1.0, 0.2), Vec3::splat(0.3)),
                Light::spot(Vec3::new(-2.0, 3.0, 1.0), Vec3::new(0.5, -1.0, 0.0), 0.6, 4.0, Vec3::ONE),
            ];
            let mats: Vec<Material> = (0..8)
                .map(|i| Material {
                    shininess: if uniform { 32.0 } else { shin[i] },
                    emissive: Vec3::splat(0.01 * i as f32),
                    ..Material::plastic(Vec3::new(0.1 * i as f32, 0.5, 0.9 - 0.1 * i as f32))
                })
                .collect();
            let ns = ns.map(|n| n.try_normalize().unwrap_or(Vec3::Y));
            let vs = ps.map(|p| (eye - p).try_normalize().unwrap_or(Vec3::Z));
            let m8 = Materials8::gather(std::array::from_fn(|i| &mats[i]));
            let c8 = illuminate8(&m8, Vec3::splat(0.1), &lights,
                V3x8::from_lanes(&ps), V3x8::from_lanes(&ns), V3x8::from_lanes(&vs));
            for i in 0..8 {
                let s = SurfacePoint { position: ps[i], normal: ns[i], to_eye: vs[i] };
                let want = illuminate(&mats[i], Vec3::splat(0.1), &lights, &s, |_, _, _| 1.0);
                let got = c8.lane(i);
                prop_assert!((want - got).abs().max_element() <= 1e-5 * want.max_element().max(1.0),
                    "lane {}: {} vs {}", i, got, want);
            }
            // With a shadow term per light and lane: the lanes' S_i must
            // scale the same light as the scalar closure's.
            let s_of = |li: usize, k: usize| ((li * 3 + k) % 4) as f32 / 3.0;
            let c8 = illuminate8_shadowed(&m8, Vec3::splat(0.1), &lights,
                V3x8::from_lanes(&ps), V3x8::from_lanes(&ns), V3x8::from_lanes(&vs),
                |li, _, _| f32x8::new(std::array::from_fn(|k| s_of(li, k))));
            for i in 0..8 {
                let s = SurfacePoint { position: ps[i], normal: ns[i], to_eye: vs[i] };
                let want = illuminate(&mats[i], Vec3::splat(0.1), &lights, &s, |li, _, _| s_of(li, i));
                let got = c8.lane(i);
                prop_assert!((want - got).abs().max_element() <= 1e-5 * want.max_element().max(1.0),
                    "shadowed lane {}: {} vs {}", i, got, want);
            }
        }
    }
}
