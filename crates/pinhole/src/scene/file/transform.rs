//! A node's `transform`: the list of the notes' modelling operations
//! ([`Op`]) as the file writes them, and the matrix they compose to
//! ([`compose`]): `[A, B, C]` is `C · B · A` (column vectors, `A` acts
//! first).
//!
//! Read from the schema's nodes; consumed by the builder.

use glam::{BVec3, Mat4, Vec3, Vec4};
use serde::Deserialize;
use toml::Spanned;

use super::values::{Num, Triple, V3};
use super::Ctx;
use crate::camera::View;
use crate::error::{Error, Result};
use crate::math::transform;

/// One modelling transform of the notes.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Op {
    /// `T(t)`.
    Translate(V3),
    /// `R_x(θ)`, degrees.
    RotateX(Num),
    /// `R_y(θ)`, degrees.
    RotateY(Num),
    /// `R_z(θ)`, degrees.
    RotateZ(Num),
    /// Rotation about an axis through the origin or `center`.
    Rotate(RotateOp),
    /// Scaling, uniform (one number) or per axis.
    Scale(Triple),
    /// The six shear coefficients.
    Shear(ShearOp),
    /// Reflection negating the named axes ("x", "yz", ...).
    Reflect(String),
    /// Reflection in the plane `a x + b y + c z + d = 0`.
    ReflectPlane([Num; 4]),
    /// The frame of a camera at `eye` looking at `target`.
    LookAt(LookAtOp),
    /// A general matrix, four rows.
    Matrix([[Num; 4]; 4]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RotateOp {
    pub(super) axis: V3,
    pub(super) degrees: Num,
    pub(super) center: Option<V3>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(super) struct ShearOp {
    pub(super) xy: Option<Num>,
    pub(super) xz: Option<Num>,
    pub(super) yx: Option<Num>,
    pub(super) yz: Option<Num>,
    pub(super) zx: Option<Num>,
    pub(super) zy: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LookAtOp {
    pub(super) eye: V3,
    pub(super) target: V3,
    pub(super) up: Option<V3>,
}

/// The matrix of a transform list: `[A, B, C]` is `C · B · A`. The product
/// starts from the first operation (not from the identity), so a list
/// gives bit for bit the matrix of the same product written in code.
pub(super) fn compose(ctx: &Ctx, ops: &[Spanned<Op>]) -> Result<Mat4> {
    let mut m: Option<Mat4> = None;
    for op in ops {
        let a = op_matrix(ctx, op)?;
        let next = match m {
            None => a,
            Some(m) => a * m,
        };
        let det = next.determinant();
        if !(det.is_finite() && det != 0.0 && next.is_finite()) {
            return Err(ctx.err(
                op.span(),
                "the transform becomes singular or overflows here (a zero scale?)",
            ));
        }
        m = Some(next);
    }
    Ok(m.unwrap_or(Mat4::IDENTITY))
}

/// The matrix of one operation (degrees become radians in f32, as
/// `f32::to_radians` does in code).
pub(super) fn op_matrix(ctx: &Ctx, op: &Spanned<Op>) -> Result<Mat4> {
    let bad = |what: &str, e: Error| ctx.wrap(op.span(), what, e);
    Ok(match op.get_ref() {
        Op::Translate(t) => transform::translation(t.0),
        Op::RotateX(d) => transform::rotation_x(d.0.to_radians()),
        Op::RotateY(d) => transform::rotation_y(d.0.to_radians()),
        Op::RotateZ(d) => transform::rotation_z(d.0.to_radians()),
        Op::Rotate(r) => {
            let m = transform::rotation_axis(r.axis.0, r.degrees.0.to_radians())
                .map_err(|e| bad("rotate", e))?;
            match r.center {
                Some(c) => transform::about_point(c.0, m),
                None => m,
            }
        }
        Op::Scale(s) => transform::scaling(s.0),
        Op::Shear(s) => {
            let g = |c: Option<Num>| c.map_or(0.0, |n| n.0);
            transform::shear(g(s.xy), g(s.xz), g(s.yx), g(s.yz), g(s.zx), g(s.zy))
        }
        Op::Reflect(axes) => {
            let mut negate = [false; 3];
            for ch in axes.chars() {
                let i = match ch {
                    'x' => 0,
                    'y' => 1,
                    'z' => 2,
                    _ => {
                        return Err(ctx.err(
                            op.span(),
                            format!("reflect '{axes}': name the axes to negate with x, y and z, e.g. \"x\" or \"xz\""),
                        ))
                    }
                };
                if negate[i] {
                    return Err(ctx.err(op.span(), format!("reflect '{axes}': '{ch}' twice")));
                }
                negate[i] = true;
            }
            if negate == [false; 3] {
                return Err(ctx.err(op.span(), "reflect: name at least one axis (x, y, z)"));
            }
            transform::reflection(BVec3::from_array(negate))
        }
        Op::ReflectPlane(p) => transform::reflection_plane(Vec4::from_array(p.map(|n| n.0)))
            .map_err(|e| bad("reflect_plane", e))?,
        Op::LookAt(l) => View::look_at(l.eye.0, l.target.0, l.up.map_or(Vec3::Y, |u| u.0))
            .map_err(|e| bad("look_at", e))?
            .world_from_view(),
        Op::Matrix(rows) => Mat4::from_cols_array_2d(&rows.map(|r| r.map(|n| n.0))).transpose(),
    })
}
