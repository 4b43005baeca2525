//! Points and lines in the scene: sets of one-pixel points and line
//! segments (glTF's POINTS, LINES, LINE_LOOP and LINE_STRIP primitives),
//! hung on scene-graph nodes like mesh objects, and their flattened
//! world-space form for the renderers.
//!
//! Produced by the glTF loader (`scene::load::gltf`) and by code calling
//! [`Scene::add_primitives`]; flattened by [`PrimitiveList::from_scene`]
//! into [`super::DrawList::primitives`]; drawn by `raster::lines::overlay`
//! after the triangles (the ray tracer's image gets them composited the
//! same way: they have no area, so no ray can hit them).
//!
//! Points and lines are unlit, as in every glTF viewer: a vertex's colour
//! is `color · vertex colour + emissive` (the material's base colour
//! factor, `COLOR_0` where the file has it, the emissive factor times its
//! strength); alpha is ignored (they are drawn opaque).

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::{NodeId, Scene};
use crate::geometry::Aabb;

/// What a [`PrimitiveMesh`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PrimitiveKind {
    /// Each index is a point, drawn as one pixel.
    Points,
    /// Each pair of indices is a segment, drawn one pixel wide.
    Lines,
}

/// The geometry of a set of points or line segments in object space,
/// shared by every instance.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveMesh {
    /// Points or segments.
    pub kind: PrimitiveKind,
    /// Object-space positions.
    pub positions: Vec<Vec3>,
    /// Linear RGB per position, or empty (white).
    pub colors: Vec<Vec3>,
    /// For [`PrimitiveKind::Points`], the points (indices into
    /// `positions`); for [`PrimitiveKind::Lines`], the segments, two
    /// indices each (so an even count). Strips and loops are expanded
    /// into segments by [`strip_segments`].
    pub indices: Vec<u32>,
}

impl PrimitiveMesh {
    /// The number of points or segments.
    pub fn count(&self) -> usize {
        match self.kind {
            PrimitiveKind::Points => self.indices.len(),
            PrimitiveKind::Lines => self.indices.len() / 2,
        }
    }

    /// Checks the indices, the counts and that every position and colour is
    /// finite; `what` names the set in the message.
    pub fn validate(&self, what: &str) -> crate::Result<()> {
        let n = self.positions.len();
        if let Some(bad) = self.indices.iter().find(|&&i| i as usize >= n) {
            return Err(crate::Error::invalid(format!(
                "{what}: index {bad} out of range: the primitive has {n} vertices"
            )));
        }
        if self.kind == PrimitiveKind::Lines && !self.indices.len().is_multiple_of(2) {
            return Err(crate::Error::invalid(format!(
                "{what}: {} line indices is not a whole number of segments",
                self.indices.len()
            )));
        }
        if !self.colors.is_empty() && self.colors.len() != n {
            return Err(crate::Error::invalid(format!(
                "{what}: {} colours for {n} positions",
                self.colors.len()
            )));
        }
        if !self.positions.iter().all(|p| p.is_finite())
            || !self.colors.iter().all(|c| c.is_finite())
        {
            return Err(crate::Error::invalid(format!(
                "{what}: a position or colour is not finite"
            )));
        }
        Ok(())
    }

    /// The object-space box around the positions the indices use.
    pub fn bounds(&self) -> Aabb {
        self.indices.iter().fold(Aabb::EMPTY, |b, &i| {
            let p = self.positions[i as usize];
            b.union(&Aabb { min: p, max: p })
        })
    }
}

/// A set of points or segments placed in the world: the points-and-lines
/// twin of [`super::Object`].
#[derive(Clone, Debug)]
pub struct Primitives {
    /// A name for messages.
    pub name: String,
    /// The geometry, shared between instances.
    pub mesh: Arc<PrimitiveMesh>,
    /// The unlit colour (linear), multiplied by the vertex colours.
    pub color: Vec3,
    /// Added to the colour (glTF emissive factor × strength).
    pub emissive: Vec3,
    /// The node the set hangs from.
    pub node: NodeId,
    /// `world_from_object`: the world transform of `node`, kept current by
    /// [`Scene::set_local`] and [`Scene::update_transforms`].
    pub world_from_object: Mat4,
}

/// Segments of a line strip (`closed` false) or loop (`closed` true), two
/// indices per segment: `v0 v1, v1 v2, …`, and `v_last v0` for a loop of
/// at least two vertices (glTF LINE_STRIP and LINE_LOOP).
pub fn strip_segments(indices: &[u32], closed: bool) -> Vec<u32> {
    let mut out: Vec<u32> = indices.windows(2).flat_map(|w| [w[0], w[1]]).collect();
    if closed && indices.len() > 2 {
        out.extend([indices[indices.len() - 1], indices[0]]);
    }
    out
}

