//! The builder: from the raw tables (`schema`) to a [`Scene`] — the named
//! meshes (a model file, loaded once however many nodes use it, or a
//! procedural shape), the tree of nodes with their transforms and
//! geometry (a mesh instance, a glTF file's grafted scene, an analytic
//! sphere or infinite plane), the top-level spheres and planes, then the
//! lights, cameras and `[render]` settings, into a [`SceneFile`].
//!
//! Materials, lights and cameras are built by the helpers in `material`,
//! `light` and `camera`; each error is a parse error at the value's span.

use std::collections::HashMap;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec3;
use toml::Spanned;

use super::camera::camera;
use super::render::{render_table, RenderTable};
use super::schema::{NodePlane, NodeSphere, RawFile, RawMesh, RawNode};
use super::transform::compose;
use super::{list, Ctx, SceneFile, MAX_TRIANGLES};
use crate::error::{Error, Result};
use crate::geometry::{procedural, Aabb, Mesh};
use crate::scene::{Material, NodeId, Plane, Scene, Sphere, Texture};

/// A mesh with the materials it came with (a model file's, or one default).
type Shared = (Arc<Mesh>, Vec<Material>);

/// What a geometry key gives: one mesh, or a glTF file's whole scene (its
/// node graph, lights and cameras), loaded once and grafted under every
/// node that instances it.
#[derive(Clone)]
pub(super) enum Geometry {
    Mesh(Shared),
    Model(Arc<crate::scene::load::LoadedScene>),
}

/// A node that instances a glTF file: where its cameras come from.
pub(super) struct ModelNode {
    pub(super) name: String,
    pub(super) node: NodeId,
    pub(super) model: Arc<crate::scene::load::LoadedScene>,
}

pub(super) struct Builder<'a> {
    pub(super) ctx: &'a Ctx<'a>,
    pub(super) scene: Scene,
    pub(super) materials: HashMap<String, Material>,
    pub(super) meshes: HashMap<String, Geometry>,
    pub(super) files: HashMap<PathBuf, Geometry>,
    pub(super) models: Vec<ModelNode>,
    pub(super) textures: HashMap<(PathBuf, bool), Arc<Texture>>,
    pub(super) warnings: Vec<String>,
    pub(super) triangles: usize,
}

/// The geometry keys a node or `[mesh.NAME]` may hold, at most one.
fn geometry_keys(m: &RawMesh) -> Vec<(&'static str, Range<usize>)> {
    let mut keys = Vec::new();
    let mut put = |name, span: Option<Range<usize>>| {
        if let Some(s) = span {
            keys.push((name, s));
        }
    };
    put("file", m.file.as_ref().map(Spanned::span));
    put("plane", m.plane.as_ref().map(Spanned::span));
    put("cube", m.cube.as_ref().map(Spanned::span));
    put("uv_sphere", m.uv_sphere.as_ref().map(Spanned::span));
    put("cylinder", m.cylinder.as_ref().map(Spanned::span));
    put("cone", m.cone.as_ref().map(Spanned::span));
    put("torus", m.torus.as_ref().map(Spanned::span));
    keys
}

impl<'a> Builder<'a> {
    pub(super) fn new(ctx: &'a Ctx<'a>) -> Self {
        Builder {
            ctx,
            scene: Scene::default(),
            materials: HashMap::new(),
            meshes: HashMap::new(),
            files: HashMap::new(),
            models: Vec::new(),
            textures: HashMap::new(),
            warnings: Vec::new(),
            triangles: 0,
        }
    }

