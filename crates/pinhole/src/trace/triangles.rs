//! Triangle sets for the ray tracer: an indexed mesh borrowing its vertex
//! and index arrays, and a flat "soup" with the three vertices of each
//! triangle stored together (one cache line per triangle test, no index
//! lookup).
//!
//! Produced from world positions and index triples (a mesh's, or the
//! `scene::DrawList`'s); consumed by the acceleration structures of
//! `trace::accel` through the [`Primitives`] trait, with the watertight
//! ray–triangle test of `trace::intersect`.

use glam::Vec3;

use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::trace::accel::{closer, Primitives};
use crate::trace::intersect::{PreparedRay, WatertightRay};
use crate::trace::{Hit, Ray};

/// An indexed triangle mesh in world space, borrowed: positions and
/// counter-clockwise index triples (as in [`DrawList`](crate::scene::DrawList)). Intersected with
/// the watertight test, so rays through shared edges never slip through.
#[derive(Clone, Copy, Debug)]
pub struct TriangleMesh<'a> {
    positions: &'a [Vec3],
    triangles: &'a [[u32; 3]],
}

impl<'a> TriangleMesh<'a> {
    /// A mesh over `positions` and `triangles`. Fails with
    /// [`Error::InvalidParameter`] when an index is out of range, or with
    /// [`Error::Limits`] beyond `u32::MAX` triangles (hits name triangles
    /// by `u32`).
    pub fn new(positions: &'a [Vec3], triangles: &'a [[u32; 3]]) -> Result<Self> {
        if u32::try_from(triangles.len()).is_err() {
            return Err(Error::Limits(format!(
                "{} triangles: the ray tracer indexes at most {}",
                triangles.len(),
                u32::MAX
            )));
        }
        if let Some((i, t)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= positions.len()))
        {
            return Err(Error::invalid(format!(
                "triangle {i} has vertex index {:?} beyond the {} positions",
                t,
                positions.len()
            )));
        }
        Ok(TriangleMesh {
            positions,
            triangles,
        })
    }

    /// The three vertices of triangle `i`.
    #[inline(always)]
    pub fn vertices(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The flat copy with contiguous vertices (the faster layout to trace).
    pub fn to_soup(&self) -> TriangleSoup {
        TriangleSoup {
            vertices: (0..self.triangles.len())
                .map(|i| self.vertices(i))
                .collect(),
        }
    }
}

/// Triangles stored as three world-space vertices each, contiguously
/// (36 bytes a triangle): the layout a leaf test reads fastest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleSoup {
    /// The triangles' vertices, counter-clockwise from the front.
    pub vertices: Vec<[Vec3; 3]>,
}

impl TriangleSoup {
    /// A soup from vertex triples. Hits name triangles by `u32`, so more
    /// than `u32::MAX` triangles is refused with [`Error::Limits`].
    pub fn new(vertices: Vec<[Vec3; 3]>) -> Result<Self> {
        if u32::try_from(vertices.len()).is_err() {
            return Err(Error::Limits(format!(
                "{} triangles: the ray tracer indexes at most {}",
                vertices.len(),
                u32::MAX
            )));
        }
        Ok(TriangleSoup { vertices })
    }

