//! Shadow casters culled per light: the objects that can draw on some
//! shadow map, found by the scene graph's hierarchical frustum culling
//! (`scene::cull`) against each depth pass's view volume
//! (`raster::shadow::pass_frusta`).
//!
//! A caster outside every pass volume covers no texel of any map, so the
//! maps drawn from the culled casters, fitted to the whole scene's bounds
//! ([`Casters::bounds`], `Rasterizer::set_shadow_bounds`), are the whole
//! scene's maps texel for texel. With frustum culling on, the camera's
//! draw list has lost the casters outside its view whose shadows fall
//! inside it; these are found again here without flattening the whole
//! scene.

use glam::{Mat4, Vec3};
use rayon::prelude::*;

use crate::geometry::Aabb;
use crate::raster::shadow::pass_frusta;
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
    let frusta = pass_frusta(&scene.lights, map_size, Some(view), &bounds);
    let mut objects = vec![false; scene.objects.len()];
    let mut spheres = vec![false; scene.spheres.len()];
    let mut culler = FrustumCuller::new();
    for m in &frusta {
        let v = culler.cull(scene, &graph, m);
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
    let draw = DrawList::from_objects(scene, &objects, &spheres);
    Casters {
        stats: CasterStats {
            passes: frusta.len(),
            kept,
            culled: scene.objects.len() + scene.spheres.len() - kept,
            triangles: draw.triangles.len(),
        },
        draw,
        bounds,
    }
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
        let camera = crate::render::CameraSpec::default()
            .resolve(&scene, 1.0)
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
