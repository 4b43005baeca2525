//! The OpenEXR output read back with the `exr` crate: every channel there,
//! of its stated type, holding the frame's and the auxiliary buffers'
//! values (the float and uint channels exactly, the half colour to f16's
//! rounding), in both renderers.

use glam::Vec3;
use pinhole::output::exr::write_exr;
use pinhole::render::{render, RenderOptions, Renderer};
use pinhole::scene::default::scene as default_scene;

use exr::prelude::{f16, FlatSamples};

#[test]
fn an_exr_reads_back_as_the_arrays() {
    let scene = default_scene();
    let (w, h) = (72u32, 40u32);
    let dir = std::env::temp_dir().join(format!("pinhole-exr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let cam = pinhole::render::CameraSpec::default()
            .resolve(&scene, w as f32 / h as f32)
            .unwrap();
        let o = RenderOptions {
            renderer,
            aux: true,
            ..RenderOptions::default()
        };
        let f = render(&scene, &cam, w, h, &o, None).unwrap();
        let aux = f.aux.as_ref().unwrap();
        for hdr in [false, true] {
            let path = dir.join(format!("{renderer:?}-{hdr}.exr"));
            write_exr(&f.fb, Some(aux), hdr, &path).unwrap();
            let image = exr::prelude::read_all_flat_layers_from_file(&path).unwrap();
            assert_eq!(image.layer_data.len(), 1, "one part");
            let layer = &image.layer_data[0];
            assert_eq!(layer.size.0, w as usize);
            assert_eq!(layer.size.1, h as usize);
            let names: Vec<String> = layer
                .channel_data
                .list
                .iter()
                .map(|c| c.name.to_string())
                .collect();
            // Sorted by name, as OpenEXR stores them.
            assert_eq!(
                names,
                [
                    "A",
                    "B",
                    "G",
                    "N.X",
                    "N.Y",
                    "N.Z",
                    "R",
                    "Z",
                    "albedo.B",
                    "albedo.G",
                    "albedo.R",
                    "instance_id",
                    "triangle_id"
                ]
            );
            let channel = |name: &str| {
                &layer
                    .channel_data
                    .list
                    .iter()
                    .find(|c| c.name.to_string() == name)
                    .unwrap()
                    .sample_data
            };
            let halves = |name: &str| match channel(name) {
                FlatSamples::F16(v) => v.clone(),
                other => panic!("{name} is not half: {other:?}"),
            };
            let floats = |name: &str| match channel(name) {
                FlatSamples::F32(v) => v.clone(),
                other => panic!("{name} is not float: {other:?}"),
            };
            let uints = |name: &str| match channel(name) {
                FlatSamples::U32(v) => v.clone(),
                other => panic!("{name} is not uint: {other:?}"),
            };
            for (k, name) in ["R", "G", "B"].into_iter().enumerate() {
                let want: Vec<f16> =
                    f.fb.color
                        .iter()
                        .map(|c| f16::from_f32(if hdr { c[k] } else { c[k].clamp(0.0, 1.0) }))
                        .collect();
                assert_eq!(halves(name), want, "{name}");
            }
            assert!(halves("A").iter().all(|a| *a == f16::ONE), "opaque");
            // Bit for bit, +inf background included.
            let z = floats("Z");
            assert!(z
                .iter()
                .zip(&f.fb.depth)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert!(z.contains(&f32::INFINITY), "some background");
            for (k, name) in ["N.X", "N.Y", "N.Z"].into_iter().enumerate() {
                let want: Vec<f32> = aux.normal.iter().map(|n| n[k]).collect();
                assert_eq!(floats(name), want, "{name}");
            }
            for (k, name) in ["albedo.R", "albedo.G", "albedo.B"].into_iter().enumerate() {
                let want: Vec<f32> = aux.albedo.iter().map(|n: &Vec3| n[k]).collect();
                assert_eq!(floats(name), want, "{name}");
            }
            for (name, ids) in [
                ("instance_id", &aux.instance_id),
                ("triangle_id", &aux.triangle_id),
            ] {
                let got = uints(name);
                let want: Vec<u32> = ids.iter().map(|&i| i as u32).collect();
                assert_eq!(got, want, "{name}");
                // The background's −1 as 32 bits, and real ids too.
                assert!(got.contains(&u32::MAX), "{name}");
                assert!(got.iter().any(|&i| i != u32::MAX), "{name}");
            }
        }
    }
}
