//! The rasterizer: clipping, culling, setup and binning, scan conversion,
//! the z-buffer and fragment shading.

pub mod clip;
pub mod line;
pub mod line_clip;
pub mod triangle;
