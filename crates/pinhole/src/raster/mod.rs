//! The rasterizer: clipping, culling, setup and binning, scan conversion,
//! the z-buffer and fragment shading.

pub mod aov;
pub mod casters;
pub mod clip;
pub mod line;
pub mod line_clip;
pub mod pipeline;
pub mod primitives;
pub mod rasterize;
pub mod setup;
pub mod shadow;
pub mod transparency;
pub mod triangle;
pub mod vector;
pub mod visibility;
pub mod wireframe;

pub use line::LineAlgorithm;

pub use pipeline::{RasterSettings, RasterView, Rasterizer, RenderStats};
pub use shadow::{ShadowFilter, ShadowSettings, ShadowStats};
pub use triangle::TriangleAlgorithm;
pub use visibility::{BspScene, BspTree, Visibility, VisibilityStats};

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
