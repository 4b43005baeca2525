//! MTL illumination models (`illum 0`–`10`) mapped onto the notes' model.
//!
//! The Wavefront MTL specification names eleven models; each becomes a
//! [`Material`] of the notes' equation plus the ray tracer's secondary
//! rays (`k_r` reflection, refraction through `Tf`, Schlick's Fresnel):
//!
//! | illum | MTL's words | material |
//! |---|---|---|
//! | 0 | colour on, ambient off | `Lighting::Constant`: `Kd` as it is, no light |
//! | 1 | colour, ambient on | ambient + diffuse: `Ks` set to 0 |
//! | 2 | highlight on | ambient + diffuse + specular (`Ks`, `Ns`) |
//! | 3 | reflection on, ray trace on | 2 + mirror rays, `k_r = Ks` |
//! | 4 | glass on, ray trace on | 3 + transparency by `d` (`k_t = 1 − d`, refracted by `Ni`) |
//! | 5 | Fresnel on, ray trace on | 3 with Fresnel: `k_r(θ) = Ks + (1 − Ks)(1 − cos θ)^5` |
//! | 6 | refraction on, ray trace on | 3 + refraction: `(1 − Ks) Tf I_t` (Snell, `Ni`) |
//! | 7 | refraction and Fresnel on | 6 with Fresnel: `F I_r + (1 − F) Tf I_t`, `F0 = ((Ni − 1)/(Ni + 1))²` |
//! | 8 | reflection on, ray trace off | 3, the reflection read from the environment (no ray) |
//! | 9 | glass on, ray trace off | 4, reflection and refraction read from the environment |
//! | 10 | casts shadows onto invisible surfaces | `Lighting::ShadowMatte` (ray tracer) |
//!
//! Without `illum` a material is model 2. `Tf` (the transmission filter,
//! r g b) is used by models 6 and 7 only; `d`/`Tr` (dissolve) by every
//! model as the notes' interpolated transparency. Where the specification
//! and physics part, physics wins: model 7's reflection weight is `F`
//! itself (the specification's `Ks F` would let a clear glass reflect
//! less than Fresnel says), and `Ks` keeps the highlight.

use glam::Vec3;

use crate::scene::{Lighting, Material};

/// The highest `illum` the specification defines.
pub const MAX_ILLUM: u32 = 10;

/// Applies illumination model `illum` (0..=10) with transmission filter
/// `tf` to a material whose `Ka Kd Ks Ns Ni d` are already read.
pub fn apply_illum(m: &mut Material, illum: u32, tf: Vec3) {
    let ks = m.specular;
    match illum {
        0 => m.lighting = Lighting::Constant,
        1 => m.specular = Vec3::ZERO,
        2 => {}
        3 | 8 => m.reflectivity = ks,
        4 | 9 => m.reflectivity = ks,
        5 => {
            m.reflectivity = ks;
            m.fresnel = true;
        }
        6 => {
            m.reflectivity = ks;
            m.refraction = tf;
        }
        7 => {
            m.reflectivity = ks;
            m.refraction = tf;
            m.fresnel = true;
        }
        _ => m.lighting = Lighting::ShadowMatte,
    }
    if matches!(illum, 8 | 9) {
        m.trace_rays = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Material {
        Material {
            specular: Vec3::new(0.3, 0.4, 0.5),
            opacity: 0.75,
            ior: 1.5,
            ..Material::plastic(Vec3::splat(0.5))
        }
    }

    /// Every model against the table: what each field becomes.
    #[test]
    fn every_illum_gives_the_documented_material() {
        let tf = Vec3::new(0.9, 0.8, 0.7);
        let ks = Vec3::new(0.3, 0.4, 0.5);
        for illum in 0..=MAX_ILLUM {
            let mut m = base();
            apply_illum(&mut m, illum, tf);
            let expect_kr = if matches!(illum, 3..=9) {
                ks
            } else {
                Vec3::ZERO
            };
            let expect_refr = if matches!(illum, 6 | 7) {
                tf
            } else {
                Vec3::ZERO
            };
            let expect_spec = if illum == 1 { Vec3::ZERO } else { ks };
            let lighting = match illum {
                0 => Lighting::Constant,
                10 => Lighting::ShadowMatte,
                _ => Lighting::Lit,
            };
            assert_eq!(m.reflectivity, expect_kr, "illum {illum}: k_r");
            assert_eq!(m.refraction, expect_refr, "illum {illum}: Tf");
            assert_eq!(m.specular, expect_spec, "illum {illum}: Ks");
            assert_eq!(m.fresnel, matches!(illum, 5 | 7), "illum {illum}: Fresnel");
            assert_eq!(
                m.trace_rays,
                !matches!(illum, 8 | 9),
                "illum {illum}: traced"
            );
            assert_eq!(m.lighting, lighting, "illum {illum}");
            // Dissolve and the index are every model's.
            assert_eq!((m.opacity, m.ior), (0.75, 1.5), "illum {illum}");
        }
    }

    /// Each `illum` read from an MTL file gives the material the table
    /// gives; an `illum` outside 0..=10, or not whole, is an error at its
    /// line.
    #[test]
    fn illum_round_trips_through_the_mtl_reader() {
        let path = std::path::Path::new("t.mtl");
        for illum in 0..=MAX_ILLUM {
            let text = format!(
                "newmtl a\nKd 0.5 0.5 0.5\nKs 0.3 0.4 0.5\nTf 0.9 0.8 0.7\nNi 1.5\nd 0.75\nillum {illum}\n"
            );
            let mut warnings = Vec::new();
            let read =
                super::super::obj::parse_mtl_with_warnings(path, text.as_bytes(), &mut warnings)
                    .unwrap();
            let mut expected = base().named("a");
            apply_illum(&mut expected, illum, Vec3::new(0.9, 0.8, 0.7));
            assert_eq!(read, vec![expected], "illum {illum}");
            assert!(warnings.is_empty(), "{warnings:?}");
        }
        for bad in ["11", "2.5", "-1"] {
            let text = format!("newmtl a\nillum {bad}\n");
            let e = super::super::obj::parse_mtl_with_warnings(path, text.as_bytes(), &mut vec![])
                .unwrap_err()
                .to_string();
            assert!(e.contains(":2:") && e.contains("illum"), "{bad}: {e}");
        }
    }
}
