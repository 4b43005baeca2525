//! Shadow casters: which objects and triangles draw on the maps, and how.
//!
//! - Culling per light: the objects that can draw on some map, found by
//!   the scene graph's hierarchical frustum culling (`scene::cull`) against
//!   each depth pass's view volume ([`super::pass_frusta`]). A caster
//!   outside every pass volume covers no texel of any map, so the maps
//!   drawn from the culled casters, fitted to the whole scene's bounds
//!   ([`Casters::bounds`], `Rasterizer::set_shadow_bounds`), are the whole
//!   scene's maps texel for texel. With frustum culling on, the camera's
//!   draw list has lost the casters outside its view whose shadows fall
//!   inside it; these are found again here without flattening the whole
//!   scene.
//! - Per pass: how each triangle of the casters' draw list is drawn
//!   ([`Masks`]: with its whole area, alpha-tested or not at all, by its
//!   material; [`pass_modes`]: a closed solid the light is outside of with
//!   its front faces only).
//!
//! Culling is called by the `render` facade before the rasterizer runs;
//! the modes are read by the depth pass (`pass`).

use glam::{Mat4, Vec3};
use rayon::prelude::*;

use super::plan::pass_frusta;
use crate::geometry::Aabb;
use crate::scene::cull::{FrustumCuller, SceneBounds};
use crate::scene::{DrawList, Scene};

/// The casters of a frame and what culling them counted.
#[derive(Clone, Debug)]
pub struct Casters {
    /// The objects and spheres that meet some pass volume, flattened
    /// (every infinite plane too, as `DrawList::from_objects` keeps them).
    pub draw: DrawList,
    /// The box around the whole scene's draw-list positions: what
    /// `DrawList::from_scene(scene)` would hold, to fit the maps to.
    pub bounds: Aabb,
    /// What culling counted.
    pub stats: CasterStats,
}

/// What culling the shadow casters counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CasterStats {
    /// Depth passes whose volumes were culled against.
    pub passes: usize,
    /// Objects and spheres kept.
    pub kept: usize,
    /// Objects and spheres culled (outside every pass volume).
    pub culled: usize,
    /// Triangles of the kept casters.
    pub triangles: usize,
}

/// The box around the positions `DrawList::from_scene(scene)` holds,
/// without building it: each object's vertices transformed as the draw
/// list transforms them (all of them for a one-material mesh, those its
/// triangles use otherwise), and the analytic stand-ins.
pub fn draw_bounds(scene: &Scene) -> Aabb {
    let objects = scene
        .objects
        .par_iter()
        .map(|o| {
            let mesh = &*o.mesh;
            let m = o.world_from_object;
            let mut b = Aabb::EMPTY;
            if mesh.material_ids.iter().all(|&id| id == 0) {
                for p in &mesh.positions {
                    b.grow(m.transform_point3(*p));
                }
            } else {
                for t in &mesh.triangles {
                    for &v in t {
                        b.grow(m.transform_point3(mesh.positions[v as usize]));
                    }
                }
            }
            b
        })
        .reduce(|| Aabb::EMPTY, |a, b| a.union(&b));
    let spheres: Vec<usize> = (0..scene.spheres.len()).collect();
    let analytic = DrawList::from_objects(scene, &[], &spheres);
    analytic.positions.iter().fold(objects, |mut b, p: &Vec3| {
        b.grow(*p);
        b
    })
}

/// The shadow casters of a frame whose camera has clip matrix `view`, for
/// the scene's lights with maps of `map_size` texels (resolved, not auto).
pub fn shadow_casters(scene: &Scene, view: &Mat4, map_size: u32) -> Casters {
    let graph = SceneBounds::new(scene);
    let bounds = draw_bounds(scene);
    let set = cull_casters(scene, &graph, &bounds, view, map_size);
    let draw = DrawList::from_objects(scene, &set.objects, &set.spheres);
    Casters {
        stats: CasterStats {
            triangles: draw.triangles.len(),
            ..set.stats
        },
        draw,
        bounds,
    }
}

/// Which objects and spheres of a frame cast shadows: what
/// [`cull_casters`] keeps (the counts' `triangles` left at zero: they are
/// known once the kept part is flattened).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CasterSet {
    /// Kept objects, ascending.
    pub objects: Vec<usize>,
    /// Kept analytic spheres, ascending.
    pub spheres: Vec<usize>,
    /// What culling counted.
    pub stats: CasterStats,
}

impl CasterSet {
    /// True when nothing of `scene` was culled.
    pub fn is_all(&self, scene: &Scene) -> bool {
        self.objects.len() == scene.objects.len() && self.spheres.len() == scene.spheres.len()
    }
}

