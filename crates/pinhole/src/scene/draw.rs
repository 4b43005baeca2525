//! The draw list: a scene flattened into world-space arrays, the form both
//! renderers consume.
//!
//! Produced from a [`Scene`] once per frame (or once for a static scene);
//! consumed by the rasterizer's vertex stage and shading pass. Flattening
//! applies each object's modelling transform (points by `M`, normals by the
//! inverse transpose) and splits vertices that triangles of different
//! materials share, so that the three vertices of every triangle carry that
//! triangle's material (Gouraud shading lights vertices, and a vertex lit
//! with two materials would need two colours).

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use rayon::prelude::*;

use super::{Light, Material, Scene};
use crate::geometry::Mesh;

/// World-space geometry ready to render.
#[derive(Clone, Debug, Default)]
pub struct DrawList {
    /// World positions.
    pub positions: Vec<Vec3>,
    /// Unit world normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position (zero where a mesh had none).
    pub uvs: Vec<Vec2>,
    /// World tangents for normal mapping (`geometry::tangent`), one per
    /// position when some object's mesh has tangents (zero where a mesh had
    /// none), else empty. Tangents are directions on the surface: they go
    /// through the linear part of `world_from_object` (not the normals'
    /// inverse transpose), renormalised, and a mirroring transform negates
    /// `w`, since the normal and tangent turn with it but the bitangent
    /// `w·(N × T)` would not.
    pub tangents: Vec<Vec4>,
    /// The material of each vertex (index into `materials`).
    pub vertex_material: Vec<u32>,
    /// Triangles, counter-clockwise from the front.
    pub triangles: Vec<[u32; 3]>,
    /// The material of each triangle.
    pub triangle_material: Vec<u32>,
    /// The object each triangle came from (index into `Scene::objects`).
    pub triangle_object: Vec<u32>,
    /// All materials.
    pub materials: Vec<Material>,
    /// The scene's lights.
    pub lights: Vec<Light>,
    /// `I_a`.
    pub ambient: Vec3,
    /// Background colour, linear (where there is no environment).
    pub background: Vec3,
    /// The scene's environment.
    pub environment: Option<std::sync::Arc<super::environment::Environment>>,
    /// Triangles before this index come from meshes; from it on they are
    /// the rasterizer's stand-ins for analytic spheres and planes, which
    /// the ray tracer intersects exactly instead.
    pub mesh_triangles: usize,
    /// Points and lines, flattened (all of them: they are not culled).
    pub primitives: super::primitives::PrimitiveList,
    /// The triangles and vertices each mesh object flattened into, with
    /// its mesh (a shadow map's depth pass culls the back faces of closed
    /// meshes: `raster::shadow`).
    pub object_spans: Vec<ObjectSpan>,
}

/// The part of a [`DrawList`] one mesh object flattened into.
#[derive(Clone, Debug)]
pub struct ObjectSpan {
    /// Its triangles, an index range of [`DrawList::triangles`].
    pub triangles: Range<usize>,
    /// Its vertices, an index range of [`DrawList::positions`].
    pub vertices: Range<usize>,
    /// The mesh it was flattened from. The triangles keep its winding (a
    /// mirroring transform is undone), so a closed mesh wound outwards
    /// ([`Mesh::is_closed_outward`]) stays so in the world.
    pub mesh: Arc<Mesh>,
    /// True when the object's transform is singular (flattening it).
    pub flat: bool,
}

/// The linear maps of an object's transform: for normals (the inverse
/// transpose; a singular transform, whose geometry is flat anyway, has
/// none and uses the identity), and for tangents, with the sign a mirroring
/// transform gives their `w`.
fn object_maps(m: &Mat4) -> (Mat3, Mat3, f32, bool) {
    let linear = Mat3::from_mat4(*m);
    let nm = linear.inverse().transpose();
    let nm = if nm.is_finite() { nm } else { Mat3::IDENTITY };
    // A mirroring transform (negative determinant: a reflection, a
    // negative scale) reverses the winding; two corners are swapped so
    // front faces stay counter-clockwise.
    let mirrored = linear.determinant() < 0.0;
    (nm, linear, if mirrored { -1.0 } else { 1.0 }, mirrored)
}

