//! Every documented limit refuses a hostile input with one clear error,
//! before allocating what the input's counts would cost: a counting
//! allocator records the largest allocation and the peak of live bytes
//! made on the test's own thread while the input is read.
//! (`crates/pinhole-cli/tests/limits_prlimit.rs` runs the same inputs
//! through the binary under a 4 GiB address-space limit.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

use pinhole::scene::load;
use pinhole::{Error, ErrorGroup};

struct Counting;

thread_local! {
    static TRACKING: Cell<bool> = const { Cell::new(false) };
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(delta: isize, size: usize) {
    let _ = TRACKING.try_with(|t| {
        if t.get() {
            LIVE.with(|l| {
                let live = l.get() + delta;
                l.set(live);
                PEAK.with(|p| p.set(p.get().max(live)));
            });
            LARGEST.with(|m| m.set(m.get().max(size)));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as isize, layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(-(layout.size() as isize), 0);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size as isize - layout.size() as isize, new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f` on this thread and returns its result with the largest single
/// allocation and the peak of live bytes (above the start) it made.
fn measured<T>(f: impl FnOnce() -> T) -> (T, usize, usize) {
    LIVE.with(|l| l.set(0));
    PEAK.with(|p| p.set(0));
    LARGEST.with(|m| m.set(0));
    TRACKING.with(|t| t.set(true));
    let out = f();
    TRACKING.with(|t| t.set(false));
    (
        out,
        LARGEST.with(Cell::get),
        PEAK.with(Cell::get).max(0) as usize,
    )
}

const MIB: usize = 1 << 20;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-limits-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, file: &str, bytes: &[u8]) -> PathBuf {
    let p = dir(name).join(file);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Loads `path` as a scene, measured; the error, its group and message.
fn refused(path: &Path) -> (Error, usize, usize) {
    let (r, largest, peak) = measured(|| pinhole::load(path));
    match r {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => (e, largest, peak),
    }
}

/// A PLY header announcing `vertices` vertices and one face.
fn ply_header(format: &str, vertices: u64) -> Vec<u8> {
    format!(
        "ply\nformat {format} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes()
}

#[test]
fn a_ply_claiming_4e9_vertices_is_refused_before_allocating() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let mut bytes = ply_header(format, 4_000_000_000);
        bytes.extend_from_slice(if format == "ascii" {
            b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".as_slice()
        } else {
            &[0u8; 49]
        });
        let path = write("ply", &format!("{format}.ply"), &bytes);
        let (e, largest, peak) = refused(&path);
        assert_eq!(e.group(), ErrorGroup::Limits, "{format}: {e}");
        assert!(e.to_string().contains("4000000000"), "{e}");
        assert!(
            largest < MIB && peak < 4 * MIB,
            "{format}: {largest} {peak}"
        );
    }
    // Within the vertex limit but far beyond the file: a truncated file,
    // found before allocating too.
    let path = write(
        "ply",
        "small.ply",
        &ply_header("binary_little_endian", 1_000_000),
    );
    let (e, largest, _) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    assert!(
        e.to_string()
            .contains("bytes after it can hold (the file is truncated)"),
        "{e}"
    );
    assert!(largest < MIB);
}

#[test]
fn a_binary_stl_announcing_more_triangles_than_it_holds_is_refused() {
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&u32::MAX.to_le_bytes());
    bytes.extend_from_slice(&[0; 50]);
    let path = write("stl", "big.stl", &bytes);
    let (e, largest, _) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    assert!(e.to_string().contains("truncated"), "{e}");
    assert!(largest < MIB);
}

fn gltf_json(body: &str) -> Vec<u8> {
    format!(r#"{{"asset":{{"version":"2.0"}},{body}}}"#).into_bytes()
}

/// A glTF whose one mesh reads POSITION from `accessor` (a JSON object).
fn gltf_with_accessor(accessor: &str) -> Vec<u8> {
    gltf_json(&format!(
        r#""buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "accessors":[{accessor}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0"#,
        "A".repeat(48)
    ))
}

#[test]
fn a_gltf_accessor_beyond_its_buffer_is_refused_before_allocating() {
    let path = write(
        "gltf",
        "count.gltf",
        &gltf_with_accessor(
            r#"{"bufferView":0,"componentType":5126,"count":1000000000,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}"#,
        ),
    );
    let (e, largest, peak) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    assert!(e.to_string().contains("overrun buffer view"), "{e}");
    assert!(largest < MIB && peak < 4 * MIB, "{largest} {peak}");
    // Without a buffer view (zeros and sparse values): the vertex limit.
    let path = write(
        "gltf",
        "viewless.gltf",
        &gltf_with_accessor(
            r#"{"componentType":5126,"count":1000000000,"type":"VEC3","min":[0,0,0],"max":[1,1,1],"sparse":{"count":1,"indices":{"bufferView":0,"componentType":5125},"values":{"bufferView":0}}}"#,
        ),
    );
    let (e, largest, _) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(largest < MIB, "{largest}");
}

#[test]
fn a_gltf_node_cycle_and_a_million_deep_chain_are_refused_without_recursion() {
    let path = write(
        "nodes",
        "cycle.gltf",
        &gltf_json(r#""nodes":[{"children":[1]},{"children":[0]}],"scenes":[{"nodes":[0]}]"#),
    );
    let (e, _, _) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    let n = 1_000_000;
    let mut nodes = String::with_capacity(n * 20);
    for i in 0..n {
        if i + 1 < n {
            nodes.push_str(&format!(r#"{{"children":[{}]}},"#, i + 1));
        } else {
            nodes.push_str("{}");
        }
    }
    let path = write(
        "nodes",
        "deep.gltf",
        &gltf_json(&format!(r#""nodes":[{nodes}],"scenes":[{{"nodes":[0]}}]"#)),
    );
    // On a thread with a small stack: the walk must not recurse.
    let e = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || pinhole::load(&path).err())
        .unwrap()
        .join()
        .expect("the deep chain overflowed the stack")
        .expect("the deep chain loaded");
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(
        e.to_string()
            .contains(&format!("limit of {}", load::gltf::MAX_NODE_DEPTH)),
        "{e}"
    );
}

/// A PNG of `w × h` that is only its header (and no pixel data).
fn png_header(w: u32, h: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut chunk = b"IHDR".to_vec();
    chunk.extend(w.to_be_bytes());
    chunk.extend(h.to_be_bytes());
    chunk.extend([8, 6, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    png.extend(&chunk);
    png.extend(crc32(&chunk).to_be_bytes());
    // An IDAT chunk (an empty zlib stream): the decoder reads the header
    // up to the first one.
    let idat = [
        b"IDAT".as_slice(),
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ]
    .concat();
    png.extend(8u32.to_be_bytes());
    png.extend(&idat);
    png.extend(crc32(&idat).to_be_bytes());
    png.extend(0u32.to_be_bytes());
    png.extend(b"IEND");
    png.extend(crc32(b"IEND").to_be_bytes());
    png
}

#[test]
fn a_100000_square_png_is_refused_from_its_header() {
    let path = write("png", "huge.png", &png_header(100_000, 100_000));
    let (r, largest, peak) = measured(|| pinhole::scene::Texture::load(&path));
    let e = r.expect_err("a 100000² texture loaded");
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(e.to_string().contains("100000×100000"), "{e}");
    assert!(largest < MIB && peak < 4 * MIB, "{largest} {peak}");
    // Within the side limit, beyond the texel limit.
    let path = write("png", "wide.png", &png_header(16_384, 16_384));
    let e = pinhole::scene::Texture::load(&path).expect_err("loaded");
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    // Through an MTL's map_Kd, the same error reaches the model's loader.
    let d = dir("png");
    std::fs::write(d.join("m.mtl"), "newmtl a\nmap_Kd huge.png\n").unwrap();
    std::fs::write(
        d.join("m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
    )
    .unwrap();
    let (e, largest, _) = refused(&d.join("m.obj"));
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(largest < MIB);
}

#[test]
fn a_file_beyond_the_size_limit_is_refused_unread() {
    let path = dir("size").join("huge.obj");
    let f = std::fs::File::create(&path).unwrap();
    // Sparse: no disk is used.
    f.set_len(load::MAX_FILE_BYTES + 1).unwrap();
    let (e, largest, _) = refused(&path);
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(largest < MIB, "{largest}");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn deep_nesting_in_a_scene_file_is_refused_without_overflowing_the_stack() {
    for (open, close) in [("[", "]"), ("{a=", "}")] {
        let text = format!("x = {}1{}\n", open.repeat(100_000), close.repeat(100_000));
        let r = std::thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(move || pinhole::scene::file::parse(&text, Path::new("deep.toml")).err())
            .unwrap()
            .join()
            .expect("deep nesting overflowed the stack");
        let e = r.expect("deeply nested file parsed");
        assert!(e.to_string().contains("nest"), "{e}");
    }
    let dotted = format!("{} = 1\n", vec!["a"; 100_000].join("."));
    let r = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || pinhole::scene::file::parse(&dotted, Path::new("deep.toml")).err())
        .unwrap()
        .join()
        .expect("a deep dotted key overflowed the stack");
    assert!(r.is_some());
}

#[test]
fn max_memory_refuses_a_render_before_allocating_its_frame() {
    let scene = pinhole::scene::builtin::builtin("default").unwrap();
    let camera = pinhole::CameraSpec::default().resolve(&scene, 1.0).unwrap();
    let mut options = pinhole::RenderOptions::default();
    options
        .set("max_memory", &pinhole::render::settings::Value::Int(256))
        .unwrap();
    let (r, largest, _) =
        measured(|| pinhole::render(&scene, &camera, 16_384, 16_384, &options, None));
    let Err(e) = r else {
        panic!("a 16384² frame rendered within 256 MiB");
    };
    assert_eq!(e.group(), ErrorGroup::Limits, "{e}");
    assert!(e.to_string().starts_with("max_memory: "), "{e}");
    assert!(largest < MIB, "{largest}");
    // A small frame fits.
    pinhole::render(&scene, &camera, 32, 32, &options, None).unwrap();
    // The estimate grows with the frame.
    let a = pinhole::render::memory::estimate(&scene, 100, 100, 1, &options);
    let b = pinhole::render::memory::estimate(&scene, 200, 100, 1, &options);
    assert_eq!(b.frame, 2 * a.frame);
    assert_eq!(a.scene, b.scene);
}