/// [`shadow_casters`] without the flattening, from the scene graph's
/// bounds (`graph`) and the box of the scene's draw-list positions
/// (`bounds`, [`draw_bounds`]) worked out before: a caller that keeps both
/// between frames of an unchanged scene (`render::SceneCache`) culls per
/// frame and flattens only when the kept part changed.
pub fn cull_casters(
    scene: &Scene,
    graph: &SceneBounds,
    bounds: &Aabb,
    view: &Mat4,
    map_size: u32,
) -> CasterSet {
    let frusta = pass_frusta(&scene.lights, map_size, Some(view), bounds);
    let mut objects = vec![false; scene.objects.len()];
    let mut spheres = vec![false; scene.spheres.len()];
    let mut culler = FrustumCuller::new();
    for m in &frusta {
        let v = culler.cull(scene, graph, m);
        for &o in &v.objects {
            objects[o] = true;
        }
        for &s in &v.spheres {
            spheres[s] = true;
        }
    }
    let pick = |keep: &[bool]| -> Vec<usize> {
        keep.iter()
            .enumerate()
            .filter_map(|(i, &k)| k.then_some(i))
            .collect()
    };
    let (objects, spheres) = (pick(&objects), pick(&spheres));
    let kept = objects.len() + spheres.len();
    CasterSet {
        stats: CasterStats {
            passes: frusta.len(),
            kept,
            culled: scene.objects.len() + scene.spheres.len() - kept,
            triangles: 0,
        },
        objects,
        spheres,
    }
}

/// [`pass_modes`]' values: drawn from both sides, front faces only (a
/// closed mesh the light is outside of), or left out (masked or hidden).
pub(super) const BOTH_SIDES: u8 = 0;
pub(super) const FRONT_ONLY: u8 = 1;
const LEFT_OUT: u8 = 2;

/// How the triangles of a draw list cast shadows, by their material
/// (`scene::material::classify`): as the camera sees them. A hidden material
/// (an untextured mask below its cutoff) casts none; a textured mask
/// casts where its texels pass the cutoff, and a textured blend where its
/// texels' alpha reaches 0.5 (fully transparent texels never cast), tested
/// per fragment of the light's pass; an untextured see-through surface
/// (blended, or of opacity below 1) casts with its whole area when its
/// alpha reaches 0.5 and not at all below; everything else casts with its
/// whole area. A map holds one depth, so partial transparency is rounded
/// to all or nothing at one half, where the ray tracer's shadow rays are
/// attenuated by `1 − alpha` (the shadow twins classify at one half too).
#[derive(Default)]
pub(super) struct Masks {
    /// Per triangle, true when it casts with its whole area; empty when
    /// all do.
    pub(super) plain: Vec<bool>,
    /// The alpha-tested triangles, and the index of each in the draw list.
    pub(super) masked: Vec<[u32; 3]>,
    pub(super) sources: Vec<u32>,
}

impl Masks {
    pub(super) fn of(draw: &DrawList) -> Masks {
        use crate::scene::material::{classify, AlphaClass};
        use crate::scene::AlphaMode;
        #[derive(Clone, Copy, PartialEq)]
        enum Cast {
            Plain,
            Masked,
            None,
        }
        let casts: Vec<Cast> = draw
            .materials
            .iter()
            .map(|m| match (classify(m), m.alpha_mode) {
                (AlphaClass::Hidden, _) => Cast::None,
                (AlphaClass::Transparent, AlphaMode::Mask(_)) => Cast::Masked,
                // Blended: a texture is tested texel by texel (fully
                // transparent texels cast nothing); an untextured surface
                // of alpha 0 casts nothing.
                (AlphaClass::Transparent, AlphaMode::Blend) if m.diffuse_map.is_some() => {
                    Cast::Masked
                }
                // Untextured and see-through (blended, or an opacity below
                // 1): casts when it stops at least half the light.
                (AlphaClass::Transparent, _)
                    if crate::scene::material::fragment_alpha(m, 1.0) < 0.5 =>
                {
                    Cast::None
                }
                _ => Cast::Plain,
            })
            .collect();
        // A triangle without a material (a hand-made list) casts whole.
        let cast = |t: usize| {
            draw.triangle_material
                .get(t)
                .and_then(|&m| casts.get(m as usize))
                .copied()
                .unwrap_or(Cast::Plain)
        };
        if casts.iter().all(|c| *c == Cast::Plain) {
            return Masks::default();
        }
        let mut masks = Masks {
            plain: (0..draw.triangles.len())
                .map(|t| cast(t) == Cast::Plain)
                .collect(),
            ..Masks::default()
        };
        for t in 0..draw.triangles.len() {
            if cast(t) == Cast::Masked {
                masks.masked.push(draw.triangles[t]);
                masks.sources.push(t as u32);
            }
        }
        masks
    }

