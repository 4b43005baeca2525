//! Light sources of the notes: point, directional and spot lights.
//!
//! Produced by scenes and loaders; consumed by `shade::illumination`.

use glam::Vec3;

/// Where a light is and how it spreads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light from a point, in all directions.
    Point {
        /// World position.
        position: Vec3,
    },
    /// Light from infinitely far away, all rays parallel.
    Directional {
        /// The direction the light travels (from the light towards the scene).
        direction: Vec3,
    },
    /// A point light restricted to a cone.
    Spot {
        /// World position.
        position: Vec3,
        /// The cone's axis, the direction the light travels.
        direction: Vec3,
        /// Half-angle of the cone, radians: no light outside it.
        cone_angle: f32,
        /// Exponent of the `cos^e` falloff from the axis towards the cone's edge.
        falloff: f32,
    },
}

/// The kinds of light by name, without their parameters: the words scene
/// files (`type = "spot"`), Python's `add_light(kind)` and the benches'
/// tables use, declared once here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightType {
    /// [`LightKind::Point`].
    Point,
    /// [`LightKind::Directional`].
    Directional,
    /// [`LightKind::Spot`].
    Spot,
}

crate::named_words!(
    LightType,
    "light kind",
    [
        ("point", LightType::Point),
        ("directional", LightType::Directional),
        ("spot", LightType::Spot),
    ]
);

impl LightKind {
    /// The kind's name.
    pub fn light_type(&self) -> LightType {
        match self {
            LightKind::Point { .. } => LightType::Point,
            LightKind::Directional { .. } => LightType::Directional,
            LightKind::Spot { .. } => LightType::Spot,
        }
    }
}

/// A light source: its kind, its intensity `I_p` per channel and its
/// attenuation coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position, direction and cone.
    pub kind: LightKind,
    /// `I_p` per RGB channel (linear).
    pub color: Vec3,
    /// `(a1, a2, a3)` of the notes' `f_att = min(1, 1 / (a1 + a2 d + a3 d²))`;
    /// `(1, 0, 0)` is no attenuation. Ignored for directional lights.
    pub attenuation: [f32; 3],
}

impl Light {
    /// A white point light without attenuation.
    pub fn point(position: Vec3, color: Vec3) -> Self {
        Light {
            kind: LightKind::Point { position },
            color,
            attenuation: [1.0, 0.0, 0.0],
        }
    }

    /// A directional light travelling along `direction`.
    pub fn directional(direction: Vec3, color: Vec3) -> Self {
        Light {
            kind: LightKind::Directional {
                direction: direction.normalize_or_zero(),
            },
            color,
            attenuation: [1.0, 0.0, 0.0],
        }
    }

    /// A spot light at `position` pointing along `direction`, with a cone
    /// half-angle in radians and a falloff exponent.
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        cone_angle: f32,
        falloff: f32,
        color: Vec3,
    ) -> Self {
        Light {
            kind: LightKind::Spot {
                position,
                direction: direction.normalize_or_zero(),
                cone_angle,
                falloff,
            },
            color,
            attenuation: [1.0, 0.0, 0.0],
        }
    }

    /// Returns the light with attenuation coefficients `(a1, a2, a3)`.
    pub fn with_attenuation(mut self, a: [f32; 3]) -> Self {
        self.attenuation = a;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_light_kind_has_its_word_and_parses_back() {
        let lights = [
            Light::point(Vec3::ZERO, Vec3::ONE),
            Light::directional(Vec3::NEG_Y, Vec3::ONE),
            Light::spot(Vec3::ZERO, Vec3::NEG_Y, 0.5, 1.0, Vec3::ONE),
        ];
        let words: Vec<String> = lights
            .iter()
            .map(|l| l.kind.light_type().to_string())
            .collect();
        assert_eq!(words, ["point", "directional", "spot"]);
        for w in &words {
            assert_eq!(w.parse::<LightType>().unwrap().to_string(), *w);
        }
        let e = "laser".parse::<LightType>().unwrap_err();
        assert_eq!(
            e,
            "unknown light kind 'laser' (expected point, directional or spot)"
        );
    }
}