/// A vertex of `mesh` in the world: position, unit normal, uv and (with
/// `with_tangents`) tangent.
#[inline]
fn world_vertex(
    mesh: &Mesh,
    vi: usize,
    m: &Mat4,
    (nm, linear, w_sign, _): &(Mat3, Mat3, f32, bool),
    with_tangents: bool,
) -> (Vec3, Vec3, Vec2, Vec4) {
    let t = if with_tangents {
        mesh.tangents.get(vi).map_or(Vec4::ZERO, |t| {
            (*linear * t.truncate())
                .try_normalize()
                .map_or(Vec4::ZERO, |x| x.extend(t.w * w_sign))
        })
    } else {
        Vec4::ZERO
    };
    (
        m.transform_point3(mesh.positions[vi]),
        (*nm * mesh.normals[vi]).try_normalize().unwrap_or(Vec3::Z),
        mesh.uvs.get(vi).copied().unwrap_or(Vec2::ZERO),
        t,
    )
}

/// One object's ranges of the draw list's per-vertex and per-triangle
/// arrays.
struct Out<'a> {
    positions: &'a mut [Vec3],
    normals: &'a mut [Vec3],
    uvs: &'a mut [Vec2],
    /// Empty without tangents.
    tangents: &'a mut [Vec4],
    vertex_material: &'a mut [u32],
    triangles: &'a mut [[u32; 3]],
    triangle_material: &'a mut [u32],
    triangle_object: &'a mut [u32],
}

impl<'a> Out<'a> {
    /// The first `nv` vertices and `nt` triangles, and the rest.
    fn split(self, nv: usize, nt: usize) -> (Out<'a>, Out<'a>) {
        let (p0, p1) = self.positions.split_at_mut(nv);
        let (n0, n1) = self.normals.split_at_mut(nv);
        let (u0, u1) = self.uvs.split_at_mut(nv);
        let (t0, t1) = self.tangents.split_at_mut(nv.min(self.tangents.len()));
        let (m0, m1) = self.vertex_material.split_at_mut(nv);
        let (r0, r1) = self.triangles.split_at_mut(nt);
        let (q0, q1) = self.triangle_material.split_at_mut(nt);
        let (o0, o1) = self.triangle_object.split_at_mut(nt);
        (
            Out {
                positions: p0,
                normals: n0,
                uvs: u0,
                tangents: t0,
                vertex_material: m0,
                triangles: r0,
                triangle_material: q0,
                triangle_object: o0,
            },
            Out {
                positions: p1,
                normals: n1,
                uvs: u1,
                tangents: t1,
                vertex_material: m1,
                triangles: r1,
                triangle_material: q1,
                triangle_object: o1,
            },
        )
    }

    /// Copies a separately flattened object in, its vertex indices moved up
    /// by `vbase` and its materials by `mbase`.
    fn copy_from(self, p: &DrawList, vbase: u32, mbase: u32) {
        self.positions.copy_from_slice(&p.positions);
        self.normals.copy_from_slice(&p.normals);
        self.uvs.copy_from_slice(&p.uvs);
        if !self.tangents.is_empty() {
            self.tangents.copy_from_slice(&p.tangents);
        }
        for (o, &m) in self.vertex_material.iter_mut().zip(&p.vertex_material) {
            *o = m + mbase;
        }
        for (o, t) in self.triangles.iter_mut().zip(&p.triangles) {
            *o = t.map(|v| v + vbase);
        }
        for (o, &m) in self.triangle_material.iter_mut().zip(&p.triangle_material) {
            *o = m + mbase;
        }
        self.triangle_object.copy_from_slice(&p.triangle_object);
    }
}

/// Vertices (or triangles) per parallel task within one object.
const FLATTEN_CHUNK: usize = 16 * 1024;

