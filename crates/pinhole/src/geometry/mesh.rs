//! Triangle meshes in object coordinates (the notes' ORC).
//!
//! Produced by the loaders (`scene::load`) and by `geometry::procedural`;
//! consumed by the scene, which places them in the world, and by the
//! renderers through the flattened draw list.

use glam::{Vec2, Vec3, Vec4};

use super::bounds::Aabb;
use crate::error::{Error, Result};

/// An indexed triangle mesh. Front faces are counter-clockwise.
///
/// Every per-vertex array has either one entry per position or none at all
/// (`normals` is always filled once a mesh is validated).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions in object coordinates.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position, or empty.
    pub uvs: Vec<Vec2>,
    /// Vertex indices of each triangle, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle index into the owning object's materials, or empty for
    /// material 0 everywhere.
    pub material_ids: Vec<u32>,
    /// Tangents for normal mapping, one per position, or empty: `xyz` the
    /// unit direction of increasing `u`, perpendicular to the normal, `w =
    /// ±1` the bitangent's sign, `B = w · (N × T)` (see
    /// `geometry::tangent`).
    pub tangents: Vec<Vec4>,
}

impl Mesh {
    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The box around all positions.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter())
    }

    /// True when the mesh bounds solids and faces out of them: every edge,
    /// with vertices at equal positions taken as one (seams duplicate
    /// vertices), is shared by exactly two triangles that run it in
    /// opposite directions, and each connected piece encloses a positive
    /// volume (counter-clockwise seen from outside). From any point outside
    /// such a mesh, the first surface along a ray is a front face, so a
    /// depth-only pass from there may cull its back faces and see the same
    /// depths. False for open meshes (a floor), degenerate triangles,
    /// non-manifold edges, inconsistent or inward winding, and a hollow
    /// solid's inner shell (conservative: such meshes are drawn from both
    /// sides).
    pub fn is_closed_outward(&self) -> bool {
        use rayon::prelude::*;
        let n = self.positions.len();
        if self.triangles.is_empty()
            || n >= 1 << 31
            || self.triangles.len() > u32::MAX as usize / 3
            || self.triangles.iter().flatten().any(|&i| i as usize >= n)
            || self.positions.iter().any(|p| !p.is_finite())
        {
            return false;
        }
        // Weld: each vertex to the first of those at its position (+0.0
        // for −0.0, so the two zeros weld).
        let mut order: Vec<u128> = self
            .positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let p = *p + Vec3::ZERO;
                let key = (p.x.to_bits() as u128) << 64
                    | (p.y.to_bits() as u128) << 32
                    | p.z.to_bits() as u128;
                key << 32 | i as u128
            })
            .collect();
        order.par_sort_unstable();
        let mut weld = vec![0u32; n];
        let mut first = order[0];
        for &v in &order {
            if v >> 32 != first >> 32 {
                first = v;
            }
            weld[v as u32 as usize] = first as u32;
        }
        // Each edge once per direction it is run in, as (lower vertex,
        // higher vertex, direction, triangle): a closed, consistently wound
        // surface has each undirected edge exactly twice, once each way.
        let mut welded = Vec::with_capacity(self.triangles.len());
        for t in &self.triangles {
            let w = t.map(|i| weld[i as usize]);
            if w[0] == w[1] || w[1] == w[2] || w[2] == w[0] {
                return false;
            }
            welded.push(w);
        }
        // Bucketed by lower vertex (a counting sort), each bucket holding
        // (higher vertex, direction, triangle): a few per vertex to sort.
        let mut start = vec![0u32; n + 1];
        for w in &welded {
            for k in 0..3 {
                start[w[k].min(w[(k + 1) % 3]) as usize + 1] += 1;
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut edges = vec![0u64; welded.len() * 3];
        for (ti, w) in welded.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (w[k], w[(k + 1) % 3]);
                let slot = &mut fill[a.min(b) as usize];
                edges[*slot as usize] =
                    (a.max(b) as u64) << 33 | ((a > b) as u64) << 32 | ti as u64;
                *slot += 1;
            }
        }
        // Pieces: triangles joined across their shared edges (union-find;
        // pieces that only touch at a vertex stay apart).
        let mut parent: Vec<u32> = (0..welded.len() as u32).collect();
        fn root(parent: &mut [u32], mut i: u32) -> u32 {
            while parent[i as usize] != i {
                let up = parent[parent[i as usize] as usize];
                parent[i as usize] = up;
                i = up;
            }
            i
        }
        for i in 0..n {
            let bucket = &mut edges[start[i] as usize..start[i + 1] as usize];
            bucket.sort_unstable();
            let bucket = &*bucket;
            // Both directions of each edge, and no third use of it.
            if !bucket.len().is_multiple_of(2) {
                return false;
            }
            for (k, e) in bucket.chunks_exact(2).enumerate() {
                let (edge, dir) = (|x: u64| x >> 33, |x: u64| (x >> 32) & 1);
                let third = bucket
                    .get(2 * k + 2)
                    .is_some_and(|&next| edge(next) == edge(e[0]));
                if edge(e[0]) != edge(e[1]) || dir(e[0]) != 0 || dir(e[1]) != 1 || third {
                    return false;
                }
                let (a, b) = (
                    root(&mut parent, e[0] as u32),
                    root(&mut parent, e[1] as u32),
                );
                parent[a.max(b) as usize] = a.min(b);
            }
        }
        // The volume each piece encloses (divergence theorem, in f64),
        // keyed by its root triangle.
        let mut volume = vec![0.0f64; welded.len()];
        for (ti, t) in self.triangles.iter().enumerate() {
            let r = root(&mut parent, ti as u32) as usize;
            let [a, b, c] = t.map(|i| self.positions[i as usize].as_dvec3());
            volume[r] += a.dot(b.cross(c));
        }
        (0..welded.len()).all(|ti| parent[ti] != ti as u32 || volume[ti] > 0.0)
    }

    /// Replaces the normals by area-weighted averages of the face normals of
    /// the triangles around each vertex (smooth shading for meshes without
    /// normals). A vertex no triangle uses, or only degenerate ones, gets +z.
    pub fn compute_smooth_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            // The cross product's length is twice the area: area weighting for free.
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
            .collect();
    }

    /// Checks the invariants the renderers rely on: indices in range, finite
    /// coordinates, per-vertex arrays of the right length. Fills in normals
    /// when absent. `what` names the mesh in error messages.
    pub fn validate(&mut self, what: &str) -> Result<()> {
        let n = self.positions.len();
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::invalid(format!(
                "{what}: vertex {i} has a non-finite coordinate {:?}",
                self.positions[i]
            )));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(Error::invalid(format!(
                    "{what}: triangle {t} uses vertex index {i}, but there are only {n} vertices"
                )));
            }
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return Err(Error::invalid(format!(
                "{what}: {} texture coordinates for {n} vertices",
                self.uvs.len()
            )));
        }
        if !self.tangents.is_empty() && self.tangents.len() != n {
            return Err(Error::invalid(format!(
                "{what}: {} tangents for {n} vertices",
                self.tangents.len()
            )));
        }
        if let Some(i) = self
            .tangents
            .iter()
            .position(|t| !t.is_finite() || t.truncate().length_squared() == 0.0)
        {
            return Err(Error::invalid(format!(
                "{what}: tangent {i} {:?} is zero or not finite",
                self.tangents[i]
            )));
        }
        if !self.material_ids.is_empty() && self.material_ids.len() != self.triangles.len() {
            return Err(Error::invalid(format!(
                "{what}: {} material ids for {} triangles",
                self.material_ids.len(),
                self.triangles.len()
            )));
        }
        if self.normals.len() != n {
            self.compute_smooth_normals();
        } else if self.normals.iter().any(|v| v.try_normalize().is_none()) {
            // A file's zero or NaN normals (tools write them for unused or
            // degenerate vertices) are replaced by smooth ones; the rest kept.
            let given = std::mem::take(&mut self.normals);
            self.compute_smooth_normals();
            for (smooth, g) in self.normals.iter_mut().zip(given) {
                if let Some(g) = g.try_normalize() {
                    *smooth = g;
                }
            }
        } else {
            for v in &mut self.normals {
                *v = v.normalize();
            }
        }
        // Tangents: perpendicular to the (final) normals, unit, w = ±1.
        for (t, &n) in self.tangents.iter_mut().zip(&self.normals) {
            let w = if t.w < 0.0 { -1.0 } else { 1.0 };
            let x = t.truncate();
            *t = super::tangent::orthonormal(n, x, n.cross(x) * w);
        }
        Ok(())
    }

    /// Fills `tangents` from the normals and texture coordinates
    /// ([`super::tangent::generate`]); call after the normals are final.
    pub fn compute_tangents(&mut self) {
        self.tangents =
            super::tangent::generate(&self.positions, &self.normals, &self.uvs, &self.triangles);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::procedural::{cone, cube, cylinder, plane, torus, uv_sphere};

    /// `a` and `b` as one mesh, `b` moved by `offset`.
    fn union(a: &Mesh, b: &Mesh, offset: Vec3) -> Mesh {
        let mut m = a.clone();
        let base = m.positions.len() as u32;
        m.positions.extend(b.positions.iter().map(|p| *p + offset));
        m.normals.extend(&b.normals);
        m.uvs.extend(&b.uvs);
        m.triangles
            .extend(b.triangles.iter().map(|t| t.map(|i| i + base)));
        m
    }

    fn reversed(m: &Mesh) -> Mesh {
        let mut r = m.clone();
        for t in &mut r.triangles {
            t.swap(1, 2);
        }
        r
    }

    #[test]
    fn closed_outward_meshes_are_told_from_the_rest() {
        // The procedural solids are closed and wound outwards (their seams
        // and poles duplicate vertices at equal positions).
        let solids = [
            cube(2.0).unwrap(),
            uv_sphere(1.0, 24, 12).unwrap(),
            torus(1.0, 0.3, 24, 12).unwrap(),
            cylinder(0.5, 2.0, 24).unwrap(),
            cone(0.5, 2.0, 24).unwrap(),
        ];
        for (k, m) in solids.iter().enumerate() {
            assert!(m.is_closed_outward(), "solid {k}");
            assert!(!reversed(m).is_closed_outward(), "solid {k} wound inwards");
        }
        let c = &solids[0];
        // Two solids side by side are closed; one of them inside out is not.
        assert!(union(c, &solids[1], Vec3::X * 5.0).is_closed_outward());
        assert!(!union(c, &reversed(&solids[1]), Vec3::X * 5.0).is_closed_outward());
        // Nor when the inside-out one touches the other at a corner: pieces
        // are joined by edges, not vertices.
        let mut unit = c.clone();
        for p in &mut unit.positions {
            *p *= 0.5;
        }
        assert!(union(c, &unit, Vec3::splat(1.5)).is_closed_outward());
        assert!(!union(c, &reversed(&unit), Vec3::splat(1.5)).is_closed_outward());
        // A hollow box (its inner wall faces the cavity) is left open:
        // conservative.
        let mut small = c.clone();
        for p in &mut small.positions {
            *p *= 0.5;
        }
        assert!(!union(c, &reversed(&small), Vec3::ZERO).is_closed_outward());
        // Open, holed, doubled, degenerate, not finite.
        assert!(!plane(2.0, 2.0, 1).unwrap().is_closed_outward());
        let mut holed = c.clone();
        holed.triangles.pop();
        assert!(!holed.is_closed_outward());
        let mut doubled = c.clone();
        doubled.triangles.push(c.triangles[0]);
        assert!(!doubled.is_closed_outward());
        let mut degenerate = c.clone();
        let t = c.triangles[0];
        degenerate.triangles.push([t[0], t[0], t[1]]);
        assert!(!degenerate.is_closed_outward());
        let mut nan = c.clone();
        nan.positions[0].x = f32::NAN;
        assert!(!nan.is_closed_outward());
        assert!(!Mesh::default().is_closed_outward());
        let no_positions = Mesh {
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        assert!(!no_positions.is_closed_outward());
    }
}
