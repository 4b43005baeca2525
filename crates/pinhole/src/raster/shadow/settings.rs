//! Shadow settings and limits: [`ShadowSettings`] (on/off, map size,
//! filter), the [`ShadowFilter`], the map size as given ([`MapSize`], with
//! [`AUTO_MAP_SIZE`] and [`auto_map_size`]), the accepted sizes, and the
//! counters of a frame's maps ([`ShadowStats`]).
//!
//! Made by the front ends; read by the planning (`plan`) and the build
//! ([`super::ShadowMaps::build`]).

use std::fmt;
use std::str::FromStr;
use std::time::Duration;

use crate::error::{Error, Result};

/// The default shadow map size, texels per side (each cube face too).
pub const DEFAULT_MAP_SIZE: u32 = 2048;
/// The smallest accepted map size.
pub const MIN_MAP_SIZE: u32 = 16;
/// The largest accepted map size: a cube map of 4096² faces holds
/// 6 × 64 MiB of f32 depth, which is as much as is sensible to allocate
/// per light.
pub const MAX_MAP_SIZE: u32 = 4096;

/// The [`ShadowSettings::map_size`] that means "auto": the rasterizer
/// takes [`auto_map_size`] of the frame it draws (what the command line's
/// `--shadow-map-size auto` and `pinhole::render`'s default do).
pub const AUTO_MAP_SIZE: u32 = 0;

/// The smallest map [`MapSize::Auto`] picks, whatever the frame: the bias
/// is reckoned in texels, and with coarser texels it outgrows the gaps
/// between nearby surfaces (a 256² map loses the contact shadows of
/// AlphaBlendModeTest's panels on the wall behind them; 1024² keeps them).
pub const AUTO_MIN_MAP_SIZE: u32 = 1024;

/// The map size [`MapSize::Auto`] picks for a `width`×`height` frame: the
/// frame's longer side rounded up to a multiple of 64, at least
/// [`AUTO_MIN_MAP_SIZE`] and at most [`MAX_MAP_SIZE`]. A map fitted to the
/// view then has about one texel per pixel or more (1280 for 1280×720: 1.8
/// texels per pixel overall; fewer where the view sees the ground at a
/// slant).
pub fn auto_map_size(width: u32, height: u32) -> u32 {
    width
        .max(height)
        .div_ceil(64)
        .saturating_mul(64)
        .clamp(AUTO_MIN_MAP_SIZE, MAX_MAP_SIZE)
}

/// A shadow map size as given on the command line: `auto` (from the frame
/// size, [`auto_map_size`]) or texels per side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MapSize {
    /// [`auto_map_size`] of the frame.
    #[default]
    Auto,
    /// This many texels per side.
    Texels(u32),
}

impl MapSize {
    /// Texels per side for a `width`×`height` frame.
    pub fn resolve(self, width: u32, height: u32) -> u32 {
        match self {
            MapSize::Auto => auto_map_size(width, height),
            MapSize::Texels(n) => n,
        }
    }
}

impl fmt::Display for MapSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapSize::Auto => f.write_str("auto"),
            MapSize::Texels(n) => write!(f, "{n}"),
        }
    }
}

impl FromStr for MapSize {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if s == "auto" {
            return Ok(MapSize::Auto);
        }
        s.parse::<u32>()
            .map(MapSize::Texels)
            .map_err(|_| format!("expected auto or a whole number of texels, got '{s}'"))
    }
}

/// How the shadow map is sampled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadowFilter {
    /// One depth comparison at the nearest texel: `S_i` is 0 or 1, as the
    /// notes' bitmap.
    None,
    /// Percentage-closer filtering: a 3×3 grid of comparisons one texel
    /// apart, each bilinearly weighted (a tent over 4×4 texels), so
    /// `S_i` goes smoothly from 0 to 1 across an edge. Deterministic.
    #[default]
    Pcf,
}

crate::named_words!(
    ShadowFilter,
    "shadow filter",
    [("none", ShadowFilter::None), ("pcf", ShadowFilter::Pcf),]
);

