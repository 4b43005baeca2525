//! Loaders (OBJ + MTL, PLY, STL) and procedural shapes: what they build, and
//! that every malformed input is an error that names the problem, never a
//! panic. Files are written under the system temp folder, one fresh folder
//! per test.

mod common;

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::{Vec2, Vec3};
use pinhole::geometry::procedural::{cone, cube, cylinder, plane, torus, uv_sphere};
use pinhole::geometry::Mesh;
use pinhole::scene::load::{self, load, load_model, MAX_TRIANGLES};
use pinhole::Error;

// ---------------------------------------------------------------------------
// Helpers

/// A fresh, empty folder under the system temp folder.
fn temp_dir() -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    // One folder per test run (`pinhole-loaders-<pid>`), one sub-folder per
    // call, so a run leaves one entry in the temporary folder, not dozens.
    let dir = std::env::temp_dir()
        .join(format!("pinhole-loaders-{}", std::process::id()))
        .join(NEXT.fetch_add(1, Ordering::Relaxed).to_string());
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `bytes` to a new file `name` in a fresh folder.
fn write(name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    write_in(&temp_dir(), name, bytes)
}

/// Writes `bytes` to the file `name` in `dir`.
fn write_in(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    fs::write(&path, bytes).unwrap();
    path
}

/// The line and message of the parse error `load` must return for `path`.
fn parse_error(path: &Path) -> (Option<usize>, String) {
    match load(path) {
        Err(Error::Parse {
            file,
            line,
            message,
        }) => {
            assert_eq!(file, path, "the error names another file");
            (line, message)
        }
        Err(other) => panic!("{}: expected a parse error, got {other:?}", path.display()),
        Ok(m) => panic!(
            "{}: expected a parse error, loaded {} triangles",
            path.display(),
            m.mesh.triangle_count()
        ),
    }
}

/// Asserts the parse error for `path` mentions every one of `words` (and is
/// at `line`, when given).
fn assert_parse_error(path: &Path, line: Option<usize>, words: &[&str]) {
    let (at, message) = parse_error(path);
    for w in words {
        assert!(
            message.to_lowercase().contains(&w.to_lowercase()),
            "{}: message {message:?} does not mention {w:?}",
            path.display()
        );
    }
    if line.is_some() {
        assert_eq!(at, line, "{}: wrong line for {message:?}", path.display());
    }
}

fn assert_unit_normals(mesh: &Mesh) {
    assert_eq!(mesh.normals.len(), mesh.positions.len());
    for n in &mesh.normals {
        assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} is not unit");
    }
}

/// The volume enclosed, positive when the triangles face outward
/// (divergence theorem over the triangles' cones to the origin).
fn signed_volume(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize].as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Welds vertices by position (bit for bit, −0 as +0).
fn weld(mesh: &Mesh) -> Vec<usize> {
    let mut ids = HashMap::new();
    mesh.positions
        .iter()
        .map(|p| {
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            let next = ids.len();
            *ids.entry(key).or_insert(next)
        })
        .collect()
}

/// Asserts the surface is closed and consistently oriented once welded by
/// position: every directed edge occurs exactly once and so does its
/// reverse, so each edge is shared by exactly two triangles.
fn assert_closed(what: &str, mesh: &Mesh) {
    let id = weld(mesh);
    let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| id[i as usize]);
        assert!(
            a != b && b != c && c != a,
            "{what}: degenerate triangle {t:?}"
        );
        for e in [(a, b), (b, c), (c, a)] {
            *edges.entry(e).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &edges {
        assert_eq!(n, 1, "{what}: directed edge {a}->{b} used {n} times");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "{what}: edge {a}->{b} has no opposite (a hole or a flipped triangle)"
        );
    }
}

/// Asserts every vertex normal agrees with the winding of the triangles
/// that use it.
fn assert_normals_follow_winding(what: &str, mesh: &Mesh) {
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let face = (b - a).cross(c - a).normalize();
        for &i in t {
            let n = mesh.normals[i as usize];
            assert!(
                face.dot(n) > 0.0,
                "{what}: vertex normal {n} disagrees with face normal {face}"
            );
        }
    }
}

fn assert_close(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: {got} is not within {rel} of {want}"
    );
}

// ---------------------------------------------------------------------------
// Procedural shapes

#[test]
fn cube_is_closed_flat_and_of_volume_s3() {
    let s = 2.5;
    let m = cube(s).unwrap();
    assert_eq!((m.positions.len(), m.triangle_count()), (24, 12));
    assert_eq!(m.uvs.len(), 24);
    assert_closed("cube", &m);
    assert_unit_normals(&m);
    assert_normals_follow_winding("cube", &m);
    assert_close("cube volume", signed_volume(&m), (s * s * s) as f64, 1e-6);
    // Flat: each normal is an axis, and the vertex lies on that face.
    for (p, n) in m.positions.iter().zip(&m.normals) {
        assert!(n.abs().max_element() == 1.0 && n.abs().element_sum() == 1.0);
        assert!((p.dot(*n) - s / 2.0).abs() < 1e-6);
    }
    let b = m.bounds();
    assert_eq!(
        (b.min, b.max),
        (Vec3::splat(-s / 2.0), Vec3::splat(s / 2.0))
    );
}

#[test]
fn sphere_is_closed_outward_and_of_volume_four_thirds_pi_r3() {
    let r = 1.5;
    let m = uv_sphere(r, 64, 32).unwrap();
    assert_eq!(m.triangle_count(), 2 * 64 * 31);
    assert_closed("sphere", &m);
    assert_unit_normals(&m);
    assert_normals_follow_winding("sphere", &m);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        assert!(
            (p.length() - r).abs() < 1e-5,
            "vertex {p} is off the sphere"
        );
        assert!(
            (*p / r - *n).length() < 1e-5,
            "normal {n} is not radial at {p}"
        );
    }
    let v = signed_volume(&m);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * (r as f64).powi(3);
    // An inscribed tessellation: a little less than the sphere, by O(1/n²).
    assert!(v < exact);
    assert_close("sphere volume", v, exact, 0.01);
}

