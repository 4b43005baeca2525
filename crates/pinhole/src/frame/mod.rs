//! The frame buffer (notes: "Frame Buffer"): what both renderers write
//! and the output writers read.
//!
//! Colour and depth ([`FrameBuffer`]) with its size limits
//! ([`check_size`]), the auxiliary id and normal buffers ([`AuxBuffers`]),
//! the pixel rectangles a render may be restricted to ([`Scissor`],
//! [`PixelRect`]), the counters of the points-and-lines overlay
//! ([`PrimitiveStats`]) and visualisations of the buffers
//! ([`depth_to_grey`]). Neither renderer calls back into `output`; both
//! fill these types.

pub(crate) mod aux;
mod buffer;
mod scissor;
mod visualize;

pub use aux::{AuxBuffers, AuxParts, OUTPUT_NAMES};
pub use buffer::{check_size, FrameBuffer, MAX_DIMENSION, MAX_PIXELS};
pub use scissor::{PixelRect, Scissor};
pub use visualize::depth_to_grey;

/// Counters of the points-and-lines pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PrimitiveStats {
    /// Line segments submitted.
    pub lines: u64,
    /// Segments with a part inside the view volume (the rest were clipped
    /// away entirely).
    pub lines_drawn: u64,
    /// Points submitted.
    pub points: u64,
    /// Points inside the view volume.
    pub points_drawn: u64,
    /// Pixels scan conversion produced inside the clip rectangle.
    pub fragments: u64,
    /// Of those, how many passed the depth test and were written.
    pub depth_passed: u64,
}
