//! The ray tracer's light visibility: shadow rays that let light through
//! blended surfaces (Whitted's transmitted shadow) and area lights
//! (emissive surfaces, `scene::emitters`) sampled with stratified shadow
//! rays.
//!
//! Used by the Whitted recursion (`trace::whitted`) for every lit hit.
//!
//! - **Transmitted shadow.** A shadow ray that meets a surface of the
//!   transparent pass (alpha `Blend`, or an opacity below 1) is not
//!   stopped: it is attenuated by `1 − alpha` (the fragment alpha of
//!   `scene::material`, with the texel's alpha of a blended texture) and
//!   goes on. Masked cut-outs are already let through by the scene's
//!   queries. Refraction (`Material::refraction`) is not followed by
//!   shadow rays: such a surface shadows fully, as in the shadow maps.
//! - **Area lights.** `n` samples per lit point (`area_light_samples`,
//!   for every camera sample): sample `k` picks the emitting triangle in
//!   stratum `[(k + ξ)/n)` of the total area and a uniform point on it (a
//!   hash of the lit point's coordinates and `k` gives `ξ` and the point:
//!   deterministic, the same whatever the thread count). Each sample is a
//!   point light of intensity `L_e cos θ_e A / (π n d²)` (see
//!   `scene::emitters`) in the notes' equation, diffuse and specular,
//!   times its shadow ray's visibility.

use glam::Vec3;

use super::surface::Surface;
use super::Ray;
use super::Tracer;
use crate::scene::material::{classify, fragment_alpha, AlphaClass};
use crate::scene::{AlphaMode, Light, Material};
use crate::shade::{light_contribution, SurfacePoint};

/// Whether any material makes a transmitted shadow (blended or see-through).
pub(super) fn any_translucent<'m>(mut materials: impl Iterator<Item = &'m Material>) -> bool {
    materials.any(|m| {
        classify(m) == AlphaClass::Transparent && !matches!(m.alpha_mode, AlphaMode::Mask(_))
    })
}

/// A hash of a point's coordinates and an index to three numbers in [0, 1).
/// The coordinates' 8 lowest mantissa bits are left out, so that the last
/// bits of a hit point's rounding (another platform's libm) rarely change
/// the numbers.
fn hash3(p: Vec3, k: u32) -> [f32; 3] {
    let mut h = (p.x.to_bits() >> 8).wrapping_mul(0x8da6_b343)
        ^ (p.y.to_bits() >> 8).wrapping_mul(0xd816_3841)
        ^ (p.z.to_bits() >> 8).wrapping_mul(0xcb1a_b31f)
        ^ k.wrapping_mul(0x9e37_79b9);
    let mut next = || {
        h = h.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
        let w = ((h >> ((h >> 28) + 4)) ^ h).wrapping_mul(277_803_737);
        (((w >> 22) ^ w) >> 8) as f32 / (1u32 << 24) as f32
    };
    [next(), next(), next()]
}

