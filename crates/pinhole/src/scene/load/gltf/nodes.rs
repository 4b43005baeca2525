//! The glTF node graph into a pinhole [`Scene`]: the default scene's (or
//! scene 0's) trees walked root first, each node's local transform, its
//! mesh instanced (shared when reused), its points and lines, camera and
//! light, with the triangle and node limits.
//!
//! Consumes the parsed document; produces the [`GltfScene`] the entry
//! points return.

use glam::{Mat4, Quat, Vec3};

use super::{GltfScene, Loader, MAX_NODES, MAX_NODE_DEPTH};
use crate::error::{Error, Result};
use crate::scene::load::MAX_TRIANGLES;
use crate::scene::{NodeId, Scene};

impl Loader {
    /// Walks the default scene (or scene 0) into a pinhole scene.
    pub(super) fn build(mut self, doc: &gltf::Document) -> Result<GltfScene> {
        let mut scene = Scene::default();
        if doc.nodes().len() > MAX_NODES {
            return Err(Error::Limits(format!(
                "{}: {} nodes exceed the limit of {MAX_NODES}",
                self.path.display(),
                doc.nodes().len()
            )));
        }
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                return Err(self.parse("the file has no scene to render"));
            }
        };
        let mut cameras = Vec::new();
        let mut visited = vec![false; doc.nodes().len()];
        let mut triangles = 0usize;
        let mut primitives = 0usize;
        let mut stack: Vec<(gltf::Node, NodeId, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Scene::ROOT, 1))
            .collect();
        while let Some((node, parent, depth)) = stack.pop() {
            if depth > MAX_NODE_DEPTH {
                return Err(Error::Limits(format!(
                    "{}: node {} is {depth} levels deep, beyond the limit of {MAX_NODE_DEPTH}",
                    self.path.display(),
                    node.index()
                )));
            }
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(self.parse(format!(
                    "node {} has two parents or is its own ancestor (the nodes must form trees)",
                    node.index()
                )));
            }
            let local = self.local_transform(&node)?;
            let name = node
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("node {}", node.index()));
            let id = scene.add_node(parent, &name, local);
            if let Some(mesh) = node.mesh() {
                if let Some((m, materials)) = self.mesh(&mesh)? {
                    triangles = triangles.saturating_add(m.triangle_count());
                    if triangles > MAX_TRIANGLES {
                        return Err(Error::Limits(format!(
                            "{}: the scene's {triangles}+ triangles (counting instances) exceed the limit of {MAX_TRIANGLES}",
                            self.path.display()
                        )));
                    }
                    let label = mesh.name().map(str::to_string).unwrap_or(name.clone());
                    scene.add_instance(id, &label, m, materials);
                }
                let label = mesh.name().map(str::to_string).unwrap_or(name.clone());
                for (m, color, emissive) in self
                    .primitive_sets
                    .get(&mesh.index())
                    .cloned()
                    .unwrap_or_default()
                {
                    primitives = primitives.saturating_add(m.count());
                    if primitives > MAX_TRIANGLES {
                        return Err(Error::Limits(format!(
                            "{}: the scene's {primitives}+ points and segments (counting instances) exceed the limit of {MAX_TRIANGLES}",
                            self.path.display()
                        )));
                    }
                    scene.add_primitives(id, &label, m, color, emissive);
                }
            }
            if node.skin().is_some() {
                self.warn(
                    "skins are not supported: skinned meshes are drawn in their bind pose".into(),
                );
            }
            let world = scene.world_from_node(id);
            if let Some(cam) = node.camera() {
                let label = cam.name().map(str::to_string).unwrap_or(name.clone());
                cameras.push((label, cam, world));
            }
            if let Some(light) = node.light() {
                let l = self.light(&light, world)?;
                scene.lights.push(l);
            }
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, id, depth + 1)));
        }
        if scene.objects.is_empty() && scene.primitives.is_empty() {
            return Err(self.parse("no triangles, lines or points in the file's scene"));
        }
        if doc.animations().next().is_some() {
            self.warn("animations are not supported: the scene is shown at rest".into());
        }
        let bounds = scene.bounds();
        let cameras = cameras
            .into_iter()
            .map(|(label, cam, world)| {
                let c = self.camera(&cam, world, &bounds)?;
                Ok((label, c))
            })
            .collect::<Result<Vec<_>>>()?;
        for w in self.path_warnings.take() {
            self.warn(w);
        }
        Ok(GltfScene {
            scene,
            cameras,
            warnings: self.warnings,
        })
    }

    pub(super) fn local_transform(&self, node: &gltf::Node) -> Result<Mat4> {
        let m = match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => Mat4::from_cols_array_2d(&matrix),
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                let q = Quat::from_array(rotation);
                let len = q.length();
                if !(len.is_finite() && len > 1e-6) {
                    return Err(self.parse(format!(
                        "node {}: rotation {rotation:?} is not a unit quaternion",
                        node.index()
                    )));
                }
                let q = q / len;
                Mat4::from_scale_rotation_translation(
                    Vec3::from_array(scale),
                    q,
                    Vec3::from_array(translation),
                )
            }
        };
        if !m.is_finite() {
            return Err(self.parse(format!(
                "node {}: transform has a non-finite entry",
                node.index()
            )));
        }
        Ok(m)
    }
}