/// Flattens object `oi`, whose mesh has one material (every vertex is
/// kept, in order), into `out`: its vertices are `vbase..`, its material
/// `mbase`.
fn flatten_one_material(o: &super::Object, oi: u32, vbase: u32, mbase: u32, out: Out<'_>) {
    use rayon::prelude::*;
    let mesh = &*o.mesh;
    let m = o.world_from_object;
    let maps = object_maps(&m);
    let with_tangents = !out.tangents.is_empty();
    out.positions
        .par_chunks_mut(FLATTEN_CHUNK)
        .zip(out.normals.par_chunks_mut(FLATTEN_CHUNK))
        .zip(out.uvs.par_chunks_mut(FLATTEN_CHUNK))
        .enumerate()
        .for_each(|(c, ((p, n), u))| {
            let first = c * FLATTEN_CHUNK;
            for k in 0..p.len() {
                let (wp, wn, wu, _) = world_vertex(mesh, first + k, &m, &maps, false);
                (p[k], n[k], u[k]) = (wp, wn, wu);
            }
        });
    if with_tangents {
        out.tangents
            .par_chunks_mut(FLATTEN_CHUNK)
            .enumerate()
            .for_each(|(c, t)| {
                for (k, t) in t.iter_mut().enumerate() {
                    *t = world_vertex(mesh, c * FLATTEN_CHUNK + k, &m, &maps, true).3;
                }
            });
    }
    out.vertex_material.fill(mbase);
    let mirrored = maps.3;
    out.triangles
        .par_chunks_mut(FLATTEN_CHUNK)
        .zip(mesh.triangles.par_chunks(FLATTEN_CHUNK))
        .for_each(|(o, t)| {
            for (o, t) in o.iter_mut().zip(t) {
                let idx = t.map(|v| vbase + v);
                *o = if mirrored {
                    [idx[0], idx[2], idx[1]]
                } else {
                    idx
                };
            }
        });
    out.triangle_material.fill(mbase);
    out.triangle_object.fill(oi);
}

/// Flattens object `oi`, whose mesh has several materials, on its own:
/// its vertices are split by material (a vertex shared by triangles of
/// two materials is emitted once per material, in the order triangles
/// first use it), indices and materials from 0.
fn flatten_split(o: &super::Object, oi: u32, with_tangents: bool) -> DrawList {
    let mesh = &*o.mesh;
    let m = o.world_from_object;
    let maps = object_maps(&m);
    let mat_count = o.materials.len().max(1) as u32;
    let mut d = DrawList::default();
    let mut remap: HashMap<(u32, u32), u32> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let local = mesh.material_ids.get(t).copied().unwrap_or(0);
        let mat = local.min(mat_count - 1);
        let idx = tri.map(|v| {
            *remap.entry((v, mat)).or_insert_with(|| {
                let (p, n, u, tg) = world_vertex(mesh, v as usize, &m, &maps, with_tangents);
                d.positions.push(p);
                d.normals.push(n);
                d.uvs.push(u);
                if with_tangents {
                    d.tangents.push(tg);
                }
                d.vertex_material.push(mat);
                d.positions.len() as u32 - 1
            })
        });
        d.triangles.push(if maps.3 {
            [idx[0], idx[2], idx[1]]
        } else {
            idx
        });
        d.triangle_material.push(mat);
        d.triangle_object.push(oi);
    }
    d
}

impl DrawList {
    /// What a ray leaving the scene in direction `d` sees: the
    /// environment's radiance, else the background colour.
    #[inline]
    pub fn sky(&self, d: Vec3) -> Vec3 {
        self.environment
            .as_ref()
            .map_or(self.background, |e| e.radiance(d))
    }

    /// The environment's diffuse light reflected by lit material `m` at
    /// unit normal `n` (`Environment::diffuse`); zero without an
    /// environment and for materials that are not lit.
    #[inline]
    pub fn environment_diffuse(&self, m: &Material, n: Vec3) -> Vec3 {
        match &self.environment {
            Some(e) if m.lighting == super::Lighting::Lit => e.diffuse(m.diffuse, n),
            _ => Vec3::ZERO,
        }
    }

