//! Procedural meshes: cube, UV sphere, torus, plane, cylinder, cone.
//!
//! Produced here from a few numbers; consumed by the scene builders (the
//! default scene, the CLI's `--shape`, tests), which place them in the world
//! like any loaded mesh.
//!
//! Conventions shared by every shape:
//! - centred at the origin of object coordinates; the cylinder and the cone
//!   stand along +y with their base at `y = -height / 2`;
//! - triangles counter-clockwise seen from outside, so the signed volume is
//!   positive and the geometric normals point outward;
//! - exact unit vertex normals from the analytic surface (flat on the faces
//!   of the cube and on the caps, smooth elsewhere);
//! - texture coordinates with `v = 0` at the bottom of the image, as in OBJ
//!   (see `scene::load`); `u` runs counter-clockwise around +y seen from above,
//!   so a map reads the right way round from outside;
//! - where `u` wraps around (sphere, torus, cylinder, cone), the seam column
//!   of vertices is duplicated with `u = 1`, and its positions are bitwise
//!   equal to the `u = 0` column (the angle is taken from the index modulo the
//!   segment count), so welding by position closes the surface exactly.
//!
//! Parameters come from users (the CLI, scene files), so the functions check
//! them and return [`Error::InvalidParameter`] instead of panicking: sizes
//! must be finite and positive, angular counts at least 3. Counts so large
//! that the mesh would exceed [`MAX_TRIANGLES`] return [`Error::Limits`].

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::mesh::Mesh;
use crate::error::{Error, Result};

/// The most triangles a procedural shape may have: the same memory budget
/// as `scene::load::MAX_TRIANGLES` (about 2 GB of vertices and indices).
pub const MAX_TRIANGLES: usize = 50_000_000;

/// An axis-aligned cube of edge `size`: 24 vertices (4 per face, so each face
/// has its own flat normal and a full `[0, 1]²` of texture coordinates), 12
/// triangles.
pub fn cube(size: f32) -> Result<Mesh> {
    positive("cube size", size)?;
    let h = size * 0.5;
    // Each face as (normal, u axis, v axis) with u × v = normal, so corners
    // taken in the order (−u−v, +u−v, +u+v, −u+v) run counter-clockwise
    // seen from outside.
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    let mut mesh = Mesh::default();
    for (n, u, v) in faces {
        debug_assert!(u.cross(v).abs_diff_eq(n, 0.0));
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.positions.push((n + su * u + sv * v) * h);
            mesh.normals.push(n);
            mesh.uvs.push(Vec2::new((su + 1.0) * 0.5, (sv + 1.0) * 0.5));
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
    }
    finish("cube", mesh)
}

/// A sphere of `radius` tessellated along meridians and parallels:
/// `segments` (≥ 3) slices around +y and `rings` (≥ 2) bands from pole to
/// pole. The poles get one vertex per slice (each with its own `u`) and one
/// triangle per slice; `2 · segments · (rings − 1)` triangles in all.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Result<Mesh> {
    positive("sphere radius", radius)?;
    at_least("sphere segments", segments, 3)?;
    at_least("sphere rings", rings, 2)?;
    limit(
        "sphere",
        2 * u128::from(segments) * (u128::from(rings) - 1),
        (u128::from(segments) + 1) * (u128::from(rings) + 1),
    )?;
    let (s, r) = (segments as usize, rings as usize);
    let mut mesh = Mesh::default();
    // Vertex (i, j): parallel i from the north pole (θ = 0) down, meridian j
    // (φ = 2π j / segments); i = 0 and i = rings are the poles.
    for i in 0..=r {
        let theta = PI * i as f32 / r as f32;
        let (sin_t, cos_t) = if i == 0 {
            (0.0, 1.0)
        } else if i == r {
            (0.0, -1.0)
        } else {
            theta.sin_cos()
        };
        for j in 0..=s {
            let (sin_p, cos_p) = angle(j, s).sin_cos();
            // −sin φ on z: φ grows counter-clockwise about +y seen from above.
            let n = Vec3::new(sin_t * cos_p, cos_t, -sin_t * sin_p);
            mesh.positions.push(n * radius);
            mesh.normals.push(n.normalize());
            // At the poles u sits mid-slice, where the slice's one triangle is.
            let u = if i == 0 || i == r {
                (j as f32 + 0.5) / s as f32
            } else {
                j as f32 / s as f32
            };
            mesh.uvs.push(Vec2::new(u, 1.0 - i as f32 / r as f32));
        }
    }
    let id = |i: usize, j: usize| (i * (s + 1) + j) as u32;
    for i in 0..r {
        for j in 0..s {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
            // ∂/∂θ × ∂/∂φ points outward, so (a, d, c) and (a, c, b) are
            // counter-clockwise; at a pole one of the two is degenerate.
            if i != r - 1 {
                mesh.triangles.push([a, d, c]);
            }
            if i != 0 {
                mesh.triangles.push([a, c, b]);
            }
        }
    }
    finish("sphere", mesh)
}

