//! glTF points and lines (POINTS, LINES, LINE_LOOP, LINE_STRIP, indexed
//! and not), loaded from files written here and drawn by both renderers:
//! pixels checked against analytic positions and against the line
//! scan converters called directly, depth against triangles, clipping at
//! the near plane, ids in the auxiliary outputs, and thread counts.

use std::collections::BTreeSet;
use std::path::Path;

use base64::Engine as _;
use glam::Vec3;
use pinhole::camera::{Camera, Projection, View};
use pinhole::raster::lines::algorithms::draw_line;
use pinhole::raster::{CullMode, LineAlgorithm};
use pinhole::render::{render, Frame, FrameStats, RenderOptions, Renderer};
use pinhole::scene::load::gltf;
use pinhole::scene::Scene;
use pinhole::shade::ShadingMode;
use pinhole::Error;
use serde_json::{json, Value};

const W: u32 = 32;
const H: u32 = 32;

const POINTS: u32 = 0;
const LINES: u32 = 1;
const LINE_LOOP: u32 = 2;
const LINE_STRIP: u32 = 3;
const TRIANGLES: u32 = 4;

/// One glTF primitive to write.
struct Prim<'a> {
    mode: u32,
    positions: &'a [[f32; 3]],
    colors: Option<&'a [[f32; 3]]>,
    indices: Option<&'a [u16]>,
    /// Material index (0: orange, 1: grey, none: glTF's default white).
    material: Option<u32>,
}

impl<'a> Prim<'a> {
    fn new(mode: u32, positions: &'a [[f32; 3]]) -> Prim<'a> {
        Prim {
            mode,
            positions,
            colors: None,
            indices: None,
            material: Some(0),
        }
    }
}

/// The colour of material 0 as drawn: base colour (0.8, 0.4, 0) plus
/// emissive (0.1, 0, 0).
const ORANGE_DRAWN: Vec3 = Vec3::new(0.9, 0.4, 0.0);

/// A glTF document with one mesh of `prims` on one node (translated by
/// `offset`), every buffer in one base64 data URI.
fn document(prims: &[Prim], offset: [f32; 3]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push = |bin: &mut Vec<u8>, bytes: Vec<u8>, acc: Value| -> usize {
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len()}));
        bin.extend(bytes);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let mut acc = acc;
        acc["bufferView"] = json!(views.len() - 1);
        accessors.push(acc);
        accessors.len() - 1
    };
    let floats =
        |v: &[[f32; 3]]| -> Vec<u8> { v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect() };
    let mut primitives = Vec::new();
    for p in prims {
        let (min, max) = p.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), q| (a.min(Vec3::from(*q)), b.max(Vec3::from(*q))),
        );
        let pos = push(
            &mut bin,
            floats(p.positions),
            json!({"componentType": 5126, "count": p.positions.len(), "type": "VEC3",
                   "min": min.to_array(), "max": max.to_array()}),
        );
        let mut attributes = json!({"POSITION": pos});
        if let Some(c) = p.colors {
            let a = push(
                &mut bin,
                floats(c),
                json!({"componentType": 5126, "count": c.len(), "type": "VEC3"}),
            );
            attributes["COLOR_0"] = json!(a);
        }
        let mut prim = json!({"attributes": attributes, "mode": p.mode});
        if let Some(m) = p.material {
            prim["material"] = json!(m);
        }
        if let Some(ix) = p.indices {
            let a = push(
                &mut bin,
                ix.iter().flat_map(|i| i.to_le_bytes()).collect(),
                json!({"componentType": 5123, "count": ix.len(), "type": "SCALAR"}),
            );
            prim["indices"] = json!(a);
        }
        primitives.push(prim);
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "parent", "translation": offset, "children": [1]},
                  {"name": "child", "mesh": 0}],
        "meshes": [{"primitives": primitives}],
        "materials": [
            {"name": "orange", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.4, 0.0, 1.0]},
             "emissiveFactor": [0.1, 0.0, 0.0]},
            {"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.3, 0.3, 1.0], "metallicFactor": 0.0}}
        ],
        "buffers": [{"byteLength": bin.len(),
                     "uri": format!("data:application/octet-stream;base64,{b64}")}],
        "bufferViews": views,
        "accessors": accessors,
    });
    serde_json::to_vec(&doc).unwrap()
}

