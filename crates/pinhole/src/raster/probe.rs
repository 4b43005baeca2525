//! Environment probes: the rasterizer's approximation of mirrors and
//! glass. A rasterizer has no secondary rays; as real-time renderers do,
//! each reflecting or refracting surface (the triangles of one material
//! of one object) gets a cube map of the scene rendered from its centre
//! (without itself), and its fragments look up
//! the reflected (`R = 2(N·V)N − V`) and the transmitted (`−V`, the view
//! ray carried straight through: refraction's bending is not followed)
//! directions there, weighted as the ray tracer weighs its rays (`k_r`,
//! Schlick's Fresnel, `(1 − F)·Tf`).
//!
//! Limits: the probe sees the scene from one point, so reflections of
//! nearby surfaces are displaced (parallax); other mirrors in a probe show
//! their local shading only (one bounce); the probe's resolution is
//! [`PROBE_SIZE`]. Built by the render facade (which renders the six
//! faces through the rasterizer); read by the shading pass.

use glam::Vec3;

use crate::scene::Material;
use crate::shade::fresnel::{dielectric_f0, schlick};

/// Texels per side of each probe face.
pub const PROBE_SIZE: u32 = 96;

/// The six face directions of a probe, with each face's up: +x, −x, +y,
/// −y, +z, −z.
pub const FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Y),
    (Vec3::NEG_X, Vec3::NEG_Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::NEG_Z),
    (Vec3::Z, Vec3::NEG_Y),
    (Vec3::NEG_Z, Vec3::NEG_Y),
];

/// One cube map: six square faces of linear colour, each rendered looking
/// along [`FACES`]' direction with a 90° field of view.
#[derive(Clone, Debug)]
pub struct Probe {
    /// Texels per side.
    pub size: u32,
    /// The faces, row-major from the top-left as the camera saw them.
    pub faces: [Vec<Vec3>; 6],
}

impl Probe {
    /// The colour seen in direction `d` from the probe's centre (nearest
    /// texel).
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        let a = d.abs();
        // The face whose axis dominates, then the direction projected on it.
        let k = if a.x >= a.y && a.x >= a.z {
            if d.x > 0.0 {
                0
            } else {
                1
            }
        } else if a.y >= a.z {
            if d.y > 0.0 {
                2
            } else {
                3
            }
        } else if d.z > 0.0 {
            4
        } else {
            5
        };
        let (forward, up) = FACES[k];
        let right = forward.cross(up);
        let m = d.dot(forward).max(f32::MIN_POSITIVE);
        // In [-1, 1] on the face, +x right, +y up.
        let (u, v) = (d.dot(right) / m, d.dot(up) / m);
        let n = self.size as f32;
        let x = (((u * 0.5 + 0.5) * n) as i64).clamp(0, self.size as i64 - 1) as usize;
        let y = (((0.5 - v * 0.5) * n) as i64).clamp(0, self.size as i64 - 1) as usize;
        self.faces[k][y * self.size as usize + x]
    }
}

/// The probes of a frame: one per surface that reflects or refracts.
#[derive(Clone, Debug, Default)]
pub struct Probes {
    /// Whose each probe is: the scene object and its material's name.
    pub owners: Vec<(u32, String)>,
    /// The probes, in the order of `owners`.
    pub probes: Vec<Probe>,
}

impl Probes {
    /// The light a reflecting or refracting material `m` at a fragment of
    /// object `object` receives from the scene through the probe of that
    /// object's material of `m`'s name: `k_r`
    /// (or Fresnel) times the reflected direction's colour, plus the
    /// refracted share through `Tf`; without a probe, the colours are
    /// `sky`'s in those directions (the environment). `n` is the unit
    /// normal facing the viewer, `v` the unit direction to the eye.
    pub fn transport(
        &self,
        m: &Material,
        object: u32,
        n: Vec3,
        v: Vec3,
        sky: impl Fn(Vec3) -> Vec3,
    ) -> Vec3 {
        let probe = self
            .owners
            .iter()
            .position(|(o, name)| *o == object && *name == m.name)
            .map(|i| &self.probes[i]);
        let look = |d: Vec3| probe.map_or_else(|| sky(d), |p| p.lookup(d));
        let cos = n.dot(v).clamp(0.0, 1.0);
        let r = 2.0 * n.dot(v) * n - v;
        if m.refraction != Vec3::ZERO {
            let kr = if m.fresnel {
                Vec3::splat(schlick(dielectric_f0(m.ior), cos))
            } else {
                m.reflectivity
            };
            kr * look(r) + (Vec3::ONE - kr) * m.refraction * look(-v)
        } else {
            let kr = if m.fresnel {
                m.reflectivity.map(|f0| schlick(f0, cos))
            } else {
                m.reflectivity
            };
            kr * look(r)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each face's texels are its own index: every direction finds the face
    /// whose axis it is nearest, and the face's corners map to its corners.
    #[test]
    fn lookups_find_the_face_and_texel_of_a_direction() {
        let size = 4;
        let faces = std::array::from_fn(|k| {
            (0..16)
                .map(|i| Vec3::new(k as f32, (i % 4) as f32, (i / 4) as f32))
                .collect()
        });
        let p = Probe { size, faces };
        for (k, (f, up)) in FACES.iter().enumerate() {
            assert_eq!(p.lookup(*f).x, k as f32, "face {k}");
            let right = f.cross(*up);
            // Up and right on the face: the top-right texel.
            let c = p.lookup(*f + (*up + right) * 0.9);
            assert_eq!(c, Vec3::new(k as f32, 3.0, 0.0), "face {k}");
            let c = p.lookup(*f - (*up + right) * 0.9);
            assert_eq!(c, Vec3::new(k as f32, 0.0, 3.0), "face {k}");
        }
    }
}