#[test]
fn torus_is_closed_outward_and_of_volume_2pi2_r_r2() {
    let (big, small) = (2.0f32, 0.5f32);
    let m = torus(big, small, 96, 48).unwrap();
    assert_eq!(m.triangle_count(), 2 * 96 * 48);
    assert_closed("torus", &m);
    assert_unit_normals(&m);
    assert_normals_follow_winding("torus", &m);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        let centre = Vec3::new(p.x, 0.0, p.z).normalize() * big;
        assert!(((*p - centre).length() - small).abs() < 1e-5);
        assert!(
            ((*p - centre) / small - *n).length() < 1e-4,
            "normal {n} at {p}"
        );
    }
    let exact = 2.0 * std::f64::consts::PI.powi(2) * big as f64 * (small as f64).powi(2);
    assert_close("torus volume", signed_volume(&m), exact, 0.01);
}

#[test]
fn cylinder_is_closed_outward_and_of_volume_pi_r2_h() {
    let (r, h, n) = (0.75f32, 3.0f32, 48u32);
    let m = cylinder(r, h, n).unwrap();
    assert_eq!(m.triangle_count(), 4 * n as usize);
    assert_closed("cylinder", &m);
    assert_unit_normals(&m);
    assert_normals_follow_winding("cylinder", &m);
    let b = m.bounds();
    assert!((b.min.y + h / 2.0).abs() < 1e-6 && (b.max.y - h / 2.0).abs() < 1e-6);
    for (p, nrm) in m.positions.iter().zip(&m.normals) {
        assert!(p.dot(*nrm) > 0.0, "normal {nrm} points inward at {p}");
    }
    // The tessellation is a prism over a regular n-gon: exact, then close.
    let polygon =
        0.5 * n as f64 * (r as f64).powi(2) * (2.0 * std::f64::consts::PI / n as f64).sin();
    assert_close(
        "cylinder prism volume",
        signed_volume(&m),
        polygon * h as f64,
        1e-5,
    );
    let exact = std::f64::consts::PI * (r as f64).powi(2) * h as f64;
    assert_close("cylinder volume", signed_volume(&m), exact, 0.01);
}

#[test]
fn cone_is_closed_outward_and_of_volume_pi_r2_h_over_3() {
    let (r, h, n) = (1.0f32, 2.0f32, 64u32);
    let m = cone(r, h, n).unwrap();
    assert_eq!(m.triangle_count(), 2 * n as usize);
    assert_closed("cone", &m);
    assert_unit_normals(&m);
    assert_normals_follow_winding("cone", &m);
    for (p, nrm) in m.positions.iter().zip(&m.normals) {
        assert!(p.dot(*nrm) > 0.0, "normal {nrm} points inward at {p}");
    }
    let polygon =
        0.5 * n as f64 * (r as f64).powi(2) * (2.0 * std::f64::consts::PI / n as f64).sin();
    assert_close(
        "cone pyramid volume",
        signed_volume(&m),
        polygon * h as f64 / 3.0,
        1e-5,
    );
    let exact = std::f64::consts::PI * (r as f64).powi(2) * h as f64 / 3.0;
    assert_close("cone volume", signed_volume(&m), exact, 0.01);
    // The side normal is perpendicular to the slant line from rim to apex.
    let rim = Vec3::new(r, -h / 2.0, 0.0);
    let apex = Vec3::new(0.0, h / 2.0, 0.0);
    let i = m.positions.iter().position(|p| *p == rim).unwrap();
    assert!(m.normals[i].dot((apex - rim).normalize()).abs() < 1e-6);
}

#[test]
fn plane_faces_up_and_covers_its_rectangle() {
    let m = plane(4.0, 2.0, 3).unwrap();
    assert_eq!((m.positions.len(), m.triangle_count()), (16, 18));
    assert_unit_normals(&m);
    assert!(m.normals.iter().all(|n| *n == Vec3::Y));
    assert_normals_follow_winding("plane", &m);
    let area: f32 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            0.5 * (b - a).cross(c - a).dot(Vec3::Y)
        })
        .sum();
    assert!((area - 8.0).abs() < 1e-5, "signed area {area}");
    let b = m.bounds();
    assert_eq!(
        (b.min, b.max),
        (Vec3::new(-2.0, 0.0, -1.0), Vec3::new(2.0, 0.0, 1.0))
    );
    // u along +x, v along −z: the far left corner is the image's top left.
    let i = m
        .positions
        .iter()
        .position(|p| *p == Vec3::new(-2.0, 0.0, -1.0))
        .unwrap();
    assert_eq!(m.uvs[i], Vec2::new(0.0, 1.0));
}

#[test]
fn procedural_shapes_reject_bad_parameters() {
    let cases: Vec<(&str, pinhole::Result<Mesh>, &str)> = vec![
        ("cube 0", cube(0.0), "cube size"),
        ("cube nan", cube(f32::NAN), "cube size"),
        ("sphere r<0", uv_sphere(-1.0, 8, 8), "sphere radius"),
        (
            "sphere segments",
            uv_sphere(1.0, 2, 8),
            "segments must be at least 3",
        ),
        (
            "sphere rings",
            uv_sphere(1.0, 8, 1),
            "rings must be at least 2",
        ),
        (
            "torus minor",
            torus(1.0, 1.0, 8, 8),
            "smaller than the major",
        ),
        (
            "torus sides",
            torus(2.0, 1.0, 8, 2),
            "sides must be at least 3",
        ),
        ("torus inf", torus(f32::INFINITY, 1.0, 8, 8), "major radius"),
        (
            "plane 0 subdiv",
            plane(1.0, 1.0, 0),
            "subdivisions must be at least 1",
        ),
        ("plane size", plane(1.0, -2.0, 1), "size_z"),
        ("cylinder h", cylinder(1.0, 0.0, 8), "cylinder height"),
        (
            "cylinder segments",
            cylinder(1.0, 1.0, 0),
            "segments must be at least 3",
        ),
        ("cone r", cone(-0.5, 1.0, 8), "cone radius"),
        (
            "cone segments",
            cone(1.0, 1.0, 2),
            "segments must be at least 3",
        ),
    ];
    for (what, result, words) in cases {
        match result {
            Err(Error::InvalidParameter(m)) => {
                assert!(m.contains(words), "{what}: {m:?} lacks {words:?}")
            }
            other => panic!("{what}: expected InvalidParameter, got {other:?}"),
        }
    }
    assert!(matches!(
        uv_sphere(1.0, u32::MAX, u32::MAX),
        Err(Error::Limits(_))
    ));
    assert!(matches!(plane(1.0, 1.0, 100_000), Err(Error::Limits(_))));
}

// ---------------------------------------------------------------------------
// OBJ

const QUAD_AND_PENTAGON_OBJ: &str = "\
# a quad and a pentagon with two materials
mtllib shapes.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 3 0 0
v 3.5 1 0
v 2.5 2 0
v 1.5 1 0
usemtl red
f 1 2 3 4
usemtl blue
f 5 6 7 8 9
";

