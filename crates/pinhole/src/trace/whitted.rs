//! The Whitted ray tracer (notes: "Shading with Ray Tracing"):
//!
//! ```text
//! colour = ambient
//! for each light: if a shadow ray reaches it unblocked, add its diffuse
//!                 and specular terms (the same illumination module as the
//!                 rasterizer)
//! recursively add the reflected ray (k_r) and the refracted ray (k_t,
//! Snell's law, total internal reflection), to a depth limit
//! ```
//!
//! This file holds the [`Tracer`] and the recursion alone: the colour of a
//! ray from its closest hit, with shadow, reflection and refraction rays.
//! It consumes a [`TraceScene`] (closest hits and occlusion, from
//! `trace::scene`), the surface at each hit (`trace::surface`), a camera
//! and [`TraceSettings`]; the frame loop ([`Tracer::render`], in
//! `trace::frame`) calls it for every primary ray. `max_depth = 1` is ray
//! casting: primary rays and shadow rays only.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;

use super::differentials::RayDiff;
use super::{Hit, Ray};
use super::{TraceScene, TraceSettings};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::scene::emitters::Emitters;
use crate::scene::material::fragment_alpha;
use crate::scene::{AlphaMode, Lighting, Material};
use crate::shade::fresnel::{dielectric_f0, schlick};
use crate::shade::{illuminate, ShadingMode, SurfacePoint};

/// An offset that lifts a secondary ray's origin off the surface it
/// leaves: relative to the magnitude of the coordinates, so it is no larger
/// than needed at the origin and still enough far from it (no acne, no
/// visible peter-panning).
#[inline]
pub(super) fn offset(p: Vec3, n: Vec3) -> Vec3 {
    let scale = 1e-4 * (1.0 + p.abs().max_element());
    p + n * scale
}

/// The tracer: one scene, one camera, settings.
pub struct Tracer<'a> {
    pub(super) scene: &'a TraceScene<'a>,
    pub(super) camera: &'a Camera,
    pub(super) settings: TraceSettings,
    /// Whether any material has a texture map: only then are ray
    /// differentials made and carried.
    pub(super) textured: bool,
    /// The emissive surfaces, sampled as area lights (`trace::lights`).
    pub(super) emitters: Emitters,
    /// Whether some surface lets shadow rays through attenuated.
    pub(super) translucent: bool,
    pub(super) shadow_rays: AtomicUsize,
    pub(super) secondary_rays: AtomicUsize,
    /// Whether [`Tracer::render`] turns depth into grey levels at the end
    /// (the `depth` shading mode); the render facade defers it until the
    /// scene's points and lines are drawn over the traced image.
    pub(crate) depth_grey: bool,
    /// Whether the colour is wanted: off, the frame loop casts the primary
    /// rays for depth and the auxiliary outputs and shades nothing (the
    /// colour buffer holds the background).
    pub(crate) color: bool,
}