/// A ring torus around the y axis: the tube's centre circle has radius
/// `major`, the tube radius `minor` (0 < `minor` < `major`). `segments` (≥ 3)
/// steps around the ring, `sides` (≥ 3) around the tube;
/// `2 · segments · sides` triangles.
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Result<Mesh> {
    positive("torus major radius", major)?;
    positive("torus minor radius", minor)?;
    if minor >= major {
        return Err(Error::invalid(format!(
            "torus minor radius {minor} must be smaller than the major radius {major}"
        )));
    }
    at_least("torus segments", segments, 3)?;
    at_least("torus sides", sides, 3)?;
    limit(
        "torus",
        2 * u128::from(segments) * u128::from(sides),
        (u128::from(segments) + 1) * (u128::from(sides) + 1),
    )?;
    let (s, k) = (segments as usize, sides as usize);
    let mut mesh = Mesh::default();
    // Vertex (i, j): angle φ_i around the ring, ψ_j around the tube (ψ = 0 on
    // the outer equator, growing upward).
    for i in 0..=s {
        let (sin_p, cos_p) = angle(i, s).sin_cos();
        for j in 0..=k {
            let (sin_s, cos_s) = angle(j, k).sin_cos();
            let n = Vec3::new(cos_s * cos_p, sin_s, -cos_s * sin_p);
            let centre = Vec3::new(cos_p, 0.0, -sin_p) * major;
            mesh.positions.push(centre + n * minor);
            mesh.normals.push(n.normalize());
            mesh.uvs
                .push(Vec2::new(i as f32 / s as f32, j as f32 / k as f32));
        }
    }
    let id = |i: usize, j: usize| (i * (k + 1) + j) as u32;
    for i in 0..s {
        for j in 0..k {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            // ∂/∂φ × ∂/∂ψ points away from the tube's centre circle.
            mesh.triangles.push([a, b, c]);
            mesh.triangles.push([a, c, d]);
        }
    }
    finish("torus", mesh)
}

/// A rectangle of `size_x` by `size_z` in the plane y = 0, facing +y, cut
/// into `subdivisions` × `subdivisions` squares (≥ 1) of two triangles each.
/// Texture coordinates map `[0, 1]²` with `u` along +x and `v` along −z (seen
/// from above with −z up, the image reads upright).
pub fn plane(size_x: f32, size_z: f32, subdivisions: u32) -> Result<Mesh> {
    positive("plane size_x", size_x)?;
    positive("plane size_z", size_z)?;
    at_least("plane subdivisions", subdivisions, 1)?;
    let n = u128::from(subdivisions);
    limit("plane", 2 * n * n, (n + 1) * (n + 1))?;
    let d = subdivisions as usize;
    let mut mesh = Mesh::default();
    for j in 0..=d {
        let fz = j as f32 / d as f32;
        for i in 0..=d {
            let fx = i as f32 / d as f32;
            mesh.positions
                .push(Vec3::new((fx - 0.5) * size_x, 0.0, (fz - 0.5) * size_z));
            mesh.normals.push(Vec3::Y);
            mesh.uvs.push(Vec2::new(fx, 1.0 - fz));
        }
    }
    let id = |i: usize, j: usize| (j * (d + 1) + i) as u32;
    for j in 0..d {
        for i in 0..d {
            let (a, b, c, e) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            // +x × +z = −y, so the front (+y) side needs (a, c, b) order.
            mesh.triangles.push([a, c, b]);
            mesh.triangles.push([a, e, c]);
        }
    }
    finish("plane", mesh)
}