fn load(prims: &[Prim]) -> pinhole::Result<Scene> {
    load_at(prims, [0.0; 3])
}

fn load_at(prims: &[Prim], offset: [f32; 3]) -> pinhole::Result<Scene> {
    let g = gltf::from_bytes(Path::new("lines.gltf"), &document(prims, offset))?;
    assert!(
        g.warnings.iter().all(|w| !w.contains("skipped")),
        "{:?}",
        g.warnings
    );
    Ok(g.scene)
}

/// Looking down −z from z = 10 with an orthographic box of `W`×`H` world
/// units whose corner is the world origin: world (x, y) is window
/// (x, H − y), so world y = H − r − 0.5 is the centre of pixel row r.
fn ortho() -> Camera {
    Camera::new(
        View::look_at(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, Vec3::Y).unwrap(),
        Projection::orthographic(0.0, W as f32, 0.0, H as f32, 1.0, 20.0).unwrap(),
    )
    .unwrap()
}

/// A 90° perspective camera at the origin looking down −z.
fn perspective() -> Camera {
    Camera::new(
        View::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y).unwrap(),
        Projection::perspective_fovy(90f32.to_radians(), 1.0, 0.1, 50.0).unwrap(),
    )
    .unwrap()
}

fn options(renderer: Renderer, algorithm: LineAlgorithm) -> RenderOptions {
    RenderOptions {
        renderer,
        shading: ShadingMode::Unlit,
        cull: CullMode::None,
        line_algorithm: algorithm,
        aux: true,
        ..RenderOptions::default()
    }
}

fn draw(scene: &Scene, camera: &Camera, o: &RenderOptions) -> Frame {
    render(scene, camera, W, H, o, None).unwrap()
}

/// The pixels of `frame` whose colour is `c`.
fn pixels_of(frame: &Frame, c: Vec3) -> BTreeSet<(i32, i32)> {
    (0..H as i32)
        .flat_map(|y| (0..W as i32).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            (frame.fb.color[(y * W as i32 + x) as usize] - c)
                .abs()
                .max_element()
                < 1e-6
        })
        .collect()
}

/// The pixels the line scan converter gives for a window-space segment.
fn scan(algorithm: LineAlgorithm, a: (i32, i32), b: (i32, i32)) -> BTreeSet<(i32, i32)> {
    let mut s = BTreeSet::new();
    draw_line(algorithm, a.0, a.1, b.0, b.1, |x, y| {
        s.insert((x, y));
    });
    s
}

/// World point at the centre of pixel (x, y) for [`ortho`].
fn at(x: f32, y: f32, z: f32) -> [f32; 3] {
    [x + 0.5, H as f32 - y - 0.5, z]
}

#[test]
fn a_horizontal_line_covers_exactly_its_row_indexed_or_not() {
    let ends = [at(2.0, 10.0, 0.0), at(20.0, 10.0, 0.0)];
    let want: BTreeSet<(i32, i32)> = (2..=20).map(|x| (x, 10)).collect();
    for indices in [None, Some(&[1u16, 0][..])] {
        let mut p = Prim::new(LINES, &ends);
        p.indices = indices;
        let scene = load(&[p]).unwrap();
        assert_eq!(scene.line_count(), 1);
        for alg in LineAlgorithm::ALL {
            let f = draw(&scene, &ortho(), &options(Renderer::Raster, alg));
            assert_eq!(pixels_of(&f, ORANGE_DRAWN), want, "{alg:?} {indices:?}");
            // Nothing else is drawn: every other pixel is background.
            let drawn = f.fb.depth.iter().filter(|d| d.is_finite()).count();
            assert_eq!(drawn, want.len());
            // View depth of a line at z = 0 seen from z = 10.
            assert_eq!(f.fb.depth[10 * W as usize + 5], 10.0);
        }
    }
}

