//! KHR_lights_punctual lights: point, spot and directional lights placed
//! by their node's world transform, falling off with the inverse square,
//! a spot's smooth cone as Warn's model ([`spot_cone`]).
//!
//! Consumed by the node walk (`nodes.rs`).

use glam::{Mat4, Vec3};

use super::Loader;
use crate::error::Result;
use crate::scene::Light;

impl Loader {
    /// A KHR_lights_punctual light placed by its node's world transform
    /// (lights shine down the node's −z).
    pub(super) fn light(
        &mut self,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
    ) -> Result<Light> {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from_array(light.color()) * light.intensity();
        if !color.is_finite() || color.min_element() < 0.0 {
            return Err(self.parse(format!(
                "light {}: colour times intensity {color} must be finite and non-negative",
                light.index()
            )));
        }
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world
            .transform_vector3(-Vec3::Z)
            .try_normalize()
            .ok_or_else(|| {
                self.parse(format!(
                    "light {}: its node's transform is singular",
                    light.index()
                ))
            })?;
        if light.range().is_some() {
            self.warn(
                "light range is ignored: lights fall off with the inverse square to infinity"
                    .into(),
            );
        }
        let inverse_square = [0.0, 0.0, 1.0];
        Ok(match light.kind() {
            Kind::Directional => Light::directional(direction, color),
            Kind::Point => Light::point(position, color).with_attenuation(inverse_square),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let (cone, falloff) = spot_cone(inner_cone_angle, outer_cone_angle);
                Light::spot(position, direction, cone, falloff, color)
                    .with_attenuation(inverse_square)
            }
        })
    }
}

/// A glTF spot cone (smooth from full light at `inner` to none at
/// `outer`, radians) as Warn's model: the cut-off at `outer` and the
/// exponent `e` with `cos(mid)^e = 1/2` at the middle angle, so the light
/// is halved where glTF's ramp is half-way (`e = 0` for a cone of zero
/// width at the axis).
pub fn spot_cone(inner: f32, outer: f32) -> (f32, f32) {
    let outer = outer.clamp(1e-4, std::f32::consts::FRAC_PI_2);
    let inner = inner.clamp(0.0, outer);
    let mid = 0.5 * (inner + outer);
    let cos_mid = mid.cos();
    let falloff = if cos_mid < 1.0 {
        (0.5f32.ln() / cos_mid.ln()).clamp(0.0, 10_000.0)
    } else {
        0.0
    };
    (outer, falloff)
}