impl Scene {
    /// Hangs a set of points or segments on `node`; returns its index in
    /// [`Scene::primitives`].
    ///
    /// # Panics
    /// If `node` is not a node of this scene (a programming error).
    pub fn add_primitives(
        &mut self,
        node: NodeId,
        name: &str,
        mesh: Arc<PrimitiveMesh>,
        color: Vec3,
        emissive: Vec3,
    ) -> usize {
        assert!(node < self.nodes.len(), "add_primitives: no node {node}");
        self.primitives.push(Primitives {
            name: name.to_string(),
            mesh,
            color,
            emissive,
            node,
            world_from_object: self.world_from_node(node),
        });
        self.primitives.len() - 1
    }

    /// The number of line segments in the scene (counting instances).
    pub fn line_count(&self) -> usize {
        self.primitive_count(PrimitiveKind::Lines)
    }

    /// The number of points in the scene (counting instances).
    pub fn point_count(&self) -> usize {
        self.primitive_count(PrimitiveKind::Points)
    }

    fn primitive_count(&self, kind: PrimitiveKind) -> usize {
        self.primitives
            .iter()
            .filter(|p| p.mesh.kind == kind)
            .map(|p| p.mesh.count())
            .sum()
    }

    /// The world-space box around every point and segment.
    pub fn primitive_bounds(&self) -> Aabb {
        self.primitives.iter().fold(Aabb::EMPTY, |b, p| {
            b.union(&p.mesh.bounds().transformed(&p.world_from_object))
        })
    }

    /// Recomputes the primitives' `world_from_object` from the graph.
    pub(crate) fn update_primitive_transforms(&mut self) {
        for i in 0..self.primitives.len() {
            self.primitives[i].world_from_object = self.world_from_node(self.primitives[i].node);
        }
    }
}

/// Points and segments flattened into world space, in the order of
/// [`Scene::primitives`] (the order they are drawn in).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PrimitiveList {
    /// World positions.
    pub positions: Vec<Vec3>,
    /// The final unlit colour of each position (linear).
    pub colors: Vec<Vec3>,
    /// Segments (pairs of indices into `positions`).
    pub lines: Vec<[u32; 2]>,
    /// For each segment, its set (index into [`Scene::primitives`]) and its
    /// index within the set.
    pub line_source: Vec<[u32; 2]>,
    /// Points (indices into `positions`).
    pub points: Vec<u32>,
    /// For each point, its set and its index within the set.
    pub point_source: Vec<[u32; 2]>,
    /// The `instance_id` of set 0 (`frame::AuxBuffers`): the sets follow the
    /// objects, spheres and planes, so this is their total count.
    pub first_instance: u32,
}

impl PrimitiveList {
    /// Flattens every set of the scene (points by `world_from_object`).
    pub fn from_scene(scene: &Scene) -> PrimitiveList {
        let mut out = PrimitiveList {
            first_instance: (scene.objects.len() + scene.spheres.len() + scene.planes.len()) as u32,
            ..PrimitiveList::default()
        };
        for (si, p) in scene.primitives.iter().enumerate() {
            let m = p.world_from_object;
            let mesh = &*p.mesh;
            let base = out.positions.len() as u32;
            out.positions
                .extend(mesh.positions.iter().map(|&q| m.transform_point3(q)));
            out.colors.extend((0..mesh.positions.len()).map(|i| {
                let v = mesh.colors.get(i).copied().unwrap_or(Vec3::ONE);
                p.color * v + p.emissive
            }));
            let si = si as u32;
            match mesh.kind {
                PrimitiveKind::Lines => {
                    for (k, s) in mesh.indices.chunks_exact(2).enumerate() {
                        out.lines.push([base + s[0], base + s[1]]);
                        out.line_source.push([si, k as u32]);
                    }
                }
                PrimitiveKind::Points => {
                    for (k, &i) in mesh.indices.iter().enumerate() {
                        out.points.push(base + i);
                        out.point_source.push([si, k as u32]);
                    }
                }
            }
        }
        out
    }

    /// The `(instance_id, triangle_id)` of segment `k`, or of point
    /// `k − lines.len()` when `k` is past the segments (the numbering of
    /// `raster::lines::overlay`' id buffer): the set's instance and the
    /// segment's or point's index within the set.
    pub fn resolve(&self, k: u32) -> (i32, i32) {
        let k = k as usize;
        let [set, index] = if k < self.line_source.len() {
            self.line_source[k]
        } else {
            self.point_source[k - self.line_source.len()]
        };
        ((self.first_instance + set) as i32, index as i32)
    }