const SHAPES_MTL: &str = "\
newmtl red
Ka 0.1 0 0
Kd 0.8 0.1 0.1
Ks 0.5 0.5 0.5
Ns 50
Ke 0.2 0 0
d 0.75
illum 2
map_Kd red.png

newmtl blue
Kd 0 0 1
Tr 0.25
";

#[test]
fn obj_polygons_are_triangulated_and_materials_mapped() {
    let dir = temp_dir();
    let path = dir.join("shapes.obj");
    fs::write(&path, QUAD_AND_PENTAGON_OBJ).unwrap();
    fs::write(dir.join("shapes.mtl"), SHAPES_MTL).unwrap();
    let model = load(&path).unwrap();
    // `map_Kd red.png` names a file that is not there: a warning, not a failure.
    assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
    assert!(
        model.warnings[0].contains("red.png"),
        "{:?}",
        model.warnings
    );
    let m = &model.mesh;
    // A quad is 2 triangles, a pentagon 3.
    assert_eq!(m.triangle_count(), 5);
    assert_eq!(m.positions.len(), 9);
    assert_eq!(m.material_ids, vec![0, 0, 1, 1, 1]);
    let mats = &model.materials;
    assert_eq!(mats.len(), 2);
    let red = &mats[0];
    assert_eq!(red.name, "red");
    assert_eq!(red.ambient, Vec3::new(0.1, 0.0, 0.0));
    assert_eq!(red.diffuse, Vec3::new(0.8, 0.1, 0.1));
    assert_eq!(red.specular, Vec3::splat(0.5));
    assert_eq!(red.shininess, 50.0);
    assert_eq!(red.emissive, Vec3::new(0.2, 0.0, 0.0));
    assert_eq!(red.opacity, 0.75);
    let blue = &mats[1];
    assert_eq!(blue.name, "blue");
    assert_eq!(blue.diffuse, Vec3::Z);
    assert_eq!(blue.ambient, Vec3::Z, "a missing Ka follows Kd");
    assert_eq!(blue.opacity, 0.75, "opacity is 1 - Tr");
    // Every triangle keeps the polygon's counter-clockwise winding (+z).
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        assert!((b - a).cross(c - a).z > 0.0);
    }
    let area: f32 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            0.5 * (b - a).cross(c - a).z
        })
        .sum();
    // Unit square + the pentagon (shoelace: 2.5).
    assert!((area - 3.5).abs() < 1e-5, "area {area}");
}

#[test]
fn obj_without_normals_gets_smooth_unit_normals() {
    // A closed tetrahedron, counter-clockwise from outside, no `vn`.
    let path = write(
        "tetra.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    );
    let (m, mats) = load_model(&path).unwrap();
    assert_eq!(mats, vec![pinhole::scene::Material::default()]);
    assert!(m.material_ids.is_empty());
    assert_unit_normals(&m);
    // Smooth normals at sharp corners need not agree with every face, but
    // they point away from the centre.
    let centre = Vec3::splat(0.25);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        assert!(n.dot(*p - centre) > 0.0, "normal {n} at {p}");
    }
    // The apex at the origin averages its three faces: −(1, 1, 1)/√3.
    let n0 = m.normals[0];
    assert!((n0 - Vec3::splat(-1.0).normalize()).length() < 1e-5, "{n0}");
    assert!(signed_volume(&m) > 0.0);
}

#[test]
fn obj_keeps_normals_and_uvs_and_merges_objects() {
    let path = write(
        "two.obj",
        "\
o first
v 0 0 0
v 1 0 0
v 0 1 0
vt 0 0
vt 1 0
vt 0 1
vn 0 0 2
f 1/1/1 2/2/1 3/3/1
o second
v 5 0 0
v 6 0 0
v 5 1 0
f -3//1 -2//1 -1//1
",
    );
    let m = load(&path).unwrap().mesh;
    assert_eq!(m.triangle_count(), 2);
    assert_eq!(m.positions.len(), 6);
    // The given normal, normalized; uvs as written (no flip).
    assert!(m.normals.iter().all(|n| *n == Vec3::Z));
    assert_eq!(&m.uvs[..3], &[Vec2::ZERO, Vec2::X, Vec2::Y]);
    assert_eq!(m.uvs.len(), 6, "the object without uvs gets (0, 0)");
    // The second object's triangle, found through the merged indices.
    let t = m.triangles[1].map(|i| m.positions[i as usize]);
    assert_eq!(
        t,
        [
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0)
        ]
    );
}

#[test]
fn obj_missing_mtl_loads_with_default_material_and_a_warning() {
    let path = write("nomtl.obj", QUAD_AND_PENTAGON_OBJ);
    let model = load(&path).unwrap();
    assert_eq!(model.mesh.triangle_count(), 5);
    assert_eq!(model.materials, vec![pinhole::scene::Material::default()]);
    assert!(model.mesh.material_ids.is_empty());
    assert_eq!(model.warnings.len(), 1);
    assert!(
        model.warnings[0].contains("shapes.mtl"),
        "{:?}",
        model.warnings
    );
}

#[test]
fn obj_faces_without_material_get_an_appended_default() {
    let dir = temp_dir();
    fs::write(dir.join("shapes.mtl"), SHAPES_MTL).unwrap();
    let path = dir.join("mixed.obj");
    fs::write(
        &path,
        "mtllib shapes.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl blue\nf 1 3 2\nusemtl nosuch\nf 2 1 3\n",
    )
    .unwrap();
    let model = load(&path).unwrap();
    assert_eq!(model.materials.len(), 3);
    assert_eq!(model.materials[2], pinhole::scene::Material::default());
    assert_eq!(model.mesh.material_ids, vec![2, 1, 2]);
}

