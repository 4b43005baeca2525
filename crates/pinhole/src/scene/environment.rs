//! The environment: light arriving from infinitely far away in every
//! direction, seen behind the scene (rays that leave it), in mirrors and
//! through glass, and optionally lighting diffuse surfaces as an ambient
//! term that depends on the normal.
//!
//! Three kinds ([`Sky`]): one constant colour, a two-colour gradient from
//! the zenith (+y) to the nadir (−y), or an equirectangular (latitude–
//! longitude) map. **Orientation** (Mitsuba 3's `envmap`, y up): a unit
//! direction `d` is at `u = atan2(d.x, −d.z) / 2π` (wrapped into [0, 1)),
//! `v = acos(d.y) / π`, with `(0, 0)` the top-left of the image: the top
//! row is the zenith, the bottom row the nadir, the map's centre
//! `(0.5, 0.5)` is the direction +z, the left edge (and the right) −z, a
//! quarter from the left +x. Seen from inside, the image is not mirrored.
//! Blender (z up) puts its map's centre at its +x, which its y-up glTF
//! export makes +x: a map aimed for Blender is turned a quarter about y
//! here.
//!
//! Lookups are bilinear between texel centres, wrapping across the seam
//! at `u = 0` and clamped at the poles' rows.
//!
//! **Diffuse light** ([`Environment::diffuse`]): a Lambertian surface of
//! diffuse colour `k_d` and normal `n` reflects `k_d E(n) / π`, `E` the
//! irradiance of the environment over the hemisphere about `n`, times the
//! strength `light` (0: none). `E` is exact for the constant and the
//! gradient (radiance linear in `d.y` has irradiance
//! `π A + (2π/3) B n.y`), and for a map the order-2 spherical-harmonic
//! approximation of Ramamoorthi and Hanrahan (2001), projected once from
//! every texel weighted by its exact solid angle: deterministic. The term
//! is not shadowed (no occlusion): an ambient light that knows directions.

use glam::Vec3;

use crate::error::{Error, Result};

/// The largest equirectangular map accepted, in texels per side (its
/// width; the height is half).
pub const MAX_ENVIRONMENT_WIDTH: u32 = 16384;

/// What the environment looks like.
#[derive(Clone, Debug, PartialEq)]
pub enum Sky {
    /// One colour (linear) in every direction.
    Constant(Vec3),
    /// Linear in `d.y` from `bottom` (−y) to `top` (+y).
    Gradient {
        /// The zenith's colour (linear).
        top: Vec3,
        /// The nadir's colour (linear).
        bottom: Vec3,
    },
    /// An equirectangular map (see the module docs for its orientation).
    Map(EquirectMap),
}

/// An equirectangular map: `width = 2 · height` texels of linear radiance,
/// row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct EquirectMap {
    /// Texels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The texels.
    pub texels: Vec<Vec3>,
}

impl EquirectMap {
    /// A map of `width × height` texels; errors unless `width = 2 · height`,
    /// within [`MAX_ENVIRONMENT_WIDTH`], with one texel each, all finite.
    pub fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Result<EquirectMap> {
        check_map_size(width, height)?;
        if texels.len() != width as usize * height as usize {
            return Err(Error::invalid(format!(
                "an environment map of {width}x{height} needs {} texels, got {}",
                width as usize * height as usize,
                texels.len()
            )));
        }
        if texels.iter().any(|t| !t.is_finite()) {
            return Err(Error::invalid("an environment map's texels must be finite"));
        }
        Ok(EquirectMap {
            width,
            height,
            texels,
        })
    }