    pub(super) fn build(mut self, raw: RawFile) -> Result<SceneFile> {
        let ctx = self.ctx;
        if let Some(a) = raw.ambient {
            self.scene.ambient = a.0;
        }
        if let Some(b) = raw.background {
            self.scene.background = b.0;
        }
        if let Some(f) = &raw.focus {
            self.scene.focus = Some(Aabb {
                min: f.min.0,
                max: f.max.0,
            });
        }
        // Materials first (sorted by name, so textures load in a fixed order).
        let mut names: Vec<_> = raw.material.keys().cloned().collect();
        names.sort();
        for name in names {
            let m = self.material(&name, &raw.material[&name])?;
            self.materials.insert(name, m);
        }
        let mut names: Vec<_> = raw.mesh.keys().cloned().collect();
        names.sort();
        for name in names {
            let m = &raw.mesh[&name];
            let keys = geometry_keys(m.get_ref());
            match keys.len() {
                0 => {
                    return Err(ctx.err(
                        m.span(),
                        format!(
                            "mesh '{name}' has no geometry: give one of file, plane, cube, uv_sphere, cylinder, cone, torus"
                        ),
                    ))
                }
                1 => {}
                _ => return Err(two_geometries(ctx, &keys)),
            }
            let shared = self.geometry(m.get_ref())?.expect("one geometry key");
            self.meshes.insert(name, shared);
        }
        for node in &raw.node {
            self.node(node, Scene::ROOT)?;
        }
        for s in &raw.sphere {
            let radius = s.radius.get_ref().0;
            if radius <= 0.0 {
                return Err(ctx.err(
                    s.radius.span(),
                    format!("sphere radius must be positive (got {radius})"),
                ));
            }
            self.scene.spheres.push(Sphere {
                name: s.name.clone().unwrap_or_else(|| "sphere".into()),
                center: s.center.0,
                radius,
                material: self.material_ref(s.material.as_ref())?,
            });
        }
        for p in &raw.plane {
            let normal = p.normal.get_ref().0.try_normalize().ok_or_else(|| {
                ctx.err(p.normal.span(), "plane normal must not be the zero vector")
            })?;
            self.scene.planes.push(Plane {
                name: p.name.clone().unwrap_or_else(|| "plane".into()),
                point: p.point.0,
                normal,
                material: self.material_ref(p.material.as_ref())?,
            });
        }
        for l in &raw.light {
            let light = self.light(l)?;
            self.scene.lights.push(light);
        }
        let cameras = raw
            .camera
            .iter()
            .enumerate()
            .map(|(i, c)| match &c.from {
                Some(from) => self.model_camera(c, from),
                None => camera(ctx, i, c),
            })
            .collect::<Result<Vec<_>>>()?;
        let active_camera = match &raw.active_camera {
            None => (!cameras.is_empty()).then_some(0),
            Some(name) => Some(
                cameras
                    .iter()
                    .position(|c| &c.name == name.get_ref())
                    .ok_or_else(|| {
                        ctx.err(
                            name.span(),
                            format!(
                                "no camera named '{}' (cameras: {})",
                                name.get_ref(),
                                list(cameras.iter().map(|c| c.name.as_str()))
                            ),
                        )
                    })?,
            ),
        };
        let render = match &raw.render {
            Some(r) => render_table(ctx, r)?,
            None => RenderTable {
                file: ctx.file.to_path_buf(),
                ..RenderTable::default()
            },
        };
        Ok(SceneFile {
            scene: self.scene,
            cameras,
            active_camera,
            render,
            path: ctx.file.to_path_buf(),
            warnings: self.warnings,
        })
    }

