//! Lines (notes: "Scan Conversion of a Line", "Clipping"): the line
//! algorithms, line clipping, and what is drawn with them.
//!
//! - [`algorithms`]: DDA, integer incremental and midpoint scan conversion;
//! - [`clip`]: Liang–Barsky in homogeneous clip space, Liang–Barsky and
//!   Cohen–Sutherland against a window rectangle;
//! - [`wireframe`]: the raster wireframe of a draw list;
//! - [`overlay`]: the scene's points and lines drawn over a finished frame
//!   (rasterized or ray traced);
//! - [`vector`]: the wireframe as clipped segments and SVG.
//!
//! Reads the vertex stage's clip coordinates and the view
//! (`raster::settings`); writes a frame buffer or segments. Used by the
//! orchestrator (`raster::pipeline`) and the `render` facade.

pub mod algorithms;
pub mod clip;
pub mod overlay;
pub mod vector;
pub mod wireframe;

pub use algorithms::LineAlgorithm;
