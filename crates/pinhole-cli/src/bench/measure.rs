//! The arithmetic of every bench's figures: the median of the timed runs
//! (the library's, `pinhole::math::median`, which the library's benches
//! use too) and rounding to three decimals for the JSON lines.

pub use pinhole::math::median;

/// `x` rounded to three decimals.
pub fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}
