//! Projections and the canonical view volume (notes: "Projection", "Volume
//! of Visibility", "Canonical View Volume").
//!
//! Produced from the user's camera settings; consumed by
//! [`super::Camera::clip_from_world`] and by anything that needs the near
//! and far planes (clipping, depth output).
//!
//! # Depth convention
//! We follow OpenGL (`gluPerspective`, `glFrustum`, `glOrtho`, which the
//! notes name, and glam's `*_rh_gl`): after the divide by w the canonical
//! view volume is `[−1, 1]³`, the near plane goes to z = −1 and the far
//! plane to z = +1, so a smaller z is closer. The notes' perspective
//! normalization sends the near plane to +1 ("larger z → closer"); we chose
//! GL so that our matrices can be checked entry by entry against glam and
//! against the GL peers (Mesa llvmpipe), and so that the depth test is the
//! usual `LESS`. [`perspective_normalization_notes`] shows the notes' own
//! construction and the flip that brings it to ours.

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::math::transform::{scaling, translation};

/// A projection from view coordinates (camera looking down −z) to clip
/// coordinates. Distances `near` and `far` are positive distances in front
/// of the eye, so the planes are z = −near and z = −far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Symmetric perspective, as `gluPerspective`.
    Perspective {
        /// Vertical field of view, radians, in (0, π).
        fovy: f32,
        /// Width over height of the image.
        aspect: f32,
        /// Distance to the near plane, > 0.
        near: f32,
        /// Distance to the far plane, > near.
        far: f32,
    },
    /// General (possibly off-centre) perspective, as `glFrustum`: the
    /// window `[left, right] × [bottom, top]` lies on the near plane.
    Frustum {
        /// x of the left side of the near window.
        left: f32,
        /// x of the right side of the near window.
        right: f32,
        /// y of the bottom of the near window.
        bottom: f32,
        /// y of the top of the near window.
        top: f32,
        /// Distance to the near plane, > 0.
        near: f32,
        /// Distance to the far plane, > near.
        far: f32,
    },
    /// Orthographic parallel projection of the box `[left, right] ×
    /// [bottom, top] × [−far, −near]`, as `glOrtho`.
    Orthographic {
        /// x of the left plane.
        left: f32,
        /// x of the right plane.
        right: f32,
        /// y of the bottom plane.
        bottom: f32,
        /// y of the top plane.
        top: f32,
        /// Distance to the near plane (may be ≤ 0 for a parallel view).
        near: f32,
        /// Distance to the far plane, > near.
        far: f32,
    },
    /// Oblique parallel projection: the orthographic box after a shear of x
    /// and y by depth,
    /// `x' = x + depth_scale·cos(angle)·d`, `y' = y + depth_scale·sin(angle)·d`
    /// with `d = −(z + z_ref)` the depth behind the projection plane
    /// z = −z_ref. A point that lies `d` farther away than that plane is
    /// drawn `depth_scale·d` away from where an orthographic view draws it,
    /// in the image direction `angle` (counter-clockwise from +x); the plane
    /// z = −z_ref itself is unchanged, so an object centred on it stays
    /// centred. The projectors make the angle `atan(1/depth_scale)` with
    /// the projection plane.
    Oblique {
        /// x of the left plane (after the shear).
        left: f32,
        /// x of the right plane (after the shear).
        right: f32,
        /// y of the bottom plane (after the shear).
        bottom: f32,
        /// y of the top plane (after the shear).
        top: f32,
        /// Distance to the near plane.
        near: f32,
        /// Distance to the far plane, > near.
        far: f32,
        /// Image length of a unit of depth, ≥ 0 (1 cavalier, 1/2 cabinet).
        depth_scale: f32,
        /// Image direction in which depth recedes, radians from +x.
        angle: f32,
        /// Distance to the projection plane that the shear leaves fixed.
        z_ref: f32,
    },
}

/// The image direction in which depth recedes in [`Projection::cavalier`]
/// and [`Projection::cabinet`]: 45°, up and to the right.
pub const OBLIQUE_RECEDING_ANGLE: f32 = std::f32::consts::FRAC_PI_4;

/// Check one value is finite, naming it.
fn finite(what: &str, x: f32) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "projection {what} is not finite ({x})"
        )))
    }
}

