//! Shading: the illumination equation shared by both renderers, and the
//! shading modes that decide where it is evaluated.
//!
//! Consumed by the rasterizer's fragment stage (and the ray tracer to come).

pub mod illumination;
pub mod lanes;

pub use illumination::{illuminate, light_contribution, SurfacePoint};

use std::fmt;
use std::str::FromStr;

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

impl ShadingMode {
    /// Every mode, in the order of the CLI's help.
    pub const ALL: [ShadingMode; 6] = [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::Unlit,
        ShadingMode::Normals,
        ShadingMode::Depth,
    ];

    /// The mode's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
            ShadingMode::Unlit => "unlit",
            ShadingMode::Normals => "normals",
            ShadingMode::Depth => "depth",
        }
    }
}

impl fmt::Display for ShadingMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ShadingMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ShadingMode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!("unknown shading mode '{s}' (expected flat, gouraud, phong, unlit, normals or depth)")
            })
    }
}
