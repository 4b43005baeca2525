//! The total illumination equation of the notes ("Lighting & Shading"),
//! evaluated per RGB channel:
//!
//! `I = I_a k_a O_a + Σ_i S_i f_att,i I_p,i [k_d O_d (N·L_i) + k_s O_s (R_i·V)^n] + emissive`
//!
//! with `f_att = min(1, 1 / (a1 + a2 d + a3 d²))` and `R = 2 (N·L) N − L`
//! (the notes' line for R is garbled; this is the mirror of L about N).
//! The shadow term `S_i` comes from the caller: 1 for the rasterizer until
//! shadow maps exist, a shadow ray's answer in the ray tracer.
//!
//! Produced: nothing; consumed by both renderers' shading stages. This is
//! the one place the equation lives.

use glam::Vec3;

use crate::scene::{Light, LightKind, Material};

/// What the equation needs to know about the point being lit.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// World position.
    pub position: Vec3,
    /// Unit surface normal, facing the viewer's side for two-sided use.
    pub normal: Vec3,
    /// Unit vector from the point towards the eye (`V`).
    pub to_eye: Vec3,
}

/// The direction towards the light (`L`, unit), the distance to it (infinite
/// for directional lights) and the light's spot factor at the point.
#[inline]
fn light_geometry(light: &Light, p: Vec3) -> (Vec3, f32, f32) {
    match light.kind {
        LightKind::Directional { direction } => (-direction, f32::INFINITY, 1.0),
        LightKind::Point { position } => {
            let d = position - p;
            let dist = d.length();
            (d / dist.max(f32::MIN_POSITIVE), dist, 1.0)
        }
        LightKind::Spot {
            position,
            direction,
            cone_angle,
            falloff,
        } => {
            let d = position - p;
            let dist = d.length();
            let l = d / dist.max(f32::MIN_POSITIVE);
            // Outside the cone no light; inside, cos^falloff of the angle to
            // the axis (Warn's spot model).
            let cos_axis = (-l).dot(direction);
            let spot = if cos_axis >= cone_angle.cos() {
                cos_axis.max(0.0).powf(falloff)
            } else {
                0.0
            };
            (l, dist, spot)
        }
    }
}

/// The notes' attenuation `f_att = min(1, 1 / (a1 + a2 d + a3 d²))`; 1 for
/// directional lights, whose distance is infinite.
#[inline]
pub fn attenuation(a: [f32; 3], distance: f32) -> f32 {
    if !distance.is_finite() {
        return 1.0;
    }
    let denom = a[0] + a[1] * distance + a[2] * distance * distance;
    if denom <= 1.0 {
        1.0
    } else {
        1.0 / denom
    }
}

/// `x^n` for the Phong exponent: whole exponents (the common case, and
/// every MTL `Ns` written as an integer) by repeated squaring, which is
/// several times cheaper than `powf` and as accurate; others by `powf`.
#[inline]
pub fn phong_power(x: f32, n: f32) -> f32 {
    // (`n as i32` saturates, and the range check keeps it exact; `trunc`
    // would be a library call without SSE4.1.)
    if (0.0..=4096.0).contains(&n) && n == (n as i32) as f32 {
        x.powi(n as i32)
    } else {
        x.powf(n)
    }
}

/// One light's diffuse plus specular term at the point, attenuated and spot
/// limited, without the shadow factor. Returns also the unit direction to the
/// light and its distance, which a shadow test needs.
#[inline]
pub fn light_contribution(light: &Light, m: &Material, s: &SurfacePoint) -> (Vec3, Vec3, f32) {
    let (l, dist, spot) = light_geometry(light, s.position);
    let n_dot_l = s.normal.dot(l);
    if n_dot_l <= 0.0 || spot <= 0.0 {
        // The light is behind the surface: neither diffuse nor specular
        // (a highlight from behind would be the classic Phong artefact).
        return (Vec3::ZERO, l, dist);
    }
    let diffuse = m.diffuse * n_dot_l;
    let r = 2.0 * n_dot_l * s.normal - l;
    let r_dot_v = r.dot(s.to_eye);
    let specular = if r_dot_v > 0.0 && m.shininess > 0.0 {
        m.specular * phong_power(r_dot_v, m.shininess)
    } else {
        Vec3::ZERO
    };
    let f = attenuation(light.attenuation, dist) * spot;
    (light.color * f * (diffuse + specular), l, dist)
}