    /// True when there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty() && self.points.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_loops_become_segments() {
        assert_eq!(strip_segments(&[0, 1, 2, 3], false), vec![0, 1, 1, 2, 2, 3]);
        assert_eq!(
            strip_segments(&[0, 1, 2, 3], true),
            vec![0, 1, 1, 2, 2, 3, 3, 0]
        );
        // A two-vertex loop is one segment (closing it would draw it twice).
        assert_eq!(strip_segments(&[4, 5], true), vec![4, 5]);
        assert!(strip_segments(&[4], true).is_empty());
        assert!(strip_segments(&[], false).is_empty());
    }

    #[test]
    fn primitives_follow_their_node_and_flatten_in_world_space() {
        let mut s = Scene::default();
        let n = s.add_node(Scene::ROOT, "n", Mat4::from_translation(Vec3::X));
        let mesh = Arc::new(PrimitiveMesh {
            kind: PrimitiveKind::Lines,
            positions: vec![Vec3::ZERO, Vec3::Y, Vec3::Z],
            colors: vec![Vec3::ONE, Vec3::X, Vec3::Y],
            indices: strip_segments(&[0, 1, 2], true),
        });
        mesh.validate("test").unwrap();
        s.add_primitives(n, "l", mesh.clone(), Vec3::splat(0.5), Vec3::Z * 0.25);
        s.add_primitives(
            n,
            "p",
            Arc::new(PrimitiveMesh {
                kind: PrimitiveKind::Points,
                indices: vec![2],
                ..(*mesh).clone()
            }),
            Vec3::ONE,
            Vec3::ZERO,
        );
        assert_eq!((s.line_count(), s.point_count()), (3, 1));
        s.set_local(n, Mat4::from_translation(Vec3::Y * 2.0));
        let d = PrimitiveList::from_scene(&s);
        assert_eq!(d.positions[1], Vec3::new(0.0, 3.0, 0.0));
        assert_eq!(d.lines, vec![[0, 1], [1, 2], [2, 0]]);
        assert_eq!(d.line_source[2], [0, 2]);
        assert_eq!(d.points, vec![5]);
        assert_eq!(d.point_source, vec![[1, 0]]);
        assert_eq!(d.colors[1], Vec3::new(0.5, 0.0, 0.25));
        assert_eq!(d.positions[5], Vec3::new(0.0, 2.0, 1.0));
        assert_eq!(s.primitive_bounds().max, Vec3::new(0.0, 3.0, 1.0));
        assert!(s.bounds().max.y >= 3.0);
    }

    #[test]
    fn grafted_primitives_move_with_their_nodes() {
        let mut model = Scene::default();
        let n = model.add_node(Scene::ROOT, "n", Mat4::from_translation(Vec3::Y));
        let mesh = Arc::new(PrimitiveMesh {
            kind: PrimitiveKind::Points,
            positions: vec![Vec3::X],
            colors: Vec::new(),
            indices: vec![0],
        });
        model.add_primitives(Scene::ROOT, "on root", mesh.clone(), Vec3::ONE, Vec3::ZERO);
        model.add_primitives(n, "on n", mesh, Vec3::ONE, Vec3::ZERO);
        let mut s = Scene::default();
        let at = s.add_node(Scene::ROOT, "at", Mat4::from_translation(Vec3::Z * 5.0));
        s.graft(model.clone(), at).unwrap();
        s.graft(model, at).unwrap();
        let d = PrimitiveList::from_scene(&s);
        assert_eq!(d.positions.len(), 4);
        assert_eq!(d.positions[0], Vec3::new(1.0, 0.0, 5.0));
        assert_eq!(d.positions[1], Vec3::new(1.0, 1.0, 5.0));
        assert_eq!(d.positions[3], Vec3::new(1.0, 1.0, 5.0));
        assert!(s.primitives.iter().all(|p| p.node < s.nodes.len()));
        s.set_local(at, Mat4::IDENTITY);
        assert_eq!(
            PrimitiveList::from_scene(&s).positions[3],
            Vec3::new(1.0, 1.0, 0.0)
        );
    }

    #[test]
    fn validation_catches_bad_indices_and_odd_segments() {
        let mut m = PrimitiveMesh {
            kind: PrimitiveKind::Lines,
            positions: vec![Vec3::ZERO; 2],
            colors: Vec::new(),
            indices: vec![0, 2],
        };
        assert!(m.validate("x").unwrap_err().to_string().contains("index 2"));
        m.indices = vec![0, 1, 1];
        assert!(m.validate("x").is_err());
        m.indices = vec![0, 1];
        assert!(m.validate("x").is_ok());
        m.positions[0].x = f32::NAN;
        assert!(m.validate("x").is_err());
    }
}