    /// True when triangle `t` casts with its whole area.
    fn plain(&self, t: usize) -> bool {
        self.plain.get(t).copied().unwrap_or(true)
    }
}

/// The triangle ranges and world boxes of `draw`'s objects whose meshes
/// are closed and wound outwards ([`Mesh::is_closed_outward`], remembered
/// per mesh while it lives).
///
/// [`Mesh::is_closed_outward`]: crate::geometry::Mesh::is_closed_outward
pub(super) fn solids(draw: &DrawList, masks: &Masks) -> Vec<(std::ops::Range<usize>, Aabb)> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, Weak};
    type Known = HashMap<usize, (Weak<crate::geometry::Mesh>, bool)>;
    // Keyed by the mesh's address; an entry holds a weak reference, so
    // while it can be upgraded the mesh is the one analysed and unchanged
    // (an `Arc` with a weak reference cannot be mutated in place:
    // `Arc::get_mut` refuses and `Arc::make_mut` moves it).
    static KNOWN: Mutex<Option<Known>> = Mutex::new(None);
    let spans: Vec<_> = draw
        .object_spans
        .iter()
        .filter(|s| {
            // A masked surface shows its back faces through its holes.
            !s.flat
                && s.triangles.end <= draw.mesh_triangles.min(draw.triangles.len())
                && s.vertices.end <= draw.positions.len()
                && s.triangles.clone().all(|t| masks.plain(t))
        })
        .collect();
    if spans.is_empty() {
        return Vec::new();
    }
    let key = |m: &Arc<crate::geometry::Mesh>| Arc::as_ptr(m) as usize;
    let lookup = |known: &Known, m: &Arc<crate::geometry::Mesh>| match known.get(&key(m)) {
        Some((w, c)) if w.as_ptr() == Arc::as_ptr(m) && w.strong_count() > 0 => Some(*c),
        _ => None,
    };
    // Meshes not seen before are analysed in parallel, outside the lock.
    let mut new: Vec<&Arc<crate::geometry::Mesh>> = {
        let mut known = KNOWN.lock().unwrap_or_else(|e| e.into_inner());
        let known = known.get_or_insert_with(HashMap::new);
        known.retain(|_, (w, _)| w.strong_count() > 0);
        spans
            .iter()
            .map(|s| &s.mesh)
            .filter(|m| lookup(known, m).is_none())
            .collect()
    };
    new.sort_by_key(|m| key(m));
    new.dedup_by_key(|m| key(m));
    let analysed: Vec<bool> = new.par_iter().map(|m| m.is_closed_outward()).collect();
    let closed: Vec<bool> = {
        let mut known = KNOWN.lock().unwrap_or_else(|e| e.into_inner());
        let known = known.get_or_insert_with(HashMap::new);
        for (m, c) in new.iter().zip(&analysed) {
            known.insert(key(m), (Arc::downgrade(m), *c));
        }
        spans
            .iter()
            .map(|s| lookup(known, &s.mesh).unwrap_or(false))
            .collect()
    };
    spans
        .iter()
        .zip(closed)
        .filter(|(_, c)| *c)
        .map(|(s, _)| {
            // The span's triangles index its own vertices.
            let b = Aabb::from_points(draw.positions[s.vertices.clone()].iter());
            (s.triangles.clone(), b)
        })
        .collect()
}

