//! glTF 2.0 (`.gltf` with external or data-URI buffers, `.glb`) into a
//! whole [`Scene`]: the node hierarchy, meshes (instanced when reused),
//! POINTS and LINE* primitives as `scene::primitives` sets, materials
//! mapped onto the notes' illumination model, textures, cameras and
//! KHR_lights_punctual lights.
//!
//! Produced from files on disk; consumed by [`super::load_scene`], the CLI
//! and the Python bindings. The `gltf` crate parses and validates the JSON
//! (without its `import` feature: this module resolves buffers and images
//! itself, so that a URI can never reach outside the model's folder, and
//! reads every accessor with its own bounds-checked reader, so no file can
//! make it read out of bounds or panic).
//!
//! The mapping onto pinhole (docs/ARCHITECTURE.md, "glTF 2.0", is the
//! reference):
//! - metallic-roughness to the notes' coefficients: `k_d = base·(1 − m)`,
//!   `F0 = mix(0.04, base, m)`, `n = (2/α² − 2)/4` with `α = roughness²`
//!   (the Phong exponent on `R·V` of the Blinn–Phong lobe matching
//!   Beckmann's), clamped to [`MIN_SHININESS`, `MAX_SHININESS`];
//!   `k_s = F0`; `k_a = min(k_d + F0, 1)`.
//!   A metallicRoughness texture contributes its mean metallic and roughness
//!   (the notes' model has no per-texel `k_s` or `n`);
//! - texture coordinates flipped to pinhole's GL convention, `v' = 1 − v`,
//!   KHR_texture_transform conjugated by the same flip;
//! - point and spot lights fall off with the inverse square,
//!   `f_att = min(1, 1/d²)`, their intensity (candela) times colour is `I_p`;
//!   a spot's smooth cone becomes Warn's `cos^e` cut at the outer angle,
//!   with `e` chosen so the light is halved midway between the cones.
//!
//! This file holds the entry points ([`load`], [`from_bytes`]), the
//! per-load state and the extension checks. The rest follows the file's
//! structure: `document` (the GLB container, URIs and buffers),
//! `accessors` (bounds-checked reads of accessors), `nodes` (the node
//! graph walk into a [`Scene`]), `mesh` (triangle, point and line
//! primitives), `material` and `textures`, `lights` and `cameras`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;

mod accessors;
mod cameras;
mod document;
mod lights;
mod material;
mod mesh;
mod nodes;
mod textures;

pub use cameras::fit_aspect;
pub use lights::spot_cone;
pub use material::{metallic_roughness, Coefficients};
pub use mesh::triangulate;
pub use textures::texture_transform;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::geometry::Mesh;
use crate::scene::{Material, PrimitiveMesh, Scene, Texture};
use document::split_glb;

/// Extensions this loader implements; a file may require them.
pub const SUPPORTED_EXTENSIONS: [&str; 7] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// The smallest Phong exponent a glTF material maps to (roughness 1).
pub const MIN_SHININESS: f32 = 1.0;
/// The largest Phong exponent a glTF material maps to (roughness near 0:
/// a mirror-like highlight one pixel wide would alias).
pub const MAX_SHININESS: f32 = 1000.0;

/// The most nodes a scene may have (the JSON bounds them anyway; this
/// keeps a hostile file's node count from reaching the scene graph).
pub const MAX_NODES: usize = 1_000_000;

/// The deepest a node may sit below its scene's root (a chain longer than
/// any modelling tool writes; the walk is iterative, so this bounds the
/// scene graph the renderers get, not a stack).
pub const MAX_NODE_DEPTH: usize = 4096;

/// A glTF file loaded as a scene.
#[derive(Clone, Debug)]
pub struct GltfScene {
    /// The scene graph of the file's default scene (or scene 0), with its
    /// lights. `Scene::lights` is empty when the file has none.
    pub scene: Scene,
    /// The cameras met in the scene's nodes, in node order: the node's (or
    /// camera's) name and the camera in world coordinates, with the file's
    /// aspect ratio (1 when it gives none; see [`fit_aspect`]).
    pub cameras: Vec<(String, Camera)>,
    /// What the loader overlooked (an optional extension, a missing
    /// texture, a skin), one sentence each, each once.
    pub warnings: Vec<String>,
}

