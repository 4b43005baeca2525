//! The frame buffer (notes: "Frame Buffer"): a colour buffer and a depth
//! buffer, row 0 at the top.
//!
//! Written by the rasterizer's shading pass and the ray tracer's frame loop;
//! read by the output writers. Colours are linear; depth is the view depth
//! of DESIGN.md: distance from the eye plane along the view axis, in scene
//! units, +inf where nothing was drawn.

use glam::Vec3;

use crate::error::{Error, Result};

/// The largest width or height accepted: window coordinates must stay
/// within the rasterizer's fixed-point range (±16384 px at 8 sub-pixel bits).
pub const MAX_DIMENSION: u32 = 16384;
/// The largest pixel count accepted (about 268 megapixels, ~4.3 GB of
/// buffers), so an absurd size fails cleanly instead of exhausting memory.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Colour and depth of every pixel.
#[derive(Clone, Debug)]
pub struct FrameBuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB per pixel, row-major from the top-left.
    pub color: Vec<Vec3>,
    /// View depth per pixel; +inf for background.
    pub depth: Vec<f32>,
}

impl FrameBuffer {
    /// A frame buffer of the given size, cleared to black and +inf.
    /// Sizes of zero or beyond [`MAX_DIMENSION`] / [`MAX_PIXELS`] are errors.
    pub fn new(width: u32, height: u32) -> Result<FrameBuffer> {
        check_size(width, height)?;
        let n = width as usize * height as usize;
        Ok(FrameBuffer {
            width,
            height,
            color: vec![Vec3::ZERO; n],
            depth: vec![f32::INFINITY; n],
        })
    }

    /// A frame buffer of the given size made of `spare`'s arrays where they
    /// have that many pixels (holding an earlier frame, which a renderer
    /// overwrites pixel by pixel: no allocation, no clearing), new ones
    /// (black and +inf) where not. Sizes as [`FrameBuffer::new`].
    pub fn reuse(spare: Option<FrameBuffer>, width: u32, height: u32) -> Result<FrameBuffer> {
        check_size(width, height)?;
        let n = width as usize * height as usize;
        let (color, depth) = spare.map_or((Vec::new(), Vec::new()), |f| (f.color, f.depth));
        Ok(FrameBuffer {
            width,
            height,
            color: if color.len() == n {
                color
            } else {
                vec![Vec3::ZERO; n]
            },
            depth: if depth.len() == n {
                depth
            } else {
                vec![f32::INFINITY; n]
            },
        })
    }

    /// The colour at pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        self.color[(y * self.width + x) as usize]
    }

    /// Sets every pixel to `color` and depth to +inf.
    pub fn clear(&mut self, color: Vec3) {
        self.color.fill(color);
        self.depth.fill(f32::INFINITY);
    }
}

/// Checks an image size against the documented limits.
pub fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::invalid(format!(
            "image size {width}x{height} is empty: width and height must be at least 1"
        )));
    }
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(Error::Limits(format!(
            "image size {width}x{height} is too large: at most {MAX_DIMENSION} pixels per side"
        )));
    }
    if width as u64 * height as u64 > MAX_PIXELS {
        return Err(Error::Limits(format!(
            "image size {width}x{height} is too large: at most {MAX_PIXELS} pixels"
        )));
    }
    Ok(())
}
