//! Subtractive colour (notes: "Additive/Subtractive Primaries"): RGB ↔ CMY
//! ↔ CMYK, and the four separations of a rendered image.
//!
//! Consumes device colour values in [0, 1] (the encoded sRGB bytes of an
//! image, divided by 255: inks are laid on device values, not on light);
//! produced for the CMYK writers in [`crate::output`].
//!
//! CMY is the complement of RGB, `C = 1 − R` and so on. CMYK replaces the
//! grey part every ink has in common by black (under-colour removal):
//! `K = min(C, M, Y)`, and the coloured inks are rescaled to what is left,
//! `C' = (C − K) / (1 − K)`. The notes stop at subtracting K (`C − K`);
//! with the division the three inks span [0, 1] again whatever K is, which
//! is the convention of print (and of PostScript's and PDF's DeviceCMYK);
//! the inverse is `C = C' (1 − K) + K`. For K = 1 (black) the division is
//! 0/0: the inks are then 0 by definition, since black ink alone prints
//! black.

use glam::Vec3;

/// Cyan, magenta, yellow and black ink amounts in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cmyk {
    /// Cyan.
    pub c: f32,
    /// Magenta.
    pub m: f32,
    /// Yellow.
    pub y: f32,
    /// Black (key).
    pub k: f32,
}

/// RGB to CMY: the complement, `(1 − R, 1 − G, 1 − B)`.
#[inline]
pub fn rgb_to_cmy(rgb: Vec3) -> Vec3 {
    Vec3::ONE - rgb
}

/// CMY to RGB: the complement again.
#[inline]
pub fn cmy_to_rgb(cmy: Vec3) -> Vec3 {
    Vec3::ONE - cmy
}

/// CMY to CMYK with full under-colour removal: `K = min(C, M, Y)`, the
/// inks rescaled by `1 / (1 − K)`; pure black is `(0, 0, 0, 1)`.
#[inline]
pub fn cmy_to_cmyk(cmy: Vec3) -> Cmyk {
    let k = cmy.min_element();
    if k >= 1.0 {
        return Cmyk {
            c: 0.0,
            m: 0.0,
            y: 0.0,
            k: 1.0,
        };
    }
    let s = 1.0 / (1.0 - k);
    Cmyk {
        c: (cmy.x - k) * s,
        m: (cmy.y - k) * s,
        y: (cmy.z - k) * s,
        k,
    }
}

/// CMYK to CMY: `C = C' (1 − K) + K` and so on.
#[inline]
pub fn cmyk_to_cmy(v: Cmyk) -> Vec3 {
    let keep = 1.0 - v.k;
    Vec3::new(v.c * keep + v.k, v.m * keep + v.k, v.y * keep + v.k)
}

/// RGB (device values in [0, 1], clamped) to CMYK.
#[inline]
pub fn rgb_to_cmyk(rgb: Vec3) -> Cmyk {
    cmy_to_cmyk(rgb_to_cmy(rgb.clamp(Vec3::ZERO, Vec3::ONE)))
}

/// CMYK to RGB: `R = (1 − C')(1 − K)` and so on.
#[inline]
pub fn cmyk_to_rgb(v: Cmyk) -> Vec3 {
    cmy_to_rgb(cmyk_to_cmy(v))
}

/// The CMYK bytes (C, M, Y, K per pixel, 0 = no ink, 255 = full ink) of
/// 8-bit RGB bytes, as a CMYK8 TIFF or a separation stores them.
pub fn cmyk8_from_rgb8(rgb: &[u8]) -> Vec<u8> {
    let q = |v: f32| (v * 255.0 + 0.5) as u8;
    rgb.chunks_exact(3)
        .flat_map(|p| {
            let v = rgb_to_cmyk(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0);
            [q(v.c), q(v.m), q(v.y), q(v.k)]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> impl Iterator<Item = Vec3> {
        let steps = 17;
        (0..steps * steps * steps).map(move |i| {
            let f = |k: u32| k as f32 / (steps - 1) as f32;
            Vec3::new(f(i % steps), f(i / steps % steps), f(i / (steps * steps)))
        })
    }

    #[test]
    fn rgb_cmyk_rgb_round_trip_on_a_grid() {
        for rgb in grid() {
            let back = cmyk_to_rgb(rgb_to_cmyk(rgb));
            assert!(
                (back - rgb).abs().max_element() <= 2.0 * f32::EPSILON,
                "{rgb} -> {back}"
            );
        }
    }

    #[test]
    fn k_is_the_smallest_ink_and_one_ink_is_removed() {
        for rgb in grid() {
            let cmy = rgb_to_cmy(rgb);
            let v = rgb_to_cmyk(rgb);
            assert_eq!(v.k, cmy.x.min(cmy.y).min(cmy.z));
            for ink in [v.c, v.m, v.y, v.k] {
                assert!((0.0..=1.0).contains(&ink), "{v:?}");
            }
            // Under-colour removal leaves no grey behind: one ink is zero
            // (all three for a grey).
            assert_eq!(v.c.min(v.m).min(v.y), 0.0, "{rgb}: {v:?}");
            // CMY -> CMYK -> CMY is the identity too.
            let back = cmyk_to_cmy(v);
            assert!((back - cmy).abs().max_element() <= 2.0 * f32::EPSILON);
        }
    }

    #[test]
    fn known_colours() {
        let black = rgb_to_cmyk(Vec3::ZERO);
        assert_eq!(
            black,
            Cmyk {
                c: 0.0,
                m: 0.0,
                y: 0.0,
                k: 1.0
            }
        );
        assert_eq!(cmyk_to_rgb(black), Vec3::ZERO);
        let white = rgb_to_cmyk(Vec3::ONE);
        assert_eq!((white.c, white.m, white.y, white.k), (0.0, 0.0, 0.0, 0.0));
        let red = rgb_to_cmyk(Vec3::X);
        assert_eq!((red.c, red.m, red.y, red.k), (0.0, 1.0, 1.0, 0.0));
        // A dark red (0.5, 0, 0): CMY (0.5, 1, 1), K 0.5, inks (0, 1, 1).
        let dark = rgb_to_cmyk(Vec3::new(0.5, 0.0, 0.0));
        assert_eq!((dark.c, dark.m, dark.y, dark.k), (0.0, 1.0, 1.0, 0.5));
        // Mid grey is black ink only.
        let grey = rgb_to_cmyk(Vec3::splat(0.25));
        assert_eq!((grey.c, grey.m, grey.y, grey.k), (0.0, 0.0, 0.0, 0.75));
        // Out-of-range input is clamped first.
        assert_eq!(
            rgb_to_cmyk(Vec3::new(2.0, -1.0, 0.5)),
            rgb_to_cmyk(Vec3::new(1.0, 0.0, 0.5))
        );
    }

    #[test]
    fn bytes_of_a_known_image() {
        let rgb = [255, 0, 0, 0, 0, 0, 255, 255, 255, 0, 255, 255, 128, 128, 0];
        let cmyk = cmyk8_from_rgb8(&rgb);
        assert_eq!(
            cmyk,
            [0, 255, 255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 0, 255, 127]
        );
    }
}
