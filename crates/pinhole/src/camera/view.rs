//! The view reference coordinate system (VRC) of the notes' "Viewing".
//!
//! Produced from an eye, a look point or direction and an up vector;
//! consumed by [`super::Camera`], which puts `view_from_world` in front of a
//! projection.

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::math::transform::translation;

/// The unit direction from the target to the eye of an isometric view,
/// `(1, 1, 1)/√3`: the projectors run along `−(1, 1, 1)`, one of the notes'
/// "Direction of Projection = (±1, ±1, ±1)", so the three axes are
/// foreshortened equally. Use it with an orthographic projection (see
/// [`View::isometric`]); any sign pattern of the components is isometric too.
pub const ISOMETRIC_DIRECTION: Vec3 = Vec3::splat(0.577_350_26);

/// A camera frame: the eye and the orthonormal, right-handed axes of the
/// view reference coordinates, expressed in world coordinates.
///
/// `u` points right, `v` up and `n` back toward the viewer, so the camera
/// looks down `−n` (DESIGN.md: VRC, camera looking down −z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The eye (centre of projection), the VRC origin.
    pub eye: Vec3,
    /// Unit right vector, the VRC +x axis.
    pub u: Vec3,
    /// Unit up vector, the VRC +y axis.
    pub v: Vec3,
    /// Unit back vector, the VRC +z axis; the look direction is `−n`.
    pub n: Vec3,
}