/// How each of `draw`'s triangles is drawn in a pass through
/// `clip_from_world` (see [`PassTriangles`](super::pass::PassTriangles)): a solid's back faces can be
/// culled when its whole box lies beyond the near plane, since then the
/// light is outside it and nothing of it is cut away in front; masked and
/// hidden triangles ([`Masks`]) are left out of the plain list. False (and
/// `modes` left alone) when no solid qualifies and every triangle is
/// plain: all are then drawn from both sides.
pub(super) fn pass_modes(
    draw: &DrawList,
    solids: &[(std::ops::Range<usize>, Aabb)],
    masks: &Masks,
    clip_from_world: &Mat4,
    modes: &mut Vec<u8>,
) -> bool {
    let beyond = |b: &Aabb| {
        b.corners().iter().all(|c| {
            let v = *clip_from_world * c.extend(1.0);
            v.z > -v.w
        })
    };
    let mut culled: Vec<&std::ops::Range<usize>> = solids
        .iter()
        .filter(|(_, b)| beyond(b))
        .map(|(r, _)| r)
        .collect();
    if culled.is_empty() && masks.plain.is_empty() {
        return false;
    }
    modes.clear();
    if masks.plain.is_empty() {
        modes.resize(draw.triangles.len(), BOTH_SIDES);
    } else {
        modes.extend(
            masks
                .plain
                .iter()
                .map(|&p| if p { BOTH_SIDES } else { LEFT_OUT }),
        );
    }
    culled.sort_by_key(|r| r.start);
    for r in culled {
        // `solids` keeps only spans of plain triangles.
        modes[r.clone()].fill(FRONT_ONLY);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::FrameBuffer;
    use crate::raster::{RasterSettings, RasterView, Rasterizer, ShadowSettings};

    /// The bounds found without flattening are the flattened list's, bit
    /// for bit, on scenes with rotated instances, analytic spheres and
    /// planes, and multi-material meshes.
    #[test]
    fn draw_bounds_are_the_draw_lists_bounds() {
        let scenes = [
            crate::scene::field::instanced_field(9, 3).unwrap(),
            crate::scene::default::scene(),
            crate::scene::light_kinds::scene(),
            crate::scene::default::teapot_in_stadium(),
        ];
        for scene in &scenes {
            let all = DrawList::from_scene(scene);
            let b = all.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
                b.grow(*p);
                b
            });
            assert_eq!(draw_bounds(scene), b);
        }
    }

    /// Bounds left on a rasterizer from another scene (here a small box)
    /// lose no shadow: the maps fit their union with the frame's lists.
    #[test]
    fn stale_shadow_bounds_lose_no_caster() {
        let scene = crate::scene::light_kinds::scene();
        let all = DrawList::from_scene(&scene);
        // The scene's bounding sphere framed from the facade's default
        // direction, with the camera layer alone (no front end here).
        let (center, radius) = scene.framing_bounds().bounding_sphere();
        let camera = crate::camera::Camera::frame_sphere(
            center,
            radius,
            Vec3::new(0.55, 0.45, 1.0),
            Vec3::Y,
            crate::camera::ProjectionKind::Perspective,
            40f32.to_radians(),
            1.0,
        )
        .unwrap();
        let view = RasterView::from_camera(&camera);
        let shadows = ShadowSettings {
            map_size: 256,
            ..ShadowSettings::on()
        };
        let render = |bounds: Option<Aabb>| {
            let mut r = Rasterizer::new();
            r.set_shadows(shadows).unwrap();
            r.set_shadow_bounds(bounds);
            let mut fb = FrameBuffer::new(64, 64).unwrap();
            r.render(&all, &view, &RasterSettings::default(), &mut fb, None)
                .unwrap();
            fb.color
        };
        let stale = Aabb {
            min: Vec3::new(-0.5, 0.0, -0.5),
            max: Vec3::new(0.5, 0.3, 0.5),
        };
        assert!(render(Some(stale)) == render(None));
    }

    /// The field (many instances, most outside the view) seen from its
    /// camera over a corner: culled casters give the same image as the
    /// whole scene, bit for bit, and far fewer objects.
    #[test]
    fn culled_casters_draw_the_maps_of_the_whole_scene() {
        let scene = crate::scene::field::instanced_field(12, 3).unwrap();
        let camera =
            crate::scene::field::field_camera(crate::camera::ProjectionKind::Perspective, 1.0)
                .unwrap();
        let view = RasterView::from_camera(&camera);
        let all = DrawList::from_scene(&scene);
        let bounds = all.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
            b.grow(*p);
            b
        });
        assert_eq!(draw_bounds(&scene), bounds);
        let shadows = ShadowSettings {
            map_size: 256,
            ..ShadowSettings::on()
        };
        let casters = shadow_casters(&scene, &camera.clip_from_world(), 256);
        assert!(casters.stats.passes >= 1);
        assert!(
            casters.stats.culled > 0 && casters.stats.kept > 0,
            "kept {} culled {}",
            casters.stats.kept,
            casters.stats.culled
        );
        let render = |casters: &DrawList, bounds: Option<Aabb>| {
            let mut r = Rasterizer::new();
            r.set_shadows(shadows).unwrap();
            r.set_shadow_bounds(bounds);
            let mut fb = FrameBuffer::new(96, 96).unwrap();
            let st = r
                .render_with_casters(
                    &all,
                    casters,
                    &view,
                    &RasterSettings::default(),
                    &mut fb,
                    None,
                )
                .unwrap();
            (fb.color, st.shadow.fragments)
        };
        let (whole, whole_fragments) = render(&all, None);
        let (culled, culled_fragments) = render(&casters.draw, Some(casters.bounds));
        assert_eq!(whole_fragments, culled_fragments);
        assert!(whole == culled, "culled casters changed the image");
        // And the shadows are there: some pixel is darker than with none.
        let mut r = Rasterizer::new();
        let mut fb = FrameBuffer::new(96, 96).unwrap();
        r.render(&all, &view, &RasterSettings::default(), &mut fb, None)
            .unwrap();
        assert!(fb
            .color
            .iter()
            .zip(&whole)
            .any(|(lit, shadowed)| shadowed.x < lit.x - 0.05));
    }
}
