//! The ray tracer's auxiliary outputs: the first sample's primary ray and
//! hit of every pixel, recorded by the frame loop, resolved into the
//! frame's [`AuxBuffers`] (definitions in `frame::AuxBuffers`' module).

use std::sync::Mutex;

use rayon::prelude::*;

use crate::frame::{AuxBuffers, FrameBuffer};
use crate::scene::{DrawList, Scene};
use crate::trace::{Hit, Ray};
use crate::trace::{TraceScene, TraceStats, Tracer};

/// The ray tracer's record of every pixel's first-sample ray and hit.
pub(crate) type HitCapture = Mutex<Vec<Option<(Ray, Hit)>>>;

/// Ray traces as [`Tracer::render`] does and returns the auxiliary outputs
/// as well. `scene` and `trace_scene` must be the ones the tracer was made
/// from.
pub fn render_trace(
    tracer: &mut Tracer<'_>,
    scene: &Scene,
    trace_scene: &TraceScene<'_>,
    draw: &DrawList,
    fb: &mut FrameBuffer,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> (TraceStats, AuxBuffers) {
    let (w, h) = (fb.width, fb.height);
    tracer.capture = Some(Mutex::new(vec![None; w as usize * h as usize]));
    let stats = tracer.render(fb, progress);
    let hits: Vec<Option<(Ray, Hit)>> = tracer
        .capture
        .take()
        .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
        .unwrap_or_default();
    let mut aux = AuxBuffers::new(w, h);
    let first = draw.first_triangles();
    let (objects, spheres) = (scene.objects.len(), scene.spheres.len());
    let mesh = draw.mesh_triangles;
    let wu = w as usize;
    aux.instance_id
        .par_chunks_mut(wu)
        .zip(aux.triangle_id.par_chunks_mut(wu))
        .zip(aux.normal.par_chunks_mut(wu))
        .zip(aux.albedo.par_chunks_mut(wu))
        .zip(hits.par_chunks(wu))
        .for_each(|((((ids, tris), normals), albedo), row)| {
            for (x, entry) in row.iter().enumerate() {
                let Some((ray, hit)) = entry else {
                    continue;
                };
                let p = hit.primitive as usize;
                let (instance, triangle) = if p < mesh {
                    let o = draw.triangle_object[p];
                    (o as usize, p as u32 - first[o as usize])
                } else if p < mesh + spheres {
                    (objects + (p - mesh), 0)
                } else {
                    (objects + spheres + (p - mesh - spheres), 0)
                };
                ids[x] = instance as i32;
                tris[x] = triangle as i32;
                normals[x] = trace_scene.shading_normal(ray, hit);
                albedo[x] = trace_scene.albedo(ray, hit);
            }
        });
    (stats, aux)
}