/// Shadow settings of the rasterizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadowSettings {
    /// Render shadow maps and apply `S_i`. Off by default in the library
    /// (a `Rasterizer` draws without shadows unless asked); the CLI turns
    /// it on by default for both renderers.
    pub enabled: bool,
    /// Texels per side of each map (each cube face too), or
    /// [`AUTO_MAP_SIZE`] for [`auto_map_size`] of the frame.
    pub map_size: u32,
    /// How the maps are sampled.
    pub filter: ShadowFilter,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            enabled: false,
            map_size: DEFAULT_MAP_SIZE,
            filter: ShadowFilter::Pcf,
        }
    }
}

impl ShadowSettings {
    /// Shadows on, with the default size and filter.
    pub fn on() -> Self {
        ShadowSettings {
            enabled: true,
            ..ShadowSettings::default()
        }
    }

    /// These settings with [`AUTO_MAP_SIZE`] replaced by
    /// [`auto_map_size`] of a `width`×`height` frame.
    pub fn resolved(&self, width: u32, height: u32) -> ShadowSettings {
        ShadowSettings {
            map_size: if self.map_size == AUTO_MAP_SIZE {
                auto_map_size(width, height)
            } else {
                self.map_size
            },
            ..*self
        }
    }

    /// Rejects a map size outside [`MIN_MAP_SIZE`]..=[`MAX_MAP_SIZE`]
    /// (other than [`AUTO_MAP_SIZE`]).
    pub fn validate(&self) -> Result<()> {
        if self.map_size == AUTO_MAP_SIZE {
            return Ok(());
        }
        if self.map_size < MIN_MAP_SIZE {
            return Err(Error::invalid(format!(
                "shadow map size {} is too small: at least {MIN_MAP_SIZE}",
                self.map_size
            )));
        }
        if self.map_size > MAX_MAP_SIZE {
            return Err(Error::Limits(format!(
                "shadow map size {} is too large: at most {MAX_MAP_SIZE}",
                self.map_size
            )));
        }
        Ok(())
    }
}

/// What building the shadow maps of one frame cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowStats {
    /// Depth-only passes rendered (one per map or cube face).
    pub passes: u32,
    /// Texels per side of each light's full grid (each cube face too);
    /// a map holds the window of it that the view's receivers need.
    pub map_size: u32,
    /// Texels in all maps together.
    pub texels: u64,
    /// Lights with a map (directional, spot) or cube map (point).
    pub lights: u32,
    /// Fragments the depth passes generated (covered texel centres, every
    /// layer).
    pub fragments: u64,
    /// Wall-clock time of building the maps.
    pub time: Duration,
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_validate_the_size() {
        let s = |n| ShadowSettings {
            map_size: n,
            ..ShadowSettings::on()
        };
        assert!(s(2048).validate().is_ok());
        assert!(matches!(s(8).validate(), Err(Error::InvalidParameter(_))));
        assert!(s(AUTO_MAP_SIZE).validate().is_ok());
        assert_eq!(s(AUTO_MAP_SIZE).resolved(1280, 720).map_size, 1280);
        assert_eq!(s(300).resolved(1280, 720).map_size, 300);
        assert!(matches!(s(8192).validate(), Err(Error::Limits(_))));
        assert_eq!("pcf".parse::<ShadowFilter>(), Ok(ShadowFilter::Pcf));
        assert_eq!("none".parse::<ShadowFilter>(), Ok(ShadowFilter::None));
        assert!("soft".parse::<ShadowFilter>().is_err());
        assert_eq!("auto".parse::<MapSize>(), Ok(MapSize::Auto));
        assert_eq!("300".parse::<MapSize>(), Ok(MapSize::Texels(300)));
        assert!("-4".parse::<MapSize>().is_err() && "big".parse::<MapSize>().is_err());
        assert_eq!(MapSize::Auto.resolve(1280, 720), 1280);
        assert_eq!(MapSize::Auto.resolve(1100, 1001), 1152);
        assert_eq!(MapSize::Auto.resolve(240, 135), AUTO_MIN_MAP_SIZE);
        assert_eq!(MapSize::Auto.resolve(20000, 100), MAX_MAP_SIZE);
        assert_eq!(MapSize::Texels(300).resolve(1280, 720), 300);
    }
}