#[test]
fn obj_malformed_inputs_are_parse_errors_with_lines() {
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: Vec<(&str, String, Option<usize>, Vec<&str>)> = vec![
        (
            "non-numeric",
            "v 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            vec!["position"],
        ),
        (
            "too few",
            "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            vec!["3 numbers"],
        ),
        (
            "bad normal",
            format!("{tri}vn 0 x 1\nf 1//1 2//1 3//1\n"),
            Some(4),
            vec!["normal"],
        ),
        (
            "out of range",
            format!("{tri}f 1 2 9\n"),
            Some(4),
            vec!["vertex index 9", "out of range"],
        ),
        (
            "negative out of range",
            format!("{tri}f 1 2 -4\n"),
            Some(4),
            vec!["-4", "out of range"],
        ),
        (
            "zero index",
            format!("{tri}f 0 1 2\n"),
            Some(4),
            vec!["index 0"],
        ),
        (
            "zero uv index",
            format!("{tri}vt 0 0\nf 1/0 2/1 3/1\n"),
            Some(5),
            vec!["texture coordinate index 0"],
        ),
        // tobj 4.0 panics on this one (overflow) without the checking pass.
        (
            "relative uv index",
            format!("{tri}vt 0 0\nf 1/-9 2/-9 3/-9\n"),
            Some(5),
            vec!["texture coordinate index -9"],
        ),
        (
            "normal index",
            format!("{tri}vn 0 0 1\nf 1//2 2//1 3//1\n"),
            Some(5),
            vec!["normal index 2"],
        ),
        (
            "huge index",
            format!("{tri}f 1 2 99999999999999999999\n"),
            Some(4),
            vec!["not an integer"],
        ),
        (
            "text index",
            format!("{tri}f a b c\n"),
            Some(4),
            vec!["not an integer"],
        ),
        (
            "four parts",
            format!("{tri}f 1/1/1/1 2 3\n"),
            Some(4),
            vec!["1/1/1/1"],
        ),
        (
            "two corners",
            format!("{tri}f 1 2\n"),
            Some(4),
            vec!["at least 3"],
        ),
        (
            "nan",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            vec!["non-finite"],
        ),
        (
            "inf",
            "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n".into(),
            Some(3),
            vec!["non-finite"],
        ),
        (
            "overflow",
            "v 0 0 1e39\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(1),
            vec!["non-finite"],
        ),
        (
            "w zero",
            "v 0 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(1),
            vec!["w = 0"],
        ),
        (
            "tiny w",
            "v 1 0 0 1e-45\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(1),
            vec!["non-finite"],
        ),
        // A nan normal or texture coordinate loads (tests/liberal.rs).
        ("no faces", tri.into(), None, vec!["nothing to draw"]),
        ("empty", String::new(), None, vec!["nothing to draw"]),
    ];
    for (what, text, line, words) in cases {
        let path = write(&format!("{}.obj", what.replace(' ', "-")), text);
        let (at, message) = parse_error(&path);
        for w in &words {
            assert!(message.contains(w), "{what}: {message:?} lacks {w:?}");
        }
        assert_eq!(at, line, "{what}: {message}");
    }
    // Text that is not UTF-8 is read as Latin-1 (tests/liberal.rs).
}

#[test]
fn obj_malformed_mtl_is_a_parse_error_on_the_mtl() {
    let cases = [
        // tobj 4.0 panics on a colour with two numbers.
        ("Kd 0.5 0.5", 2, "expected 3 numbers"),
        ("Kd 0.5 x 1", 2, "'x' is not a number"),
        ("Ns", 2, "expected 1 number"),
        // `d nan` is ignored with a warning (tests/liberal.rs).
        // Too few numbers, or a word that is not one, even where extra
        // numbers would be let pass, and with a comment after them.
        ("Tr", 2, "Tr: expected 1 number, found 0"),
        ("Tr # none", 2, "Tr: expected 1 number, found 0"),
        ("Tr 0 x", 2, "Tr: 'x' is not a number"),
        (
            "Ka # nothing",
            2,
            "Ka: expected 3 numbers (r g b) or 1, found 0",
        ),
        (
            "Kd 0.5 0.5 # two",
            2,
            "Kd: expected 3 numbers (r g b) or 1, found 2",
        ),
        ("Kd 1 1 1 x", 2, "Kd: 'x' is not a number"),
        // MSVC's `1.#INF` and a `newmtl` without a name load with a
        // warning (tests/liberal.rs).
    ];
    for (bad, line, words) in cases {
        let dir = temp_dir();
        fs::write(dir.join("m.mtl"), format!("newmtl a\n{bad}\n")).unwrap();
        let path = dir.join("m.obj");
        fs::write(
            &path,
            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
        )
        .unwrap();
        match load(&path) {
            Err(Error::Parse {
                file,
                line: at,
                message,
            }) => {
                assert!(file.ends_with("m.mtl"), "{bad}: error names {file:?}");
                assert_eq!(at, Some(line), "{bad}");
                assert!(
                    message.contains(words),
                    "{bad}: {message:?} lacks {words:?}"
                );
            }
            other => panic!("{bad}: expected a parse error, got {other:?}"),
        }
    }
    let dir = temp_dir();
    fs::write(dir.join("m.mtl"), "Kd 1 1 1\n").unwrap();
    let path = dir.join("m.obj");
    fs::write(&path, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(load(&path)
        .unwrap_err()
        .to_string()
        .contains("before any 'newmtl'"));
}

/// A one-triangle OBJ using material `use` from `m.mtl` (holding `mtl`) in
/// a fresh folder, loaded.
fn load_with_mtl(dir: &Path, mtl: &str, obj_tail: &str) -> load::Model {
    fs::write(dir.join("m.mtl"), mtl).unwrap();
    let path = dir.join("m.obj");
    fs::write(
        &path,
        format!("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n{obj_tail}"),
    )
    .unwrap();
    load(&path).unwrap()
}

#[test]
fn trailing_comments_are_ignored_on_every_obj_and_mtl_statement() {
    let dir = temp_dir();
    let img = image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 255, 255, 255]));
    img.save(dir.join("tex.png")).unwrap();
    img.save(dir.join("tex#2.png")).unwrap();
    let mtl = "\
# McGuire's Cornell boxes comment their colours
newmtl wall # Red
  Ka 0.63 0.065 0.05 # Red
  Kd 0.5 0.25 0.125\t# tab before the comment
  Ks 0.1 #grey, no space after the hash
  Ns 10 # shiny
  d 0.5 # half
  map_Kd tex.png # the texture
newmtl plain#1
  Kd 1 1 1
  map_Kd tex#2.png
