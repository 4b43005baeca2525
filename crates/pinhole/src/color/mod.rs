//! Colour: linear RGB inside, sRGB 8-bit out.
//!
//! Consumed by the image writers; the renderers only ever see linear values.
//! [`cmyk`] holds the subtractive models for print.

pub mod cmyk;

/// The sRGB transfer function (IEC 61966-2-1) from linear [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`linear_to_srgb`].
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A lookup table from linear values to 8-bit sRGB, precise to the nearest
/// 8-bit code: 4096 entries cover [0, 1] finer than the steepest step of the
/// curve needs near 1, and the dark end is handled exactly.
pub struct SrgbEncoder {
    table: Vec<u8>,
}

const TABLE_SIZE: usize = 1 << 14;

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl SrgbEncoder {
    /// Builds the table.
    pub fn new() -> Self {
        let table = (0..TABLE_SIZE)
            .map(|i| {
                let lin = i as f32 / (TABLE_SIZE - 1) as f32;
                (linear_to_srgb(lin) * 255.0 + 0.5) as u8
            })
            .collect();
        SrgbEncoder { table }
    }

    /// Encodes one linear channel value (clamped to [0, 1], NaN as 0).
    #[inline]
    pub fn encode(&self, c: f32) -> u8 {
        if c.is_nan() || c < 0.002 {
            // The linear segment (and NaN), where the table would be too coarse.
            return (linear_to_srgb(c.max(0.0)) * 255.0 + 0.5) as u8;
        }
        let i = (c.min(1.0) * (TABLE_SIZE - 1) as f32 + 0.5) as usize;
        self.table[i]
    }

    /// Encodes `src` into `dst` (equal lengths), each byte exactly as
    /// [`encode`](Self::encode) gives it: the table indices of a run are
    /// computed first (a loop the compiler vectorises), then looked up, then
    /// the values of the linear segment and NaNs redone one by one.
    pub fn encode_slice(&self, src: &[f32], dst: &mut [u8]) {
        const RUN: usize = 64;
        let mut idx = [0u16; RUN];
        for (s, d) in src.chunks(RUN).zip(dst.chunks_mut(RUN)) {
            let mut small = false;
            for (i, &c) in idx.iter_mut().zip(s) {
                small |= c.is_nan() || c < 0.002;
                // NaN and negatives give some index here; they are redone.
                *i = (c.min(1.0) * (TABLE_SIZE - 1) as f32 + 0.5) as u16;
            }
            for (b, &i) in d.iter_mut().zip(&idx) {
                *b = self.table[i as usize & (TABLE_SIZE - 1)];
            }
            if small {
                for (b, &c) in d.iter_mut().zip(s) {
                    if c.is_nan() || c < 0.002 {
                        *b = self.encode(c);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The run encoder gives `encode`'s bytes, for every kind of value.
    #[test]
    fn encode_slice_is_encode() {
        let enc = SrgbEncoder::new();
        let mut v: Vec<f32> = (0..20_000).map(|i| i as f32 / 16_000.0 - 0.1).collect();
        v.extend([
            f32::NAN,
            -0.0,
            0.0,
            0.002,
            0.001_999_9,
            1.0,
            1.5,
            f32::INFINITY,
            -f32::INFINITY,
        ]);
        v.extend((0..300).map(|i| (i as f32 * 0.618).fract() * 0.004));
        let mut out = vec![0u8; v.len()];
        enc.encode_slice(&v, &mut out);
        for (c, b) in v.iter().zip(&out) {
            assert_eq!(*b, enc.encode(*c), "{c}");
        }
    }

    #[test]
    fn round_trip() {
        for i in 0..=100 {
            let c = i as f32 / 100.0;
            assert!((srgb_to_linear(linear_to_srgb(c)) - c).abs() < 1e-5);
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        // Mid grey: linear 0.214 is sRGB ~0.5.
        assert!((linear_to_srgb(0.214_041) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn encoder_matches_exact_curve_within_one_code() {
        let e = SrgbEncoder::new();
        for i in 0..=10_000 {
            let c = i as f32 / 10_000.0;
            let exact = (linear_to_srgb(c) * 255.0).round() as i32;
            assert!((e.encode(c) as i32 - exact).abs() <= 1, "{c}");
        }
        assert_eq!(e.encode(-1.0), 0);
        assert_eq!(e.encode(f32::NAN), 0);
        assert_eq!(e.encode(7.0), 255);
    }
}
