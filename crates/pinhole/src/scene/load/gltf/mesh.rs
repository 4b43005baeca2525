//! glTF meshes: the triangle primitives of a mesh as one pinhole [`Mesh`]
//! with a material slot per primitive (positions, normals, texture
//! coordinates, tangents), POINTS and LINE* primitives as
//! `scene::primitives` sets, and the spec's strip and fan order
//! ([`triangulate`]).
//!
//! Reads accessors through `accessors.rs` and materials through
//! `material.rs`; consumed by the node walk (`nodes.rs`).

use std::collections::HashMap;
use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};
use gltf::mesh::Mode;

use super::{Loader, SharedMesh};
use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::load::MAX_TRIANGLES;
use crate::scene::primitives::strip_segments;
use crate::scene::{PrimitiveKind, PrimitiveMesh};

impl Loader {
    /// The pinhole mesh of a glTF mesh (all its triangle primitives, one
    /// material slot each), built once and shared by every node using it.
    pub(super) fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<Option<SharedMesh>> {
        if let Some(m) = self.meshes.get(&mesh.index()) {
            return Ok(m.clone());
        }
        let label = match mesh.name() {
            Some(n) => format!("mesh {} '{n}'", mesh.index()),
            None => format!("mesh {}", mesh.index()),
        };
        let mut out = Mesh::default();
        let mut materials = Vec::new();
        let mut slots: HashMap<Option<usize>, u32> = HashMap::new();
        let mut any_uvs = false;
        let mut uv_missing = false;
        // Per vertex: whether its tangent came from the file; and whether
        // the mesh needs tangents at all (a file gives them, or a material
        // has a normal map).
        let mut tangent_given: Vec<bool> = Vec::new();
        let mut want_tangents = false;
        for prim in mesh.primitives() {
            let what = format!("{label} primitive {}", prim.index());
            let mode = prim.mode();
            if matches!(
                mode,
                Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
            ) {
                // Drawn by the point and line rasterizers (scene::primitives).
                self.points_or_lines(mesh.index(), &prim, &what)?;
                continue;
            }
            if prim.morph_targets().next().is_some() {
                self.warn(format!("{what}: morph targets are ignored"));
            }
            let pos = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| self.parse(format!("{what}: no POSITION attribute")))?;
            let positions = self.read_floats(&pos, 3)?;
            let n = pos.count();
            let normals = match prim.get(&gltf::Semantic::Normals) {
                Some(a) => Some(self.check_count(&what, "NORMAL", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 3))
            .transpose()?;
            let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
                Some(a) => Some(self.check_count(&what, "TEXCOORD_0", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 2))
            .transpose()?;
            let tangents = match prim.get(&gltf::Semantic::Tangents) {
                Some(a) => Some(self.check_count(&what, "TANGENT", &a, n)?),
                None => None,
            }
            .map(|a| self.read_floats(&a, 4))
            .transpose()?;
            let indices = self.primitive_indices(&prim, n, &what)?;
            let tris = triangulate(mode, &indices);
            if tris.len() > MAX_TRIANGLES {
                return Err(Error::Limits(format!(
                    "{}: {what}: {} triangles exceed the limit of {MAX_TRIANGLES}",
                    self.path.display(),
                    tris.len()
                )));
            }
            if tris.is_empty() {
                continue;
            }
            let slot = match slots.get(&prim.material().index()) {
                Some(&s) => s,
                None => {
                    let s = materials.len() as u32;
                    materials.push(self.material(&prim.material())?);
                    slots.insert(prim.material().index(), s);
                    s
                }
            };
            let p = |i: u32| Vec3::from_slice(&positions[3 * i as usize..3 * i as usize + 3]);
            let uv = |i: u32| {
                uvs.as_ref().map(|u| {
                    let (s, t) = (u[2 * i as usize], u[2 * i as usize + 1]);
                    Vec2::new(s, 1.0 - t) // glTF's v runs down the image
                })
            };
            let tangent = |i: u32| {
                tangents.as_ref().map_or(Vec4::ZERO, |t| {
                    Vec4::from_slice(&t[4 * i as usize..4 * i as usize + 4])
                })
            };
            want_tangents |= tangents.is_some() || materials[slot as usize].normal_map.is_some();
            any_uvs |= uvs.is_some();
            uv_missing |= uvs.is_none();
            let base = out.positions.len();
            if base + 3 * tris.len() > u32::MAX as usize || base + n > u32::MAX as usize {
                return Err(Error::Limits(format!(
                    "{}: {label} has more than 2^32 vertices",
                    self.path.display()
                )));
            }
            match &normals {
                Some(nrm) => {
                    // Shared vertices, the file's normals.
                    for i in 0..n as u32 {
                        out.positions.push(p(i));
                        out.normals
                            .push(Vec3::from_slice(&nrm[3 * i as usize..3 * i as usize + 3]));
                        out.uvs.push(uv(i).unwrap_or(Vec2::ZERO));
                        out.tangents.push(tangent(i));
                        tangent_given.push(tangents.is_some());
                    }
                    let b = base as u32;
                    out.triangles.extend(tris.iter().map(|t| t.map(|i| i + b)));
                }
                None => {
                    // The spec asks for flat normals: three vertices per
                    // triangle, each with the face normal.
                    for t in &tris {
                        let [a, b, c] = t.map(p);
                        let fnrm = (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Z);
                        let v0 = out.positions.len() as u32;
                        for &i in t {
                            out.positions.push(p(i));
                            out.normals.push(fnrm);
                            out.uvs.push(uv(i).unwrap_or(Vec2::ZERO));
                            out.tangents.push(tangent(i));
                            tangent_given.push(tangents.is_some());
                        }
                        out.triangles.push([v0, v0 + 1, v0 + 2]);
                    }
                }
            }
            out.material_ids
                .extend(std::iter::repeat_n(slot, tris.len()));
        }
        if out.triangles.is_empty() {
            self.meshes.insert(mesh.index(), None);
            return Ok(None);
        }
        if !any_uvs {
            out.uvs.clear();
        } else if uv_missing {
            self.warn(format!(
                "{label}: some primitives lack TEXCOORD_0; they get (0, 0)"
            ));
        }
        if out.material_ids.iter().all(|&m| m == 0) {
            out.material_ids.clear();
        }
        let what = format!("{}: {label}", self.path.display());
        let given = std::mem::take(&mut out.tangents);
        let invalid = |e: Error| match e {
            Error::InvalidParameter(m) => self.parse(
                m.strip_prefix(&format!("{}: ", self.path.display()))
                    .unwrap_or(&m)
                    .to_string(),
            ),
            other => other,
        };
        out.validate(&what).map_err(invalid)?;
        if want_tangents {
            // The file's TANGENT where given (and usable), else generated
            // from the final normals and the uvs (`geometry::tangent`).
            out.compute_tangents();
            for ((t, g), from_file) in out.tangents.iter_mut().zip(given).zip(tangent_given) {
                if from_file && g.is_finite() && g.truncate().length_squared() > 0.0 {
                    *t = g;
                }
            }
            out.validate(&what).map_err(invalid)?;
        }
        let entry = Some((Arc::new(out), materials));
        self.meshes.insert(mesh.index(), entry.clone());
        Ok(entry)
    }

