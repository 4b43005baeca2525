//! The ray tracer's auxiliary outputs: the first sample's primary ray and
//! hit of every pixel, resolved into the frame's [`AuxBuffers`] by the
//! frame loop as it finishes each band (definitions in `frame::AuxBuffers`'
//! module).

use super::frame::AuxOut;
use crate::frame::{AuxBuffers, FrameBuffer};
use crate::scene::{DrawList, Scene};
use crate::trace::{Hit, Ray};
use crate::trace::{TraceScene, TraceStats, Tracer};

/// Ray traces as [`Tracer::render`] does and returns the auxiliary outputs
/// as well, resolved by the frame loop band by band as it goes into every
/// pixel of `aux`'s non-empty arrays. `scene` and `trace_scene` must be
/// the ones the tracer was made from.
pub fn render_trace(
    tracer: &Tracer<'_>,
    scene: &Scene,
    trace_scene: &TraceScene<'_>,
    draw: &DrawList,
    fb: &mut FrameBuffer,
    aux: AuxBuffers,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> (TraceStats, AuxBuffers) {
    let mut aux = aux;
    let wanted = (!aux.normal.is_empty(), !aux.albedo.is_empty());
    let first = draw.first_triangles();
    let (objects, spheres) = (scene.objects.len(), scene.spheres.len());
    let mesh = draw.mesh_triangles;
    let resolve = |ray: &Ray, hit: &Hit| {
        let p = hit.primitive as usize;
        let (instance, triangle) = if p < mesh {
            let o = draw.triangle_object[p];
            (o as usize, p as u32 - first[o as usize])
        } else if p < mesh + spheres {
            (objects + (p - mesh), 0)
        } else {
            (objects + spheres + (p - mesh - spheres), 0)
        };
        let (normal, albedo) = trace_scene.normal_albedo(ray, hit, wanted);
        (instance as i32, triangle as i32, normal, albedo)
    };
    let out = AuxOut {
        instance_id: &mut aux.instance_id,
        triangle_id: &mut aux.triangle_id,
        normal: &mut aux.normal,
        albedo: &mut aux.albedo,
        resolve: &resolve,
    };
    let stats = tracer.render_with_aux(fb, Some(out), progress);
    (stats, aux)
}
