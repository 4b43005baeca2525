//! glTF materials onto the notes' illumination model: metallic-roughness
//! to `k_a`, `k_d`, `k_s` and `n` ([`metallic_roughness`]), emissive
//! (with KHR_materials_emissive_strength), alpha modes, double-sidedness,
//! the texture maps a material uses (`textures.rs`), and the reach of
//! KHR_materials_ior (the dielectric's `F0 = ((n − 1)/(n + 1))²` and the
//! ray tracer's index), KHR_materials_specular (that `F0` times
//! `specularColorFactor`, clamped to 1, times `specularFactor`) and
//! KHR_materials_transmission (`transmissionFactor` t: the diffuse share
//! times `1 − t`, and the ray tracer's Fresnel-split refraction filtered by
//! `base · t · (1 − metallic)`; the factors only, textures not read).
//!
//! Consumed by the mesh builder (`mesh.rs`), one material per primitive.

use glam::Vec3;

use super::{Loader, MAX_SHININESS, MIN_SHININESS};
use crate::error::Result;
use crate::scene::{AlphaMode, Material};

impl Loader {
    /// The notes' material for a glTF material (see the module docs).
    pub(super) fn material(&mut self, mat: &gltf::Material) -> Result<Material> {
        if let Some(m) = self.materials.get(&mat.index()) {
            return Ok(m.clone());
        }
        let Some(index) = mat.index() else {
            // No material: pinhole's neutral plastic, not glTF's default
            // (fully metallic and rough, which lit by Phong is near black).
            return Ok(Material::default());
        };
        let name = mat
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {index}"));
        let pbr = mat.pbr_metallic_roughness();
        let [r, g, b, a] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let mut metallic = pbr.metallic_factor();
        let mut roughness = pbr.roughness_factor();
        if let Some(info) = pbr.metallic_roughness_texture() {
            if let Some((m, r)) = self.metal_rough_mean(&info.texture()) {
                metallic *= m;
                roughness *= r;
            }
        }
        let metallic = metallic.clamp(0.0, 1.0);
        let roughness = roughness.clamp(0.0, 1.0);
        let ior = mat.ior().unwrap_or(1.5);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(self.parse(format!(
                "material {index}: KHR_materials_ior: ior {ior} must be at least 1"
            )));
        }
        // glTF's default dielectric (index 1.5) reflects 4 %.
        let f0 = match mat.ior() {
            Some(n) => ((n - 1.0) / (n + 1.0)).powi(2),
            None => 0.04,
        };
        let f0_dielectric = match mat.specular() {
            Some(spec) => {
                if spec.specular_texture().is_some() || spec.specular_color_texture().is_some() {
                    self.warn("KHR_materials_specular textures are not used".into());
                }
                (Vec3::from_array(spec.specular_color_factor()) * f0).min(Vec3::ONE)
                    * spec.specular_factor()
            }
            None => Vec3::splat(f0),
        };
        let transmission = mat.transmission().map_or(0.0, |t| {
            if t.transmission_texture().is_some() {
                self.warn("KHR_materials_transmission textures are not used".into());
            }
            t.transmission_factor().clamp(0.0, 1.0)
        });
        let mut coefficients = metallic_roughness_f0(base, metallic, roughness, f0_dielectric);
        coefficients.diffuse *= 1.0 - transmission;
        coefficients.ambient =
            (coefficients.ambient - base * (1.0 - metallic) * transmission).max(Vec3::ZERO);
        let diffuse_map = match pbr.base_color_texture() {
            Some(info) => self.texture_map(&name, &info, true),
            None => None,
        };
        let emissive_map = match mat.emissive_texture() {
            Some(info) => self.texture_map(&name, &info, true),
            None => None,
        };
        let strength = mat.emissive_strength().unwrap_or(1.0);
        // The normal map is data, not colour: decoded linear.
        let (normal_map, normal_scale) = match mat.normal_texture() {
            Some(nt) => {
                let map = self.normal_texture_map(&name, &nt);
                (map, nt.scale())
            }
            None => (None, 1.0),
        };
        if !normal_scale.is_finite() {
            return Err(self.parse(format!(
                "material {index}: normalTexture.scale is not finite"
            )));
        }
        if mat.occlusion_texture().is_some() {
            self.warn("occlusion textures are not used".into());
        }
        let m = Material {
            name,
            ambient: coefficients.ambient,
            diffuse: coefficients.diffuse,
            specular: coefficients.specular,
            shininess: coefficients.shininess,
            emissive: Vec3::from_array(mat.emissive_factor()) * strength,
            opacity: a.clamp(0.0, 1.0),
            reflectivity: Vec3::ZERO,
            // Blending is see-through, not refraction: no bending; the
            // index bends KHR_materials_transmission's refraction.
            ior: if transmission > 0.0 { ior } else { 1.0 },
            refraction: base * transmission * (1.0 - metallic),
            fresnel: transmission > 0.0,
            trace_rays: true,
            lighting: crate::scene::Lighting::Lit,
            diffuse_map,
            emissive_map,
            normal_map,
            normal_scale,
            alpha_mode: match mat.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => {
                    AlphaMode::Mask(mat.alpha_cutoff().unwrap_or(0.5))
                }
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            double_sided: mat.double_sided(),
        };
        if !(m.ambient.is_finite()
            && m.diffuse.is_finite()
            && m.specular.is_finite()
            && m.emissive.is_finite()
            && m.opacity.is_finite())
        {
            return Err(self.parse(format!("material {index}: a non-finite factor")));
        }
        self.materials.insert(mat.index(), m.clone());
        Ok(m)
    }
}