    /// The mesh of the one geometry key of `m`, or `None` when it has none.
    pub(super) fn geometry(&mut self, m: &RawMesh) -> Result<Option<Geometry>> {
        let ctx = self.ctx;
        let shape = |span: Range<usize>, what: &str, r: Result<Mesh>| -> Result<Geometry> {
            let mesh = r.map_err(|e| ctx.err(span, format!("{what}: {e}")))?;
            Ok(Geometry::Mesh((Arc::new(mesh), vec![Material::default()])))
        };
        let shared = if let Some(f) = &m.file {
            self.file(f)?
        } else if let Some(p) = &m.plane {
            let s = p.get_ref();
            shape(
                p.span(),
                "plane",
                procedural::plane(s.size_x.0, s.size_z.0, s.subdivisions),
            )?
        } else if let Some(c) = &m.cube {
            shape(c.span(), "cube", procedural::cube(c.get_ref().size.0))?
        } else if let Some(u) = &m.uv_sphere {
            let s = u.get_ref();
            shape(
                u.span(),
                "uv_sphere",
                procedural::uv_sphere(s.radius.0, s.segments, s.rings),
            )?
        } else if let Some(c) = &m.cylinder {
            let s = c.get_ref();
            shape(
                c.span(),
                "cylinder",
                procedural::cylinder(s.radius.0, s.height.0, s.segments),
            )?
        } else if let Some(c) = &m.cone {
            let s = c.get_ref();
            shape(
                c.span(),
                "cone",
                procedural::cone(s.radius.0, s.height.0, s.segments),
            )?
        } else if let Some(t) = &m.torus {
            let s = t.get_ref();
            shape(
                t.span(),
                "torus",
                procedural::torus(s.major.0, s.minor.0, s.segments, s.sides),
            )?
        } else {
            return Ok(None);
        };
        Ok(Some(shared))
    }

    /// A model file, loaded once however many nodes use it: a one-mesh
    /// format (OBJ, PLY, STL) as a mesh, a glTF file as a scene.
    fn file(&mut self, f: &Spanned<String>) -> Result<Geometry> {
        let path = self.ctx.path(f.get_ref());
        if let Some(s) = self.files.get(&path) {
            return Ok(s.clone());
        }
        let what = format!("mesh file '{}'", f.get_ref());
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !ext
            .as_deref()
            .is_some_and(|e| crate::scene::load::SCENE_EXTENSIONS.contains(&e))
        {
            let format = match &ext {
                Some(e) => format!("the model format '.{e}' is not supported"),
                None => "no extension tells the model format".to_string(),
            };
            return Err(self.ctx.err(
                f.span(),
                format!(
                    "{what}: {format} (supported: {})",
                    crate::scene::load::SCENE_EXTENSIONS.join(", ")
                ),
            ));
        }
        let failed = |e: Error| match e {
            Error::Io { path, source } => self.ctx.err(
                f.span(),
                format!("{what}: cannot read {}: {source}", path.display()),
            ),
            other => self.ctx.wrap(f.span(), &what, other),
        };
        let (geometry, warnings) = if matches!(ext.as_deref(), Some("gltf" | "glb")) {
            let mut loaded = crate::scene::load::load_scene(&path).map_err(failed)?;
            let warnings = std::mem::take(&mut loaded.warnings);
            (Geometry::Model(Arc::new(loaded)), warnings)
        } else {
            let model = crate::scene::load::load(&path).map_err(failed)?;
            if model.primitives.is_empty() {
                let shared = (Arc::new(model.mesh), model.materials);
                (Geometry::Mesh(shared), model.warnings)
            } else {
                // Points or lines too: the model as a one-node scene.
                let loaded = crate::scene::load::LoadedScene::from_model(&path, model);
                let warnings = loaded.warnings.clone();
                (Geometry::Model(Arc::new(loaded)), warnings)
            }
        };
        for w in warnings {
            self.warnings.push(format!("{}: {w}", path.display()));
        }
        self.files.insert(path, geometry.clone());
        Ok(geometry)
    }

