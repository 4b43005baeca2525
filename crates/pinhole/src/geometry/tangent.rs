//! Tangent frames for normal mapping.
//!
//! A vertex tangent is a `Vec4`: `xyz` the unit direction of increasing
//! `u` on the surface, perpendicular to the vertex normal, and `w = ±1` the
//! sign that makes the bitangent `B = w · (N × T)` point along increasing
//! `v` (pinhole's v-up convention, see `scene::texture`). This is glTF's
//! TANGENT convention too: its bitangent points up the image, which is
//! increasing `v` once the loader has flipped `v' = 1 − v`.
//!
//! Produced by the glTF loader (TANGENT, or [`generate`] when a material
//! has a normal map and the primitive has no tangents); consumed by the
//! draw list (`scene::draw`), which carries them into world space, and by
//! both renderers' normal mapping (`scene::normal_map`).
//!
//! [`generate`] is the standard per-triangle method (Lengyel 2001): each
//! triangle's `∂p/∂u` and `∂p/∂v` from its edges and uv differences,
//! summed at its vertices (unnormalised, so larger triangles weigh more),
//! then per vertex Gram–Schmidt against the normal and the sign from the
//! handedness of (T, B, N). It is not MikkTSpace: on meshes whose tangents
//! were baked with MikkTSpace the frames can differ slightly where
//! triangles of one vertex disagree (the baked file's TANGENT is used when
//! present, which is what glTF asks).

use glam::{Vec2, Vec3, Vec4};

/// Per-vertex tangents (one per position) of a triangle mesh with unit
/// normals and texture coordinates, all slices of equal length. Triangles
/// with no uv area add nothing; a vertex no triangle gives a direction gets
/// an arbitrary unit vector perpendicular to its normal, with `w = +1`.
pub fn generate(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    triangles: &[[u32; 3]],
) -> Vec<Vec4> {
    let n = positions.len();
    let mut tan = vec![Vec3::ZERO; n];
    let mut bit = vec![Vec3::ZERO; n];
    for t in triangles {
        let [i0, i1, i2] = t.map(|i| i as usize);
        if i0 >= n || i1 >= n || i2 >= n || uvs.len() < n {
            continue;
        }
        let (e1, e2) = (positions[i1] - positions[i0], positions[i2] - positions[i0]);
        let (d1, d2) = (uvs[i1] - uvs[i0], uvs[i2] - uvs[i0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det == 0.0 || !det.is_finite() {
            continue;
        }
        let r = 1.0 / det;
        // Solve e1 = d1.x·T + d1.y·B, e2 = d2.x·T + d2.y·B.
        let t_dir = (e1 * d2.y - e2 * d1.y) * r;
        let b_dir = (e2 * d1.x - e1 * d2.x) * r;
        if !(t_dir.is_finite() && b_dir.is_finite()) {
            continue;
        }
        for i in [i0, i1, i2] {
            tan[i] += t_dir;
            bit[i] += b_dir;
        }
    }
    (0..n)
        .map(|i| {
            let nrm = normals.get(i).copied().unwrap_or(Vec3::Z);
            orthonormal(nrm, tan[i], bit[i])
        })
        .collect()
}

/// The tangent of a vertex with unit normal `n` from its accumulated
/// `∂p/∂u` (`t`) and `∂p/∂v` (`b`): `t` made perpendicular to `n`
/// (Gram–Schmidt) and normalised, `w = −1` when (T, B, N) is left-handed.
/// Falls back to an arbitrary perpendicular (`w = +1`) when `t` is
/// parallel to `n` or zero.
pub fn orthonormal(n: Vec3, t: Vec3, b: Vec3) -> Vec4 {
    let n = n.normalize_or(Vec3::Z);
    let Some(tt) = (t - n * n.dot(t)).try_normalize() else {
        return n.any_orthonormal_vector().extend(1.0);
    };
    let w = if n.cross(tt).dot(b) < 0.0 { -1.0 } else { 1.0 };
    tt.extend(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit quad in the xy plane facing +z, corners (0,0), (1,0), (1,1),
    /// (0,1), with the given uvs at those corners.
    fn quad(uvs: [Vec2; 4]) -> Vec<Vec4> {
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        generate(&p, &[Vec3::Z; 4], &uvs, &[[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn a_quad_with_uv_along_xy_has_tangent_x_and_positive_sign() {
        let uvs = [Vec2::new(0.0, 0.0), Vec2::X, Vec2::ONE, Vec2::Y];
        for t in quad(uvs) {
            assert!(
                (t - Vec4::new(1.0, 0.0, 0.0, 1.0)).abs().max_element() < 1e-6,
                "{t}"
            );
        }
    }

    #[test]
    fn mirrored_u_flips_the_tangent_and_keeps_the_bitangent() {
        // u runs along −x: T = −x; B must still be +y = w·(z × −x) = −w·y.
        let uvs = [Vec2::X, Vec2::ZERO, Vec2::Y, Vec2::ONE];
        for t in quad(uvs) {
            assert!(
                (t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-6,
                "{t}"
            );
        }
    }

    #[test]
    fn mirrored_v_flips_only_the_sign() {
        let uvs = [Vec2::Y, Vec2::ONE, Vec2::X, Vec2::ZERO];
        for t in quad(uvs) {
            assert!(
                (t - Vec4::new(1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-6,
                "{t}"
            );
        }
    }

    #[test]
    fn rotated_and_scaled_uvs_give_the_analytic_tangent() {
        // uv = S·R(θ)·(x, y) with S = diag(2, ½): the analytic ∂p/∂u is
        // the first column of the inverse map, R(−θ)·(½, 0).
        let th = 0.7f32;
        let (c, s) = (th.cos(), th.sin());
        let uv = |x: f32, y: f32| Vec2::new(2.0 * (c * x - s * y), 0.5 * (s * x + c * y));
        let uvs = [uv(0.0, 0.0), uv(1.0, 0.0), uv(1.0, 1.0), uv(0.0, 1.0)];
        // Direction (cos θ, −sin θ); ∂p/∂v ∝ (sin θ, cos θ) = z × T: w = +1.
        let want = Vec3::new(c, -s, 0.0);
        for t in quad(uvs) {
            assert!((t.truncate() - want).length() < 1e-5, "{t} vs {want}");
            assert_eq!(t.w, 1.0);
        }
    }

    #[test]
    fn gram_schmidt_against_a_tilted_normal_and_fallbacks() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        let t = orthonormal(n, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        assert!(t.truncate().dot(n).abs() < 1e-6);
        assert!((t.truncate().length() - 1.0).abs() < 1e-6);
        // Parallel or zero direction: any perpendicular, sign +1.
        for d in [n, Vec3::ZERO] {
            let t = orthonormal(n, d, Vec3::ZERO);
            assert!(t.truncate().dot(n).abs() < 1e-6 && t.w == 1.0);
        }
        // No uvs at all: every vertex gets a fallback.
        let g = generate(&[Vec3::ZERO; 3], &[Vec3::Z; 3], &[], &[[0, 1, 2]]);
        assert!(g.iter().all(|t| t.truncate().dot(Vec3::Z).abs() < 1e-6));
    }
}