";
    let model = load_with_mtl(
        &dir,
        mtl,
        "usemtl wall # the red one\nf 1 2 3 # a triangle\nusemtl plain#1\nf 1 3 2\n",
    );
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let [wall, plain] = &model.materials[..] else {
        panic!("{:?}", model.materials);
    };
    assert_eq!(wall.name, "wall");
    assert_eq!(wall.ambient, Vec3::new(0.63, 0.065, 0.05));
    assert_eq!(wall.diffuse, Vec3::new(0.5, 0.25, 0.125));
    assert_eq!(wall.specular, Vec3::splat(0.1));
    assert_eq!(wall.shininess, 10.0);
    assert_eq!(wall.opacity, 0.5);
    assert!(wall.diffuse_map.is_some(), "map_Kd with a comment after it");
    // A `#` inside a word is kept: names and file names may hold one.
    assert_eq!(plain.name, "plain#1");
    assert!(plain.diffuse_map.is_some(), "map_Kd tex#2.png");
    // `usemtl NAME # comment` finds NAME, and `f … # comment` is a face.
    assert_eq!(model.mesh.material_ids, vec![0, 1]);
}

#[test]
fn obj_comments_after_coordinates_and_faces_are_cut() {
    let path = write(
        "c.obj",
        "v 0 0 0 # origin\nv 1 0 0 #x\nv 0 1 0\t# y\nvn 0 0 1 # up\nf 1//1 2//1 3//1 # one\n",
    );
    let model = load(&path).unwrap();
    assert_eq!(model.mesh.triangle_count(), 1);
    assert_eq!(model.mesh.positions[1], Vec3::X);
    // What the comment hides is not read: this face has only two corners.
    let path = write("c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 # 3\n");
    assert_parse_error(&path, Some(4), &["at least 3 vertices", "has 2"]);
    // A `#` inside a word stays: MSVC's `1.#INF` is no number, not `1.`.
    let path = write("c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 1.#INF\nf 1 2 3\n");
    assert_parse_error(&path, Some(3), &["vertex position"]);
}

#[test]
fn mtl_extra_numbers_use_the_first_with_one_warning_per_kind() {
    let dir = temp_dir();
    // McGuire's teapot writes `Tr 0  0`; the others are as real writers do.
    let mtl = "\
newmtl a
Tr 0  0
Ns 10 20
Ni 1.5 1.0
Kd 0.5 0.25 0.125 1
d 1 1 # d wins over Tr
newmtl b
Tr 0.25 0
Ns 30 40 50
";
    let model = load_with_mtl(&dir, mtl, "usemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n");
    let [a, b] = &model.materials[..] else {
        panic!("{:?}", model.materials);
    };
    assert_eq!(a.shininess, 10.0);
    assert_eq!(a.ior, 1.5);
    assert_eq!(a.diffuse, Vec3::new(0.5, 0.25, 0.125));
    assert_eq!(a.opacity, 1.0);
    assert_eq!(b.opacity, 0.75, "the first number of Tr is used");
    assert_eq!(b.shininess, 30.0);
    // One warning per statement kind, at its first such line.
    let w = &model.warnings;
    assert_eq!(w.len(), 5, "{w:#?}");
    for (at, what) in [
        ("m.mtl:2:", "Tr takes 1 number, found 2"),
        ("m.mtl:3:", "Ns takes 1 number, found 2"),
        ("m.mtl:4:", "Ni takes 1 number, found 2"),
        ("m.mtl:5:", "Kd takes 3 numbers (r g b) or 1, found 4"),
        ("m.mtl:6:", "d takes 1 number, found 2"),
    ] {
        assert!(
            w.iter().any(|w| w.contains(at) && w.contains(what)),
            "no warning {at} {what}: {w:#?}"
        );
    }
    // Without extra numbers, no warning.
    let model = load_with_mtl(&temp_dir(), "newmtl a\nTr 0\n", "usemtl a\nf 1 2 3\n");
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

/// Every OBJ under `../shared/assets` whose `mtllib` names a file that
/// exists, found by walking the folder (read in place, never copied).
fn shared_objs_with_mtl(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            shared_objs_with_mtl(&path, out);
            continue;
        }
        if !path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
        {
            continue;
        }
        let text = String::from_utf8_lossy(&fs::read(&path).unwrap()).into_owned();
        let folder = path.parent().unwrap();
        let has_mtl = text.lines().any(|l| {
            let Some(names) = l.trim_start().strip_prefix("mtllib") else {
                return false;
            };
            let names = names.trim();
            folder.join(names).is_file()
                || names.split_whitespace().any(|n| folder.join(n).is_file())
        });
        if has_mtl {
            out.push(path);
        }
    }
}

#[test]
fn every_shared_obj_with_an_mtl_loads() {
    let dir = common::assets_dir();
    if common::absent(&dir) {
        return;
    }
    // tinyobjloader's edge cases that are broken on purpose, each with the
    // error it must still give (on the OBJ, not its MTL).
    let known_failures = [
        ("invalid-face-definition.obj", "at least 3 vertices"),
        ("issue-140-zero-face-idx.obj", "index 0 is invalid"),
        // Only `usemtl`, `newmtl` and `Ka` lines: no geometry.
        ("issue-356-leading-spaces-newmtl.obj", "nothing to draw"),
        // `nan`, `inf` and MSVC's `1.#IND` as coordinates.
        ("test-nan.obj", "vertex position"),
    ];
    let mut objs = Vec::new();
    shared_objs_with_mtl(&dir, &mut objs);
    let mut loaded = 0;
    for path in &objs {
        let name = path.file_name().unwrap().to_string_lossy();
        let result = load(path);
        match known_failures.iter().find(|(n, _)| *n == name) {
            Some((_, why)) => match result {
                Err(Error::Parse { file, message, .. }) => {
                    assert_eq!(&file, path, "{name}: {message}");
                    assert!(message.contains(why), "{name}: {message}");
                }
                other => panic!("{name} is listed as failing with {why:?}: {other:?}"),
            },
            None => {
                let model = result.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                // line-prim.obj and points-prim.obj are lines and points.
                assert!(model.mesh.triangle_count() > 0 || !model.primitives.is_empty());
                loaded += 1;
            }
        }
    }
    println!("{loaded} shared OBJs with an MTL load");
    // McGuire's ten Cornell boxes, the teapot, the conference room,
    // Sponza and tinyobjloader's good cases; finding none would pass
    // vacuously.
    assert!(loaded >= 40, "only {loaded} of {} loaded", objs.len());
}

// ---------------------------------------------------------------------------
// Dispatch and files