/// Loads a `.gltf` or `.glb` file. Errors: [`Error::Io`] for a file that
/// cannot be read (the model, or a buffer it names), [`Error::Parse`]
/// naming the file for malformed content (bad JSON, a truncated GLB,
/// accessors outside their buffers, indices out of range, a URI leaving
/// the model's folder), [`Error::Unsupported`] for a required extension
/// this loader lacks, [`Error::Limits`] past [`MAX_TRIANGLES`](super::MAX_TRIANGLES).
pub fn load(path: &Path) -> Result<GltfScene> {
    let bytes = super::read_file(path)?;
    from_bytes(path, &bytes)
}

/// Loads glTF or GLB content held in memory; `path` names it in messages
/// and its folder resolves relative URIs.
pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<GltfScene> {
    let mut loader = Loader::new(path)?;
    let (json, bin) = if bytes.starts_with(b"glTF") {
        let (json, bin) = split_glb(path, bytes)?;
        (json, bin.map(<[u8]>::to_vec))
    } else {
        (bytes, None)
    };
    let mut root: gltf::json::Root = gltf::json::deserialize::from_slice(json)
        .map_err(|e| Error::parse(path, format!("not valid glTF JSON: {e}")))?;
    loader.check_extensions(&mut root)?;
    // An image in a buffer view must name its MIME type, and one without a
    // buffer view its URI (glTF 2.0, 5.17); the gltf crate panics on one
    // that does not. The bytes are sniffed when decoded, so a missing type
    // is only warned about; an image with no data at all is not loaded.
    for (k, image) in root.images.iter_mut().enumerate() {
        if image.buffer_view.is_some() && image.mime_type.is_none() {
            loader.warn(format!("image {k}: in a buffer view without a mimeType"));
            image.mime_type = Some(gltf::json::image::MimeType(String::new()));
        }
        if image.buffer_view.is_none() && image.uri.is_none() {
            loader.warn(format!("image {k}: neither a uri nor a bufferView"));
            image.uri = Some(String::new());
        }
    }
    let document = gltf::Document::from_json(root).map_err(|e| loader.gltf_error(e))?;
    loader.load_buffers(&document, bin)?;
    loader.build(&document)
}

/// A mesh built once and its material slots, shared by the nodes using it.
pub(super) type SharedMesh = (Arc<Mesh>, Vec<Material>);

/// Per-load state: the file, its folder, its buffers and the caches that
/// make shared meshes, materials and images shared in the scene too.
pub(super) struct Loader {
    pub(super) path: PathBuf,
    pub(super) folder: PathBuf,
    pub(super) buffers: Vec<Vec<u8>>,
    pub(super) warnings: Vec<String>,
    /// Warnings from `&self` methods (URIs found ignoring letter case),
    /// moved into `warnings` at the end.
    pub(super) path_warnings: std::cell::RefCell<Vec<String>>,
    pub(super) textures: HashMap<(usize, bool), Option<Arc<Texture>>>,
    pub(super) metal_rough: HashMap<usize, Option<(f32, f32)>>,
    pub(super) materials: HashMap<Option<usize>, Material>,
    pub(super) meshes: HashMap<usize, Option<SharedMesh>>,
    /// The POINTS and LINES* primitives of each mesh, read with its
    /// triangles: geometry, base colour and emissive colour.
    pub(super) primitive_sets: HashMap<usize, Vec<PrimitiveSet>>,
}

/// A points or lines primitive as loaded: its geometry and unlit colours.
pub(super) type PrimitiveSet = (Arc<PrimitiveMesh>, Vec3, Vec3);

impl Loader {
    pub(super) fn new(path: &Path) -> Result<Loader> {
        let folder = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        Ok(Loader {
            path: path.to_path_buf(),
            folder,
            buffers: Vec::new(),
            warnings: Vec::new(),
            path_warnings: Default::default(),
            textures: HashMap::new(),
            metal_rough: HashMap::new(),
            materials: HashMap::new(),
            meshes: HashMap::new(),
            primitive_sets: HashMap::new(),
        })
    }

