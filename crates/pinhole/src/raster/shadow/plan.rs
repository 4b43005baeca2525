//! Planning: the depth passes of each light for a frame (one map, a cube,
//! an aimed map or cascades, each fitted to the receivers), and their clip
//! matrices for culling the casters ([`pass_frusta`]).
//!
//! Reads the lights, the scene's bounds and the camera's clip matrix;
//! produces the [`Plan`]s that [`super::ShadowMaps`]' build renders.

use glam::{Mat4, Vec3};
use rayon::prelude::*;

use super::cascade::cascade_slices;
use super::fit::receiver_region;
use super::frusta::{orthographic_pass, perspective_pass, PassSpec};
use super::layout::{Plan, CUBE_DIRECTIONS};
use super::settings::MIN_MAP_SIZE;
use crate::geometry::Aabb;
use crate::scene::{Light, LightKind};

/// Spot lights whose cone half-angle exceeds this (60°) get a cube map: a
/// single perspective map of a wider cone wastes most texels at its rim.
pub const SPOT_CUBE_ANGLE: f32 = std::f32::consts::FRAC_PI_3;

/// The box around `positions` (in parallel: a draw list can hold
/// millions).
pub(crate) fn positions_bounds(positions: &[Vec3]) -> Aabb {
    positions
        .par_iter()
        .with_min_len(4096)
        .fold(
            || Aabb::EMPTY,
            |mut b, p| {
                b.grow(*p);
                b
            },
        )
        .reduce(|| Aabb::EMPTY, |a, b| a.union(&b))
}

/// The depth passes of each light of `lights` for maps of `size` texels
/// fitted to the part of `bounds` the camera of `view` sees (see
/// [`ShadowMaps::build_for_view`](super::ShadowMaps::build_for_view)).
pub(super) fn plan(lights: &[Light], size: u32, view: Option<&Mat4>, bounds: &Aabb) -> Vec<Plan> {
    plan_with(lights, size, view, bounds, true)
}

/// [`plan`], with each pass cut to the receivers' window when `fit`.
pub(super) fn plan_with(
    lights: &[Light],
    size: u32,
    view: Option<&Mat4>,
    bounds: &Aabb,
    fit: bool,
) -> Vec<Plan> {
    let receivers = match view {
        Some(m) => receiver_region(m, bounds),
        None if bounds.is_empty() => Vec::new(),
        None => bounds.corners().to_vec(),
    };
    // A perspective view over a deep range of receivers: the slices of
    // cascades, and the receivers in each.
    let slices = view
        .and_then(|m| cascade_slices(m, bounds))
        .map(|(depth, splits, m)| {
            let parts: Vec<Vec<Vec3>> = m.iter().map(|m| receiver_region(m, bounds)).collect();
            (depth, splits, parts)
        });
    lights
        .iter()
        .map(|light| {
            if bounds.is_empty() {
                return Plan::Unshadowed;
            }
            let whole = light_plan(light, size, bounds, &receivers, fit, false);
            // A light with one map gets one per slice, each fitted to the
            // slice's receivers (unless some slice would need a cube map).
            let Some((depth, splits, parts)) = &slices else {
                return whole;
            };
            if !matches!(whole, Plan::Single(_)) {
                return whole;
            }
            let passes: Option<Vec<Option<PassSpec>>> = parts
                .iter()
                .map(|r| match light_plan(light, size, bounds, r, fit, true) {
                    Plan::Single(spec) => Some(Some(spec)),
                    Plan::Unshadowed => Some(None),
                    _ => None,
                })
                .collect();
            match passes {
                Some(maps) if maps.iter().any(Option::is_some) => Plan::Cascades {
                    depth: *depth,
                    splits: splits.clone(),
                    maps,
                },
                _ => whole,
            }
        })
        .collect()
}