#[test]
fn dispatch_by_extension_and_io_errors() {
    let dir = temp_dir();
    for name in ["missing.obj", "missing.PLY", "missing.stl"] {
        let path = dir.join(name);
        match load(&path) {
            Err(Error::Io { path: p, .. }) => assert_eq!(p, path),
            other => panic!("{name}: expected an Io error, got {other:?}"),
        }
    }
    let path = write("model.fbx", "whatever");
    match load(&path) {
        Err(Error::Unsupported(m)) => {
            assert!(m.contains("fbx") && m.contains("obj, ply, stl"), "{m}")
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
    let path = write("noext", "v 0 0 0");
    assert!(matches!(load(&path), Err(Error::Unsupported(_))));
    // Extensions in any case.
    let path = write("UPPER.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(load(&path).unwrap().mesh.triangle_count(), 1);
    // A folder is not a readable file.
    match load(&temp_dir().join("folder.obj").tap_mkdir()) {
        Err(Error::Io { .. }) => {}
        other => panic!("expected an Io error for a folder, got {other:?}"),
    }
    assert_eq!(load::SUPPORTED_EXTENSIONS, ["obj", "ply", "stl"]);
}

trait TapMkdir {
    fn tap_mkdir(self) -> Self;
}

impl TapMkdir for PathBuf {
    fn tap_mkdir(self) -> Self {
        fs::create_dir_all(&self).unwrap();
        self
    }
}

// ---------------------------------------------------------------------------
// PLY

/// A small mesh with a quad, a triangle and a pentagon (fans: 2 + 1 + 3),
/// normals and uvs, for writing in every PLY encoding.
struct PlyMesh {
    positions: Vec<[f32; 3]>,
    faces: Vec<Vec<u32>>,
}

fn ply_mesh() -> PlyMesh {
    PlyMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, 0.5, 1.0],
            [2.0, 0.0, 0.5],
            [2.5, 1.0, -0.25],
        ],
        faces: vec![vec![0, 1, 2, 3], vec![1, 5, 2], vec![2, 5, 6, 4, 3]],
    }
}

#[derive(Clone, Copy, PartialEq)]
enum PlyFormat {
    Ascii,
    Le,
    Be,
}

/// Writes `mesh` as PLY with float x y z, nx ny nz, u v, a skipped colour,
/// `list uchar int vertex_indices` faces with a skipped trailing property,
/// and a skipped extra element.
fn write_ply(format: PlyFormat, mesh: &PlyMesh) -> Vec<u8> {
    let name = match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::Le => "binary_little_endian",
        PlyFormat::Be => "binary_big_endian",
    };
    let mut out = format!(
        "ply\nformat {name} 1.0\ncomment written by the pinhole tests\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         property float u\nproperty float v\nproperty uchar red\n\
         element face {}\nproperty list uchar int vertex_indices\nproperty int flags\n\
         element extra 2\nproperty short a\nproperty list uchar float b\n\
         end_header\n",
        mesh.positions.len(),
        mesh.faces.len()
    )
    .into_bytes();
    let f32s = |out: &mut Vec<u8>, v: f32| match format {
        PlyFormat::Le => out.extend(v.to_le_bytes()),
        _ => out.extend(v.to_be_bytes()),
    };
    let i32s = |out: &mut Vec<u8>, v: i32| match format {
        PlyFormat::Le => out.extend(v.to_le_bytes()),
        _ => out.extend(v.to_be_bytes()),
    };
    for (i, p) in mesh.positions.iter().enumerate() {
        let n = Vec3::from_array(*p).normalize_or(Vec3::Z).to_array();
        let uv = [p[0] * 0.25, p[1] * 0.5];
        if format == PlyFormat::Ascii {
            let line = format!(
                "{} {} {} {} {} {} {} {} {}\n",
                p[0],
                p[1],
                p[2],
                n[0],
                n[1],
                n[2],
                uv[0],
                uv[1],
                i * 10
            );
            out.extend(line.into_bytes());
        } else {
            for v in p.iter().chain(&n).chain(&uv) {
                f32s(&mut out, *v);
            }
            out.push((i * 10) as u8);
        }
    }
    for f in &mesh.faces {
        if format == PlyFormat::Ascii {
            let ids: Vec<String> = f.iter().map(|i| i.to_string()).collect();
            out.extend(format!("{} {} 7\n", f.len(), ids.join(" ")).into_bytes());
        } else {
            out.push(f.len() as u8);
            for &i in f {
                i32s(&mut out, i as i32);
            }
            i32s(&mut out, 7);
        }
    }
    for _ in 0..2 {
        if format == PlyFormat::Ascii {
            out.extend(b"-3 2 0.5 1.5\n");
        } else {
            match format {
                PlyFormat::Le => out.extend((-3i16).to_le_bytes()),
                _ => out.extend((-3i16).to_be_bytes()),
            }
            out.push(2);
            f32s(&mut out, 0.5);
            f32s(&mut out, 1.5);
        }
    }
    out
}

fn assert_same_mesh(what: &str, a: &Mesh, b: &Mesh) {
    assert_eq!(a.positions, b.positions, "{what}: positions");
    assert_eq!(a.normals, b.normals, "{what}: normals");
    assert_eq!(a.uvs, b.uvs, "{what}: uvs");
    assert_eq!(a.triangles, b.triangles, "{what}: triangles");
    assert_eq!(a.material_ids, b.material_ids, "{what}: material ids");
}

#[test]
fn ply_ascii_and_binary_encodings_load_the_same_mesh() {
    let mesh = ply_mesh();
    let load_as = |f: PlyFormat, name: &str| {
        let model = load(&write(name, write_ply(f, &mesh))).unwrap();
        assert!(model.warnings.is_empty(), "{name}: {:?}", model.warnings);
        model.mesh
    };
    let ascii = load_as(PlyFormat::Ascii, "m-ascii.ply");
    let le = load_as(PlyFormat::Le, "m-le.ply");
    let be = load_as(PlyFormat::Be, "m-be.ply");
    assert_eq!(ascii.triangle_count(), 2 + 1 + 3);
    assert_eq!(ascii.positions.len(), 7);
    let want: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| Vec3::from_array(*p))
        .collect();
    assert_eq!(ascii.positions, want);
    assert_eq!(ascii.uvs[6], Vec2::new(2.5 * 0.25, 0.5));
    // Fans around each polygon's first vertex, in order.
    assert_eq!(&ascii.triangles[..3], &[[0, 1, 2], [0, 2, 3], [1, 5, 2]]);
    assert_eq!(ascii.triangles[5], [2, 4, 3]);
    assert_unit_normals(&ascii);
    assert_same_mesh("ascii vs little-endian", &ascii, &le);
    assert_same_mesh("ascii vs big-endian", &ascii, &be);
}

