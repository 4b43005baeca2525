//! Viewing and projection (notes: "Viewing", "Projection", "Volume of
//! Visibility", "Canonical View Volume", "Viewport Transformation").
//!
//! Produced from the user's camera description or from a scene's bounds;
//! consumed by the rasterizer (world → clip → NDC → window) and the ray
//! tracer (camera rays through the same pixel centres).
//!
//! The chain, read right to left as the notes do:
//! `window_from_ndc · divide-by-w · clip_from_view · view_from_world`.
//! Conventions: VRC with the camera looking down −z ([`View`]); OpenGL's
//! canonical view volume, near → z = −1, far → +1 ([`Projection`]); pixel
//! (0, 0) at the top-left of the image ([`Viewport`]).

mod framing;
mod projection;
mod view;
mod viewport;

pub use framing::{Camera, ProjectionKind};
pub use projection::{
    orthographic_normalization, perspective_normalization_notes, Projection, OBLIQUE_RECEDING_ANGLE,
};
pub use view::{View, ISOMETRIC_DIRECTION};
pub use viewport::Viewport;