#[test]
fn strips_stay_open_and_loops_close() {
    let corners = [at(2.0, 10.0, 0.0), at(20.0, 10.0, 0.0), at(20.0, 26.0, 0.0)];
    let (a, b, c) = ((2, 10), (20, 10), (20, 26));
    for alg in LineAlgorithm::ALL {
        let strip: BTreeSet<_> = scan(alg, a, b).union(&scan(alg, b, c)).copied().collect();
        let closing = scan(alg, c, a);
        let looped: BTreeSet<_> = strip.union(&closing).copied().collect();
        for (mode, want) in [(LINE_STRIP, &strip), (LINE_LOOP, &looped)] {
            for indices in [None, Some(&[0u16, 1, 2][..])] {
                let mut p = Prim::new(mode, &corners);
                p.indices = indices;
                let scene = load(&[p]).unwrap();
                assert_eq!(scene.line_count(), if mode == LINE_LOOP { 3 } else { 2 });
                let f = draw(&scene, &ortho(), &options(Renderer::Raster, alg));
                assert_eq!(&pixels_of(&f, ORANGE_DRAWN), want, "{alg:?} mode {mode}");
            }
        }
        // The diagonal's middle is drawn by the loop only.
        assert!(looped.contains(&(11, 18)) && !strip.contains(&(11, 18)));
    }
}

#[test]
fn points_land_on_their_pixels_with_their_colours() {
    let pos = [at(5.0, 1.0, 0.0), at(30.0, 30.0, 0.0), at(0.0, 17.0, 0.0)];
    let colors = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // Unindexed, coloured, no material (white): the vertex colours.
    let mut p = Prim::new(POINTS, &pos);
    p.colors = Some(&colors);
    p.material = None;
    let scene = load(&[p]).unwrap();
    assert_eq!(scene.point_count(), 3);
    let f = draw(
        &scene,
        &ortho(),
        &options(Renderer::Raster, LineAlgorithm::Midpoint),
    );
    for ((x, y), c) in [(5, 1), (30, 30), (0, 17)].into_iter().zip(colors) {
        assert_eq!(f.fb.color[y * W as usize + x], Vec3::from(c));
    }
    assert_eq!(f.fb.depth.iter().filter(|d| d.is_finite()).count(), 3);
    // Indexed, one point used twice and one not at all, material colour
    // times vertex colour plus emissive.
    let mut p = Prim::new(POINTS, &pos);
    p.colors = Some(&colors);
    p.indices = Some(&[2, 2]);
    let scene = load(&[p]).unwrap();
    let f = draw(
        &scene,
        &ortho(),
        &options(Renderer::Raster, LineAlgorithm::Midpoint),
    );
    assert_eq!(f.fb.color[17 * W as usize], Vec3::new(0.1, 0.0, 0.0));
    assert_eq!(f.fb.depth.iter().filter(|d| d.is_finite()).count(), 1);
}

/// A grey quad at z = 0 over the whole view, and the horizontal line of
/// the first test at depth `z`.
fn line_and_quad(z: f32) -> Scene {
    let quad = [
        [-1.0, -1.0, 0.0],
        [40.0, -1.0, 0.0],
        [40.0, 40.0, 0.0],
        [-1.0, 40.0, 0.0],
    ];
    let line = [at(2.0, 10.0, z), at(20.0, 10.0, z)];
    let mut tri = Prim::new(TRIANGLES, &quad);
    tri.indices = Some(&[0, 1, 2, 0, 2, 3]);
    tri.material = Some(1);
    load(&[tri, Prim::new(LINE_STRIP, &line)]).unwrap()
}