    /// The bilinear lookup at map coordinates `(u, v)` (`u` wraps, `v` is
    /// clamped to the centres of the first and last rows).
    pub fn sample(&self, u: f32, v: f32) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = u * w as f32 - 0.5;
        let y = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let col = |i: i64| i.rem_euclid(w) as usize;
        let (c0, c1) = (col(x0), col(x0 + 1));
        let (r0, r1) = (y0 as usize, (y0 + 1).min(h - 1) as usize);
        let at = |r: usize, c: usize| self.texels[r * self.width as usize + c];
        let top = at(r0, c0) * (1.0 - fx) + at(r0, c1) * fx;
        let bottom = at(r1, c0) * (1.0 - fx) + at(r1, c1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

/// Checks an equirectangular map's size: 2:1, within
/// [`MAX_ENVIRONMENT_WIDTH`]. A wrong shape is [`Error::InvalidParameter`],
/// a size past the limit [`Error::Limits`]; loaders turn either into
/// their own error naming the file.
pub fn check_map_size(width: u32, height: u32) -> Result<()> {
    if width > MAX_ENVIRONMENT_WIDTH || height > MAX_ENVIRONMENT_WIDTH / 2 {
        return Err(Error::Limits(format!(
            "an environment map of {width}x{height} is larger than the {}x{} accepted",
            MAX_ENVIRONMENT_WIDTH,
            MAX_ENVIRONMENT_WIDTH / 2
        )));
    }
    if height == 0 || width != 2 * height {
        return Err(Error::invalid(format!(
            "an equirectangular environment map is twice as wide as it is high, got {width}x{height}"
        )));
    }
    Ok(())
}

/// The map coordinates `(u, v)` of unit direction `d` (module docs).
pub fn direction_to_uv(d: Vec3) -> (f32, f32) {
    let u = d.x.atan2(-d.z) * (0.5 * std::f32::consts::FRAC_1_PI);
    let u = if u < 0.0 { u + 1.0 } else { u };
    let v = d.y.clamp(-1.0, 1.0).acos() * std::f32::consts::FRAC_1_PI;
    (u, v)
}

/// The unit direction at map coordinates `(u, v)`, the inverse of
/// [`direction_to_uv`].
pub fn uv_to_direction(u: f32, v: f32) -> Vec3 {
    let (phi, theta) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    Vec3::new(sp * st, ct, -cp * st)
}

/// The environment of a scene: what it looks like, its irradiance, the
/// strength of its diffuse light, and how the user named it.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// The setting's text it was made from (a file name, a colour).
    pub source: String,
    /// What it looks like.
    pub sky: Sky,
    /// The strength of its diffuse light (0: seen and reflected only).
    pub light: f32,
    /// The irradiance's spherical-harmonic coefficients (a map's), already
    /// convolved with the clamped cosine: `E(n) = Σ sh_k Y_k(n)`.
    sh: [Vec3; 9],
}

impl Environment {
    /// An environment of `sky` named `source`, lighting with strength
    /// `light` (≥ 0).
    pub fn new(source: impl Into<String>, sky: Sky, light: f32) -> Environment {
        let sh = match &sky {
            Sky::Map(m) => irradiance_sh(m),
            _ => [Vec3::ZERO; 9],
        };
        Environment {
            source: source.into(),
            sky,
            light,
            sh,
        }
    }

    /// The radiance arriving from direction `d` (any length but zero).
    #[inline]
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        match &self.sky {
            Sky::Constant(c) => *c,
            Sky::Gradient { top, bottom } => {
                let t = 0.5 * (1.0 + d.normalize_or(Vec3::Y).y);
                *bottom + (*top - *bottom) * t
            }
            Sky::Map(m) => {
                let (u, v) = direction_to_uv(d.normalize_or(Vec3::Y));
                m.sample(u, v)
            }
        }
    }

    /// The irradiance `E(n)` at a surface of unit normal `n` open to the
    /// whole environment (module docs); never negative.
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        use std::f32::consts::PI;
        match &self.sky {
            Sky::Constant(c) => *c * PI,
            Sky::Gradient { top, bottom } => {
                let (a, b) = ((*top + *bottom) * 0.5, (*top - *bottom) * 0.5);
                a * PI + b * (2.0 * PI / 3.0) * n.y
            }
            Sky::Map(_) => {
                let y = sh_basis(n);
                let mut e = Vec3::ZERO;
                for (c, b) in self.sh.iter().zip(y) {
                    e += *c * b;
                }
                e.max(Vec3::ZERO)
            }
        }
    }

    /// The diffuse light a surface of diffuse colour `kd` and unit normal
    /// `n` reflects: `light · k_d · E(n) / π`.
    #[inline]
    pub fn diffuse(&self, kd: Vec3, n: Vec3) -> Vec3 {
        if self.light == 0.0 {
            return Vec3::ZERO;
        }
        kd * self.irradiance(n) * (self.light * std::f32::consts::FRAC_1_PI)
    }
}

