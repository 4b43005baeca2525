//! The rasterizer: clipping, culling, setup and binning, scan conversion,
//! the z-buffer and fragment shading, the other visible-surface
//! algorithms, transparency, lines and shadow maps.
//!
//! Lowest first: [`settings`] (what a frame is drawn with, and the view)
//! and [`stats`]; [`clip`], [`setup`] (vertex stage, clipping, culling,
//! binning), [`triangle`] and [`rasterize`] (scan conversion and the
//! z-buffer per tile), [`interpolate`] (perspective-correct weights);
//! [`visibility`] and [`transparency`]; [`lines`] (line algorithms,
//! clipping, wireframe, overlay, vector output); [`shadow`] (the shadow
//! maps and their casters); [`pipeline`], the orchestrator that runs them
//! for a frame and shades it; [`aov`], the auxiliary outputs drawn through
//! it. Nothing here imports `pipeline` but `aov`, which runs it.

pub(crate) mod aov;
pub(crate) mod background;
pub mod clip;
pub(crate) mod interpolate;
pub mod lines;
pub mod msaa;
pub mod pipeline;
pub mod probe;
pub(crate) mod rasterize;
pub mod settings;
pub(crate) mod setup;
pub mod shadow;
pub mod stats;
pub mod transparency;
pub mod triangle;
pub mod visibility;

pub use lines::LineAlgorithm;

pub use pipeline::Rasterizer;
pub use settings::{RasterSettings, RasterView, Visibility, VIEWPORT_REACH};
pub use shadow::{ShadowFilter, ShadowSettings, ShadowStats};
pub use stats::RenderStats;
pub use triangle::TriangleAlgorithm;
pub use visibility::{BspScene, BspTree, VisibilityStats};

/// Which faces back-face culling removes (notes: "Back Face Culling").
/// Front faces are counter-clockwise on screen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CullMode {
    /// Remove faces seen from behind.
    #[default]
    Back,
    /// Remove faces seen from the front.
    Front,
    /// Draw both.
    None,
}

crate::named_words!(
    CullMode,
    "cull mode",
    [
        ("back", CullMode::Back),
        ("front", CullMode::Front),
        ("none", CullMode::None),
    ]
);