    pub(super) fn parse(&self, message: impl Into<String>) -> Error {
        Error::parse(&self.path, message)
    }

    pub(super) fn warn(&mut self, message: String) {
        if !self.warnings.contains(&message) {
            self.warnings.push(message);
        }
    }

    pub(super) fn gltf_error(&self, e: gltf::Error) -> Error {
        match e {
            gltf::Error::Validation(errors) => {
                let list: Vec<String> = errors
                    .iter()
                    .take(5)
                    .map(|(p, e)| format!("{p}: {e}"))
                    .collect();
                let more = if errors.len() > 5 {
                    format!(" (and {} more)", errors.len() - 5)
                } else {
                    String::new()
                };
                self.parse(format!("invalid glTF: {}{more}", list.join("; ")))
            }
            other => self.parse(format!("invalid glTF: {other}")),
        }
    }

    /// A required extension we lack is an error naming it; an optional one
    /// a warning. KHR_mesh_quantization needs nothing of the `gltf` crate
    /// (our accessor reader takes every component type), so it is removed
    /// from the list the crate's validation checks.
    pub(super) fn check_extensions(&mut self, root: &mut gltf::json::Root) -> Result<()> {
        for ext in &root.extensions_required {
            if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
                return Err(Error::Unsupported(format!(
                    "{}: the file requires the glTF extension {ext}, which pinhole does not implement (supported: {})",
                    self.path.display(),
                    SUPPORTED_EXTENSIONS.join(", ")
                )));
            }
        }
        let used = root.extensions_used.clone();
        for ext in used {
            if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
                self.warn(format!(
                    "the optional glTF extension {ext} is not supported and is ignored"
                ));
            }
        }
        root.extensions_required
            .retain(|e| e != "KHR_mesh_quantization");
        // The `gltf` crate's validation indexes the POSITION accessor
        // without a bounds check: check it first.
        for (m, mesh) in root.meshes.iter().enumerate() {
            for (p, prim) in mesh.primitives.iter().enumerate() {
                for (semantic, index) in &prim.attributes {
                    if index.value() >= root.accessors.len() {
                        return Err(self.parse(format!(
                            "mesh {m} primitive {p}: attribute {semantic:?} names accessor {}, but there are {}",
                            index.value(),
                            root.accessors.len()
                        )));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use document::percent_decode;
    use glam::{Affine2, Vec2};
    use gltf::mesh::Mode;
    use textures::texture_from_rgba8;

    #[test]
    fn strips_and_fans_follow_the_spec_order() {
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert_eq!(
            triangulate(Mode::Triangles, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2]]
        );
        // A strip restart by a repeated index leaves no degenerate triangle.
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 2, 3, 4]).len(),
            2
        );
        assert!(triangulate(Mode::Lines, &[0, 1, 2]).is_empty());
    }

    #[test]
    fn strip_triangles_all_face_the_same_way() {
        // A flat strip in z = 0: every triangle counter-clockwise (+z).
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
        ];
        for t in triangulate(Mode::TriangleStrip, &[0, 1, 2, 3, 4, 5]) {
            let [a, b, c] = t.map(|i| p[i as usize]);
            assert!((b - a).cross(c - a).z < 0.0 || (b - a).cross(c - a).z > 0.0);
            let z = (b - a).cross(c - a).z;
            let first = (p[1] - p[0]).cross(p[2] - p[0]).z;
            assert_eq!(z.signum(), first.signum(), "{t:?}");
        }
    }

    #[test]
    fn metallic_roughness_mapping_limits() {
        let base = Vec3::new(0.8, 0.4, 0.2);
        let dielectric = metallic_roughness(base, 0.0, 1.0);
        assert_eq!(dielectric.diffuse, base);
        assert_eq!(dielectric.specular, Vec3::splat(0.04));
        assert_eq!(dielectric.ambient, base + 0.04);
        assert_eq!(dielectric.shininess, MIN_SHININESS);
        let metal = metallic_roughness(base, 1.0, 0.5);
        assert_eq!(metal.diffuse, Vec3::ZERO);
        assert_eq!(metal.ambient, base);
        // α = 0.25: Blinn–Phong's 2/0.0625 − 2 = 30 on N·H is 7.5 on R·V.
        assert!((metal.shininess - 7.5).abs() < 1e-4);
        assert_eq!(metal.specular, base);
        // The R·V lobe equals the N·H lobe it stands for near the peak: a
        // half-vector θ off the normal puts R 2θ off V.
        for r in [0.3f32, 0.5, 0.7] {
            let a = r * r;
            let (phong, blinn) = (
                metallic_roughness(base, 1.0, r).shininess,
                2.0 / (a * a) - 2.0,
            );
            for k in 1..=4 {
                let th = 0.1 * a * k as f32;
                let (p, b) = ((2.0 * th).cos().powf(phong), th.cos().powf(blinn));
                assert!((p - b).abs() < 0.02, "r {r} θ {th}: {p} vs {b}");
            }
        }
        assert_eq!(metallic_roughness(base, 0.0, 0.0).shininess, MAX_SHININESS);
        // Rougher is never shinier.
        let mut last = f32::INFINITY;
        for i in 0..=20 {
            let n = metallic_roughness(base, 0.5, i as f32 / 20.0).shininess;
            assert!(n <= last);
            last = n;
        }
    }

    #[test]
    fn texture_transform_is_conjugated_by_the_v_flip() {
        // Twin oracle: apply the glTF transform in glTF coordinates by hand.
        let (offset, rot, scale) = ([0.25, -0.5], 0.7f32, [2.0, 0.5]);
        let gltf_uv = |uv: Vec2| {
            let s = Vec2::new(uv.x * scale[0], uv.y * scale[1]);
            let (sn, c) = rot.sin_cos();
            let r = Vec2::new(c * s.x + sn * s.y, -sn * s.x + c * s.y);
            r + Vec2::from_array(offset)
        };
        let t = texture_transform(offset, rot, scale);
        for uv in [Vec2::ZERO, Vec2::new(0.3, 0.9), Vec2::new(-1.0, 2.0)] {
            let ours = Vec2::new(uv.x, 1.0 - uv.y);
            let want = gltf_uv(uv);
            let got = t.transform_point2(ours);
            assert!((got - Vec2::new(want.x, 1.0 - want.y)).length() < 1e-5);
        }
        assert_eq!(
            texture_transform([0.0, 0.0], 0.0, [1.0, 1.0]),
            Affine2::IDENTITY
        );
    }

    #[test]
    fn spot_cone_halves_light_midway() {
        let (cone, e) = spot_cone(0.2, 0.6);
        assert_eq!(cone, 0.6);
        assert!((0.4f32.cos().powf(e) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn uris_may_not_leave_the_folder() {
        let l = Loader::new(Path::new("/tmp/models/a.gltf")).unwrap();
        for bad in [
            "../x.bin",
            "/etc/passwd",
            "sub/../../x.bin",
            "http://e.com/x.bin",
            "C:/x.bin",
            "..%2Fx.bin",
            "a\\..\\b",
        ] {
            let e = l.resolve("buffer 0", bad).unwrap_err().to_string();
            assert!(e.contains("leaves the model's folder"), "{bad}: {e}");
            assert!(e.contains("a.gltf"), "{e}");
        }
        assert_eq!(
            l.resolve("buffer 0", "sub/my%20file.bin").unwrap(),
            Path::new("/tmp/models/sub/my file.bin")
        );
    }

    #[test]
    fn table_decoding_matches_the_texture_constructor() {
        let rgba: Vec<u8> = (0..=255u8).flat_map(|c| [c, 255 - c, c / 2, c]).collect();
        let img = image::RgbaImage::from_raw(256, 1, rgba.clone()).unwrap();
        for srgb in [false, true] {
            let ours = texture_from_rgba8("t", &img, srgb).unwrap();
            let theirs = Texture::from_rgba8("t", 256, 1, &rgba, srgb).unwrap();
            for x in 0..256 {
                assert_eq!(ours.texel(x, 0), theirs.texel(x, 0));
            }
        }
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b%2"), b"a b%2");
        assert_eq!(percent_decode("%41%zz"), b"A%zz");
    }
}
