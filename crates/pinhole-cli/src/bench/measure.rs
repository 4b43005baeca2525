//! The arithmetic of every bench's figures: the median of the timed runs
//! and rounding to three decimals for the JSON lines.

/// The median of `v` (the mean of the middle two for an even count);
/// sorts `v`, so its first and last are then the minimum and maximum.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `x` rounded to three decimals.
pub fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}