/// The passes of one light for the points `receivers` (in `bounds`). A
/// narrow spot light's map spans its cone, or with `aim_spots` (a
/// cascade's slice, a part of what the cone lights) the narrower cone
/// around the receivers when there is one.
fn light_plan(
    light: &Light,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
    aim_spots: bool,
) -> Plan {
    // The receivers' bounding sphere (centre of their box).
    let sphere = {
        let b = receivers.iter().fold(Aabb::EMPTY, |mut b, p| {
            b.grow(*p);
            b
        });
        let c = b.center();
        (
            c,
            receivers.iter().map(|p| p.distance(c)).fold(0.0, f32::max),
        )
    };
    let single = |spec: Option<PassSpec>| spec.map_or(Plan::Unshadowed, Plan::Single);
    // A light outside the receivers' bounding sphere that sees it within
    // `widest` (at most SPOT_CUBE_ANGLE): one perspective map aimed at the
    // receivers (every caster that can shadow them lies in that cone, and
    // its texels are spent on what the camera sees).
    let aimed = |position: Vec3, widest: f32| -> Option<Plan> {
        let (to, d) = (sphere.0 - position, (sphere.0 - position).length());
        if !d.is_nan() && d > sphere.1 * 1.05 {
            let half = (sphere.1 / d).asin();
            if half <= widest {
                let tan_half = half.tan() * (1.0 + 4.0 / size as f32);
                return Some(single(perspective_pass(
                    position,
                    to / d,
                    tan_half,
                    size,
                    bounds,
                    receivers,
                    fit,
                )));
            }
        }
        None
    };
    let cube = |position: Vec3| -> Plan {
        if let Some(plan) = aimed(position, SPOT_CUBE_ANGLE) {
            return plan;
        }
        // A little over 90°: the major-axis face choice stays at least two
        // texels inside the face, so filter taps do too.
        let tan_half = 1.0 + 4.0 / size as f32;
        let faces: [Option<PassSpec>; 6] = std::array::from_fn(|f| {
            perspective_pass(
                position,
                CUBE_DIRECTIONS[f],
                tan_half,
                size,
                bounds,
                receivers,
                fit,
            )
        });
        if faces.iter().all(Option::is_none) {
            Plan::Unshadowed
        } else {
            Plan::Cube {
                position,
                faces: Box::new(faces),
            }
        }
    };
    match light.kind {
        LightKind::Directional { direction } if direction != Vec3::ZERO => {
            single(orthographic_pass(direction, size, bounds, receivers, fit))
        }
        LightKind::Directional { .. } => Plan::Unshadowed,
        LightKind::Point { position } => cube(position),
        LightKind::Spot {
            position,
            direction,
            cone_angle,
            ..
        } => {
            if direction == Vec3::ZERO || cone_angle <= 0.0 || receivers.is_empty() {
                Plan::Unshadowed
            } else if cone_angle > SPOT_CUBE_ANGLE {
                cube(position)
            } else if let Some(plan) = aim_spots.then(|| aimed(position, cone_angle)).flatten() {
                plan
            } else {
                // A texel of margin around the cone's edge.
                let tan_half = cone_angle.tan() * (1.0 + 4.0 / size as f32);
                single(perspective_pass(
                    position, direction, tan_half, size, bounds, receivers, fit,
                ))
            }
        }
    }
}

/// The clip matrices of every depth pass [`ShadowMaps::build_fitted`](super::ShadowMaps::build_fitted)
/// renders for `lights` with maps of `map_size` texels (resolved: not
/// [`AUTO_MAP_SIZE`](super::AUTO_MAP_SIZE)) fitted to `bounds` as `view` sees them. A caster
/// that meets none of their volumes (a culler's frustum test, e.g.
/// `scene::cull::FrustumCuller`) draws on no map, and can be left out of
/// the casters without changing a texel.
pub fn pass_frusta(
    lights: &[Light],
    map_size: u32,
    view: Option<&Mat4>,
    bounds: &Aabb,
) -> Vec<Mat4> {
    plan(lights, map_size.max(MIN_MAP_SIZE), view, bounds)
        .into_iter()
        .flat_map(|p| {
            p.all()
                .into_iter()
                .map(|spec| spec.clip_from_world)
                .collect::<Vec<_>>()
        })
        .collect()
}
