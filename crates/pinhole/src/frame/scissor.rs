//! The scissor rectangle (notes: "Scissoring → Clipping + Rasterization").
//!
//! Given by the user (`--scissor x,y,w,h`); consumed by the rasterizer,
//! which intersects its pixel rectangle (`WindowMap::clip`, the rectangle
//! every triangle's bounding box and every tile's rows are cut to) with
//! it, and by the ray tracer, which casts no ray for a pixel outside it.
//! Geometry is never clipped against it and the projection does not change:
//! a scissored image equals the full image inside the rectangle, and
//! outside it holds the background (depth +inf).
//!
//! The notes name scissoring as the cheap alternative to clipping: instead
//! of cutting primitives, rasterize them and throw away the pixels outside
//! the window. Doing it at the bounding box and tile level costs nothing
//! per pixel.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// A pixel rectangle `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    /// First column.
    pub x0: i32,
    /// First row.
    pub y0: i32,
    /// One past the last column.
    pub x1: i32,
    /// One past the last row.
    pub y1: i32,
}

/// A window rectangle in whole pixels, `(x, y)` its top-left pixel (y
/// down, as the image is stored); pixel (i, j) is inside when
/// `x ≤ i < x + width` and `y ≤ j < y + height`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Scissor {
    /// First column.
    pub x: u32,
    /// First row (from the top).
    pub y: u32,
    /// Width in pixels, at least 1.
    pub width: u32,
    /// Height in pixels, at least 1.
    pub height: u32,
}

impl Scissor {
    /// Checks that the rectangle is not empty and lies inside a
    /// `width × height` image.
    pub fn validate(&self, width: u32, height: u32) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::invalid(format!(
                "scissor {self} is empty: width and height must be at least 1"
            )));
        }
        let right = self.x as u64 + self.width as u64;
        let bottom = self.y as u64 + self.height as u64;
        if right > width as u64 || bottom > height as u64 {
            return Err(Error::invalid(format!(
                "scissor {self} reaches outside the {width}x{height} image"
            )));
        }
        Ok(())
    }

    /// Is pixel (x, y) inside?
    #[inline]
    pub fn contains(&self, x: u32, y: u32) -> bool {
        x >= self.x && y >= self.y && x - self.x < self.width && y - self.y < self.height
    }

    /// `rect` cut to the scissor (an empty rectangle when they do not meet).
    pub fn intersect(&self, rect: PixelRect) -> PixelRect {
        let sx1 = (self.x as i64 + self.width as i64).min(i32::MAX as i64) as i32;
        let sy1 = (self.y as i64 + self.height as i64).min(i32::MAX as i64) as i32;
        let r = PixelRect {
            x0: rect.x0.max(self.x.min(i32::MAX as u32) as i32),
            y0: rect.y0.max(self.y.min(i32::MAX as u32) as i32),
            x1: rect.x1.min(sx1),
            y1: rect.y1.min(sy1),
        };
        // Keep an empty result well formed (x0 ≤ x1, y0 ≤ y1).
        PixelRect {
            x1: r.x1.max(r.x0),
            y1: r.y1.max(r.y0),
            ..r
        }
    }
}

impl fmt::Display for Scissor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x, self.y, self.width, self.height)
    }
}

impl FromStr for Scissor {
    type Err = String;
    /// Parses `x,y,w,h` (whole, non-negative numbers).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("scissor '{s}' is not x,y,w,h in whole pixels, e.g. 10,20,64,48");
        let v: Vec<u32> = s
            .split(',')
            .map(|c| c.trim().parse::<u32>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        match v[..] {
            [x, y, width, height] => Ok(Scissor {
                x,
                y,
                width,
                height,
            }),
            _ => Err(bad()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_validates() {
        let s: Scissor = "10, 20,30,40".parse().unwrap();
        assert_eq!(
            s,
            Scissor {
                x: 10,
                y: 20,
                width: 30,
                height: 40
            }
        );
        assert!(s.validate(40, 60).is_ok());
        assert!(s.validate(39, 60).is_err());
        assert!(s.validate(40, 59).is_err());
        for bad in ["1,2,3", "1,2,3,4,5", "-1,0,4,4", "a,b,c,d", "1.5,0,2,2", ""] {
            assert!(bad.parse::<Scissor>().is_err(), "{bad}");
        }
        let empty: Scissor = "0,0,0,5".parse().unwrap();
        assert!(empty.validate(10, 10).is_err());
        let huge = Scissor {
            x: u32::MAX,
            y: 0,
            width: u32::MAX,
            height: 1,
        };
        assert!(huge.validate(10, 10).is_err());
    }

    #[test]
    fn contains_and_intersect_agree() {
        let s = Scissor {
            x: 3,
            y: 2,
            width: 4,
            height: 5,
        };
        let full = PixelRect {
            x0: 0,
            y0: 0,
            x1: 10,
            y1: 10,
        };
        let r = s.intersect(full);
        for y in 0..10 {
            for x in 0..10 {
                let in_rect =
                    x >= r.x0 as u32 && x < r.x1 as u32 && y >= r.y0 as u32 && y < r.y1 as u32;
                assert_eq!(in_rect, s.contains(x, y), "({x}, {y})");
            }
        }
        let apart = s.intersect(PixelRect {
            x0: 8,
            y0: 0,
            x1: 10,
            y1: 10,
        });
        assert!(apart.x0 >= apart.x1);
    }
}