#[test]
fn lines_in_front_of_a_triangle_show_and_behind_it_hide_in_both_renderers() {
    let row: BTreeSet<(i32, i32)> = (2..=20).map(|x| (x, 10)).collect();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let o = options(renderer, LineAlgorithm::Midpoint);
        let front = draw(&line_and_quad(1.0), &ortho(), &o);
        assert_eq!(pixels_of(&front, ORANGE_DRAWN), row, "{renderer:?}");
        assert!((front.fb.depth[10 * W as usize + 5] - 9.0).abs() < 1e-5);
        let behind = draw(&line_and_quad(-1.0), &ortho(), &o);
        assert!(pixels_of(&behind, ORANGE_DRAWN).is_empty(), "{renderer:?}");
        // Every pixel shows the quad (unlit grey, depth 10).
        assert!(behind.fb.depth.iter().all(|&d| (d - 10.0).abs() < 1e-4));
        // Ids: the line's pixels name its set (after the one object) and
        // its segment; the quad's, object 0.
        let aux = front.aux.as_ref().unwrap();
        let i = 10 * W as usize + 5;
        assert_eq!(
            (aux.instance_id[i], aux.triangle_id[i]),
            (1, 0),
            "{renderer:?}"
        );
        assert_eq!(aux.normal[i], Vec3::ZERO);
        assert_eq!(aux.instance_id[11 * W as usize + 5], 0);
        let aux = behind.aux.as_ref().unwrap();
        assert!(aux.instance_id.iter().all(|&id| id == 0));
        match &front.stats {
            FrameStats::Raster(s) => {
                assert_eq!((s.primitives.lines, s.primitives.lines_drawn), (1, 1));
                assert_eq!(s.primitives.depth_passed, 19);
            }
            FrameStats::Trace(s) => assert_eq!(s.primitives.depth_passed, 19),
        }
    }
}

/// A square wall across the view at z = −4, far wider than the image.
const WALL: [[f32; 3]; 4] = [
    [-9.0, -9.0, -4.0],
    [9.0, -9.0, -4.0],
    [9.0, 9.0, -4.0],
    [-9.0, 9.0, -4.0],
];

#[test]
fn depth_along_a_line_is_perspective_correct() {
    // A line through the quad z = −4 from (−2, 0.25, −2) to (2, 0.25, −6):
    // it pierces the quad at x = 0, the image centre, though the screen
    // midpoint of its ends (x = −1 and x = 1/3 in NDC) is left of it. In
    // front of the quad on the left, behind it on the right.
    let quad = WALL;
    let line = [[-2.0, 0.25, -2.0], [2.0, 0.25, -6.0]];
    let mut tri = Prim::new(TRIANGLES, &quad);
    tri.indices = Some(&[0, 1, 2, 0, 2, 3]);
    tri.material = Some(1);
    let scene = load(&[tri, Prim::new(LINES, &line)]).unwrap();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let f = draw(
            &scene,
            &perspective(),
            &options(renderer, LineAlgorithm::Midpoint),
        );
        let shown = pixels_of(&f, ORANGE_DRAWN);
        let last = shown.iter().map(|p| p.0).max().unwrap();
        let first = shown.iter().map(|p| p.0).min().unwrap();
        // From the left edge (x = −1 in NDC) to the centre column.
        assert_eq!(first, 0, "{renderer:?}");
        assert!(
            (15..=16).contains(&last),
            "{renderer:?}: last column {last}"
        );
    }
}

#[test]
fn a_line_crossing_the_near_plane_is_clipped_not_wrapped() {
    // From (1, 0.25, −5) in front of the eye to (1, 0.25, 5) behind it.
    // Its visible part runs from NDC (0.2, 0.05) out through the right
    // edge along y = x/4; unclipped, the far end would divide by a
    // negative w and land at NDC (−0.2, −0.05), left of the centre.
    let line = [[1.0, 0.25, -5.0], [1.0, 0.25, 5.0]];
    let scene = load(&[Prim::new(LINES, &line)]).unwrap();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let f = draw(
            &scene,
            &perspective(),
            &options(renderer, LineAlgorithm::Midpoint),
        );
        let shown = pixels_of(&f, ORANGE_DRAWN);
        assert!(shown.iter().all(|p| p.0 >= 19), "{renderer:?}: {shown:?}");
        assert!(shown.iter().any(|p| p.0 == W as i32 - 1), "{shown:?}");
        for &(x, y) in &shown {
            // Window y = 16 − (x − 16)/4 along the line, at the pixel centre.
            let want = 16.0 - (x as f32 + 0.5 - 16.0) / 4.0;
            assert!((y as f32 + 0.5 - want).abs() <= 1.0, "({x}, {y})");
        }
        assert!(shown.len() >= 12, "{shown:?}");
    }
}

