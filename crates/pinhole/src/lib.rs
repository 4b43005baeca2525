//! pinhole: a CPU renderer that implements the classic graphics pipeline of a
//! university course, completely and for real.
//!
//! One scene model ([`Scene`]), two renderers (the rasterizer in
//! [`raster`], the Whitted ray tracer in [`trace`]), one illumination
//! module ([`shade::illumination`]) used by both, one facade ([`render()`])
//! that every front end calls with one settings table
//! ([`render::settings`]). The modules are layers, lowest first: `error`,
//! `math`, `color`, `geometry`, `camera`, `scene`, `shade`, `frame`,
//! `raster` | `trace`, `output`, `render`; each uses only those before it
//! (`docs/ARCHITECTURE.md` is the map, with the conventions: column
//! vectors, right-handed world, camera looking down −z, GL-style canonical
//! view volume, top-left pixel origin).
//!
//! ```
//! let mut scene = pinhole::scene::builtin::builtin("default")?;
//! let options = pinhole::RenderOptions::default();
//! let camera = pinhole::CameraSpec::default().resolve(&scene, 4.0 / 3.0)?;
//! pinhole::render::light_if_unlit(&mut scene, &camera);
//! let frame = pinhole::render(&scene, &camera, 64, 48, &options, None)?;
//! assert_eq!(frame.fb.color.len(), 64 * 48);
//! # Ok::<(), pinhole::Error>(())
//! ```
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

pub use camera::{Camera, ProjectionKind, View};
pub use error::{Error, ErrorGroup, Result};
pub use frame::{AuxBuffers, FrameBuffer};
pub use render::settings::MAX_THREADS;
pub use render::{render, Frame, FrameStats, RenderOptions, Renderer};
pub use scene::camera::CameraSpec;
pub use scene::load::{load_scene as load, LoadedScene};
pub use scene::{Material, Scene};
