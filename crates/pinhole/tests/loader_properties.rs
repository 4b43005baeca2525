//! Property tests of the loaders: random valid meshes written here in each
//! format (OBJ, PLY ASCII and both binary orders, STL ASCII and binary,
//! glTF) and read back equal: every triangle's corners at the positions
//! written, in order, and (OBJ, PLY) the points of a point set.

use std::path::PathBuf;

use base64::Engine as _;
use glam::Vec3;
use proptest::prelude::*;

/// A random mesh: positions exactly representable (and printed exactly),
/// triangles of three distinct vertices.
#[derive(Clone, Debug)]
struct Random {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

fn random_mesh() -> impl Strategy<Value = Random> {
    (3usize..40)
        .prop_flat_map(|n| {
            let coords =
                proptest::collection::vec((-4096i32..4096, -4096i32..4096, -4096i32..4096), n);
            let tris = proptest::collection::vec((0..n as u32, 1..n as u32, 1..n as u32), 1..60);
            (coords, tris).prop_map(move |(c, t)| Random {
                positions: c
                    .into_iter()
                    .map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32) / 64.0)
                    .collect(),
                triangles: t
                    .into_iter()
                    .map(|(a, db, dc)| {
                        let n = n as u32;
                        let b = (a + db) % n;
                        let mut c = (a + dc) % n;
                        if c == b {
                            c = (b + 1) % n;
                            if c == a {
                                c = (c + 1) % n;
                            }
                        }
                        [a, b, c]
                    })
                    .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                    .collect(),
            })
        })
        .prop_filter("a triangle", |m| !m.triangles.is_empty())
}

fn corners(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<[Vec3; 3]> {
    triangles
        .iter()
        .map(|t| t.map(|i| positions[i as usize]))
        .collect()
}

fn file(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-props-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The triangles' corners of the one mesh `path` loads as.
fn read_back(path: &std::path::Path) -> Vec<[Vec3; 3]> {
    let loaded = pinhole::load(path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.objects.len(), 1);
    let o = &loaded.scene.objects[0];
    assert_eq!(o.world_from_object, glam::Mat4::IDENTITY);
    corners(&o.mesh.positions, &o.mesh.triangles)
}

fn obj(m: &Random) -> Vec<u8> {
    let mut s = String::new();
    for p in &m.positions {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &m.triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s.into_bytes()
}

fn ply(m: &Random, format: &str) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.positions.len(),
        m.triangles.len()
    )
    .into_bytes();
    let big = format == "binary_big_endian";
    let f = |out: &mut Vec<u8>, x: f32| {
        out.extend(if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        })
    };
    let i = |out: &mut Vec<u8>, x: u32| {
        out.extend(if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        })
    };
    for p in &m.positions {
        if format == "ascii" {
            out.extend(format!("{} {} {}\n", p.x, p.y, p.z).bytes());
        } else {
            for c in p.to_array() {
                f(&mut out, c);
            }
        }
    }
    for t in &m.triangles {
        if format == "ascii" {
            out.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).bytes());
        } else {
            out.push(3);
            for &c in t {
                i(&mut out, c);
            }
        }
    }
    out
}

fn stl_ascii(m: &Random) -> Vec<u8> {
    let mut s = String::from("solid random\n");
    for c in corners(&m.positions, &m.triangles) {
        s += "facet normal 0 0 0\nouter loop\n";
        for p in c {
            s += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
        }
        s += "endloop\nendfacet\n";
    }
    s += "endsolid random\n";
    s.into_bytes()
}

fn stl_binary(m: &Random) -> Vec<u8> {
    let mut out = vec![b'x'; 80];
    out.extend((m.triangles.len() as u32).to_le_bytes());
    for c in corners(&m.positions, &m.triangles) {
        out.extend([0u8; 12]);
        for p in c {
            for x in p.to_array() {
                out.extend(x.to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

fn gltf(m: &Random) -> Vec<u8> {
    let mut bin = Vec::new();
    for p in &m.positions {
        for x in p.to_array() {
            bin.extend(x.to_le_bytes());
        }
    }
    let offset = bin.len();
    for t in &m.triangles {
        for &i in t {
            bin.extend(i.to_le_bytes());
        }
    }
    let (lo, hi) = m.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    serde_json::json!({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": bin.len(), "uri": format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin))}],
        "bufferViews": [
            {"buffer": 0, "byteLength": offset},
            {"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": m.positions.len(), "type": "VEC3",
             "min": lo.to_array(), "max": hi.to_array()},
            {"bufferView": 1, "componentType": 5125, "count": 3 * m.triangles.len(), "type": "SCALAR"}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    })
    .to_string()
    .into_bytes()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn every_format_reads_back_what_was_written(m in random_mesh()) {
        let want = corners(&m.positions, &m.triangles);
        let writers: [(&str, Vec<u8>); 7] = [
            ("m.obj", obj(&m)),
            ("a.ply", ply(&m, "ascii")),
            ("l.ply", ply(&m, "binary_little_endian")),
            ("b.ply", ply(&m, "binary_big_endian")),
            ("a.stl", stl_ascii(&m)),
            ("b.stl", stl_binary(&m)),
            ("m.gltf", gltf(&m)),
        ];
        for (name, bytes) in writers {
            let path = file(name);
            std::fs::write(&path, bytes).unwrap();
            prop_assert_eq!(&read_back(&path), &want, "{}", name);
        }
    }

    #[test]
    fn point_sets_read_back_as_points(m in random_mesh()) {
        let mut s = String::new();
        for p in &m.positions {
            s += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
        s += "p";
        for i in 0..m.positions.len() {
            s += &format!(" {}", i + 1);
        }
        s += "\n";
        let mut ply_text = format!(
            "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
            m.positions.len()
        );
        for p in &m.positions {
            ply_text += &format!("{} {} {}\n", p.x, p.y, p.z);
        }
        for (name, bytes) in [("p.obj", s), ("p.ply", ply_text)] {
            let path = file(name);
            std::fs::write(&path, bytes).unwrap();
            let loaded = pinhole::load(&path).unwrap();
            prop_assert_eq!(loaded.scene.primitives.len(), 1);
            let p = &loaded.scene.primitives[0].mesh;
            let got: Vec<Vec3> = p.indices.iter().map(|&i| p.positions[i as usize]).collect();
            prop_assert_eq!(&got, &m.positions, "{}", name);
        }
    }
}
