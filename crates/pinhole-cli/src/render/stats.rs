//! `pinhole render --stats`: the lines printed about culling, the
//! rasterizer's and the ray tracer's work, points and lines. Called by
//! `render::run` and `render::output` with the frame's statistics.

use std::time::Duration;

use pinhole::raster::{RenderStats, Visibility};
use pinhole::scene::cull::CullStats;
use pinhole::trace::TraceStats;

/// `--stats`' culling line, when culling ran.
pub fn print_cull_stats(cull: Option<&pinhole::scene::cull::CullStats>, time: Option<Duration>) {
    if let Some(c) = cull {
        eprintln!(
            "{} ({:.1} ms with the bounds and the draw list)",
            describe(c),
            time.unwrap_or_default().as_secs_f64() * 1e3
        );
    }
}

/// `--stats`' lines of the rasterizer (`visibility`: the algorithm that ran).
pub fn print_raster_stats(stats: &RenderStats, visibility: Visibility) {
    let s = stats.setup;
    eprintln!(
        "raster: {} triangles: {} outside the view volume, {} culled, {} clipped, {} cover no pixel centre, {} drawn; {} fragments, {} passed the depth test, {} pixels shaded",
        s.triangles, s.outside, s.culled, s.clipped, s.empty, s.binned,
        stats.raster.fragments, stats.raster.depth_passed, stats.shaded
    );
    let v = stats.visibility;
    match visibility {
        Visibility::ZBuffer => {}
        Visibility::Painter => eprintln!(
            "visibility: painter: {} polygons sorted back to front",
            v.polygons
        ),
        Visibility::Newell => eprintln!(
            "visibility: newell: {} polygons, {} swaps, {} splits, {} pieces drawn{}",
            v.polygons,
            v.swaps,
            v.splits,
            v.pieces,
            if v.unresolved > 0 {
                format!(", {} unresolved", v.unresolved)
            } else {
                String::new()
            }
        ),
        Visibility::Bsp => eprintln!(
            "visibility: bsp: {} polygons, {} splits, tree of {} nodes holding {} polygons; {} back faces skipped, {} pieces drawn",
            v.polygons, v.splits, v.nodes, v.tree_polygons, v.back_faces, v.pieces
        ),
    }
    if v.transparent > 0 {
        eprintln!(
            "transparency: {} transparent pieces, {} fragments composited",
            v.transparent, stats.composited
        );
    }
    print_primitive_stats(&stats.primitives);
    let sh = stats.shadow;
    if sh.passes > 0 {
        eprintln!(
            "shadows: {} lights, {} depth passes of {}x{} grids cut to the view ({:.1} Mtexels, {:.1} MiB, {} fragments), built in {:.1} ms",
            sh.lights,
            sh.passes,
            sh.map_size,
            sh.map_size,
            sh.texels as f64 / 1e6,
            (sh.texels * 4) as f64 / (1 << 20) as f64,
            sh.fragments,
            sh.time.as_secs_f64() * 1e3
        );
    } else {
        eprintln!("shadows: none");
    }
}

/// `--stats`' lines of the ray tracer.
pub fn print_trace_stats(stats: &TraceStats) {
    let a = &stats.accel;
    eprintln!(
        "trace: {} built in {:.1} ms, {} nodes/cells, {:.1} MiB; {} primary, {} shadow, {} secondary rays; isa {}",
        a.kind,
        a.build.as_secs_f64() * 1e3,
        a.nodes,
        a.memory as f64 / (1 << 20) as f64,
        stats.primary_rays,
        stats.shadow_rays,
        stats.secondary_rays,
        pinhole::math::isa::active()
    );
    if let Some(i) = &a.instances {
        eprintln!(
            "trace: two levels: {} per-mesh {} structures under an instance BVH over {} instances",
            i.meshes, a.kind, i.instances
        );
    }
    if let Some(q) = &a.per_ray {
        eprintln!(
            "trace: per ray {:.1} nodes visited, {:.1} primitives tested",
            q.0, q.1
        );
    }
    print_primitive_stats(&stats.primitives);
}

/// `--stats`' line for points and lines (none when the scene has neither).
fn print_primitive_stats(p: &pinhole::frame::PrimitiveStats) {
    if p.lines + p.points > 0 {
        eprintln!(
            "points and lines: {} lines ({} drawn, the rest clipped away), {} points ({} drawn); {} fragments, {} passed the depth test",
            p.lines, p.lines_drawn, p.points, p.points_drawn, p.fragments, p.depth_passed
        );
    }
}

/// The `--stats` line of a culling pass.
fn describe(s: &CullStats) -> String {
    format!(
        "cull: {} nodes tested: {} outside, {} inside, {} intersecting; {} objects and {} spheres culled, {} of {} triangles culled",
        s.nodes_tested,
        s.nodes_outside,
        s.nodes_inside,
        s.nodes_intersecting,
        s.objects_culled,
        s.spheres_culled,
        s.triangles_culled,
        s.triangles_culled + s.triangles_kept
    )
}