    /// The index of each object's first triangle in the draw list, by object
    /// (objects without triangles get the next one's start).
    pub(crate) fn first_triangles(&self) -> Vec<u32> {
        let mut first: Vec<u32> = Vec::new();
        for (t, &o) in self.triangle_object[..self.mesh_triangles]
            .iter()
            .enumerate()
        {
            while first.len() <= o as usize {
                first.push(t as u32);
            }
        }
        first
    }

    /// Flattens a scene.
    pub fn from_scene(scene: &Scene) -> DrawList {
        let objects: Vec<usize> = (0..scene.objects.len()).collect();
        let spheres: Vec<usize> = (0..scene.spheres.len()).collect();
        Self::from_objects(scene, &objects, &spheres)
    }

    /// Flattens only the given objects and analytic spheres (ascending
    /// indices, e.g. those view frustum culling kept: `scene::cull`), and
    /// every infinite plane. `triangle_object` keeps the original indices
    /// (spheres and planes after the objects, as in
    /// [`DrawList::from_scene`]), and the vertices of the kept objects are
    /// computed exactly as there, so a render of the kept part equals a
    /// render of the whole where nothing culled is seen.
    pub fn from_objects(scene: &Scene, objects: &[usize], spheres: &[usize]) -> DrawList {
        let mut d = DrawList {
            lights: scene.lights.clone(),
            ambient: scene.ambient,
            background: scene.background,
            environment: scene.environment.clone(),
            ..DrawList::default()
        };
        let with_tangents = objects
            .iter()
            .any(|&oi| !scene.objects[oi].mesh.tangents.is_empty());
        // Where each object goes: one-material meshes are flattened in
        // parallel straight into their ranges of the arrays (across objects,
        // and within a large one); meshes whose vertices split by material
        // are flattened on their own first (their vertex count is known only
        // then) and copied in.
        let mut spans = Vec::with_capacity(objects.len());
        let mut split: Vec<Option<DrawList>> = Vec::with_capacity(objects.len());
        let (mut vertices, mut triangles) = (0usize, 0usize);
        for &oi in objects {
            let o = &scene.objects[oi];
            let mesh = &*o.mesh;
            let part = (!mesh.material_ids.iter().all(|&id| id == 0))
                .then(|| flatten_split(o, oi as u32, with_tangents));
            let (nv, nt) = part
                .as_ref()
                .map_or((mesh.positions.len(), mesh.triangles.len()), |p| {
                    (p.positions.len(), p.triangles.len())
                });
            let linear = Mat3::from_mat4(o.world_from_object);
            spans.push(ObjectSpan {
                triangles: triangles..triangles + nt,
                vertices: vertices..vertices + nv,
                mesh: Arc::clone(&o.mesh),
                flat: linear.determinant() == 0.0 || !linear.is_finite(),
            });
            split.push(part);
            (vertices, triangles) = (vertices + nv, triangles + nt);
        }
        let mut material_base = Vec::with_capacity(objects.len());
        for &oi in objects {
            material_base.push(d.materials.len() as u32);
            d.materials
                .extend(scene.objects[oi].materials.iter().cloned());
        }
        d.positions = vec![Vec3::ZERO; vertices];
        d.normals = vec![Vec3::ZERO; vertices];
        d.uvs = vec![Vec2::ZERO; vertices];
        d.tangents = vec![Vec4::ZERO; if with_tangents { vertices } else { 0 }];
        d.vertex_material = vec![0; vertices];
        d.triangles = vec![[0; 3]; triangles];
        d.triangle_material = vec![0; triangles];
        d.triangle_object = vec![0; triangles];
        // Each object's disjoint ranges of the arrays, in object order.
        let mut outs = Vec::with_capacity(objects.len());
        {
            let mut rest = Out {
                positions: &mut d.positions,
                normals: &mut d.normals,
                uvs: &mut d.uvs,
                tangents: &mut d.tangents,
                vertex_material: &mut d.vertex_material,
                triangles: &mut d.triangles,
                triangle_material: &mut d.triangle_material,
                triangle_object: &mut d.triangle_object,
            };
            for span in &spans {
                let (head, tail) = rest.split(span.vertices.len(), span.triangles.len());
                outs.push(head);
                rest = tail;
            }
        }
        outs.into_par_iter()
            .zip(split.into_par_iter())
            .enumerate()
            .for_each(|(k, (out, part))| {
                let oi = objects[k];
                let o = &scene.objects[oi];
                let (vbase, mbase) = (spans[k].vertices.start as u32, material_base[k]);
                match part {
                    Some(p) => out.copy_from(&p, vbase, mbase),
                    None => flatten_one_material(o, oi as u32, vbase, mbase, out),
                }
            });
        d.object_spans = spans;
        d.mesh_triangles = d.triangles.len();
        d.tessellate_analytic(scene, spheres);
        if with_tangents {
            d.tangents.resize(d.positions.len(), Vec4::ZERO);
        }
        if d.materials.is_empty() {
            d.materials.push(Material::default());
        }
        d.primitives = super::primitives::PrimitiveList::from_scene(scene);
        d
    }

