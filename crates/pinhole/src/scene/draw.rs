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
    /// Background colour, linear.
    pub background: Vec3,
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

impl DrawList {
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
            ..DrawList::default()
        };
        let with_tangents = objects
            .iter()
            .any(|&oi| !scene.objects[oi].mesh.tangents.is_empty());
        for &oi in objects {
            let o = &scene.objects[oi];
            let mesh = &*o.mesh;
            let m = o.world_from_object;
            // Normals go through the inverse transpose; a singular transform
            // (a zero scale) has none, and its geometry is flat anyway.
            let nm = Mat3::from_mat4(m).inverse().transpose();
            let nm = if nm.is_finite() { nm } else { Mat3::IDENTITY };
            // A mirroring transform (negative determinant: a reflection, a
            // negative scale) reverses the winding; swap two corners so
            // front faces stay counter-clockwise.
            let mirrored = Mat3::from_mat4(m).determinant() < 0.0;
            let linear = Mat3::from_mat4(m);
            let w_sign = if mirrored { -1.0 } else { 1.0 };
            let mat_base = d.materials.len() as u32;
            d.materials.extend(o.materials.iter().cloned());
            let mat_count = o.materials.len().max(1) as u32;
            let single_material = mesh.material_ids.iter().all(|&id| id == 0);
            let base = d.positions.len() as u32;
            let first_triangle = d.triangles.len();
            let mut remap: HashMap<(u32, u32), u32> = HashMap::new();
            let push_vertex = |d: &mut DrawList, v: u32, mat: u32| -> u32 {
                let vi = v as usize;
                d.positions.push(m.transform_point3(mesh.positions[vi]));
                d.normals
                    .push((nm * mesh.normals[vi]).try_normalize().unwrap_or(Vec3::Z));
                d.uvs.push(mesh.uvs.get(vi).copied().unwrap_or(Vec2::ZERO));
                if with_tangents {
                    let t = mesh.tangents.get(vi).map_or(Vec4::ZERO, |t| {
                        (linear * t.truncate())
                            .try_normalize()
                            .map_or(Vec4::ZERO, |x| x.extend(t.w * w_sign))
                    });
                    d.tangents.push(t);
                }
                d.vertex_material.push(mat);
                d.positions.len() as u32 - 1
            };
            if single_material {
                for v in 0..mesh.positions.len() as u32 {
                    push_vertex(&mut d, v, mat_base);
                }
            }
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let local = mesh.material_ids.get(t).copied().unwrap_or(0);
                let mat = mat_base + local.min(mat_count - 1);
                let idx = if single_material {
                    tri.map(|v| base + v)
                } else {
                    tri.map(|v| {
                        *remap
                            .entry((v, mat))
                            .or_insert_with(|| push_vertex(&mut d, v, mat))
                    })
                };
                let idx = if mirrored {
                    [idx[0], idx[2], idx[1]]
                } else {
                    idx
                };
                d.triangles.push(idx);
                d.triangle_material.push(mat);
                d.triangle_object.push(oi as u32);
            }
            d.object_spans.push(ObjectSpan {
                triangles: first_triangle..d.triangles.len(),
                vertices: base as usize..d.positions.len(),
                mesh: Arc::clone(&o.mesh),
                flat: linear.determinant() == 0.0 || !linear.is_finite(),
            });
        }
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