impl View {
    /// A view from `eye` looking at the point `target`, rolled so that `up`
    /// points up in the image.
    ///
    /// Errors when an input is not finite, when `eye == target`, when `up`
    /// is zero or when `up` is parallel to the look direction.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Result<View> {
        if !target.is_finite() {
            return Err(Error::invalid(format!(
                "camera target {target} is not finite"
            )));
        }
        if !eye.is_finite() {
            return Err(Error::invalid(format!("camera eye {eye} is not finite")));
        }
        if eye == target {
            return Err(Error::invalid(format!(
                "camera eye and target are the same point {eye}: there is no look direction"
            )));
        }
        Self::look_along(eye, target - eye, up)
    }

    /// A view from `eye` looking along `direction`, rolled so that `up`
    /// points up in the image.
    ///
    /// Follows the notes' "Viewing": `l = look/|look|`, `n = −l`,
    /// `u = (up × n)/|up × n|`, `v = n × u`. Errors when an input is not
    /// finite, `direction` or `up` is zero, or `up` is parallel to
    /// `direction` ("Up should not be parallel to Look, since we need them
    /// to define a plane together").
    pub fn look_along(eye: Vec3, direction: Vec3, up: Vec3) -> Result<View> {
        if !eye.is_finite() {
            return Err(Error::invalid(format!("camera eye {eye} is not finite")));
        }
        if !direction.is_finite() {
            return Err(Error::invalid(format!(
                "camera look direction {direction} is not finite"
            )));
        }
        if !up.is_finite() {
            return Err(Error::invalid(format!(
                "camera up vector {up} is not finite"
            )));
        }
        let l = direction
            .try_normalize()
            .ok_or_else(|| Error::invalid("camera look direction is the zero vector"))?;
        let up = up
            .try_normalize()
            .ok_or_else(|| Error::invalid("camera up vector is the zero vector"))?;
        let n = -l;
        let side = up.cross(n);
        // Both are unit, so |up × n| = sin(angle between them); below 1e-6
        // (about 0.00006°) the roll about the look direction is undefined.
        if side.length() < 1e-6 {
            return Err(Error::invalid(format!(
                "camera up vector {up} is parallel to the look direction {l}"
            )));
        }
        let u = side.normalize();
        let v = n.cross(u);
        Ok(View { eye, u, v, n })
    }

    /// An isometric view of `target` from `distance` away along
    /// [`ISOMETRIC_DIRECTION`] (eye at `target + distance·(1, 1, 1)/√3`).
    /// Pair it with an orthographic projection. Errors as
    /// [`View::look_at`], and when `distance` is not positive and finite.
    pub fn isometric(target: Vec3, distance: f32, up: Vec3) -> Result<View> {
        if !(distance.is_finite() && distance > 0.0) {
            return Err(Error::invalid(format!(
                "isometric view distance must be positive and finite (got {distance})"
            )));
        }
        Self::look_at(target + ISOMETRIC_DIRECTION * distance, target, up)
    }

    /// The unit look direction, `−n`.
    pub fn direction(&self) -> Vec3 {
        -self.n
    }

    /// The world → view matrix, built literally as the notes'
    /// `A⁻¹ = M2ᵀ · T(−c)`: translate the eye `c` to the origin, then apply
    /// the transpose of the rotation `M2 = [u v n]` (orthonormal, so its
    /// transpose is its inverse), whose rows `u`, `v`, `n` are the lines that
    /// end up on the x, y, z axes.
    pub fn view_from_world(&self) -> Mat4 {
        self.rotation().transpose() * translation(-self.eye)
    }

    /// The view → world matrix, the notes' `A = M1 · M2`: rotate the VRC axes
    /// onto `u`, `v`, `n` (the columns of `M2`), then translate to the eye.
    pub fn world_from_view(&self) -> Mat4 {
        translation(self.eye) * self.rotation()
    }

    /// The notes' `M2`: columns `u`, `v`, `n`.
    fn rotation(&self) -> Mat4 {
        Mat4::from_cols(
            self.u.extend(0.0),
            self.v.extend(0.0),
            self.n.extend(0.0),
            glam::Vec4::W,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mat4_close(a: Mat4, b: Mat4, tol: f32) -> bool {
        let scale = a
            .to_cols_array()
            .iter()
            .chain(b.to_cols_array().iter())
            .fold(1.0f32, |m, x| m.max(x.abs()));
        a.abs_diff_eq(b, tol * scale)
    }

    fn vec3(r: f32) -> impl Strategy<Value = Vec3> {
        (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    #[test]
    fn default_view_is_identity() {
        let v = View::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y).unwrap();
        assert!(v.u.abs_diff_eq(Vec3::X, 1e-7));
        assert!(v.v.abs_diff_eq(Vec3::Y, 1e-7));
        assert!(v.n.abs_diff_eq(Vec3::Z, 1e-7));
        assert!(mat4_close(v.view_from_world(), Mat4::IDENTITY, 1e-7));
    }

    #[test]
    fn target_lands_on_the_negative_z_axis() {
        let eye = Vec3::new(3.0, 4.0, 5.0);
        let target = Vec3::new(-1.0, 0.5, 2.0);
        let view = View::look_at(eye, target, Vec3::Y).unwrap();
        let t = view.view_from_world().transform_point3(target);
        let d = (target - eye).length();
        assert!(t.abs_diff_eq(Vec3::new(0.0, 0.0, -d), 1e-5), "{t}");
        // Up stays in the upper half of the image plane.
        let above = view.view_from_world().transform_point3(target + Vec3::Y);
        assert!(above.y > 0.0);
    }

    #[test]
    fn errors_name_the_problem() {
        let e = Vec3::ONE;
        let cases = [
            View::look_at(e, e, Vec3::Y),
            View::look_at(Vec3::ZERO, Vec3::Z, Vec3::ZERO),
            View::look_at(Vec3::ZERO, Vec3::Z, Vec3::Z * 2.0),
            View::look_at(Vec3::ZERO, Vec3::Z, -Vec3::Z),
            View::look_at(Vec3::NAN, Vec3::Z, Vec3::Y),
            View::look_at(Vec3::ZERO, Vec3::INFINITY, Vec3::Y),
            View::look_at(Vec3::ZERO, Vec3::Z, Vec3::new(0.0, f32::NAN, 0.0)),
            View::look_along(Vec3::ZERO, Vec3::ZERO, Vec3::Y),
            View::look_along(Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y),
            View::isometric(Vec3::ZERO, 0.0, Vec3::Y),
            View::isometric(Vec3::ZERO, f32::INFINITY, Vec3::Y),
            View::isometric(Vec3::ZERO, 1.0, Vec3::ONE),
        ];
        for (i, c) in cases.iter().enumerate() {
            assert!(c.is_err(), "case {i} should fail: {c:?}");
        }
        let msg = View::look_at(e, e, Vec3::Y).unwrap_err().to_string();
        assert!(msg.contains("same point"), "{msg}");
        let msg = View::look_at(Vec3::ZERO, Vec3::Z, Vec3::Z)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("parallel"), "{msg}");
    }

    #[test]
    fn isometric_foreshortens_the_axes_equally() {
        let view = View::isometric(Vec3::ZERO, 10.0, Vec3::Y).unwrap();
        let m = view.view_from_world();
        // Orthographic image of each unit axis: drop z in VRC.
        let lens: Vec<f32> = [Vec3::X, Vec3::Y, Vec3::Z]
            .iter()
            .map(|a| m.transform_vector3(*a).truncate().length())
            .collect();
        for l in &lens {
            // Each axis keeps √(2/3) of its length.
            assert!((l - (2.0f32 / 3.0).sqrt()).abs() < 1e-5, "{lens:?}");
        }
        assert!(ISOMETRIC_DIRECTION.is_normalized());
    }

    proptest! {
        #[test]
        fn look_at_matches_glam(eye in vec3(50.0), target in vec3(50.0), up in vec3(1.0)) {
            let look = target - eye;
            prop_assume!(look.length() > 1e-2 && up.length() > 1e-2);
            prop_assume!(up.normalize().cross(look.normalize()).length() > 1e-2);
            let view = View::look_at(eye, target, up).unwrap();
            let ours = view.view_from_world();
            let glam_m = Mat4::look_at_rh(eye, target, up);
            prop_assert!(mat4_close(ours, glam_m, 1e-5), "{ours} vs {glam_m}");
            // A is the inverse of A⁻¹, and the frame is right-handed.
            let round_trip = view.world_from_view() * ours;
            prop_assert!(round_trip.abs_diff_eq(Mat4::IDENTITY, 1e-6 * (1.0 + eye.length())));
            prop_assert!(view.u.cross(view.v).abs_diff_eq(view.n, 1e-5));
            prop_assert!(view.direction().abs_diff_eq(look.normalize(), 1e-5));
        }
    }
}