/// A closed cylinder of `radius` and `height` along +y, `segments` (≥ 3)
/// around: smooth sides, flat caps (each cap a fan around a centre vertex);
/// `4 · segments` triangles.
pub fn cylinder(radius: f32, height: f32, segments: u32) -> Result<Mesh> {
    positive("cylinder radius", radius)?;
    positive("cylinder height", height)?;
    at_least("cylinder segments", segments, 3)?;
    let n = u128::from(segments);
    limit("cylinder", 4 * n, 4 * n + 4)?;
    let s = segments as usize;
    let (y0, y1) = (-height * 0.5, height * 0.5);
    let mut mesh = Mesh::default();
    // Sides: a bottom and a top vertex per meridian, seam duplicated.
    for j in 0..=s {
        let dir = ring_dir(j, s);
        for (y, v) in [(y0, 0.0), (y1, 1.0)] {
            mesh.positions.push(dir * radius + Vec3::Y * y);
            mesh.normals.push(dir);
            mesh.uvs.push(Vec2::new(j as f32 / s as f32, v));
        }
    }
    for j in 0..s as u32 {
        let (a, d, b, c) = (2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3);
        // ∂/∂φ × ∂/∂y points outward: (a, b, c) with b the next meridian.
        mesh.triangles.push([a, b, c]);
        mesh.triangles.push([a, c, d]);
    }
    cap(&mut mesh, s, radius, y1, true);
    cap(&mut mesh, s, radius, y0, false);
    finish("cylinder", mesh)
}

/// A closed cone of base `radius` and `height` along +y, apex at
/// `y = height / 2`, `segments` (≥ 3) around: smooth sides with the slant
/// normal, a flat base cap; `2 · segments` triangles. The apex gets one
/// vertex per slice, whose normal is the slant normal at mid-slice.
pub fn cone(radius: f32, height: f32, segments: u32) -> Result<Mesh> {
    positive("cone radius", radius)?;
    positive("cone height", height)?;
    at_least("cone segments", segments, 3)?;
    let n = u128::from(segments);
    limit("cone", 2 * n, 3 * n + 3)?;
    let s = segments as usize;
    let (y0, y1) = (-height * 0.5, height * 0.5);
    // The side's normal leans up by the slope: (h · d + r · y) / |…| for the
    // horizontal direction d, perpendicular to the slant line (r·d … apex).
    let slant = |d: Vec3| (d * height + Vec3::Y * radius).normalize();
    let mut mesh = Mesh::default();
    for j in 0..=s {
        let dir = ring_dir(j, s);
        mesh.positions.push(dir * radius + Vec3::Y * y0);
        mesh.normals.push(slant(dir));
        mesh.uvs.push(Vec2::new(j as f32 / s as f32, 0.0));
    }
    let apex0 = mesh.positions.len() as u32;
    for j in 0..s {
        let mid = (j as f32 + 0.5) / s as f32;
        let (sin_p, cos_p) = (TAU * mid).sin_cos();
        mesh.positions.push(Vec3::Y * y1);
        mesh.normals.push(slant(Vec3::new(cos_p, 0.0, -sin_p)));
        mesh.uvs.push(Vec2::new(mid, 1.0));
    }
    for j in 0..s as u32 {
        mesh.triangles.push([j, j + 1, apex0 + j]);
    }
    cap(&mut mesh, s, radius, y0, false);
    finish("cone", mesh)
}