/// Check a field of view lies strictly between 0 and π.
fn check_fov(what: &str, fov: f32) -> Result<()> {
    finite(what, fov)?;
    if fov > 0.0 && fov < std::f32::consts::PI {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{what} must lie strictly between 0 and 180 degrees (got {:.4}°)",
            fov.to_degrees()
        )))
    }
}

/// Check a box: non-empty in x and y, near < far, perspective near > 0.
fn check_box(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32, perspective: bool) -> Result<()> {
    for (what, x) in [
        ("left", l),
        ("right", r),
        ("bottom", b),
        ("top", t),
        ("near", n),
        ("far", f),
    ] {
        finite(what, x)?;
    }
    if l >= r {
        return Err(Error::invalid(format!(
            "view volume has no width: left ({l}) must be less than right ({r})"
        )));
    }
    if b >= t {
        return Err(Error::invalid(format!(
            "view volume has no height: bottom ({b}) must be less than top ({t})"
        )));
    }
    if perspective && n <= 0.0 {
        return Err(Error::invalid(format!(
            "perspective near plane must be in front of the eye, near > 0 (got {n})"
        )));
    }
    if n >= f {
        return Err(Error::invalid(format!(
            "near plane ({n}) must be closer than the far plane ({f})"
        )));
    }
    Ok(())
}

/// The `glFrustum` matrix: the truncated pyramid with near window
/// `[l, r] × [b, t]` at z = −n and far plane z = −f to `[−1, 1]³`, near →
/// −1. Inputs are assumed valid.
fn frustum_matrix(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
    Mat4::from_cols_array_2d(&[
        [2.0 * n / (r - l), 0.0, 0.0, 0.0],
        [0.0, 2.0 * n / (t - b), 0.0, 0.0],
        [
            (r + l) / (r - l),
            (t + b) / (t - b),
            -(f + n) / (f - n),
            -1.0,
        ],
        [0.0, 0.0, -2.0 * f * n / (f - n), 0.0],
    ])
}

/// The orthographic normalizing matrix of the notes ("Canonical View
/// Volume", a), corrected: first move the box centre to the origin, then
/// scale each side to length 2, `S(2/(r−l), 2/(t−b), −2/(f−n)) ·
/// T(−(r+l)/2, −(t+b)/2, (f+n)/2)`. Multiplied out, the translation column
/// is `−(r+l)/(r−l)`, `−(t+b)/(t−b)`, `−(f+n)/(f−n)`.
///
/// The notes print `+(r+l)/(r−l)` and `+(t+b)/(t−b)`, a slip (their box
/// would land off-centre whenever it is off-centre to begin with). Their z
/// row, `2/(f−n)` and `+(f+n)/(f−n)`, is right for their own convention
/// (z = −n → +1); ours negates it (z = −n → −1). Inputs are assumed valid
/// (see [`Projection::validate`]).
pub fn orthographic_normalization(l: f32, r: f32, b: f32, t: f32, n: f32, f: f32) -> Mat4 {
    scaling(Vec3::new(2.0 / (r - l), 2.0 / (t - b), -2.0 / (f - n)))
        * translation(Vec3::new(-(r + l) / 2.0, -(t + b) / 2.0, (f + n) / 2.0))
}

