//! Shading: the illumination equation shared by both renderers, and the
//! shading modes that decide where it is evaluated.
//!
//! Consumed by the rasterizer's fragment stage and the ray tracer's shading.

pub mod fresnel;
pub mod illumination;
pub(crate) mod lanes;

pub use illumination::{illuminate, light_contribution, SurfacePoint};

/// Where and how the illumination equation is evaluated (notes: "Shading").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadingMode {
    /// Constant shading: the equation once per triangle, at its centroid with
    /// the face normal.
    Flat,
    /// Gouraud: the equation at the vertices, colours interpolated.
    Gouraud,
    /// Phong: normals interpolated, the equation at every pixel.
    #[default]
    Phong,
    /// The base (diffuse) colour, no lighting.
    Unlit,
    /// The interpolated world normal as colour, `n · 0.5 + 0.5`.
    Normals,
    /// View depth as grey, near white, far black, over the visible range.
    Depth,
}

crate::named_words!(
    ShadingMode,
    "shading mode",
    [
        ("flat", ShadingMode::Flat),
        ("gouraud", ShadingMode::Gouraud),
        ("phong", ShadingMode::Phong),
        ("unlit", ShadingMode::Unlit),
        ("normals", ShadingMode::Normals),
        ("depth", ShadingMode::Depth),
    ]
);
