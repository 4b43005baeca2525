//! The scene file's lights: a `[[light]]` table (point, directional or
//! spot) checked key by key against its type, as a [`Light`].
//!
//! Read from the schema's `RawLight`; consumed by the builder.

use std::ops::Range;

use glam::Vec3;
use toml::Spanned;

use super::build::Builder;
use super::schema::RawLight;
use super::values::{in_range, V3};
use super::Ctx;
use crate::error::Result;
use crate::scene::{Light, LightType};

impl Builder<'_> {
    pub(super) fn light(&self, l: &Spanned<RawLight>) -> Result<Light> {
        let ctx = self.ctx;
        let r = l.get_ref();
        let kind = r.kind.0;
        let type_name = kind.name();
        // Keys that do not belong to the light's type.
        let stray: [(&str, Option<Range<usize>>, bool); 5] = [
            (
                "position",
                r.position.as_ref().map(Spanned::span),
                kind != LightType::Directional,
            ),
            (
                "direction",
                r.direction.as_ref().map(Spanned::span),
                kind != LightType::Point,
            ),
            (
                "attenuation",
                r.attenuation.as_ref().map(Spanned::span),
                kind != LightType::Directional,
            ),
            (
                "cone_angle",
                r.cone_angle.as_ref().map(Spanned::span),
                kind == LightType::Spot,
            ),
            (
                "falloff",
                r.falloff.as_ref().map(Spanned::span),
                kind == LightType::Spot,
            ),
        ];
        for (key, span, allowed) in &stray {
            if let (Some(span), false) = (span, allowed) {
                return Err(ctx.err(span.clone(), format!("a {type_name} light has no '{key}'")));
            }
        }
        let need = |v: &Option<Spanned<V3>>, key: &str| {
            v.as_ref()
                .map(|s| (s.get_ref().0, s.span()))
                .ok_or_else(|| ctx.err(l.span(), format!("a {type_name} light needs '{key}'")))
        };
        let mut color = r.color.map_or(Vec3::ONE, |c| c.0);
        if let Some(i) = &r.intensity {
            color *= in_range(ctx, i, "intensity", 0.0, f32::MAX)?;
        }
        let attenuation = match &r.attenuation {
            Some(a) => {
                let v = a.get_ref().map(|n| n.0);
                if v.iter().any(|&c| c < 0.0) || v == [0.0; 3] {
                    return Err(ctx.err(
                        a.span(),
                        "attenuation coefficients [a1, a2, a3] must not be negative, nor all zero",
                    ));
                }
                v
            }
            None => [1.0, 0.0, 0.0],
        };
        let direction = |ctx: &Ctx| -> Result<Vec3> {
            let (d, span) = need(&r.direction, "direction")?;
            if d == Vec3::ZERO {
                return Err(ctx.err(span, "light direction must not be the zero vector"));
            }
            Ok(d)
        };
        Ok(match kind {
            LightType::Point => {
                Light::point(need(&r.position, "position")?.0, color).with_attenuation(attenuation)
            }
            LightType::Directional => Light::directional(direction(ctx)?, color),
            LightType::Spot => {
                let position = need(&r.position, "position")?.0;
                let cone = match &r.cone_angle {
                    Some(c) => {
                        let deg = c.get_ref().0;
                        if !(deg > 0.0 && deg <= 90.0) {
                            return Err(ctx.err(
                                c.span(),
                                format!("cone_angle {deg} must lie in (0, 90] degrees"),
                            ));
                        }
                        deg
                    }
                    None => 30.0,
                };
                let falloff = match &r.falloff {
                    Some(f) => in_range(ctx, f, "falloff", 0.0, f32::MAX)?,
                    None => 1.0,
                };
                Light::spot(position, direction(ctx)?, cone.to_radians(), falloff, color)
                    .with_attenuation(attenuation)
            }
        })
    }
}