#[test]
fn primitives_follow_the_node_hierarchy() {
    // The parent node moves the line down 3 rows.
    let ends = [at(2.0, 10.0, 0.0), at(20.0, 10.0, 0.0)];
    let scene = load_at(&[Prim::new(LINES, &ends)], [0.0, -3.0, 0.0]).unwrap();
    assert_eq!(scene.nodes[scene.primitives[0].node].name, "child");
    let f = draw(
        &scene,
        &ortho(),
        &options(Renderer::Raster, LineAlgorithm::Dda),
    );
    let want: BTreeSet<(i32, i32)> = (2..=20).map(|x| (x, 13)).collect();
    assert_eq!(pixels_of(&f, ORANGE_DRAWN), want);
}

#[test]
fn the_same_bytes_with_one_or_four_threads() {
    let quad = WALL;
    let corners = [[-3.0, -1.0, -3.0], [2.0, 0.5, -5.0], [0.5, 3.0, -2.0]];
    // Off the loop: a point on a line's vertex may lose the depth test to
    // the line, whose depth is taken at the pixel centre.
    let stars = [[-1.0, 1.0, -3.0], [1.5, -1.5, -2.5], [0.5, 0.5, -4.5]];
    let mut tri = Prim::new(TRIANGLES, &quad);
    tri.indices = Some(&[0, 1, 2, 0, 2, 3]);
    tri.material = Some(1);
    let s = load(&[
        tri,
        Prim::new(LINE_LOOP, &corners),
        Prim::new(POINTS, &stars),
    ])
    .unwrap();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let frames: Vec<(Vec<Vec3>, Vec<i32>)> = [1, 4]
            .iter()
            .map(|&n| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .unwrap()
                    .install(|| {
                        let f = draw(
                            &s,
                            &perspective(),
                            &options(renderer, LineAlgorithm::Midpoint),
                        );
                        (f.fb.color, f.aux.unwrap().instance_id)
                    })
            })
            .collect();
        assert_eq!(frames[0], frames[1]);
        // The loop and the points are drawn (instance 1 and 2).
        let ids: BTreeSet<i32> = frames[0].1.iter().copied().collect();
        assert_eq!(ids, BTreeSet::from([0, 1, 2]), "{renderer:?}");
    }
}

fn parse_message(bytes: &[u8]) -> String {
    match gltf::from_bytes(Path::new("bad.gltf"), bytes) {
        Err(Error::Parse { message, .. }) => message,
        Err(e) => panic!("expected a parse error, got {e}"),
        Ok(_) => panic!("expected a parse error, it loaded"),
    }
}

#[test]
fn bad_indices_and_colour_counts_are_clear_errors() {
    let ends = [at(2.0, 10.0, 0.0), at(20.0, 10.0, 0.0)];
    for mode in [POINTS, LINES, LINE_LOOP, LINE_STRIP] {
        let mut p = Prim::new(mode, &ends);
        p.indices = Some(&[0, 7]);
        let m = parse_message(&document(&[p], [0.0; 3]));
        assert!(
            m.contains("index 7 out of range") && m.contains("2 vertices"),
            "mode {mode}: {m}"
        );
        let mut p = Prim::new(mode, &ends);
        p.colors = Some(&[[1.0, 1.0, 1.0]]);
        let m = parse_message(&document(&[p], [0.0; 3]));
        assert!(m.contains("COLOR_0 has 1 elements"), "{m}");
    }
}