    /// Reads a POINTS, LINES, LINE_LOOP or LINE_STRIP primitive of mesh
    /// `mesh` into `primitive_sets`: positions, COLOR_0 where present,
    /// indices checked as for triangles; strips and loops expanded into
    /// segments. The colour is the material's base colour factor and its
    /// emissive factor (unlit; textures are not used).
    pub(super) fn points_or_lines(
        &mut self,
        mesh: usize,
        prim: &gltf::Primitive,
        what: &str,
    ) -> Result<()> {
        let mode = prim.mode();
        let pos = prim
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| self.parse(format!("{what}: no POSITION attribute")))?;
        let n = pos.count();
        if n > MAX_TRIANGLES {
            return Err(Error::Limits(format!(
                "{}: {what}: {n} vertices exceed the limit of {MAX_TRIANGLES}",
                self.path.display()
            )));
        }
        let positions: Vec<Vec3> = self
            .read_floats(&pos, 3)?
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect();
        let colors: Vec<Vec3> = match prim.get(&gltf::Semantic::Colors(0)) {
            Some(a) => {
                let a = self.check_count(what, "COLOR_0", &a, n)?;
                self.read_floats(&a, 3)?
                    .chunks_exact(3)
                    .map(Vec3::from_slice)
                    .collect()
            }
            None => Vec::new(),
        };
        let indices = self.primitive_indices(prim, n, what)?;
        let (kind, indices) = match mode {
            Mode::Points => (PrimitiveKind::Points, indices),
            Mode::Lines => {
                let whole = indices.len() & !1;
                (PrimitiveKind::Lines, indices[..whole].to_vec())
            }
            Mode::LineStrip => (PrimitiveKind::Lines, strip_segments(&indices, false)),
            _ => (PrimitiveKind::Lines, strip_segments(&indices, true)),
        };
        if indices.is_empty() {
            return Ok(());
        }
        let material = prim.material();
        let (color, emissive) = match material.index() {
            // glTF's default material: white.
            None => (Vec3::ONE, Vec3::ZERO),
            Some(_) => {
                let [r, g, b, _] = material.pbr_metallic_roughness().base_color_factor();
                let strength = material.emissive_strength().unwrap_or(1.0);
                if material
                    .pbr_metallic_roughness()
                    .base_color_texture()
                    .is_some()
                    || material.emissive_texture().is_some()
                {
                    self.warn(format!(
                        "{what}: points and lines use their material's colour factors, not its textures"
                    ));
                }
                (
                    Vec3::new(r, g, b),
                    Vec3::from_array(material.emissive_factor()) * strength,
                )
            }
        };
        let set = PrimitiveMesh {
            kind,
            positions,
            colors,
            indices,
        };
        let name = format!("{}: {what}", self.path.display());
        set.validate(&name).map_err(|e| match e {
            Error::InvalidParameter(m) => self.parse(
                m.strip_prefix(&format!("{name}: "))
                    .map_or(m.clone(), |rest| format!("{what}: {rest}")),
            ),
            other => other,
        })?;
        if !(color.is_finite() && emissive.is_finite()) {
            return Err(self.parse(format!("{what}: a non-finite material factor")));
        }
        self.primitive_sets
            .entry(mesh)
            .or_default()
            .push((Arc::new(set), color, emissive));
        Ok(())
    }

    pub(super) fn check_count<'d>(
        &self,
        what: &str,
        semantic: &str,
        acc: &gltf::Accessor<'d>,
        n: usize,
    ) -> Result<gltf::Accessor<'d>> {
        if acc.count() != n {
            return Err(self.parse(format!(
                "{what}: {semantic} has {} elements but POSITION has {n}",
                acc.count()
            )));
        }
        Ok(acc.clone())
    }
}

/// Triangles of a triangle-mode primitive, in the glTF spec's vertex
/// order (strips alternate winding, fans pivot on the first vertex).
/// Degenerate triangles (a repeated index, as strips use to restart) are
/// dropped.
pub fn triangulate(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    let tris: Vec<[u32; 3]> = match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [indices[i], indices[i + 1], indices[i + 2]]
                } else {
                    [indices[i + 1], indices[i], indices[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..indices.len().saturating_sub(1))
            .map(|i| [indices[i], indices[i + 1], indices[0]])
            .collect(),
        _ => Vec::new(),
    };
    tris.into_iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect()
}
