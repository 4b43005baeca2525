//! Normal mapping: the shading normal from a tangent-space normal map.
//!
//! A normal map's texel `(r, g, b)` (sampled linear, with the material's
//! sampler and uv machinery, `scene::texture`) encodes a direction in the
//! surface's tangent frame: `x` along the tangent `T` (increasing `u`), `y`
//! along the bitangent `B = w·(N × T)` (increasing `v`, up the image: glTF's
//! and OpenGL's "+Y up" normal maps), `z` along the normal `N`. The
//! shading normal is `normalize(T·x·s + B·y·s + N·z)` with `s` the map's
//! scale (glTF `normalTexture.scale`).
//!
//! **Decoding.** Each 8-bit channel `c` becomes `(255 c − 128) / 127`,
//! clamped to [−1, 1]: byte 128 is exactly 0 and 255 exactly 1, so the flat
//! texel (128, 128, 255) gives back the interpolated normal bit for bit
//! (the glTF formula `2c − 1` puts zero at 127.5, which no byte holds, and
//! tilts a "flat" map by 0.2°). The two differ by less than one byte step.
//!
//! Produced: nothing; consumed by both renderers' Phong shading, which
//! light the perturbed normal and keep the interpolated and geometric ones
//! for shadow biasing, facing and secondary rays.

use glam::{Vec3, Vec4};

use super::texture::UvFootprint;
use super::{Material, Scene};

/// The tangent-space direction of a filtered normal-map texel (see the
/// module docs), `x` and `y` multiplied by `scale`.
#[inline]
pub fn decode(texel: Vec4, scale: f32) -> Vec3 {
    let d = |c: f32| ((255.0 * c - 128.0) / 127.0).clamp(-1.0, 1.0);
    Vec3::new(d(texel.x) * scale, d(texel.y) * scale, d(texel.z))
}

/// The perturbed unit normal for the tangent-space direction `m` at a point
/// with unit normal `n` and interpolated tangent `t` (`w`'s sign is the
/// bitangent's). The tangent is made perpendicular to `n` here (it was
/// interpolated). Returns `n` itself when `m` has no tangential part, when
/// the tangent vanishes, or when the result would.
#[inline]
pub fn perturb(n: Vec3, t: Vec4, m: Vec3) -> Vec3 {
    if m.x == 0.0 && m.y == 0.0 && m.z > 0.0 {
        return n;
    }
    let Some(tt) = (t.truncate() - n * n.dot(t.truncate())).try_normalize() else {
        return n;
    };
    let sign = if t.w < 0.0 { -1.0 } else { 1.0 };
    let b = n.cross(tt) * sign;
    (tt * m.x + b * m.y + n * m.z).try_normalize().unwrap_or(n)
}

impl Material {
    /// The shading normal at a surface point with unit normal `n` and
    /// tangent `t`, its normal map looked up at `at`; `n` without a map.
    /// `n` and `t` belong to the front side; for a back face seen with
    /// culling off the caller passes them unflipped and negates the
    /// result (glTF flips the whole frame).
    pub fn mapped_normal(&self, at: &UvFootprint, n: Vec3, t: Vec4) -> Vec3 {
        match &self.normal_map {
            Some(map) => {
                let texel = map.sample(at.uv, at.duv_dx, at.duv_dy);
                perturb(n, t, decode(texel, self.normal_scale))
            }
            None => n,
        }
    }
}

/// Removes every material's normal map (`--normal-maps off`): the scene
/// is then shaded with its interpolated normals.
pub fn strip_normal_maps(scene: &mut Scene) {
    for o in &mut scene.objects {
        for m in &mut o.materials {
            m.normal_map = None;
        }
    }
    for s in &mut scene.spheres {
        s.material.normal_map = None;
    }
    for p in &mut scene.planes {
        p.material.normal_map = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_texel_decodes_to_exactly_up() {
        let texel = Vec4::new(128.0 / 255.0, 128.0 / 255.0, 1.0, 1.0);
        assert_eq!(decode(texel, 1.0), Vec3::Z);
        assert_eq!(decode(texel, 3.0), Vec3::Z);
        let n = Vec3::new(0.0, 0.6, 0.8);
        assert_eq!(perturb(n, Vec4::new(1.0, 0.0, 0.0, 1.0), Vec3::Z), n);
        // The extremes.
        assert_eq!(decode(Vec4::new(1.0, 0.0, 0.5, 1.0), 1.0).x, 1.0);
        assert_eq!(decode(Vec4::new(1.0, 0.0, 0.5, 1.0), 1.0).y, -1.0);
    }

    #[test]
    fn a_tilted_map_turns_the_normal_towards_the_tangent_and_bitangent() {
        let n = Vec3::Z;
        let t = Vec4::new(1.0, 0.0, 0.0, 1.0);
        let m = Vec3::new(0.6, 0.0, 0.8);
        assert!((perturb(n, t, m) - m).length() < 1e-6);
        // +y of the map is the bitangent w·(N × T) = +y, or −y for w = −1.
        let m = Vec3::new(0.0, 0.6, 0.8);
        assert!((perturb(n, t, m) - m).length() < 1e-6);
        let flipped = perturb(n, Vec4::new(1.0, 0.0, 0.0, -1.0), m);
        assert!((flipped - Vec3::new(0.0, -0.6, 0.8)).length() < 1e-6);
        // A tangent not perpendicular to n is straightened first.
        let skew = perturb(n, Vec4::new(1.0, 0.0, 5.0, 1.0), Vec3::new(0.6, 0.0, 0.8));
        assert!((skew - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-5);
        // No tangent: the normal as it was.
        assert_eq!(perturb(n, Vec4::ZERO, Vec3::new(0.6, 0.0, 0.8)), n);
    }
}
