//! The per-light layout of a shadow: nothing, one map, a cube of six
//! faces or cascades ([`PerLight`]), the same for the passes planned
//! ([`Plan`]) and the maps rendered ([`LightMap`]), and the cube faces'
//! directions and choice.
//!
//! Made by the planning (`plan`), turned from passes into maps by
//! [`super::ShadowMaps`]' build, and read by its lookups.

use glam::{Vec3, Vec4};

use super::depth_map::DepthMap;
use super::frusta::PassSpec;

/// What one light's shadow is made of: the passes planned for it
/// ([`Plan`]) or the maps they rendered ([`LightMap`]).
#[derive(Clone, Debug)]
pub(super) enum PerLight<T> {
    /// Nothing: the light casts no shadow (nothing in its view).
    Unshadowed,
    /// One (directional or narrow spot, or a distant point light's aimed
    /// map).
    Single(T),
    /// Six faces +x, −x, +y, −y, +z, −z around `position`; `None` for a
    /// face that sees no part of the scene.
    Cube {
        position: Vec3,
        faces: Box<[Option<T>; 6]>,
    },
    /// Cascades ([`cascade_slices`](super::cascade::cascade_slices)): `maps[k]` for the points whose view
    /// depth `depth · (p, 1)` is at most `splits[k]` (and beyond the one
    /// before); the last for the rest. `None` for a slice with no
    /// receivers.
    Cascades {
        depth: Vec4,
        splits: Vec<f32>,
        maps: Vec<Option<T>>,
    },
}

/// A light's maps.
pub(super) type LightMap = PerLight<DepthMap>;
/// The passes planned for one light.
pub(super) type Plan = PerLight<PassSpec>;

impl<T> PerLight<T> {
    /// Every map (or pass) of the light.
    pub(super) fn all(&self) -> Vec<&T> {
        match self {
            PerLight::Unshadowed => Vec::new(),
            PerLight::Single(m) => vec![m],
            PerLight::Cube { faces, .. } => faces.iter().flatten().collect(),
            PerLight::Cascades { maps, .. } => maps.iter().flatten().collect(),
        }
    }

    /// Takes every map (or pass) out of the light.
    pub(super) fn into_all(self) -> Vec<T> {
        match self {
            PerLight::Unshadowed => Vec::new(),
            PerLight::Single(m) => vec![m],
            PerLight::Cube { faces, .. } => faces.into_iter().flatten().collect(),
            PerLight::Cascades { maps, .. } => maps.into_iter().flatten().collect(),
        }
    }

    /// The same layout with each map (or pass) `f` of it, in order.
    pub(super) fn map<U>(self, mut f: impl FnMut(T) -> U) -> PerLight<U> {
        match self {
            PerLight::Unshadowed => PerLight::Unshadowed,
            PerLight::Single(m) => PerLight::Single(f(m)),
            PerLight::Cube { position, faces } => PerLight::Cube {
                position,
                faces: Box::new((*faces).map(|m| m.map(&mut f))),
            },
            PerLight::Cascades {
                depth,
                splits,
                maps,
            } => PerLight::Cascades {
                depth,
                splits,
                maps: maps.into_iter().map(|m| m.map(&mut f)).collect(),
            },
        }
    }
}

/// The six cube faces' directions, in [`LightMap::Cube`] order.
pub(super) const CUBE_DIRECTIONS: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// The face of a cube map that `v` (from the light) points into.
#[inline]
pub(super) fn cube_face(v: Vec3) -> usize {
    let a = v.abs();
    if a.x >= a.y && a.x >= a.z {
        if v.x > 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if v.y > 0.0 {
            2
        } else {
            3
        }
    } else if v.z > 0.0 {
        4
    } else {
        5
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_faces_cover_every_direction_by_major_axis() {
        assert_eq!(cube_face(Vec3::new(2.0, 1.0, -1.0)), 0);
        assert_eq!(cube_face(Vec3::new(-2.0, 1.0, -1.0)), 1);
        assert_eq!(cube_face(Vec3::new(0.1, 1.0, -0.5)), 2);
        assert_eq!(cube_face(Vec3::new(0.1, -1.0, -0.5)), 3);
        assert_eq!(cube_face(Vec3::new(0.1, 0.2, 0.5)), 4);
        assert_eq!(cube_face(Vec3::new(0.1, 0.2, -0.5)), 5);
    }
}