    /// A node and its subtree: its transform, its one geometry (if any)
    /// under a new node of the graph, then its children.
    fn node(&mut self, raw: &RawNode, parent: NodeId) -> Result<()> {
        let ctx = self.ctx;
        let local = compose(ctx, &raw.transform)?;
        let inline = inline_mesh(raw);
        let keys = node_keys(ctx, raw, &inline)?;
        let geometry = self.node_geometry(raw, &inline, &keys)?;
        let name = raw.name.clone().unwrap_or_else(|| match keys.first() {
            Some((key, _)) => (*key).to_string(),
            None => "node".to_string(),
        });
        if let Some(l) = &raw.lights {
            if !matches!(geometry, Some((Geometry::Model(_), _))) {
                return Err(ctx.err(
                    l.span(),
                    "'lights' applies to a node whose geometry is a glTF file (.gltf, .glb)",
                ));
            }
        }
        let id = self.scene.add_node(parent, &name, local);
        if let Some((geometry, span)) = geometry {
            self.instance(raw, id, &name, geometry, span)?;
        } else if let Some(sp) = &raw.sphere {
            self.node_sphere(raw, id, &name, sp)?;
        } else if let Some(pl) = &raw.infinite_plane {
            self.node_plane(raw, id, &name, pl)?;
        } else if let Some(m) = &raw.material {
            return Err(ctx.err(
                m.span(),
                "material on a node without geometry (give mesh, file, a shape, sphere or infinite_plane)",
            ));
        }
        for child in &raw.children {
            self.node(child, id)?;
        }
        Ok(())
    }

    /// A node's mesh geometry with the span that gave it: the named
    /// `[mesh.NAME]`, else its inline geometry key; `None` for an analytic
    /// sphere or plane, or no geometry.
    fn node_geometry(
        &mut self,
        raw: &RawNode,
        inline: &RawMesh,
        keys: &[(&str, Range<usize>)],
    ) -> Result<Option<(Geometry, Range<usize>)>> {
        let ctx = self.ctx;
        let analytic = raw.sphere.is_some() || raw.infinite_plane.is_some();
        Ok(if analytic {
            None
        } else if let Some(name) = &raw.mesh {
            let shared = self.meshes.get(name.get_ref()).cloned().ok_or_else(|| {
                let mut known: Vec<_> = self.meshes.keys().map(String::as_str).collect();
                known.sort();
                ctx.err(
                    name.span(),
                    format!(
                        "no mesh named '{}' (meshes: {})",
                        name.get_ref(),
                        list(known.into_iter())
                    ),
                )
            })?;
            Some((shared, name.span()))
        } else {
            let span = keys.first().map(|k| k.1.clone());
            self.geometry(inline)?.zip(span)
        })
    }

    /// Puts a node's mesh (one instance) or glTF scene (grafted) under
    /// graph node `id`, with the node's material in place of the model's
    /// when it names one, counting its triangles against the file's limit.
    fn instance(
        &mut self,
        raw: &RawNode,
        id: NodeId,
        name: &str,
        geometry: Geometry,
        span: Range<usize>,
    ) -> Result<()> {
        let ctx = self.ctx;
        let material = match &raw.material {
            Some(m) => Some(self.material_ref(Some(m))?),
            None => None,
        };
        let triangles = match &geometry {
            Geometry::Mesh((mesh, _)) => mesh.triangle_count(),
            Geometry::Model(m) => m.scene.triangle_count(),
        };
        self.triangles += triangles;
        if self.triangles > MAX_TRIANGLES {
            return Err(ctx.err(
                span,
                format!(
                    "the instances add up to {} triangles, more than the limit of {MAX_TRIANGLES}",
                    self.triangles
                ),
            ));
        }
        match geometry {
            Geometry::Mesh((mesh, mut materials)) => {
                if let Some(m) = material {
                    materials = vec![m; materials.len()];
                }
                self.scene.add_instance(id, name, mesh, materials);
            }
            Geometry::Model(model) => {
                let mut scene = model.scene.clone();
                if let Some(m) = material {
                    for o in &mut scene.objects {
                        o.materials = vec![m.clone(); o.materials.len()];
                    }
                }
                if raw.lights.as_ref().is_some_and(|l| !*l.get_ref()) {
                    scene.lights.clear();
                }
                self.scene
                    .graft(scene, id)
                    .map_err(|e| ctx.wrap(span, "glTF file", e))?;
                self.models.push(ModelNode {
                    name: name.to_string(),
                    node: id,
                    model,
                });
            }
        }
        Ok(())
    }

