//! The ray tracer's auxiliary outputs: the first sample's primary ray and
//! hit of every pixel, resolved into the frame's [`AuxBuffers`] by the
//! frame loop as it finishes each band (definitions in `frame::AuxBuffers`'
//! module).

use super::frame::AuxOut;
use crate::frame::{AuxBuffers, AuxParts, FrameBuffer};
use crate::scene::{DrawList, Scene};
use crate::trace::{Hit, Ray};
use crate::trace::{TraceScene, TraceStats, Tracer};

/// Ray traces as [`Tracer::render`] does and returns the auxiliary outputs
/// as well, resolved by the frame loop band by band as it goes: the
/// `parts` wanted, into the arrays of `spare` where they fit
/// (`AuxBuffers::reuse`). `scene` and `trace_scene` must be the ones the
/// tracer was made from.
pub fn render_trace(
    tracer: &Tracer<'_>,
    scene: &Scene,
    trace_scene: &TraceScene<'_>,
    draw: &DrawList,
    fb: &mut FrameBuffer,
    spare: Option<AuxBuffers>,
    parts: AuxParts,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> (TraceStats, AuxBuffers) {
    let (w, h) = (fb.width, fb.height);
    let mut aux = AuxBuffers::reuse(spare, w, h, parts);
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
        let (normal, albedo) = trace_scene.normal_albedo(ray, hit, (parts.normal, parts.albedo));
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