/// The notes' coefficients of a metallic-roughness surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// `k_a O_a`.
    pub ambient: Vec3,
    /// `k_d O_d`.
    pub diffuse: Vec3,
    /// `k_s O_s`.
    pub specular: Vec3,
    /// The Phong exponent `n`.
    pub shininess: f32,
}

/// Maps glTF's metallic-roughness onto the notes' illumination equation:
/// `k_d = base·(1 − m)`; `F0 = mix(0.04, base, m)` (the Fresnel
/// reflectance at normal incidence: 4 % for dielectrics, the base colour
/// for metals); `n = (2/α² − 2)/4` with `α = roughness²`: `2/α² − 2` is
/// the Blinn–Phong exponent on `N·H` whose lobe matches a Beckmann
/// distribution of width α (Walter et al. 2007), and the notes' Phong
/// lobe is on `R·V`, whose angle is twice the half-vector's, so
/// `(R·V)^n ≈ (N·H)^(4n)`; clamped to [`MIN_SHININESS`, `MAX_SHININESS`].
/// `k_s = F0`: the lobe's peak is the Fresnel reflectance, as the notes'
/// `k_s` is a fraction reflected (the microfacet lobe's own peak,
/// `F0/(4α²)` in the notes' units, was tried: without tone mapping it
/// clips every highlight of a rough metal to white under the default
/// lights; see docs/ARCHITECTURE.md, glTF).
/// The ambient colour is `k_d + F0` (clamped to 1), so that ambient light,
/// standing in for the environment, is reflected by metals too.
pub fn metallic_roughness(base: Vec3, metallic: f32, roughness: f32) -> Coefficients {
    metallic_roughness_f0(base, metallic, roughness, Vec3::splat(0.04))
}

/// [`metallic_roughness`] with the dielectric's `F0` given (glTF's 0.04 is
/// the index 1.5; KHR_materials_ior and KHR_materials_specular change it).
pub fn metallic_roughness_f0(
    base: Vec3,
    metallic: f32,
    roughness: f32,
    f0_dielectric: Vec3,
) -> Coefficients {
    let diffuse = base * (1.0 - metallic);
    let f0 = f0_dielectric.lerp(base, metallic);
    let alpha = roughness * roughness;
    let shininess = if alpha > 0.0 {
        ((2.0 / (alpha * alpha) - 2.0) / 4.0).clamp(MIN_SHININESS, MAX_SHININESS)
    } else {
        MAX_SHININESS
    };
    Coefficients {
        ambient: (diffuse + f0).min(Vec3::ONE),
        diffuse,
        specular: f0,
        shininess,
    }
}