impl Tracer<'_> {
    /// The fraction of light that reaches `origin + dist · dir` (unit
    /// `dir`) from `origin`: 0 behind an opaque surface, the product of
    /// `1 − alpha` of the translucent surfaces crossed, 1 unblocked.
    pub(super) fn transmitted(&self, origin: Vec3, dir: Vec3, dist: f32) -> f32 {
        let ray = Ray::new(origin, dir);
        if !self.translucent {
            return if self.scene.occluded(&ray, 0.0, dist) {
                0.0
            } else {
                1.0
            };
        }
        let mut through = 1.0;
        let mut t_min = 0.0;
        // Each step passes one translucent surface; a bound keeps a ray
        // grazing a thin stack of them from looping long.
        for _ in 0..64 {
            let Some(hit) = self.scene.intersect(&ray, t_min, dist) else {
                return through;
            };
            let s = self.scene.surface(&ray, &hit);
            let m = s.material;
            let alpha = match (classify(m), m.alpha_mode) {
                (AlphaClass::Transparent, AlphaMode::Blend) => {
                    let texel = if m.diffuse_map.is_some() {
                        let at = self.scene.footprint(&s, None);
                        m.diffuse_texel(&at).w
                    } else {
                        1.0
                    };
                    fragment_alpha(m, texel)
                }
                (AlphaClass::Transparent, AlphaMode::Opaque) => fragment_alpha(m, 1.0),
                _ => 1.0,
            };
            through *= 1.0 - alpha;
            if through <= 0.0 {
                return 0.0;
            }
            // Past this surface: the next hit lies beyond `t`.
            t_min = hit.t * (1.0 + 1e-5) + 1e-6;
        }
        through
    }

    /// The light of the area lights at a lit point `s` (normal `normal`,
    /// towards the eye `to_eye`) for material `m`.
    pub(super) fn area_light(
        &self,
        m: &Material,
        s: &Surface<'_>,
        normal: Vec3,
        to_eye: Vec3,
    ) -> Vec3 {
        let lights = &self.emitters;
        if lights.is_empty() {
            return Vec3::ZERO;
        }
        let n = self.settings.area_light_samples;
        let sp = SurfacePoint {
            position: s.p,
            normal,
            to_eye,
        };
        let origin = super::whitted::offset(s.p, s.ng);
        let mut sum = Vec3::ZERO;
        for k in 0..n {
            let [a, u, v] = hash3(s.p, k);
            let e = lights.pick((k as f32 + a) / n as f32);
            let q = e.point(u, v);
            let d = q - s.p;
            let dist2 = d.length_squared();
            if dist2.is_nan() || dist2 <= 0.0 {
                continue;
            }
            let dist = dist2.sqrt();
            let l = d / dist;
            let cos_e = e.cos_towards(-l);
            if cos_e <= 0.0 || normal.dot(l) <= 0.0 {
                continue;
            }
            let intensity = e.radiance * cos_e * lights.total_area()
                / (std::f32::consts::PI * n as f32 * dist2);
            let (term, _, _) = light_contribution(&Light::point(q, intensity), m, &sp);
            if term == Vec3::ZERO {
                continue;
            }
            let seen = if self.settings.shadows {
                self.shadow_rays
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                // Stop short of the emitter itself.
                self.transmitted(origin, l, (q - origin).length() * (1.0 - 1e-4))
            } else {
                1.0
            };
            sum += term * seen;
        }
        sum
    }

    /// A shadow matte's colour (MTL `illum 10`): what lies behind it along
    /// the ray, times the share of the point lights' diffuse light that
    /// reaches it (1 where no light faces it: it is not in shadow).
    pub(super) fn shadow_matte(
        &self,
        ray: &Ray,
        s: &Surface<'_>,
        t: f32,
        depth: u32,
        diff: Option<&super::differentials::RayDiff>,
    ) -> (Vec3, Option<f32>) {
        let white = Material {
            specular: Vec3::ZERO,
            ..Material::plastic(Vec3::ONE)
        };
        let sp = SurfacePoint {
            position: s.p,
            normal: s.ns,
            to_eye: -ray.direction.normalize_or(Vec3::Z),
        };
        let (mut all, mut reached) = (0.0, 0.0);
        for light in &self.scene.draw.lights {
            let (term, l, dist) = light_contribution(light, &white, &sp);
            let w = term.element_sum();
            if w > 0.0 {
                all += w;
                if self.settings.shadows {
                    reached += w * self.transmitted(super::whitted::offset(s.p, s.ng), l, dist);
                } else {
                    reached += w;
                }
            }
        }
        let lit = if all > 0.0 { reached / all } else { 1.0 };
        // The ray goes on past the matte as if it were not there.
        let next = Ray::new(super::whitted::offset(s.p, -s.ng), ray.direction);
        let _ = t;
        let (behind, _) = self.shade_hit(
            &next,
            self.scene.intersect(&next, 0.0, f32::INFINITY),
            depth + 1,
            diff,
        );
        (behind * lit, Some(t))
    }
}