    /// The soup of an indexed mesh (indices validated as in
    /// [`TriangleMesh::new`]).
    pub fn from_indexed(positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self> {
        Ok(TriangleMesh::new(positions, triangles)?.to_soup())
    }
}

#[inline(always)]
fn bounds_of([a, b, c]: [Vec3; 3]) -> Aabb {
    Aabb {
        min: a.min(b).min(c),
        max: a.max(b).max(c),
    }
}

/// The leaf loop shared by both layouts: the watertight test with the
/// ray's precomputed shear, keeping the closest hit under the tie rule.
#[inline(always)]
fn leaf_closest(
    ids: &[u32],
    verts: impl Fn(usize) -> [Vec3; 3],
    wt: &WatertightRay,
    t_min: f32,
    t_max: f32,
    best: &mut Option<Hit>,
) {
    let mut t_max = best.map_or(t_max, |b| b.t);
    for &i in ids {
        let [a, b, c] = verts(i as usize);
        if let Some((t, u, v)) = wt.intersect(a, b, c, t_min, t_max) {
            let h = Hit {
                t,
                primitive: i,
                u,
                v,
            };
            if closer(&h, best) {
                *best = Some(h);
                t_max = t;
            }
        }
    }
}

macro_rules! triangle_primitives {
    ($ty:ty, $self:ident, $i:ident => $verts:expr) => {
        impl Primitives for $ty {
            #[inline]
            fn len(&self) -> usize {
                let $self = self;
                $self.len_impl()
            }

            #[inline]
            fn bounds(&self, i: usize) -> Aabb {
                let ($self, $i) = (self, i);
                bounds_of($verts)
            }

            #[inline]
            fn intersect(
                &self,
                i: usize,
                ray: &Ray,
                t_min: f32,
                t_max: f32,
            ) -> Option<(f32, f32, f32)> {
                let ($self, $i) = (self, i);
                let [a, b, c] = $verts;
                WatertightRay::new(ray).intersect(a, b, c, t_min, t_max)
            }

            #[inline]
            fn triangle(&self, i: usize) -> Option<[Vec3; 3]> {
                let ($self, $i) = (self, i);
                Some($verts)
            }

            #[inline]
            fn intersect_ids(
                &self,
                ids: &[u32],
                ray: &PreparedRay,
                t_min: f32,
                t_max: f32,
                best: &mut Option<Hit>,
            ) {
                let $self = self;
                leaf_closest(ids, |$i| $verts, &ray.watertight, t_min, t_max, best)
            }

            #[inline]
            fn occluded_ids(&self, ids: &[u32], ray: &PreparedRay, t_min: f32, t_max: f32) -> bool {
                let $self = self;
                ids.iter().any(|&i| {
                    let $i = i as usize;
                    let [a, b, c] = $verts;
                    ray.watertight.intersect(a, b, c, t_min, t_max).is_some()
                })
            }
        }
    };
}

impl TriangleMesh<'_> {
    #[inline(always)]
    fn len_impl(&self) -> usize {
        self.triangles.len()
    }
}

impl TriangleSoup {
    #[inline(always)]
    fn len_impl(&self) -> usize {
        self.vertices.len()
    }
}

triangle_primitives!(TriangleMesh<'_>, s, i => s.vertices(i));
triangle_primitives!(TriangleSoup, s, i => s.vertices[i]);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::accel::brute::BruteForce;

    #[test]
    fn mesh_validates_indices() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert!(TriangleMesh::new(&p, &[[0, 1, 2]]).is_ok());
        assert!(TriangleMesh::new(&p, &[[0, 1, 3]]).is_err());
        assert!(TriangleSoup::from_indexed(&p, &[[3, 1, 2]]).is_err());
    }

    #[test]
    fn mesh_and_soup_agree_and_leaf_path_equals_single_tests() {
        let m = crate::geometry::procedural::torus(1.0, 0.3, 24, 12).unwrap();
        let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
        let soup = mesh.to_soup();
        let ids: Vec<u32> = (0..mesh.len() as u32).collect();
        for k in 0..200 {
            let a = k as f32 * 0.37;
            let ray = Ray::new(
                Vec3::new(3.0 * a.cos(), 0.5 * (a * 1.3).sin(), 3.0 * a.sin()),
                Vec3::new(
                    -a.cos(),
                    0.1 * (a * 0.7).cos(),
                    -a.sin() + 0.2 * (a * 2.1).sin(),
                ),
            );
            let want = BruteForce::closest(&mesh, &ray, 0.0, f32::INFINITY);
            assert_eq!(want, BruteForce::closest(&soup, &ray, 0.0, f32::INFINITY));
            let pr = PreparedRay::new(&ray);
            let mut got = None;
            mesh.intersect_ids(&ids, &pr, 0.0, f32::INFINITY, &mut got);
            assert_eq!(want, got);
            let mut got = None;
            soup.intersect_ids(&ids, &pr, 0.0, f32::INFINITY, &mut got);
            assert_eq!(want, got);
            assert_eq!(
                want.is_some(),
                soup.occluded_ids(&ids, &pr, 0.0, f32::INFINITY)
            );
        }
    }
}
