//! OpenEXR output: one frame as a single-part multi-channel `.exr`
//! (through the `exr` crate), the channels named as compositing tools
//! group them into layers (Blender, Nuke and Mitsuba write the same):
//!
//! | channels | type | content |
//! |---|---|---|
//! | `R`, `G`, `B`, `A` | half | linear colour (clamped to [0, 1] unless `hdr`); `A` is 1: the frame is opaque, background included |
//! | `Z` | float | view depth (`frame::FrameBuffer::depth`: scene units along the view axis), +inf for background |
//! | `N.X`, `N.Y`, `N.Z` | float | the unit world normal facing the viewer, 0 for background |
//! | `albedo.R`, `albedo.G`, `albedo.B` | float | the diffuse colour (`frame::AuxBuffers`) |
//! | `instance_id`, `triangle_id` | uint | the ids; background is `0xFFFFFFFF` (the −1 of the arrays, as 32 bits) |
//!
//! Without auxiliary buffers only colour and `Z` are written. Lossless
//! ZIP compression in blocks of 16 lines; the float and uint channels hold
//! exactly the values of the arrays the Python package returns.

use std::path::Path;

use exr::prelude::*;

use super::{io_error, write_atomically};
use crate::error::{Error, Result};
use crate::frame::{AuxBuffers, FrameBuffer};

/// Writes `fb` (and `aux` when given) as a multi-channel OpenEXR file;
/// `hdr` keeps colours above 1.
pub fn write_exr(fb: &FrameBuffer, aux: Option<&AuxBuffers>, hdr: bool, path: &Path) -> Result<()> {
    let colour = |k: usize| {
        FlatSamples::F16(
            fb.color
                .iter()
                .map(|c| {
                    let v = c[k];
                    f16::from_f32(if hdr { v } else { v.clamp(0.0, 1.0) })
                })
                .collect(),
        )
    };
    let f32s = |v: Vec<f32>| FlatSamples::F32(v);
    let mut channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    channels.push(AnyChannel::new("R", colour(0)));
    channels.push(AnyChannel::new("G", colour(1)));
    channels.push(AnyChannel::new("B", colour(2)));
    channels.push(AnyChannel::new(
        "A",
        FlatSamples::F16(vec![f16::ONE; fb.color.len()]),
    ));
    channels.push(AnyChannel::new("Z", f32s(fb.depth.clone())));
    if let Some(a) = aux {
        if (a.width, a.height) != (fb.width, fb.height) {
            return Err(Error::invalid(format!(
                "the auxiliary buffers are {}x{}, the frame {}x{}",
                a.width, a.height, fb.width, fb.height
            )));
        }
        for (k, name) in ["N.X", "N.Y", "N.Z"].into_iter().enumerate() {
            channels.push(AnyChannel::new(
                name,
                f32s(a.normal.iter().map(|n| n[k]).collect()),
            ));
        }
        for (k, name) in ["albedo.R", "albedo.G", "albedo.B"].into_iter().enumerate() {
            channels.push(AnyChannel::new(
                name,
                f32s(a.albedo.iter().map(|n| n[k]).collect()),
            ));
        }
        let bits = |v: &[i32]| FlatSamples::U32(v.iter().map(|&i| i as u32).collect());
        channels.push(AnyChannel::new("instance_id", bits(&a.instance_id)));
        channels.push(AnyChannel::new("triangle_id", bits(&a.triangle_id)));
    }
    let layer = Layer::new(
        (fb.width as usize, fb.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let image = Image::from_layer(layer);
    write_atomically(path, |tmp| {
        image.write().to_file(tmp).map_err(|e| match e {
            exr::error::Error::Io(io) => io_error(path, io),
            other => Error::output(path, std::io::Error::other(other.to_string())),
        })
    })
}