/// The real spherical harmonics of bands 0 to 2 at unit direction `d`.
fn sh_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// A map's irradiance coefficients: the radiance projected on the
/// harmonics, each texel a constant over its cell of the sphere whose
/// integrals of the harmonics are exact (closed forms in the cell's
/// bounding angles; in f64, row by row in order: deterministic), times the
/// clamped cosine's band factors π, 2π/3, π/4.
fn irradiance_sh(m: &EquirectMap) -> [Vec3; 9] {
    use std::f64::consts::PI;
    let (w, h) = (m.width as usize, m.height as usize);
    // The φ integrals of each column (φ = 2πu; x = sin φ sin θ,
    // z = −cos φ sin θ, y = cos θ) and the θ integrals of each row (with
    // the Jacobian sin θ).
    let columns: Vec<[f64; 6]> = (0..w)
        .map(|i| {
            let (a, b) = (
                2.0 * PI * i as f64 / w as f64,
                2.0 * PI * (i + 1) as f64 / w as f64,
            );
            let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
            let d2 = ((2.0 * b).sin() - (2.0 * a).sin()) / 4.0;
            [
                b - a,                     // 1
                ca - cb,                   // sin φ
                sb - sa,                   // cos φ
                (b - a) / 2.0 - d2,        // sin² φ
                (b - a) / 2.0 + d2,        // cos² φ
                (sb * sb - sa * sa) / 2.0, // sin φ cos φ
            ]
        })
        .collect();
    let mut acc = [[0f64; 3]; 9];
    for j in 0..h {
        let (a, b) = (PI * j as f64 / h as f64, PI * (j + 1) as f64 / h as f64);
        let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
        let t1 = ca - cb; // ∫ sin θ
        let t_s2 = (b - a) / 2.0 - ((2.0 * b).sin() - (2.0 * a).sin()) / 4.0; // ∫ sin² θ
        let t_cs = (sb * sb - sa * sa) / 2.0; // ∫ cos θ sin θ
        let t_s2c = (sb.powi(3) - sa.powi(3)) / 3.0; // ∫ sin² θ cos θ
        let t_s3 = (ca - cb) - (ca.powi(3) - cb.powi(3)) / 3.0; // ∫ sin³ θ
        let t_c2s = (ca.powi(3) - cb.powi(3)) / 3.0; // ∫ cos² θ sin θ
        for (i, c) in columns.iter().enumerate() {
            let [p1, ps, pc, pss, pcc, psc] = *c;
            // ∫ over the cell of 1, x, y, z, xy, yz, xz, z², x², y².
            let one = p1 * t1;
            let x = ps * t_s2;
            let y = p1 * t_cs;
            let z = -pc * t_s2;
            let xy = ps * t_s2c;
            let yz = -pc * t_s2c;
            let xz = -psc * t_s3;
            let zz = pcc * t_s3;
            let xx = pss * t_s3;
            let yy = p1 * t_c2s;
            let basis = [
                0.282_095 * one,
                0.488_603 * y,
                0.488_603 * z,
                0.488_603 * x,
                1.092_548 * xy,
                1.092_548 * yz,
                0.315_392 * (3.0 * zz - one),
                1.092_548 * xz,
                0.546_274 * (xx - yy),
            ];
            let l = m.texels[j * w + i];
            for k in 0..9 {
                acc[k][0] += l.x as f64 * basis[k];
                acc[k][1] += l.y as f64 * basis[k];
                acc[k][2] += l.z as f64 * basis[k];
            }
        }
    }
    let band = [
        PI,
        2.0 * PI / 3.0,
        2.0 * PI / 3.0,
        2.0 * PI / 3.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
    ];
    std::array::from_fn(|k| {
        Vec3::new(
            (acc[k][0] * band[k]) as f32,
            (acc[k][1] * band[k]) as f32,
            (acc[k][2] * band[k]) as f32,
        )
    })
}

/// A colour as the `environment` setting spells it: `#rrggbb` (sRGB, as
/// HTML writes it; made linear) or `r,g,b` (three linear numbers ≥ 0,
/// above 1 for a bright sky). `None` when `text` is neither.
pub fn parse_colour(text: &str) -> Option<Vec3> {
    let text = text.trim();
    if let Some(hex) = text.strip_prefix('#') {
        if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
            return None;
        }
        let byte = |k: usize| u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).ok();
        let srgb = |k: usize| byte(k).map(|b| crate::color::srgb_to_linear(b as f32 / 255.0));
        return Some(Vec3::new(srgb(0)?, srgb(1)?, srgb(2)?));
    }
    let parts: Vec<f32> = text
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .ok()?;
    match parts[..] {
        [r, g, b] if [r, g, b].iter().all(|c| c.is_finite() && *c >= 0.0) => {
            Some(Vec3::new(r, g, b))
        }
        _ => None,
    }
}

