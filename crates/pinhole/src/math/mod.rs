//! Vectors, matrices and the transforms of the notes, and the runtime
//! instruction-set dispatch ([`isa`]) the vector loops share.
//!
//! Vector and matrix types are glam's; the transforms are ours.

pub mod isa;
pub mod transform;

/// The median of `v` (the mean of the middle two for an even count; NaN
/// for none); sorts `v`, so its first and last are then the minimum and
/// maximum. The benches' one median (the CLI's and the library's).
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_middle_two() {
        let mut odd = [5.0, 1.0, 3.0];
        assert_eq!(median(&mut odd), 3.0);
        assert_eq!(odd, [1.0, 3.0, 5.0]);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 8.0]), 3.0);
        assert_eq!(median(&mut [7.0]), 7.0);
        assert!(median(&mut []).is_nan());
    }
}