impl<'a> Tracer<'a> {
    /// A tracer; errors for impossible settings.
    pub fn new(
        scene: &'a TraceScene<'a>,
        camera: &'a Camera,
        settings: TraceSettings,
    ) -> Result<Tracer<'a>> {
        settings.validate()?;
        if settings.aperture > 0.0 && !camera.projection.is_perspective() {
            return Err(Error::setting(
                "aperture",
                "needs a perspective camera (a thin lens has a centre of projection)",
            ));
        }
        Ok(Tracer {
            scene,
            camera,
            settings,
            textured: scene.draw.materials.iter().any(Material::has_textures),
            emitters: Emitters::from_draw(scene.draw),
            translucent: super::lights::any_translucent(scene.draw.materials.iter()),
            shadow_rays: AtomicUsize::new(0),
            secondary_rays: AtomicUsize::new(0),
            depth_grey: true,
            color: true,
        })
    }

    /// The colour seen along `ray` in `(t_min, t_max]` at recursion `depth`
    /// (1 for primary rays), and the hit's parameter.
    fn radiance(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        depth: u32,
        diff: Option<&RayDiff>,
    ) -> (Vec3, Option<f32>) {
        let hit = self.scene.intersect(ray, t_min, t_max);
        self.shade_hit(ray, hit, depth, diff)
    }

    /// The colour of a ray whose closest hit is known; `diff` are its ray
    /// differentials when textures need them.
    pub(super) fn shade_hit(
        &self,
        ray: &Ray,
        hit: Option<Hit>,
        depth: u32,
        diff: Option<&RayDiff>,
    ) -> (Vec3, Option<f32>) {
        let draw = self.scene.draw;
        let Some(hit) = hit else {
            // Leaving the scene: the environment in the ray's direction.
            return (draw.sky(ray.direction), None);
        };
        let s = self.scene.surface(ray, &hit);
        let to_eye = (-ray.direction).normalize_or(Vec3::Z);
        // Texture lookups: Phong and unlit read the textured coefficients;
        // Gouraud and flat are modulated by the texel afterwards, as in the
        // rasterizer.
        let meets = diff.and_then(|d| d.meet(ray, hit.t, s.ng));
        let uv = s
            .material
            .has_textures()
            .then(|| self.scene.footprint(&s, meets));
        let textured;
        let m = match &uv {
            Some(at)
                if matches!(
                    self.settings.shading,
                    ShadingMode::Phong | ShadingMode::Unlit
                ) =>
            {
                textured = s.material.textured(at);
                &textured
            }
            _ => s.material,
        };
        let shadow = |_: usize, l: Vec3, dist: f32| {
            if !self.settings.shadows {
                return 1.0;
            }
            self.shadow_rays.fetch_add(1, Ordering::Relaxed);
            self.transmitted(offset(s.p, s.ng), l, dist)
        };
        if m.lighting == Lighting::ShadowMatte && depth < self.settings.max_depth {
            return self.shadow_matte(ray, &s, hit.t, depth, diff);
        }
        let lit = |normal: Vec3| {
            let sp = SurfacePoint {
                position: s.p,
                normal,
                to_eye,
            };
            illuminate(m, draw.ambient, &draw.lights, &sp, shadow)
                + draw.environment_diffuse(m, normal)
                + if m.lighting == Lighting::Lit {
                    self.area_light(m, &s, normal, to_eye)
                } else {
                    Vec3::ZERO
                }
        };
        // Normal mapping: the equation lights the perturbed normal; shadow
        // rays, facing and secondary rays keep the geometric and
        // interpolated ones.
        let mapped = match (&uv, s.corners) {
            (Some(at), Some((tri, w)))
                if s.material.normal_map.is_some() && !draw.tangents.is_empty() =>
            {
                let t = tri.map(|v| draw.tangents[v as usize]);
                let t = t[0] * w.x + t[1] * w.y + t[2] * w.z;
                let side = if s.entering { 1.0 } else { -1.0 };
                s.material.mapped_normal(at, s.ns * side, t) * side
            }
            _ => s.ns,
        };
        let local = match self.settings.shading {
            ShadingMode::Phong => lit(mapped),
            ShadingMode::Flat => lit(s.ng),
            ShadingMode::Gouraud => match s.corners {
                // The equation at the three vertices (unshadowed, as the
                // rasterizer's vertex pass), interpolated by the hit's weights.
                Some((tri, w)) => {
                    let c = tri.map(|v| {
                        let vi = v as usize;
                        let sp = SurfacePoint {
                            position: draw.positions[vi],
                            normal: draw.normals[vi],
                            to_eye: (self.camera.view.eye - draw.positions[vi])
                                .normalize_or(Vec3::Z),
                        };
                        illuminate(m, draw.ambient, &draw.lights, &sp, |_, _, _| 1.0)
                            + draw.environment_diffuse(m, sp.normal)
                    });
                    c[0] * w.x + c[1] * w.y + c[2] * w.z
                }
                None => lit(s.ns),
            },
            ShadingMode::Unlit => return (m.diffuse, Some(hit.t)),
            // The normal facing the viewer, as the rasterizer shows it.
            ShadingMode::Normals => {
                return (
                    (s.ns * 0.5 + 0.5).map(crate::color::srgb_to_linear),
                    Some(hit.t),
                );
            }
            ShadingMode::Depth => return (Vec3::ZERO, Some(hit.t)),
        };
        let local = match (&uv, self.settings.shading) {
            (Some(at), ShadingMode::Gouraud | ShadingMode::Flat) => {
                local * m.diffuse_texel(at).truncate()
            }
            _ => local,
        };
        if depth >= self.settings.max_depth {
            return (local, Some(hit.t));
        }
        let d = ray.direction.normalize_or(Vec3::Z);
        let n = s.ns;
        let mut colour = local;
        // The fragment's alpha as the rasterizer takes it: the material's
        // opacity, times the texel's alpha when blended (in every shading
        // mode); a mask that let the ray stop here is opaque.
        let kt = match s.material.alpha_mode {
            AlphaMode::Mask(_) => 0.0,
            AlphaMode::Opaque => 1.0 - fragment_alpha(s.material, 1.0),
            AlphaMode::Blend => {
                let texel = uv.as_ref().map_or(1.0, |at| s.material.diffuse_texel(at).w);
                1.0 - fragment_alpha(s.material, texel)
            }
        };
        let reflect = |dir: Vec3| {
            self.secondary_rays.fetch_add(1, Ordering::Relaxed);
            let r = Ray::new(offset(s.p, s.ng), dir);
            let rd = diff.zip(meets).map(|(d, at)| d.reflected(at, n));
            self.radiance(&r, 0.0, f32::INFINITY, depth + 1, rd.as_ref())
                .0
        };
        let mirror = d - 2.0 * d.dot(n) * n;
        let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
        // Snell's law: η = n1 / n2, entering from outside (index 1); the
        // refracted direction, None under total internal reflection.
        let eta = if s.entering { 1.0 / m.ior } else { m.ior };
        let refracted = || {
            let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
            (k >= 0.0).then(|| (eta * d + (eta * cos_i - k.sqrt()) * n).normalize_or(d))
        };
        let refract = |dir: Vec3| {
            self.secondary_rays.fetch_add(1, Ordering::Relaxed);
            let r = Ray::new(offset(s.p, -s.ng), dir);
            let rd = diff.zip(meets).and_then(|(d, at)| d.refracted(at, n, eta));
            self.radiance(&r, 0.0, f32::INFINITY, depth + 1, rd.as_ref())
                .0
        };
        // MTL illum 8 and 9 read the environment instead of tracing.
        let reflect = |dir: Vec3| {
            if m.trace_rays {
                reflect(dir)
            } else {
                draw.sky(dir)
            }
        };
        let refract = |dir: Vec3| {
            if m.trace_rays {
                refract(dir)
            } else {
                draw.sky(dir)
            }
        };
        if m.refraction != Vec3::ZERO {
            // Refraction (MTL illum 6, 7; glTF transmission): the reflected
            // share F (Schlick, from the index, at the outer angle) or k_r,
            // the rest refracted through the filter.
            let t = refracted();
            let kr = if m.fresnel {
                let cos = match t {
                    Some(t) if !s.entering => (-t.dot(n)).abs(),
                    _ => cos_i,
                };
                Vec3::splat(t.map_or(1.0, |_| schlick(dielectric_f0(m.ior), cos)))
            } else {
                m.reflectivity
            };
            if kr != Vec3::ZERO {
                colour += kr * reflect(mirror);
            }
            match t {
                Some(t) => {
                    let filter = if s.entering { m.refraction } else { Vec3::ONE };
                    colour += (Vec3::ONE - kr) * filter * refract(t);
                }
                // Total internal reflection: the refracted share reflects.
                None if !m.fresnel => colour += (Vec3::ONE - kr) * reflect(mirror),
                None => {}
            }
        } else if m.reflectivity != Vec3::ZERO {
            let kr = if m.fresnel {
                m.reflectivity.map(|f0| schlick(f0, cos_i))
            } else {
                m.reflectivity
            };
            colour += kr * reflect(mirror);
        }
        if kt > 0.0 {
            let through = match refracted() {
                Some(t) => refract(t),
                // Total internal reflection: all of it is reflected.
                None => reflect(mirror),
            };
            // The notes' interpolated transparency, I = (1 − k_t) I_near + k_t I_far.
            colour = colour * (1.0 - kt) + through * kt;
        }
        (colour, Some(hit.t))
    }
}