/// The sky of a constant or gradient spelling of the `environment`
/// setting: `#rrggbb`, `r,g,b`, or `gradient:TOP,BOTTOM` with two
/// `#rrggbb` colours (zenith first). `Ok(None)` for anything else (a file
/// name); an error for a `gradient:` whose colours do not parse.
pub fn parse_sky(text: &str) -> Result<Option<Sky>> {
    if let Some(rest) = text.trim().strip_prefix("gradient:") {
        let colours: Vec<&str> = rest.split(',').collect();
        let bad = || {
            Error::setting(
                "environment",
                format!("expects gradient:#rrggbb,#rrggbb (zenith, then nadir), got '{text}'"),
            )
        };
        return match colours[..] {
            [top, bottom] if top.trim().starts_with('#') && bottom.trim().starts_with('#') => {
                let top = parse_colour(top).ok_or_else(bad)?;
                let bottom = parse_colour(bottom).ok_or_else(bad)?;
                Ok(Some(Sky::Gradient { top, bottom }))
            }
            _ => Err(bad()),
        };
    }
    if text.trim().starts_with('#') {
        return parse_colour(text)
            .map(|c| Some(Sky::Constant(c)))
            .ok_or_else(|| {
                Error::setting(
                    "environment",
                    format!("expects a colour #rrggbb, got '{text}'"),
                )
            });
    }
    Ok(parse_colour(text).map(Sky::Constant))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_map_coordinates_are_inverse() {
        for &(u, v) in &[(0.5, 0.5), (0.25, 0.3), (0.9, 0.7), (0.01, 0.5)] {
            let (u2, v2) = direction_to_uv(uv_to_direction(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v}");
        }
        // The stated orientation: the centre is +z, a quarter from the left +x.
        assert!(uv_to_direction(0.5, 0.5).abs_diff_eq(Vec3::Z, 1e-6));
        assert!(uv_to_direction(0.25, 0.5).abs_diff_eq(Vec3::X, 1e-6));
        assert!(uv_to_direction(0.0, 0.5).abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(uv_to_direction(0.3, 0.0).abs_diff_eq(Vec3::Y, 1e-6));
    }

    #[test]
    fn bilinear_lookups_wrap_across_the_seam_and_clamp_at_the_poles() {
        // 4×2: column c holds c, rows differ by 10.
        let texels = (0..8)
            .map(|i| Vec3::splat((i % 4) as f32 + 10.0 * (i / 4) as f32))
            .collect();
        let m = EquirectMap::new(4, 2, texels).unwrap();
        // At a texel centre: the texel.
        assert_eq!(m.sample(0.375, 0.25).x, 1.0);
        // On the seam (u = 0): halfway between the last and the first column.
        assert_eq!(m.sample(0.0, 0.25).x, 1.5);
        // Just left of the seam: nearly the same.
        assert!((m.sample(0.999_999, 0.25).x - 1.5).abs() < 1e-4);
        // Above the first row's centres: that row.
        assert_eq!(m.sample(0.375, 0.0).x, 1.0);
        assert_eq!(m.sample(0.375, 1.0).x, 11.0);
        assert_eq!(m.sample(0.375, 0.5).x, 6.0);
    }

    #[test]
    fn a_constant_map_has_the_constant_irradiance() {
        let c = Vec3::new(0.2, 0.5, 1.5);
        let m = EquirectMap::new(64, 32, vec![c; 64 * 32]).unwrap();
        let e = Environment::new("map", Sky::Map(m), 1.0);
        for n in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.6, 0.0, 0.8)] {
            let got = e.irradiance(n);
            assert!(
                (got - c * std::f32::consts::PI).abs().max_element() < 1e-5,
                "{got}"
            );
        }
    }

    /// Radiance linear in y is bands 0 and 1: the harmonics of a map of it
    /// give the gradient's closed form within the texels' quadrature error.
    #[test]
    fn a_gradient_map_has_the_gradients_irradiance() {
        let (top, bottom) = (Vec3::new(0.2, 0.4, 1.0), Vec3::new(0.3, 0.2, 0.1));
        let g = Environment::new("g", Sky::Gradient { top, bottom }, 1.0);
        let (w, h) = (256u32, 128u32);
        let texels = (0..w * h)
            .map(|i| {
                let d = uv_to_direction(
                    ((i % w) as f32 + 0.5) / w as f32,
                    ((i / w) as f32 + 0.5) / h as f32,
                );
                g.radiance(d)
            })
            .collect();
        let m = Environment::new("m", Sky::Map(EquirectMap::new(w, h, texels).unwrap()), 1.0);
        for n in [Vec3::Y, Vec3::NEG_Y, Vec3::X, Vec3::new(0.0, 0.6, -0.8)] {
            let (a, b) = (g.irradiance(n), m.irradiance(n));
            assert!(
                (a - b).abs().max_element() < 2e-3 * a.max_element(),
                "{n}: {a} {b}"
            );
        }
    }

    /// The harmonics' cell integrals against a fine midpoint sum: a map
    /// that is one texel of 1 and the rest 0 projects to the integral of
    /// each harmonic over that texel's cell.
    #[test]
    fn cell_integrals_match_a_fine_quadrature() {
        let (w, h) = (8u32, 4u32);
        for cell in [0usize, 5, 10, 19, 31] {
            let mut texels = vec![Vec3::ZERO; 32];
            texels[cell] = Vec3::ONE;
            let sh = irradiance_sh(&EquirectMap::new(w, h, texels).unwrap());
            let (ci, cj) = ((cell % 8) as f64, (cell / 8) as f64);
            let n = 200;
            let mut want = [0f64; 9];
            for a in 0..n {
                for b in 0..n {
                    let u = (ci + (a as f64 + 0.5) / n as f64) / w as f64;
                    let v = (cj + (b as f64 + 0.5) / n as f64) / h as f64;
                    let d = uv_to_direction(u as f32, v as f32);
                    let solid = (2.0 * std::f64::consts::PI / (w as f64 * n as f64))
                        * (std::f64::consts::PI / (h as f64 * n as f64))
                        * (std::f64::consts::PI * v).sin();
                    for (k, y) in sh_basis(d).iter().enumerate() {
                        want[k] += *y as f64 * solid;
                    }
                }
            }
            let band = [
                1.0,
                2.0 / 3.0,
                2.0 / 3.0,
                2.0 / 3.0,
                0.25,
                0.25,
                0.25,
                0.25,
                0.25,
            ];
            for k in 0..9 {
                let w = want[k] * band[k] * std::f64::consts::PI;
                assert!(
                    (sh[k].x as f64 - w).abs() < 1e-5,
                    "cell {cell} k {k}: {} {w}",
                    sh[k].x
                );
            }
        }
    }

    #[test]
    fn spellings_parse_to_skies() {
        assert_eq!(
            parse_sky("#ff0000").unwrap(),
            Some(Sky::Constant(Vec3::new(1.0, 0.0, 0.0)))
        );
        assert_eq!(
            parse_sky("0.5, 2, 0").unwrap(),
            Some(Sky::Constant(Vec3::new(0.5, 2.0, 0.0)))
        );
        assert!(matches!(
            parse_sky("gradient:#ffffff,#000000").unwrap(),
            Some(Sky::Gradient { top, bottom }) if top == Vec3::ONE && bottom == Vec3::ZERO
        ));
        assert_eq!(parse_sky("sky.hdr").unwrap(), None);
        for bad in ["#12345", "#gg0000", "gradient:#ffffff", "gradient:1,2,3"] {
            let e = parse_sky(bad).unwrap_err().to_string();
            assert!(e.starts_with("environment: expects"), "{bad}: {e}");
        }
    }

    #[test]
    fn map_sizes_must_be_two_to_one_and_bounded() {
        assert!(matches!(
            check_map_size(300, 200),
            Err(Error::InvalidParameter(_))
        ));
        assert!(matches!(
            check_map_size(0, 0),
            Err(Error::InvalidParameter(_))
        ));
        assert!(matches!(
            check_map_size(65536, 32768),
            Err(Error::Limits(_))
        ));
        assert!(check_map_size(2, 1).is_ok());
    }
}
