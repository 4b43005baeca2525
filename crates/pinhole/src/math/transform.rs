//! The transforms of the notes, in homogeneous coordinates.
//!
//! Produced here from plain numbers (angles, offsets, factors); consumed by
//! the scene graph (object → world), by [`crate::camera`] (world → view →
//! clip → window) and by anything that moves normals or planes.
//!
//! Conventions (notes, "Graphical Primitive Point" and "Homogeneous
//! coordinates"): column vectors, `P' = M · P`, so a composition such as
//! `T(c) · R · T(−c)` applies `T(−c)` first and reads right to left. Angles
//! are radians; a positive angle turns anticlockwise when one looks down the
//! axis from its arrowhead toward the origin (the right-hand rule).

use glam::{BVec3, Mat3, Mat4, Vec3, Vec4};

use crate::error::{Error, Result};

/// Build a matrix from its rows, so the code reads like the notes' matrices
/// (glam stores columns).
fn from_rows(rows: [[f32; 4]; 4]) -> Mat4 {
    Mat4::from_cols_array_2d(&rows).transpose()
}

/// The homogeneous 3D translation `T(t)`: `[I t; 0 1]` (notes, "Rotation &
/// Translation").
pub fn translation(t: Vec3) -> Mat4 {
    from_rows([
        [1.0, 0.0, 0.0, t.x],
        [0.0, 1.0, 0.0, t.y],
        [0.0, 0.0, 1.0, t.z],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// The homogeneous 2D translation `[1 0 a; 0 1 b; 0 0 1]` of the notes'
/// "Homogeneous coordinates", which turns vector addition into a product.
pub fn translation_2d(tx: f32, ty: f32) -> Mat3 {
    Mat3::from_cols_array_2d(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [tx, ty, 1.0]])
}

/// The homogeneous 2D anticlockwise rotation by `theta` radians:
/// `[cos −sin 0; sin cos 0; 0 0 1]` (notes, "Rotation (2D)").
pub fn rotation_2d(theta: f32) -> Mat3 {
    let (s, c) = theta.sin_cos();
    // Columns: where the x axis and the y axis end up (notes: "each column
    // gives the line to which our respective axes will end up").
    Mat3::from_cols_array_2d(&[[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
}

/// Rotation about the x axis by `theta` radians, the notes' `R_x(θ)`:
/// `[1 0 0; 0 cos −sin; 0 sin cos]`. Turns +y toward +z.
pub fn rotation_x(theta: f32) -> Mat4 {
    let (s, c) = theta.sin_cos();
    from_rows([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Rotation about the y axis by `theta` radians, the notes' `R_y(θ)`:
/// `[cos 0 sin; 0 1 0; −sin 0 cos]`. Turns +z toward +x.
pub fn rotation_y(theta: f32) -> Mat4 {
    let (s, c) = theta.sin_cos();
    from_rows([
        [c, 0.0, s, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [-s, 0.0, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Rotation about the z axis by `theta` radians, the notes' `R_z(θ)`:
/// `[cos −sin 0; sin cos 0; 0 0 1]`. Turns +x toward +y.
pub fn rotation_z(theta: f32) -> Mat4 {
    let (s, c) = theta.sin_cos();
    from_rows([
        [c, -s, 0.0, 0.0],
        [s, c, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Non-uniform scaling by `s.x`, `s.y`, `s.z` along the axes (notes,
/// "Non Uniform Scaling"). Angles survive only when the three are equal.
pub fn scaling(s: Vec3) -> Mat4 {
    from_rows([
        [s.x, 0.0, 0.0, 0.0],
        [0.0, s.y, 0.0, 0.0],
        [0.0, 0.0, s.z, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Shear with all six coefficients in the notes' layout
/// `[1 xy xz; yx 1 yz; zx zy 1]`: `xy` is how much y affects x, `xz` how
/// much z affects x, and so on (notes, "Shearing").
pub fn shear(xy: f32, xz: f32, yx: f32, yz: f32, zx: f32, zy: f32) -> Mat4 {
    from_rows([
        [1.0, xy, xz, 0.0],
        [yx, 1.0, yz, 0.0],
        [zx, zy, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Reflection that negates the axes flagged in `negate`: "similar to scaling
/// but with −ve signs" (notes, "Reflection"). `BVec3::new(true, false,
/// false)` mirrors in the yz plane; flagging all three is the point
/// reflection through the origin (a rotation by π composed with a mirror).
pub fn reflection(negate: BVec3) -> Mat4 {
    let f = |b: bool| if b { -1.0 } else { 1.0 };
    scaling(Vec3::new(f(negate.x), f(negate.y), f(negate.z)))
}

/// Reflection in the plane `a·x + b·y + c·z + d = 0`, given as
/// `plane = (a, b, c, d)` (the same layout as [`transform_plane`]):
/// `p' = p − 2 (n·p + d) / |n|² · n`. Errors when the normal is zero or a
/// coefficient is not finite.
pub fn reflection_plane(plane: Vec4) -> Result<Mat4> {
    if !plane.is_finite() {
        return Err(Error::invalid(format!(
            "reflection plane {plane} has a non-finite coefficient"
        )));
    }
    let n = plane.truncate();
    let len2 = n.length_squared();
    if len2 <= f32::MIN_POSITIVE {
        return Err(Error::invalid(
            "reflection plane has a zero normal (a, b, c)",
        ));
    }
    // The Householder matrix I − 2 n nᵀ / |n|², plus the offset that moves
    // the plane through the origin and back.
    let k = 2.0 / len2;
    let linear = Mat3::IDENTITY - Mat3::from_cols(n * n.x, n * n.y, n * n.z) * k;
    let mut m = Mat4::from_mat3(linear);
    m.w_axis = (-k * plane.w * n).extend(1.0);
    Ok(m)
}

/// Rotation by `theta` radians about the line through the origin along
/// `axis`, anticlockwise looking down from the axis' arrowhead.
///
/// Built exactly as the notes' "Rotation about any axis":
/// `R_a(θ) = R_ax⁻¹ · R_x(θ) · R_ax`, where `R_ax` is a rotation whose rows
/// are the orthonormal frame `â`, `(â × v)/|â × v|`, `â × (that)`; its first
/// row is the direction that ends up on the x axis. `v` is any auxiliary
/// vector not parallel to `â`: we take the coordinate axis least aligned
/// with it. `R_ax` is orthonormal, so `R_ax⁻¹ = R_axᵀ`.
///
/// Errors when `axis` is zero or not finite, or `theta` is not finite.
pub fn rotation_axis(axis: Vec3, theta: f32) -> Result<Mat4> {
    if !axis.is_finite() || !theta.is_finite() {
        return Err(Error::invalid(format!(
            "rotation about axis {axis} by {theta} rad: non-finite input"
        )));
    }
    let a = axis
        .try_normalize()
        .ok_or_else(|| Error::invalid("rotation about an axis: the axis is the zero vector"))?;

    // Choose the auxiliary vector: the coordinate axis where |â| is smallest
    // is at least 54.7° away from â, so â × v is never tiny.
    let abs = a.abs();
    let v = if abs.x <= abs.y && abs.x <= abs.z {
        Vec3::X
    } else if abs.y <= abs.z {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let r2 = a.cross(v).normalize();
    let r3 = a.cross(r2); // unit already: â ⟂ r2, both unit.

    // Rows of R_ax are the frame, so R_ax sends â to +x (and r1 × r2 = r3
    // makes it a proper rotation, det = +1).
    let r_ax = from_rows([
        [a.x, a.y, a.z, 0.0],
        [r2.x, r2.y, r2.z, 0.0],
        [r3.x, r3.y, r3.z, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    Ok(r_ax.transpose() * rotation_x(theta) * r_ax)
}

/// `m` applied about the point `c` instead of the origin: `T(c) · M · T(−c)`
/// (notes: "we rotate an object about its centroid"). `c` stays fixed
/// whenever `m` fixes the origin.
pub fn about_point(c: Vec3, m: Mat4) -> Mat4 {
    translation(c) * m * translation(-c)
}

/// Orientation from yaw, pitch and roll in the notes' order (section
/// "Different Coordinate Systems", "Plane transformations": translate, yaw
/// about Z, pitch about X, roll about Y): `R_z(yaw) · R_x(pitch) ·
/// R_y(roll)`. Read right to left, a point is rolled first, then pitched,
/// then yawed; read as frames, left to right, the body yaws, then pitches
/// about its new x axis, then rolls about its new y axis.
///
/// Note the axis names: in the notes' plane z is up (yaw about the vertical)
/// and y is the direction of flight (roll about it).
pub fn yaw_pitch_roll(yaw: f32, pitch: f32, roll: f32) -> Mat4 {
    rotation_z(yaw) * rotation_x(pitch) * rotation_y(roll)
}

/// The notes' full "plane transformation" `P_WC = M1 M2 M3 M4 P_ORC`:
/// `T(position) · R_z(yaw) · R_x(pitch) · R_y(roll)` (see [`yaw_pitch_roll`]).
pub fn placement(position: Vec3, yaw: f32, pitch: f32, roll: f32) -> Mat4 {
    translation(position) * yaw_pitch_roll(yaw, pitch, roll)
}

/// The matrix that carries surface normals under `m`: the inverse transpose
/// of its upper-left 3×3, `(M⁻¹)ᵀ`.
///
/// The notes ("Rotation about any axis", last line) write "a plane is
/// translated as n' = Mᵀ n": that is a slip. A normal must stay
/// perpendicular to every tangent `t' = M t`, and `((M⁻¹)ᵀ n) · (M t) =
/// n · t = 0` is what guarantees it; `Mᵀ` is the map that carries a plane
/// back from the new frame to the old one. For a pure rotation the inverse
/// transpose is `M` itself. The result is not normalized; for a singular `m`
/// its entries are not finite.
pub fn normal_matrix(m: &Mat4) -> Mat3 {
    Mat3::from_mat4(*m).inverse().transpose()
}

/// Transform the plane `a·x + b·y + c·z + d = 0`, given as `(a, b, c, d)`,
/// by the point transform `m`: `plane' = (M⁻¹)ᵀ · plane`, so that `m · p`
/// lies on the new plane exactly when `p` lies on the old one (the notes'
/// `Mᵀ` is a slip, see [`normal_matrix`]). The result is not normalized.
pub fn transform_plane(m: &Mat4, plane: Vec4) -> Vec4 {
    m.inverse().transpose() * plane
}

/// Apply `m` to the point `p` (w = 1) and divide by the resulting w, as the
/// notes do after a projection ("if w ≠ 1, we need to divide by w").
/// `None` when w is zero or any result is not finite (a point at infinity,
/// e.g. on the eye plane of a perspective matrix).
pub fn transform_point_homogeneous(m: &Mat4, p: Vec3) -> Option<Vec3> {
    let h = *m * p.extend(1.0);
    if h.w == 0.0 || !h.w.is_finite() {
        return None;
    }
    let q = h.truncate() / h.w;
    q.is_finite().then_some(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    /// `a ≈ b` entry by entry, relative to the larger magnitude (at least 1).
    fn mat4_close(a: Mat4, b: Mat4, tol: f32) -> bool {
        let scale = a
            .to_cols_array()
            .iter()
            .chain(b.to_cols_array().iter())
            .fold(1.0f32, |m, x| m.max(x.abs()));
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array().iter())
            .all(|(x, y)| (x - y).abs() <= tol * scale)
    }

    fn vec3_close(a: Vec3, b: Vec3, tol: f32) -> bool {
        let scale = 1.0f32.max(a.abs().max_element()).max(b.abs().max_element());
        (a - b).abs().max_element() <= tol * scale
    }

    /// Rodrigues' formula, written independently of the notes' construction:
    /// v' = v cos θ + (k × v) sin θ + k (k · v)(1 − cos θ).
    fn rodrigues(axis: Vec3, theta: f32, v: Vec3) -> Vec3 {
        let k = axis.normalize();
        let (s, c) = theta.sin_cos();
        v * c + k.cross(v) * s + k * k.dot(v) * (1.0 - c)
    }

    fn angle() -> impl Strategy<Value = f32> {
        -2.0 * PI..2.0 * PI
    }

    fn vec3(r: f32) -> impl Strategy<Value = Vec3> {
        (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn axis() -> impl Strategy<Value = Vec3> {
        vec3(10.0).prop_filter("axis too short", |v| v.length() > 0.1)
    }

    /// Rows and columns of the 3×3 part orthonormal: r_i · r_j = δ_ij (the
    /// notes' "= 1" holds only for i = j), and R⁻¹ = Rᵀ.
    fn assert_orthonormal(m: Mat4) {
        let r = Mat3::from_mat4(m);
        let rt = r.transpose();
        for i in 0..3 {
            for j in 0..3 {
                let delta = if i == j { 1.0 } else { 0.0 };
                let rows = rt.col(i).dot(rt.col(j));
                let cols = r.col(i).dot(r.col(j));
                assert!((rows - delta).abs() < 1e-5, "r{i}·r{j} = {rows}");
                assert!((cols - delta).abs() < 1e-5, "c{i}·c{j} = {cols}");
            }
        }
        assert!(mat4_close(m.inverse(), m.transpose(), 1e-5));
        assert!((r.determinant() - 1.0).abs() < 1e-5, "proper rotation");
    }

    #[test]
    fn rotations_turn_the_axes_anticlockwise() {
        // Looking down z from +z, x turns toward y; likewise y → z about x
        // and z → x about y (the cyclic order of the notes' matrices).
        let q = FRAC_PI_2;
        assert!(vec3_close(
            rotation_z(q).transform_point3(Vec3::X),
            Vec3::Y,
            1e-6
        ));
        assert!(vec3_close(
            rotation_x(q).transform_point3(Vec3::Y),
            Vec3::Z,
            1e-6
        ));
        assert!(vec3_close(
            rotation_y(q).transform_point3(Vec3::Z),
            Vec3::X,
            1e-6
        ));
        // R_z(θ) = R_−z(−θ) (notes): the axis version agrees.
        let m = rotation_axis(-Vec3::Z, -0.7).unwrap();
        assert!(mat4_close(m, rotation_z(0.7), 1e-6));
    }

    #[test]
    fn rotations_match_glam() {
        for t in [-2.0f32, -0.3, 0.0, 0.5, 1.0, 3.0] {
            assert!(mat4_close(rotation_x(t), Mat4::from_rotation_x(t), 1e-6));
            assert!(mat4_close(rotation_y(t), Mat4::from_rotation_y(t), 1e-6));
            assert!(mat4_close(rotation_z(t), Mat4::from_rotation_z(t), 1e-6));
        }
    }

    #[test]
    fn two_d_homogeneous_matrices() {
        let p = glam::Vec3::new(2.0, 3.0, 1.0);
        assert_eq!(
            translation_2d(5.0, -1.0) * p,
            glam::Vec3::new(7.0, 2.0, 1.0)
        );
        let r = rotation_2d(FRAC_PI_2) * glam::Vec3::new(1.0, 0.0, 1.0);
        assert!(vec3_close(r, glam::Vec3::new(0.0, 1.0, 1.0), 1e-6));
        // Rotation then translation, right to left, in one matrix.
        let m = translation_2d(1.0, 1.0) * rotation_2d(PI);
        assert!(vec3_close(m * p, glam::Vec3::new(-1.0, -2.0, 1.0), 1e-6));
    }

    #[test]
    fn translation_and_rotation_compose_as_the_notes_say() {
        // TR = [R t; 0 1] and RT = [R Rt; 0 1] (notes, "Rotation &
        // Translation").
        let t = Vec3::new(1.0, 2.0, 3.0);
        let r = rotation_y(0.8);
        let tr = translation(t) * r;
        let rt = r * translation(t);
        assert!(vec3_close(tr.w_axis.truncate(), t, 1e-6));
        assert!(vec3_close(
            rt.w_axis.truncate(),
            r.transform_vector3(t),
            1e-6
        ));
        assert!(!mat4_close(tr, rt, 1e-3), "RT ≠ TR");
    }

    #[test]
    fn rotation_order_matters_notes_example() {
        // Notes: R1 = R_x(90°), R2 = R_y(90°), a point on the z axis.
        let r1 = rotation_x(FRAC_PI_2);
        let r2 = rotation_y(FRAC_PI_2);
        let p = Vec3::Z;
        // R2 R1: R_x first sends +z to −y, and R_y leaves the y axis alone.
        // The notes say "puts point on y-axis"; it is the NEGATIVE y axis.
        let a = (r2 * r1).transform_point3(p);
        assert!(vec3_close(a, -Vec3::Y, 1e-6), "{a}");
        // R1 R2: R_y first sends +z to +x, R_x leaves it: the notes' "+x" is
        // right.
        let b = (r1 * r2).transform_point3(p);
        assert!(vec3_close(b, Vec3::X, 1e-6), "{b}");
    }

    #[test]
    fn shear_layout_follows_the_notes() {
        // Row x is [1 xy xz]: xy is how much y moves x.
        let m = shear(2.0, 3.0, 5.0, 7.0, 11.0, 13.0);
        assert_eq!(m.transform_point3(Vec3::Y), Vec3::new(2.0, 1.0, 13.0));
        assert_eq!(m.transform_point3(Vec3::Z), Vec3::new(3.0, 7.0, 1.0));
        assert_eq!(m.transform_point3(Vec3::X), Vec3::new(1.0, 5.0, 11.0));
    }

    #[test]
    fn reflections() {
        let m = reflection(BVec3::new(true, false, true));
        assert_eq!(
            m.transform_point3(Vec3::new(1.0, 2.0, 3.0)),
            Vec3::new(-1.0, 2.0, -3.0)
        );
        assert_eq!(reflection(BVec3::FALSE), Mat4::IDENTITY);

        // The plane x + y = 2 (normal not unit on purpose).
        let plane = Vec4::new(1.0, 1.0, 0.0, -2.0);
        let m = reflection_plane(plane).unwrap();
        let on = Vec3::new(2.0, 0.0, 5.0);
        assert!(vec3_close(m.transform_point3(on), on, 1e-6));
        assert!(vec3_close(
            m.transform_point3(Vec3::ZERO),
            Vec3::new(2.0, 2.0, 0.0),
            1e-6
        ));
        assert!(mat4_close(m * m, Mat4::IDENTITY, 1e-6), "an involution");
        assert!((Mat3::from_mat4(m).determinant() + 1.0).abs() < 1e-6);
        assert!(reflection_plane(Vec4::new(0.0, 0.0, 0.0, 1.0)).is_err());
        assert!(reflection_plane(Vec4::new(f32::NAN, 0.0, 1.0, 1.0)).is_err());
    }

    #[test]
    fn rotation_axis_rejects_bad_input() {
        assert!(rotation_axis(Vec3::ZERO, 1.0).is_err());
        assert!(rotation_axis(Vec3::new(f32::NAN, 0.0, 1.0), 1.0).is_err());
        assert!(rotation_axis(Vec3::new(f32::INFINITY, 0.0, 1.0), 1.0).is_err());
        assert!(rotation_axis(Vec3::Z, f32::NAN).is_err());
    }

    #[test]
    fn rotation_axis_on_the_coordinate_axes() {
        for t in [-1.0f32, 0.3, 2.5] {
            assert!(mat4_close(
                rotation_axis(Vec3::X, t).unwrap(),
                rotation_x(t),
                1e-6
            ));
            assert!(mat4_close(
                rotation_axis(Vec3::Y * 3.0, t).unwrap(),
                rotation_y(t),
                1e-6
            ));
            assert!(mat4_close(
                rotation_axis(Vec3::Z, t).unwrap(),
                rotation_z(t),
                1e-6
            ));
        }
    }

    #[test]
    fn yaw_pitch_roll_order() {
        let (y, p, r) = (0.3, -0.7, 1.1);
        let m = yaw_pitch_roll(y, p, r);
        assert!(mat4_close(
            m,
            rotation_z(y) * rotation_x(p) * rotation_y(r),
            1e-7
        ));
        // Pure yaw turns the nose (+y) about the vertical z.
        let nose = yaw_pitch_roll(FRAC_PI_2, 0.0, 0.0).transform_vector3(Vec3::Y);
        assert!(vec3_close(nose, -Vec3::X, 1e-6));
        // Roll about the flight direction leaves the nose where it is.
        let nose = yaw_pitch_roll(0.0, 0.0, 0.9).transform_vector3(Vec3::Y);
        assert!(vec3_close(nose, Vec3::Y, 1e-6));
        // Not the same as another order.
        assert!(!mat4_close(
            m,
            rotation_y(r) * rotation_x(p) * rotation_z(y),
            1e-3
        ));
        let pl = placement(Vec3::new(1.0, 2.0, 3.0), y, p, r);
        assert!(vec3_close(
            pl.transform_point3(Vec3::ZERO),
            Vec3::new(1.0, 2.0, 3.0),
            1e-6
        ));
    }

    #[test]
    fn plain_matrix_breaks_normals_under_non_uniform_scale() {
        // A surface with normal (1, 1, 0)/√2 and tangent (1, −1, 0), squashed
        // by 4 along y: M n = (1, 4, 0) is no longer perpendicular to
        // M t = (1, −4, 0) (dot = −15), which is why normals need (M⁻¹)ᵀ.
        let m = scaling(Vec3::new(1.0, 4.0, 1.0));
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        let t = Vec3::new(1.0, -1.0, 0.0);
        let mt = m.transform_vector3(t);
        assert!(m.transform_vector3(n).dot(mt).abs() > 1.0);
        // The notes' Mᵀ fails the same way here (M is symmetric).
        assert!((Mat3::from_mat4(m).transpose() * n).dot(mt).abs() > 1.0);
        assert!((normal_matrix(&m) * n).dot(mt).abs() < 1e-6);
    }

    #[test]
    fn normal_matrix_of_a_rotation_is_the_rotation() {
        let m = rotation_axis(Vec3::new(1.0, 2.0, -0.5), 0.9).unwrap();
        let n = normal_matrix(&(translation(Vec3::splat(4.0)) * m));
        assert!(mat4_close(
            Mat4::from_mat3(n),
            Mat4::from_mat3(Mat3::from_mat4(m)),
            1e-5
        ));
    }

    #[test]
    fn homogeneous_divide() {
        let mut m = Mat4::IDENTITY;
        m.w_axis.w = 2.0;
        assert_eq!(
            transform_point_homogeneous(&m, Vec3::new(2.0, 4.0, 6.0)),
            Some(Vec3::new(1.0, 2.0, 3.0))
        );
        // The notes' perspective matrix [1 0 0 0; 0 1 0 0; 0 0 1 0; 0 0 1/d 0]
        // projects onto z = d, and sends the eye plane z = 0 to infinity.
        let d = 2.0;
        let p = from_rows([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0 / d, 0.0],
        ]);
        let q = transform_point_homogeneous(&p, Vec3::new(3.0, 6.0, 4.0)).unwrap();
        assert!(vec3_close(q, Vec3::new(1.5, 3.0, 2.0), 1e-6));
        assert_eq!(
            transform_point_homogeneous(&p, Vec3::new(1.0, 1.0, 0.0)),
            None
        );
        let mut nan = Mat4::IDENTITY;
        nan.w_axis.w = f32::NAN;
        assert_eq!(transform_point_homogeneous(&nan, Vec3::ONE), None);
    }

    proptest! {
        #[test]
        fn axis_rotations_are_orthonormal(t in angle()) {
            assert_orthonormal(rotation_x(t));
            assert_orthonormal(rotation_y(t));
            assert_orthonormal(rotation_z(t));
        }

        #[test]
        fn arbitrary_axis_rotation_is_orthonormal(a in axis(), t in angle()) {
            assert_orthonormal(rotation_axis(a, t).unwrap());
        }

        #[test]
        fn arbitrary_axis_rotation_matches_rodrigues_and_glam(
            a in axis(), t in angle(), p in vec3(10.0)
        ) {
            let m = rotation_axis(a, t).unwrap();
            let ours = m.transform_point3(p);
            prop_assert!(vec3_close(ours, rodrigues(a, t, p), 1e-5), "{ours} vs Rodrigues");
            let glam_m = Mat4::from_axis_angle(a.normalize(), t);
            prop_assert!(mat4_close(m, glam_m, 1e-5), "{m} vs {glam_m}");
            // The axis itself is fixed.
            prop_assert!(vec3_close(m.transform_vector3(a), a, 1e-5));
        }

        #[test]
        fn translations_commute(a in vec3(100.0), b in vec3(100.0)) {
            let ab = translation(a) * translation(b);
            prop_assert!(mat4_close(ab, translation(b) * translation(a), 1e-6));
            prop_assert!(mat4_close(ab, translation(a + b), 1e-6));
        }

        #[test]
        fn scalings_commute(a in vec3(10.0), b in vec3(10.0)) {
            prop_assert!(mat4_close(
                scaling(a) * scaling(b),
                scaling(b) * scaling(a),
                1e-6
            ));
        }

        #[test]
        fn about_point_keeps_the_centroid(
            c in vec3(50.0), a in axis(), t in angle(), s in vec3(5.0), p in vec3(10.0)
        ) {
            let r = rotation_axis(a, t).unwrap();
            let m = about_point(c, r * scaling(s));
            prop_assert!(vec3_close(m.transform_point3(c), c, 1e-5));
            // A rotation about c keeps every distance to c.
            let q = about_point(c, r).transform_point3(c + p);
            prop_assert!(((q - c).length() - p.length()).abs() <= 1e-4 * (1.0 + p.length()));
        }

        #[test]
        fn normals_stay_perpendicular(
            s in (0.1f32..10.0, 0.1f32..10.0, 0.1f32..10.0),
            sh in proptest::array::uniform6(-2.0f32..2.0),
            n0 in axis(), tv in vec3(1.0)
        ) {
            let m = shear(sh[0], sh[1], sh[2], sh[3], sh[4], sh[5])
                * scaling(Vec3::new(s.0, s.1, s.2));
            prop_assume!(Mat3::from_mat4(m).determinant().abs() > 1e-2);
            let n = n0.normalize();
            // A tangent: any vector with the normal component removed.
            let t = tv - n * n.dot(tv);
            prop_assume!(t.length() > 1e-2);
            let n2 = (normal_matrix(&m) * n).normalize();
            let t2 = m.transform_vector3(t).normalize();
            prop_assert!(n2.dot(t2).abs() < 1e-4, "n'·t' = {}", n2.dot(t2));
        }

        #[test]
        fn planes_keep_their_points(
            n0 in axis(), d in -10.0f32..10.0, tv in vec3(10.0),
            a in axis(), t in angle(), s in (0.2f32..5.0, 0.2f32..5.0, 0.2f32..5.0),
            off in vec3(10.0)
        ) {
            let plane = n0.normalize().extend(d);
            // A point on the plane: the foot of the normal plus a tangent.
            let n = plane.truncate();
            let tang = tv - n * n.dot(tv);
            let p = -d * n + tang;
            prop_assert!(plane.dot(p.extend(1.0)).abs() < 1e-3);
            let m = translation(off) * rotation_axis(a, t).unwrap()
                * scaling(Vec3::new(s.0, s.1, s.2));
            let plane2 = transform_plane(&m, plane);
            let p2 = m.transform_point3(p);
            let scale = plane2.truncate().length() * (1.0 + p2.length());
            prop_assert!(plane2.dot(p2.extend(1.0)).abs() < 1e-4 * scale);
        }
    }
}