    /// A node's analytic sphere under graph node `id`, refused when the
    /// node's transform would make it an ellipsoid.
    fn node_sphere(
        &mut self,
        raw: &RawNode,
        id: NodeId,
        name: &str,
        sp: &Spanned<NodeSphere>,
    ) -> Result<()> {
        let ctx = self.ctx;
        let radius = sp.get_ref().radius.get_ref().0;
        if radius <= 0.0 {
            return Err(ctx.err(
                sp.get_ref().radius.span(),
                format!("sphere radius must be positive (got {radius})"),
            ));
        }
        let sphere = Sphere {
            name: name.to_string(),
            center: sp.get_ref().center.map_or(Vec3::ZERO, |c| c.0),
            radius,
            material: self.material_ref(raw.material.as_ref())?,
        };
        self.scene.add_sphere(id, sphere);
        // A sphere under an uneven scale or a shear would be an
        // ellipsoid: refused here, where the node is known.
        self.scene
            .validate_leaf(self.scene.analytic.len() - 1)
            .map_err(|e| ctx.err(sp.span(), e))?;
        Ok(())
    }

    /// A node's infinite plane under graph node `id`, refused when the
    /// node's transform is singular.
    fn node_plane(
        &mut self,
        raw: &RawNode,
        id: NodeId,
        name: &str,
        pl: &Spanned<NodePlane>,
    ) -> Result<()> {
        let ctx = self.ctx;
        let normal = pl
            .get_ref()
            .normal
            .get_ref()
            .0
            .try_normalize()
            .ok_or_else(|| {
                ctx.err(
                    pl.get_ref().normal.span(),
                    "plane normal must not be the zero vector",
                )
            })?;
        let plane = Plane {
            name: name.to_string(),
            point: pl.get_ref().point.map_or(Vec3::ZERO, |p| p.0),
            normal,
            material: self.material_ref(raw.material.as_ref())?,
        };
        let index = self.scene.add_plane(id, plane);
        if self.scene.planes[index].normal == Vec3::ZERO {
            return Err(ctx.err(
                pl.span(),
                format!("infinite plane '{name}': its node's transform is singular"),
            ));
        }
        Ok(())
    }
}

/// A node's inline geometry keys, as a `[mesh.NAME]` table holds them.
fn inline_mesh(raw: &RawNode) -> RawMesh {
    RawMesh {
        file: raw.file.clone(),
        plane: raw.plane.clone(),
        cube: raw.cube.clone(),
        uv_sphere: raw.uv_sphere.clone(),
        cylinder: raw.cylinder.clone(),
        cone: raw.cone.clone(),
        torus: raw.torus.clone(),
    }
}

/// A node's geometry keys and its named-mesh reference, with their spans:
/// at most one, else an error at the second.
fn node_keys(
    ctx: &Ctx,
    raw: &RawNode,
    inline: &RawMesh,
) -> Result<Vec<(&'static str, Range<usize>)>> {
    let mut keys = geometry_keys(inline);
    if let Some(m) = &raw.mesh {
        keys.insert(0, ("mesh", m.span()));
    }
    if let Some(sp) = &raw.sphere {
        keys.push(("sphere", sp.span()));
    }
    if let Some(pl) = &raw.infinite_plane {
        keys.push(("infinite_plane", pl.span()));
    }
    if keys.len() > 1 {
        return Err(two_geometries(ctx, &keys));
    }
    Ok(keys)
}

/// The error for a second geometry key: at the later of the first two.
fn two_geometries(ctx: &Ctx, keys: &[(&str, Range<usize>)]) -> Error {
    let mut keys = keys.to_vec();
    keys.sort_by_key(|k| k.1.start);
    ctx.err(
        keys[1].1.clone(),
        format!(
            "one geometry per node or mesh: '{}' and '{}' are both given (use child nodes for more)",
            keys[0].0, keys[1].0
        ),
    )
}