/// The whole equation: ambient, every light (each scaled by `shadow(i, L,
/// distance)`, the notes' `S_i` in [0, 1]) and emission. A material of
/// `Lighting::Constant` (MTL `illum 0`) is its diffuse colour plus emission.
#[inline]
pub fn illuminate(
    m: &Material,
    ambient: Vec3,
    lights: &[Light],
    s: &SurfacePoint,
    mut shadow: impl FnMut(usize, Vec3, f32) -> f32,
) -> Vec3 {
    if m.lighting == crate::scene::Lighting::Constant {
        return m.diffuse + m.emissive;
    }
    let mut c = ambient * m.ambient + m.emissive;
    for (i, light) in lights.iter().enumerate() {
        let (term, l, dist) = light_contribution(light, m, s);
        if term != Vec3::ZERO {
            c += term * shadow(i, l, dist);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point_at(p: Vec3, n: Vec3, eye: Vec3) -> SurfacePoint {
        SurfacePoint {
            position: p,
            normal: n,
            to_eye: (eye - p).normalize(),
        }
    }

    fn matte(c: Vec3) -> Material {
        Material {
            specular: Vec3::ZERO,
            ..Material::plastic(c)
        }
    }

    #[test]
    fn lambert_follows_cosine() {
        let m = matte(Vec3::ONE);
        for deg in [0.0f32, 30.0, 60.0, 89.0] {
            let a = deg.to_radians();
            let light = Light::directional(-Vec3::new(a.sin(), a.cos(), 0.0), Vec3::ONE);
            let s = point_at(Vec3::ZERO, Vec3::Y, Vec3::Y * 5.0);
            let c = illuminate(&m, Vec3::ZERO, &[light], &s, |_, _, _| 1.0);
            assert!((c.x - a.cos()).abs() < 1e-5, "{deg}: {c}");
        }
    }

    #[test]
    fn light_behind_surface_gives_only_ambient() {
        let m = Material::plastic(Vec3::splat(0.5));
        let light = Light::point(Vec3::new(0.0, -3.0, 0.0), Vec3::ONE);
        let s = point_at(Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 2.0, 2.0));
        let c = illuminate(&m, Vec3::splat(0.2), &[light], &s, |_, _, _| 1.0);
        assert!((c - Vec3::splat(0.1)).abs().max_element() < 1e-6, "{c}");
    }

    #[test]
    fn specular_peaks_at_mirror_direction() {
        let m = Material {
            diffuse: Vec3::ZERO,
            ambient: Vec3::ZERO,
            specular: Vec3::ONE,
            shininess: 50.0,
            ..Material::default()
        };
        let light = Light::point(Vec3::new(-1.0, 1.0, 0.0) * 10.0, Vec3::ONE);
        let mirror = point_at(Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 1.0, 0.0) * 10.0);
        let off = point_at(Vec3::ZERO, Vec3::Y, Vec3::new(0.3, 1.0, 0.0) * 10.0);
        let at = |s| illuminate(&m, Vec3::ZERO, &[light], &s, |_, _, _| 1.0).x;
        assert!((at(mirror) - 1.0).abs() < 1e-4);
        // (R·V)^n with the angle between R and V known.
        let v = Vec3::new(0.3, 1.0, 0.0).normalize();
        let r = Vec3::new(1.0, 1.0, 0.0).normalize();
        assert!((at(off) - r.dot(v).powf(50.0)).abs() < 1e-4);
    }

    #[test]
    fn attenuation_is_clamped_and_quadratic() {
        assert_eq!(attenuation([1.0, 0.0, 0.0], 100.0), 1.0);
        assert_eq!(attenuation([0.0, 0.0, 0.5], 1.0), 1.0); // 1/0.5 = 2 clamps to 1
        assert!((attenuation([1.0, 0.5, 0.25], 2.0) - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(attenuation([0.0, 0.0, 1.0], f32::INFINITY), 1.0);
    }

    #[test]
    fn spot_cone_cuts_light_off() {
        let m = matte(Vec3::ONE);
        let spot = Light::spot(Vec3::Y * 4.0, -Vec3::Y, 20f32.to_radians(), 1.0, Vec3::ONE);
        let under = point_at(Vec3::ZERO, Vec3::Y, Vec3::Y * 4.0);
        let outside = point_at(Vec3::new(3.0, 0.0, 0.0), Vec3::Y, Vec3::Y * 4.0);
        let at = |s| illuminate(&m, Vec3::ZERO, &[spot], &s, |_, _, _| 1.0).x;
        assert!((at(under) - 1.0).abs() < 1e-5);
        assert_eq!(at(outside), 0.0);
    }

    #[test]
    fn several_lights_add_and_shadow_term_removes_one() {
        let m = matte(Vec3::ONE);
        let a = Light::directional(-Vec3::Y, Vec3::new(0.3, 0.0, 0.0));
        let b = Light::directional(-Vec3::Y, Vec3::new(0.0, 0.5, 0.0));
        let s = point_at(Vec3::ZERO, Vec3::Y, Vec3::Y);
        let both = illuminate(&m, Vec3::ZERO, &[a, b], &s, |_, _, _| 1.0);
        assert!((both - Vec3::new(0.3, 0.5, 0.0)).abs().max_element() < 1e-6);
        let first_shadowed =
            illuminate(&m, Vec3::ZERO, &[a, b], &s, |i, _, _| (i != 0) as u8 as f32);
        assert!(
            (first_shadowed - Vec3::new(0.0, 0.5, 0.0))
                .abs()
                .max_element()
                < 1e-6
        );
    }

    #[test]
    fn emissive_is_added_unlit() {
        let m = Material {
            emissive: Vec3::new(0.2, 0.1, 0.0),
            ..matte(Vec3::ZERO)
        };
        let s = point_at(Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert_eq!(
            illuminate(&m, Vec3::ZERO, &[], &s, |_, _, _| 1.0),
            Vec3::new(0.2, 0.1, 0.0)
        );
    }
}