/// Appends a flat disc at height `y`: a centre vertex and a ring of
/// `segments` vertices, facing +y when `up`, −y otherwise. Texture
/// coordinates are the disc's projection onto `[0, 1]²` seen from outside.
fn cap(mesh: &mut Mesh, segments: usize, radius: f32, y: f32, up: bool) {
    let n = if up { Vec3::Y } else { Vec3::NEG_Y };
    let centre = mesh.positions.len() as u32;
    mesh.positions.push(Vec3::Y * y);
    mesh.normals.push(n);
    mesh.uvs.push(Vec2::splat(0.5));
    for j in 0..segments {
        let dir = ring_dir(j, segments);
        mesh.positions.push(dir * radius + Vec3::Y * y);
        mesh.normals.push(n);
        // Seen from above, −z is up in the image; from below, +z is.
        let v = if up { -dir.z } else { dir.z };
        mesh.uvs.push(Vec2::new(0.5 + 0.5 * dir.x, 0.5 + 0.5 * v));
    }
    let ring = |j: usize| centre + 1 + (j % segments) as u32;
    for j in 0..segments {
        // The ring runs counter-clockwise about +y, so it is the front
        // winding of the top cap and the back winding of the bottom one.
        if up {
            mesh.triangles.push([centre, ring(j), ring(j + 1)]);
        } else {
            mesh.triangles.push([centre, ring(j + 1), ring(j)]);
        }
    }
}

/// The angle of step `j` of `n` around a full turn; step `n` is step 0 again,
/// bit for bit, so seam vertices weld exactly.
fn angle(j: usize, n: usize) -> f32 {
    TAU * (j % n) as f32 / n as f32
}

/// The unit horizontal direction of step `j` of `n`, counter-clockwise about
/// +y seen from above, starting at +x.
fn ring_dir(j: usize, n: usize) -> Vec3 {
    let (sin_p, cos_p) = angle(j, n).sin_cos();
    Vec3::new(cos_p, 0.0, -sin_p)
}

fn positive(what: &str, value: f32) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{what} must be a finite positive number, got {value}"
        )))
    }
}

fn at_least(what: &str, value: u32, min: u32) -> Result<()> {
    if value >= min {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{what} must be at least {min}, got {value}"
        )))
    }
}

/// Refuses shapes beyond [`MAX_TRIANGLES`] (or whose vertex indices would not
/// fit in `u32`) before allocating anything.
fn limit(what: &str, triangles: u128, vertices: u128) -> Result<()> {
    if triangles > MAX_TRIANGLES as u128 || vertices > u128::from(u32::MAX) {
        return Err(Error::Limits(format!(
            "{what} with {triangles} triangles exceeds the limit of {MAX_TRIANGLES}"
        )));
    }
    Ok(())
}

fn finish(what: &str, mut mesh: Mesh) -> Result<Mesh> {
    mesh.validate(what)?;
    Ok(mesh)
}

/// The names [`named_shape`] knows, as `pinhole render --shape` lists them.
pub const SHAPE_NAMES: [&str; 5] = ["cube", "sphere", "torus", "cylinder", "cone"];

/// A shape by name, at the size `pinhole render --shape` draws it: `cube`
/// of edge 1, `sphere` of radius 0.5, `torus` of radii 0.5 and 0.2,
/// `cylinder` and `cone` of radius 0.5 and height 1, all centred on the
/// origin.
pub fn named_shape(name: &str) -> Result<Mesh> {
    match name {
        "cube" => cube(1.0),
        "sphere" => uv_sphere(0.5, 64, 32),
        "torus" => torus(0.5, 0.2, 64, 32),
        "cylinder" => cylinder(0.5, 1.0, 64),
        "cone" => cone(0.5, 1.0, 64),
        _ => Err(Error::invalid(format!(
            "unknown shape '{name}' (expected one of {})",
            SHAPE_NAMES.join(", ")
        ))),
    }
}