    /// Appends a triangle mesh standing in for each sphere and plane (the
    /// rasterizer has only triangles). Spheres: 96 × 48 quads. Planes: a
    /// square of side 2000 × the scene's radius (at least 2000 units),
    /// centred under the scene, far larger than any framing's far plane.
    fn tessellate_analytic(&mut self, scene: &Scene, spheres: &[usize]) {
        use crate::geometry::procedural::{plane, uv_sphere};
        if spheres.is_empty() && scene.planes.is_empty() {
            // Nothing to add; the scene's bounds (every mesh vertex) are
            // only needed to size the planes.
            return;
        }
        let (center, radius) = scene.bounds().bounding_sphere();
        let (center, radius) = if radius.is_finite() {
            (center, radius)
        } else {
            (Vec3::ZERO, 1.0)
        };
        let add = |d: &mut DrawList,
                   mesh: crate::geometry::Mesh,
                   m: Mat4,
                   mat: &Material,
                   object: u32| {
            let base = d.positions.len() as u32;
            let mi = d.materials.len() as u32;
            d.materials.push(mat.clone());
            let nm = Mat3::from_mat4(m).inverse().transpose();
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                d.positions.push(m.transform_point3(*p));
                d.normals.push((nm * *n).try_normalize().unwrap_or(Vec3::Z));
                d.vertex_material.push(mi);
            }
            d.uvs.extend(mesh.uvs.iter().copied());
            d.uvs.resize(d.positions.len(), Vec2::ZERO);
            for t in &mesh.triangles {
                d.triangles.push(t.map(|v| base + v));
                d.triangle_material.push(mi);
                d.triangle_object.push(object);
            }
        };
        let first_sphere = scene.objects.len() as u32;
        for &si in spheres {
            let s = &scene.spheres[si];
            if let Ok(mesh) = uv_sphere(s.radius, 96, 48) {
                add(
                    self,
                    mesh,
                    Mat4::from_translation(s.center),
                    &s.material,
                    first_sphere + si as u32,
                );
            }
        }
        let mut object = first_sphere + scene.spheres.len() as u32;
        let side = (2000.0 * radius).max(2000.0);
        for p in &scene.planes {
            let Some(n) = p.normal.try_normalize() else {
                continue;
            };
            // The plane's point nearest the scene's centre, and a frame on it.
            let origin = center - n * (center - p.point).dot(n);
            let rotation = glam::Quat::from_rotation_arc(Vec3::Y, n);
            if let Ok(mut mesh) = plane(side, side, 8) {
                let m = Mat4::from_rotation_translation(rotation, origin);
                // The analytic plane's own texture coordinates (its tangent
                // frame, in world units), so both renderers texture it alike.
                mesh.uvs = mesh
                    .positions
                    .iter()
                    .map(|&q| p.uv_at(m.transform_point3(q)))
                    .collect();
                add(self, mesh, m, &p.material, object);
            }
            object += 1;
        }
    }
}
