//! pinhole: a CPU renderer that implements the classic graphics pipeline of a
//! university course, completely and for real.
//!
//! One scene model ([`scene::Scene`]), two renderers (the rasterizer in
//! [`raster`]; the ray tracer to come), one illumination module
//! ([`shade::illumination`]) used by both. Conventions (column vectors,
//! right-handed world, camera looking down −z, GL-style canonical view
//! volume, top-left pixel origin) are in `docs/ARCHITECTURE.md`.
#![deny(missing_docs)]

pub mod camera;
pub mod color;
pub mod error;
pub mod frame;
pub mod geometry;
pub mod math;
pub mod output;
pub mod raster;
pub mod render;
pub mod scene;
pub mod shade;
pub mod trace;

pub use error::{Error, ErrorGroup, Result};

pub use render::settings::MAX_THREADS;