#[test]
fn ply_double_coordinates_and_other_index_types() {
    // double x y z, no normals, `vertex_index` as `list ushort uint`.
    let mut out = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\n\
        property double x\nproperty double y\nproperty double z\n\
        element face 1\nproperty list ushort uint vertex_index\nend_header\n"
        .to_vec();
    for p in [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for v in p {
            out.extend(v.to_be_bytes());
        }
    }
    out.extend(3u16.to_be_bytes());
    for i in [0u32, 1, 2] {
        out.extend(i.to_be_bytes());
    }
    let m = load(&write("double.ply", out)).unwrap().mesh;
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert!(m.uvs.is_empty());
    assert!(
        m.normals.iter().all(|n| *n == Vec3::Z),
        "computed smooth normals"
    );
}

#[test]
fn ply_malformed_inputs_are_parse_errors() {
    let ascii_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n";
    // Header lines 1-9; vertices on lines 10-12, the face on line 13.
    let cases: Vec<(&str, String, Option<usize>, Vec<&str>)> = vec![
        ("non-numeric", format!("{ascii_head}0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n"), Some(11), vec!["element 'vertex'", "abc"]),
        ("nan", format!("{ascii_head}0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n"), Some(12), vec!["'0 nan 0'", "not a number"]),
        ("overflow", format!("{ascii_head}0 0 0\n1 0 0\n0 1e39 0\n3 0 1 2\n"), Some(12), vec!["vertex 2", "non-finite"]),
        ("float for int", format!("{ascii_head}0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"), Some(13), vec!["'3 0 1.5 2'"]),
        ("out of range", format!("{ascii_head}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), Some(13), vec!["index 3", "only 3 vertices"]),
        ("negative", format!("{ascii_head}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), Some(13), vec!["negative vertex index -1"]),
        ("truncated ascii", format!("{ascii_head}0 0 0\n1 0 0\n0 1 0\n"), None, vec!["'face' elements", "truncated"]),
        ("short list", format!("{ascii_head}0 0 0\n1 0 0\n0 1 0\n3 0 1\n"), Some(13), vec!["element 'face'", "3 list elements"]),
        ("short vertex", format!("{ascii_head}0 0 0\n1 0\n0 1 0\n3 0 1 2\n"), Some(11), vec!["element 'vertex'"]),
        ("no vertex", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n".into(), None, vec!["no 'vertex' element"]),
        ("no z", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n".into(), None, vec!["no 'z' property"]),
        ("no index list", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int corners\nend_header\n0 0 0\n3 0 0 0\n".into(), None, vec!["vertex_indices"]),
        ("fractional indices", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n3 0 0.5 0\n".into(), Some(11), vec!["not a whole number"]),
        ("no end_header", "ply\nformat ascii 1.0\nelement vertex 1\n".into(), None, vec!["header", "end_header"]),
        ("not ply", "hello\nworld\n".into(), Some(1), vec!["header", "ply"]),
        ("bad format", "ply\nformat binary_middle_endian 1.0\nend_header\n".into(), Some(2), vec!["header"]),
        ("no vertices", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n".into(), None, vec!["nothing to draw"]),
        ("empty", String::new(), None, vec!["header"]),
    ];
    for (what, text, line, words) in cases {
        let path = write(&format!("{}.ply", what.replace(' ', "-")), text);
        let (at, message) = parse_error(&path);
        for w in &words {
            assert!(message.contains(w), "{what}: {message:?} lacks {w:?}");
        }
        if line.is_some() {
            assert_eq!(at, line, "{what}: {message}");
        }
    }
    // A header claiming too many faces is refused before reading them.
    let path = write(
        "huge.ply",
        format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
             property float y\nproperty float z\nelement face {}\n\
             property list uchar int vertex_indices\nend_header\n",
            MAX_TRIANGLES + 1
        ),
    );
    assert!(matches!(load(&path), Err(Error::Limits(_))));
}

#[test]
fn ply_binary_errors_never_panic() {
    let mesh = ply_mesh();
    let dir = temp_dir();
    for format in [PlyFormat::Le, PlyFormat::Be, PlyFormat::Ascii] {
        let full = write_ply(format, &mesh);
        // Every truncation of the file is an error. (A cut inside the last
        // line of an ASCII file can leave shorter numbers that still parse,
        // so there only cuts before that line count.)
        let whole = if format == PlyFormat::Ascii {
            full[..full.len() - 1]
                .iter()
                .rposition(|&b| b == b'\n')
                .unwrap()
                + 1
        } else {
            full.len()
        };
        for len in 0..whole {
            let path = write_in(&dir, "cut.ply", &full[..len]);
            assert!(load(&path).is_err(), "prefix of {len} bytes loaded");
        }
        // Flipping bytes anywhere may give another valid file, but never a
        // panic.
        for i in 0..full.len() {
            let mut bad = full.clone();
            bad[i] ^= 0xa5;
            let _ = load(&write_in(&dir, "flip.ply", &bad));
        }
    }
    // A binary NaN coordinate and a negative binary index.
    let mut out = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
        property float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        .to_vec();
    let head = out.len();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f32::NAN, 0.0] {
        out.extend(v.to_le_bytes());
    }
    out.push(3);
    for i in [0i32, 1, 2] {
        out.extend(i.to_le_bytes());
    }
    let path = write("nan-binary.ply", &out);
    assert_parse_error(&path, None, &["vertex 2", "non-finite"]);
    out[head + 7 * 4..head + 8 * 4].copy_from_slice(&1.0f32.to_le_bytes());
    let n = out.len();
    out[n - 8..n - 4].copy_from_slice(&(-5i32).to_le_bytes());
    let path = write("negative-binary.ply", &out);
    assert_parse_error(&path, None, &["negative vertex index -5"]);
    // Truncated in the middle of the vertices.
    let path = write("cut-binary.ply", &out[..head + 20]);
    assert_parse_error(&path, None, &["'vertex' elements", "truncated"]);
}

/// The Stanford scans, when the shared assets are present.
fn stanford() -> Option<PathBuf> {
    let dir = common::assets_dir().join("stanford");
    (!common::absent(&dir)).then_some(dir)
}

#[test]
fn stanford_bunny_loads_from_ply_obj_and_stl() {
    let Some(dir) = stanford() else {
        return;
    };
    let ply = load(&dir.join("bunny/reconstruction/bun_zipper.ply")).unwrap();
    assert_eq!(ply.mesh.triangle_count(), 69451);
    assert_eq!(ply.mesh.positions.len(), 35947);
    assert_unit_normals(&ply.mesh);
    let b = ply.mesh.bounds();
    assert!(b.min.cmpgt(Vec3::splat(-0.2)).all() && b.max.cmplt(Vec3::splat(0.2)).all());

    let obj = load(&dir.join("bunny-obj/stanford-bunny.obj")).unwrap();
    assert_eq!(obj.mesh.triangle_count(), 69451);
    let stl = load(&dir.join("bunny-stl/bunny.stl")).unwrap();
    assert_eq!(stl.mesh.triangle_count(), 69451);
    // Welded: a closed-ish scan has about half as many vertices as triangles.
    assert!(
        stl.mesh.positions.len() < 40_000,
        "{}",
        stl.mesh.positions.len()
    );
}

#[test]
fn stanford_armadillo_and_dragon_load() {
    let Some(dir) = stanford() else {
        return;
    };
    // Binary big-endian, with a face property before the index list.
    let arm = load(&dir.join("armadillo/Armadillo.ply")).unwrap();
    assert_eq!(arm.mesh.triangle_count(), 345944);
    assert_eq!(arm.mesh.positions.len(), 172974);
    // ASCII with normals.
    let dragon = load(&dir.join("dragon/dragon_vrip_res3.ply")).unwrap();
    assert_eq!(dragon.mesh.triangle_count(), 47794);
    assert_unit_normals(&dragon.mesh);
}

// ---------------------------------------------------------------------------
// STL

/// `mesh` as binary STL, with `header` at the start of the 80-byte header.
fn binary_stl(mesh: &Mesh, header: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend((mesh.triangle_count() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a).normalize();
        for v in [n, a, b, c] {
            for x in v.to_array() {
                out.extend(x.to_le_bytes());
            }
        }
        out.extend([0, 0]);
    }
    out
}

/// `mesh` as ASCII STL, with `first` as the first line.
fn ascii_stl(mesh: &Mesh, first: &str) -> String {
    let mut out = format!("{first}\n");
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a).normalize();
        out += &format!("  facet normal {} {} {}\n    outer loop\n", n.x, n.y, n.z);
        for v in [a, b, c] {
            out += &format!("      vertex {:e} {:e} {:e}\n", v.x, v.y, v.z);
        }
        out += "    endloop\n  endfacet\n";
    }
    out + "endsolid cube\n"
}

#[test]
fn stl_ascii_and_binary_agree_and_weld_vertices() {
    let cube = cube(2.0).unwrap();
    let bin = load(&write("cube.stl", binary_stl(&cube, b"binary cube")))
        .unwrap()
        .mesh;
    let ascii = load(&write("cube-ascii.STL", ascii_stl(&cube, "solid cube")))
        .unwrap()
        .mesh;
    assert_same_mesh("ascii vs binary STL", &ascii, &bin);
    // 24 corners of 12 triangles weld into the cube's 8 vertices.
    assert_eq!((bin.positions.len(), bin.triangle_count()), (8, 12));
    assert_closed("STL cube", &bin);
    assert!((signed_volume(&bin) - 8.0).abs() < 1e-5);
    // Smooth normals: averaged over the corner's faces, so outward.
    assert_unit_normals(&bin);
    for (p, n) in bin.positions.iter().zip(&bin.normals) {
        assert!(n.dot(p.normalize()) > 0.5, "normal {n} at {p}");
    }
    // A binary header that starts with "solid " is still binary (by size),
    // and a bare "solid" first line is still ASCII.
    let tricky = load(&write(
        "solid-header.stl",
        binary_stl(&cube, b"solid by a CAD tool"),
    ))
    .unwrap()
    .mesh;
    assert_same_mesh("binary with a solid header", &tricky, &bin);
    let bare = load(&write("bare.stl", ascii_stl(&cube, "solid")))
        .unwrap()
        .mesh;
    assert_same_mesh("ascii with a bare solid", &bare, &bin);
}

#[test]
fn stl_malformed_inputs_are_parse_errors() {
    let tri = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    let cases: Vec<(&str, String, Option<usize>, Vec<&str>)> = vec![
        (
            "non-numeric",
            tri.replace("vertex 1 0 0", "vertex 1 x 0"),
            Some(5),
            vec!["'x' is not a number"],
        ),
        (
            "nan",
            tri.replace("vertex 1 0 0", "vertex 1 nan 0"),
            Some(5),
            vec!["not finite"],
        ),
        (
            "inf",
            tri.replace("vertex 0 1 0", "vertex 0 inf 0"),
            Some(6),
            vec!["not finite"],
        ),
        (
            "two numbers",
            tri.replace("vertex 1 0 0", "vertex 1 0"),
            Some(5),
            vec!["expected 3 numbers"],
        ),
        (
            "four vertices",
            tri.replace("endloop", "vertex 1 1 1\nendloop"),
            Some(7),
            vec!["more than 3"],
        ),
        (
            "two vertices",
            tri.replace("vertex 0 1 0\n", ""),
            Some(6),
            vec!["needs 3 vertices"],
        ),
        (
            "no endsolid",
            tri.replace("endsolid t\n", ""),
            None,
            vec!["truncated"],
        ),
        ("cut facet", tri[..51].to_string(), None, vec!["truncated"]),
        (
            "bad keyword",
            tri.replace("outer loop", "inner loop"),
            Some(3),
            vec!["'outer loop'"],
        ),
        (
            "no triangles",
            "solid t\nendsolid t\n".into(),
            None,
            vec!["nothing to draw"],
        ),
        ("garbage", "hello".into(), None, vec!["not an STL file"]),
    ];
    for (what, text, line, words) in cases {
        let path = write(&format!("{}.stl", what.replace(' ', "-")), text);
        let (at, message) = parse_error(&path);
        for w in &words {
            assert!(message.contains(w), "{what}: {message:?} lacks {w:?}");
        }
        assert_eq!(at, line, "{what}: {message}");
    }

    let cube = cube(1.0).unwrap();
    let full = binary_stl(&cube, b"cube");
    let dir = temp_dir();
    for len in 0..full.len() {
        let path = write_in(&dir, "cut.stl", &full[..len]);
        assert!(load(&path).is_err(), "{len} bytes loaded");
    }
    let path = write("cut.stl", &full[..full.len() - 7]);
    assert_parse_error(&path, None, &["truncated", "12 triangles"]);
    let mut padded = full.clone();
    padded.extend([0; 10]);
    assert_parse_error(&write("padded.stl", &padded), None, &["too long"]);
    let mut nan = full.clone();
    nan[84 + 50 + 16..84 + 50 + 20].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_parse_error(&write("nan.stl", &nan), None, &["triangle 1", "non-finite"]);
}