/// The notes' own construction of the perspective normalization
/// ("Canonical View Volume", b ii), brought to our depth convention.
///
/// 1. `M1 = S(cot(θh/2), cot(θv/2), 1)` widens the frustum to 90° both ways.
/// 2. `M2 = S(1/f, 1/f, 1/f)` puts the far plane at z = −1.
/// 3. `M3` maps the truncated pyramid, near plane now at z = −k with
///    `k = n/f`, to the canonical cube: `[1 0 0 0; 0 1 0 0;
///    0 0 (1+k)/(1−k) 2k/(1−k); 0 0 −1 0]`. As the notes say, `(x, y, −k)`
///    goes to `(x/k, y/k, 1)`, and the far plane goes to −1: the notes'
///    convention is near → +1.
/// 4. `F = S(1, 1, −1)` flips z to ours (near → −1).
///
/// Returns `F · M3 · M2 · M1`. We found (and test) that this equals the
/// `gluPerspective` matrix of [`Projection::perspective_fovy`] times `1/f`,
/// the factor of `M2`: the same projective map (a homogeneous matrix may be
/// scaled by any non-zero number, notes "Perspective Projection"), and as
/// the factor is positive w keeps its sign, so clipping against
/// `−w ≤ x, y, z ≤ w` is unchanged too. `M3` itself is correct; only the
/// depth direction differs from ours. Inputs are assumed valid; fovx is the
/// horizontal field of view, fovy the vertical one.
pub fn perspective_normalization_notes(fovx: f32, fovy: f32, near: f32, far: f32) -> Mat4 {
    let cot = |a: f32| 1.0 / (0.5 * a).tan();
    let m1 = scaling(Vec3::new(cot(fovx), cot(fovy), 1.0));
    let m2 = scaling(Vec3::splat(1.0 / far));
    let k = near / far;
    let m3 = Mat4::from_cols_array_2d(&[
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, (1.0 + k) / (1.0 - k), -1.0],
        [0.0, 0.0, 2.0 * k / (1.0 - k), 0.0],
    ]);
    let flip = scaling(Vec3::new(1.0, 1.0, -1.0));
    flip * m3 * m2 * m1
}

impl Projection {
    /// A symmetric perspective from the vertical field of view `fovy`
    /// (radians), as `gluPerspective`. Validated.
    pub fn perspective_fovy(fovy: f32, aspect: f32, near: f32, far: f32) -> Result<Projection> {
        let p = Projection::Perspective {
            fovy,
            aspect,
            near,
            far,
        };
        p.validate()?;
        Ok(p)
    }

    /// A symmetric perspective from the horizontal field of view `fovx`
    /// (radians): `tan(fovy/2) = tan(fovx/2) / aspect`. Validated.
    pub fn perspective_fovx(fovx: f32, aspect: f32, near: f32, far: f32) -> Result<Projection> {
        check_fov("horizontal field of view", fovx)?;
        finite("aspect", aspect)?;
        if aspect <= 0.0 {
            return Err(Error::invalid(format!(
                "aspect ratio must be positive (got {aspect})"
            )));
        }
        let fovy = 2.0 * ((0.5 * fovx).tan() / aspect).atan();
        Self::perspective_fovy(fovy, aspect, near, far)
    }

    /// A general perspective frustum, as `glFrustum`. Validated.
    pub fn frustum(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
    ) -> Result<Projection> {
        let p = Projection::Frustum {
            left,
            right,
            bottom,
            top,
            near,
            far,
        };
        p.validate()?;
        Ok(p)
    }

    /// An orthographic box, as `glOrtho`. Validated.
    pub fn orthographic(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
    ) -> Result<Projection> {
        let p = Projection::Orthographic {
            left,
            right,
            bottom,
            top,
            near,
            far,
        };
        p.validate()?;
        Ok(p)
    }

    /// A general oblique projection (see [`Projection::Oblique`]). Validated.
    #[allow(clippy::too_many_arguments)] // the six planes plus the three oblique parameters
    pub fn oblique(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
        depth_scale: f32,
        angle: f32,
        z_ref: f32,
    ) -> Result<Projection> {
        let p = Projection::Oblique {
            left,
            right,
            bottom,
            top,
            near,
            far,
            depth_scale,
            angle,
            z_ref,
        };
        p.validate()?;
        Ok(p)
    }

    /// The cavalier oblique projection: projectors at 45° to the projection
    /// plane, depth lengths KEPT (`depth_scale` 1), depth receding at 45° in
    /// the image. The plane z = −z_ref stays fixed.
    ///
    /// The notes ("Projection", ii Oblique) swap the two names: they call
    /// this one cabinet. DESIGN.md ("Known traps") and the usual definition
    /// agree with this function.
    pub fn cavalier(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
        z_ref: f32,
    ) -> Result<Projection> {
        Self::oblique(
            left,
            right,
            bottom,
            top,
            near,
            far,
            1.0,
            OBLIQUE_RECEDING_ANGLE,
            z_ref,
        )
    }

    /// The cabinet oblique projection: projectors at `atan(2)` ≈ 63.4° to
    /// the projection plane, depth lengths HALVED (`depth_scale` 1/2), depth
    /// receding at 45° in the image. The plane z = −z_ref stays fixed.
    ///
    /// The notes swap the names (they call this one cavalier); see
    /// [`Projection::cavalier`].
    pub fn cabinet(
        left: f32,
        right: f32,
        bottom: f32,
        top: f32,
        near: f32,
        far: f32,
        z_ref: f32,
    ) -> Result<Projection> {
        Self::oblique(
            left,
            right,
            bottom,
            top,
            near,
            far,
            0.5,
            OBLIQUE_RECEDING_ANGLE,
            z_ref,
        )
    }

    /// Check the parameters: all finite, fields of view in (0, π), a
    /// positive aspect, a non-empty volume (left < right, bottom < top, near < far),
    /// near > 0 for the perspective kinds, oblique depth scale ≥ 0.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Projection::Perspective {
                fovy,
                aspect,
                near,
                far,
            } => {
                check_fov("vertical field of view", fovy)?;
                finite("aspect", aspect)?;
                if aspect <= 0.0 {
                    return Err(Error::invalid(format!(
                        "aspect ratio must be positive (got {aspect})"
                    )));
                }
                check_box(-1.0, 1.0, -1.0, 1.0, near, far, true)
            }
            Projection::Frustum {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => check_box(left, right, bottom, top, near, far, true),
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => check_box(left, right, bottom, top, near, far, false),
            Projection::Oblique {
                left,
                right,
                bottom,
                top,
                near,
                far,
                depth_scale,
                angle,
                z_ref,
            } => {
                check_box(left, right, bottom, top, near, far, false)?;
                finite("oblique depth scale", depth_scale)?;
                finite("oblique angle", angle)?;
                finite("oblique reference depth z_ref", z_ref)?;
                if depth_scale < 0.0 {
                    return Err(Error::invalid(format!(
                        "oblique depth scale must be ≥ 0 (got {depth_scale})"
                    )));
                }
                Ok(())
            }
        }
    }

    /// Whether the projectors meet at the eye (perspective, frustum) rather
    /// than run parallel (orthographic, oblique).
    pub fn is_perspective(&self) -> bool {
        matches!(
            self,
            Projection::Perspective { .. } | Projection::Frustum { .. }
        )
    }

    /// Distance from the eye to the near plane.
    pub fn near(&self) -> f32 {
        match *self {
            Projection::Perspective { near, .. }
            | Projection::Frustum { near, .. }
            | Projection::Orthographic { near, .. }
            | Projection::Oblique { near, .. } => near,
        }
    }

    /// Distance from the eye to the far plane.
    pub fn far(&self) -> f32 {
        match *self {
            Projection::Perspective { far, .. }
            | Projection::Frustum { far, .. }
            | Projection::Orthographic { far, .. }
            | Projection::Oblique { far, .. } => far,
        }
    }

    /// The normalizing matrix, clip ← view: after the divide by w the view
    /// volume is the canonical `[−1, 1]³`, near plane at z = −1, far at +1
    /// (see the module's depth convention). Call [`Projection::validate`]
    /// first (the constructors do); an invalid projection gives a matrix
    /// with non-finite entries.
    pub fn clip_from_view(&self) -> Mat4 {
        match *self {
            Projection::Perspective {
                fovy,
                aspect,
                near,
                far,
            } => {
                let top = near * (0.5 * fovy).tan();
                let right = top * aspect;
                frustum_matrix(-right, right, -top, top, near, far)
            }
            Projection::Frustum {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => frustum_matrix(left, right, bottom, top, near, far),
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => orthographic_normalization(left, right, bottom, top, near, far),
            Projection::Oblique {
                left,
                right,
                bottom,
                top,
                near,
                far,
                depth_scale,
                angle,
                z_ref,
            } => {
                // Shear x and y by the depth behind the plane z = −z_ref:
                // x' = x + a·(z + z_ref) with a = −depth_scale·cos(angle).
                let a = -depth_scale * angle.cos();
                let b = -depth_scale * angle.sin();
                let shear = Mat4::from_cols_array_2d(&[
                    [1.0, 0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0, 0.0],
                    [a, b, 1.0, 0.0],
                    [a * z_ref, b * z_ref, 0.0, 1.0],
                ]);
                orthographic_normalization(left, right, bottom, top, near, far) * shear
            }
        }
    }

    /// The distance in front of the eye (−z in view coordinates) of a point
    /// whose NDC depth is `ndc_z`: the inverse of the depth row of
    /// [`Projection::clip_from_view`] followed by the divide. Gives `near` at
    /// −1 and `far` at +1.
    pub fn view_depth_from_ndc(&self, ndc_z: f32) -> f32 {
        let (n, f) = (self.near(), self.far());
        if self.is_perspective() {
            // ndc = (A·z + B) / −z with A = −(f+n)/(f−n), B = −2fn/(f−n).
            let a = -(f + n) / (f - n);
            let b = -2.0 * f * n / (f - n);
            b / (ndc_z + a)
        } else {
            0.5 * (ndc_z * (f - n) + (f + n))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::transform::transform_point_homogeneous;
    use proptest::prelude::*;

    fn mat4_close(a: Mat4, b: Mat4, tol: f32) -> bool {
        let scale = a
            .to_cols_array()
            .iter()
            .chain(b.to_cols_array().iter())
            .fold(1.0f32, |m, x| m.max(x.abs()));
        a.abs_diff_eq(b, tol * scale)
    }

    /// Map the 8 corners of a view volume (near window `[l,r]×[b,t]`, far
    /// window scaled by `far_scale`) and check each lands on its ±1 corner.
    fn assert_corners(p: &Projection, l: f32, r: f32, b: f32, t: f32, far_scale: f32) {
        let m = p.clip_from_view();
        let (n, f) = (p.near(), p.far());
        for (zi, (z, s)) in [(-n, 1.0), (-f, far_scale)].into_iter().enumerate() {
            for (xi, x) in [l, r].into_iter().enumerate() {
                for (yi, y) in [b, t].into_iter().enumerate() {
                    let corner = Vec3::new(x * s, y * s, z);
                    let want = Vec3::new([-1.0, 1.0][xi], [-1.0, 1.0][yi], [-1.0, 1.0][zi]);
                    let got = transform_point_homogeneous(&m, corner).unwrap();
                    assert!(
                        got.abs_diff_eq(want, 1e-4),
                        "{p:?}: {corner} → {got}, want {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn frustum_corners_map_to_the_cube() {
        let p = Projection::frustum(-1.0, 3.0, -0.5, 2.0, 0.5, 40.0).unwrap();
        assert_corners(&p, -1.0, 3.0, -0.5, 2.0, 80.0);
        let glam_m = Mat4::frustum_rh_gl(-1.0, 3.0, -0.5, 2.0, 0.5, 40.0);
        assert!(mat4_close(p.clip_from_view(), glam_m, 1e-6));
    }

    #[test]
    fn perspective_corners_map_to_the_cube() {
        let (fovy, aspect, n, f) = (1.1f32, 1.6, 0.1, 100.0);
        let p = Projection::perspective_fovy(fovy, aspect, n, f).unwrap();
        let t = n * (0.5 * fovy).tan();
        assert_corners(&p, -t * aspect, t * aspect, -t, t, f / n);
        let glam_m = Mat4::perspective_rh_gl(fovy, aspect, n, f);
        assert!(mat4_close(p.clip_from_view(), glam_m, 1e-6));
    }

    #[test]
    fn orthographic_corners_map_to_the_cube() {
        let p = Projection::orthographic(-2.0, 6.0, 1.0, 4.0, -3.0, 10.0).unwrap();
        assert_corners(&p, -2.0, 6.0, 1.0, 4.0, 1.0);
        let glam_m = Mat4::orthographic_rh_gl(-2.0, 6.0, 1.0, 4.0, -3.0, 10.0);
        assert!(mat4_close(p.clip_from_view(), glam_m, 1e-6));
    }

    #[test]
    fn notes_orthographic_sign_slip() {
        // With the notes' printed +(r+l)/(r−l), the off-centre box [2, 6]
        // would map its left side to +2 instead of −1.
        let (l, r) = (2.0f32, 6.0f32);
        let notes_x = |x: f32| 2.0 / (r - l) * x + (r + l) / (r - l);
        assert!((notes_x(l) - 3.0).abs() < 1e-6);
        let m = orthographic_normalization(l, r, -1.0, 1.0, 1.0, 2.0);
        assert!((m.transform_point3(Vec3::new(l, 0.0, -1.0)).x + 1.0).abs() < 1e-6);
    }

    #[test]
    fn fovx_and_fovy_agree() {
        let aspect = 2.0f32;
        let fovy = 0.9f32;
        let fovx = 2.0 * (aspect * (0.5 * fovy).tan()).atan();
        let a = Projection::perspective_fovy(fovy, aspect, 1.0, 10.0).unwrap();
        let b = Projection::perspective_fovx(fovx, aspect, 1.0, 10.0).unwrap();
        assert!(mat4_close(a.clip_from_view(), b.clip_from_view(), 1e-5));
        assert!(a.is_perspective() && b.is_perspective());
    }

    #[test]
    fn oblique_shears_by_depth() {
        let z_ref = 5.0f32;
        for (p, scale) in [
            (
                Projection::cavalier(-2.0, 2.0, -2.0, 2.0, 1.0, 9.0, z_ref).unwrap(),
                1.0f32,
            ),
            (
                Projection::cabinet(-2.0, 2.0, -2.0, 2.0, 1.0, 9.0, z_ref).unwrap(),
                0.5,
            ),
        ] {
            assert!(!p.is_perspective());
            let m = p.clip_from_view();
            let ortho = Projection::orthographic(-2.0, 2.0, -2.0, 2.0, 1.0, 9.0)
                .unwrap()
                .clip_from_view();
            // The projection plane z = −z_ref is where the orthographic view
            // puts it: the object stays centred.
            let on = Vec3::new(0.7, -1.2, -z_ref);
            assert!(m
                .transform_point3(on)
                .abs_diff_eq(ortho.transform_point3(on), 1e-6));
            // A unit edge going straight back is drawn with image length
            // `scale` at 45°, up and to the right (NDC is half-size here).
            let back = m.transform_point3(on - Vec3::Z) - m.transform_point3(on);
            let len = back.truncate().length() * 2.0; // NDC → view units
            assert!((len - scale).abs() < 1e-5, "{len}");
            assert!(back.x > 0.0 && (back.x - back.y).abs() < 1e-6);
            // Projectors make atan(1/scale) with the plane: 45° cavalier,
            // atan 2 ≈ 63.43° cabinet. A projector is a direction that maps
            // to a single image point.
            let c = OBLIQUE_RECEDING_ANGLE.cos() * scale;
            let s = OBLIQUE_RECEDING_ANGLE.sin() * scale;
            let projector = Vec3::new(c, s, 1.0);
            let moved = m.transform_vector3(projector);
            assert!(moved.truncate().length() < 1e-6, "{moved}");
            let angle = (1.0 / (c * c + s * s).sqrt()).atan().to_degrees();
            let want = if scale == 1.0 {
                45.0
            } else {
                2.0f32.atan().to_degrees()
            };
            assert!((angle - want).abs() < 1e-3, "{angle}");
        }
    }

    #[test]
    fn view_depth_inverts_ndc_depth() {
        for p in [
            Projection::perspective_fovy(1.0, 1.0, 0.5, 50.0).unwrap(),
            Projection::orthographic(-1.0, 1.0, -1.0, 1.0, 0.5, 50.0).unwrap(),
            Projection::cabinet(-1.0, 1.0, -1.0, 1.0, 0.5, 50.0, 3.0).unwrap(),
        ] {
            assert!((p.view_depth_from_ndc(-1.0) - 0.5).abs() < 1e-5);
            assert!((p.view_depth_from_ndc(1.0) - 50.0).abs() < 1e-3);
            let pt = Vec3::new(0.1, 0.2, -7.0);
            let ndc = transform_point_homogeneous(&p.clip_from_view(), pt).unwrap();
            assert!((p.view_depth_from_ndc(ndc.z) - 7.0).abs() < 1e-3, "{p:?}");
        }
    }

    #[test]
    fn invalid_projections_are_rejected() {
        use std::f32::consts::PI;
        let bad = [
            Projection::perspective_fovy(0.0, 1.0, 1.0, 10.0),
            Projection::perspective_fovy(PI, 1.0, 1.0, 10.0),
            Projection::perspective_fovy(-0.5, 1.0, 1.0, 10.0),
            Projection::perspective_fovy(f32::NAN, 1.0, 1.0, 10.0),
            Projection::perspective_fovy(1.0, 0.0, 1.0, 10.0),
            Projection::perspective_fovy(1.0, f32::INFINITY, 1.0, 10.0),
            Projection::perspective_fovy(1.0, 1.0, 0.0, 10.0),
            Projection::perspective_fovy(1.0, 1.0, -1.0, 10.0),
            Projection::perspective_fovy(1.0, 1.0, 10.0, 10.0),
            Projection::perspective_fovy(1.0, 1.0, 1.0, f32::INFINITY),
            Projection::perspective_fovx(PI, 1.0, 1.0, 10.0),
            Projection::perspective_fovx(1.0, -1.0, 1.0, 10.0),
            Projection::frustum(1.0, 1.0, -1.0, 1.0, 1.0, 10.0),
            Projection::frustum(-1.0, 1.0, 1.0, 1.0, 1.0, 10.0),
            Projection::frustum(-1.0, 1.0, -1.0, 1.0, -1.0, 10.0),
            Projection::frustum(-1.0, 1.0, -1.0, 1.0, 5.0, 2.0),
            Projection::orthographic(2.0, 1.0, -1.0, 1.0, 1.0, 10.0),
            Projection::orthographic(-1.0, 1.0, -1.0, 1.0, 3.0, 3.0),
            Projection::orthographic(-1.0, f32::NAN, -1.0, 1.0, 1.0, 10.0),
            Projection::cavalier(-1.0, 1.0, -1.0, 1.0, 1.0, 10.0, f32::NAN),
            Projection::oblique(-1.0, 1.0, -1.0, 1.0, 1.0, 10.0, -1.0, 0.5, 2.0),
            Projection::oblique(-1.0, 1.0, -1.0, 1.0, 1.0, 10.0, 1.0, f32::INFINITY, 2.0),
        ];
        for (i, p) in bad.iter().enumerate() {
            assert!(p.is_err(), "case {i} should fail: {p:?}");
        }
        // Orthographic volumes may start behind the eye.
        assert!(Projection::orthographic(-1.0, 1.0, -1.0, 1.0, -5.0, 10.0).is_ok());
        let msg = Projection::perspective_fovy(1.0, 1.0, 0.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("near"), "{msg}");
    }

    proptest! {
        #[test]
        fn notes_perspective_normalization_is_gl_up_to_scale(
            fovy in 0.1f32..2.8, aspect in 0.25f32..4.0,
            near in 0.01f32..10.0, depth in 0.5f32..1000.0
        ) {
            let far = near + depth;
            let fovx = 2.0 * (aspect * (0.5 * fovy).tan()).atan();
            prop_assume!(fovx < 3.1);
            let notes = perspective_normalization_notes(fovx, fovy, near, far);
            let ours = Projection::perspective_fovy(fovy, aspect, near, far)
                .unwrap()
                .clip_from_view();
            // The homogeneous scale: ours has w = −z, the notes' w = −z/f.
            let s = ours.z_axis.w / notes.z_axis.w;
            prop_assert!((s - far).abs() <= 1e-4 * far, "scale {s}, far {far}");
            prop_assert!(mat4_close(notes * s, ours, 1e-4), "{notes} · {s} vs {ours}");
            // And the same image of a point after the divide.
            let p = Vec3::new(0.3, -0.2, -(near + 0.5 * depth));
            let a = transform_point_homogeneous(&notes, p).unwrap();
            let b = transform_point_homogeneous(&ours, p).unwrap();
            prop_assert!(a.abs_diff_eq(b, 1e-4));
        }
    }

    #[test]
    fn notes_m3_sends_near_to_plus_one() {
        // Before our flip the notes' M3 · M2 · M1 sends near → +1, far → −1.
        let (n, f) = (2.0f32, 8.0f32);
        let m = scaling(Vec3::new(1.0, 1.0, -1.0))
            * perspective_normalization_notes(FRAC_PI_2_F, FRAC_PI_2_F, n, f);
        let near = transform_point_homogeneous(&m, Vec3::new(0.0, 0.0, -n)).unwrap();
        let far = transform_point_homogeneous(&m, Vec3::new(0.0, 0.0, -f)).unwrap();
        assert!((near.z - 1.0).abs() < 1e-6 && (far.z + 1.0).abs() < 1e-6);
    }

    const FRAC_PI_2_F: f32 = std::f32::consts::FRAC_PI_2;
}
