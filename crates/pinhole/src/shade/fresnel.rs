//! Fresnel reflectance by Schlick's approximation, for the reflected and
//! refracted light of mirrors and glass (MTL `illum 5` and `7`, glTF
//! transmission): the ray tracer's secondary rays and the rasterizer's
//! environment-probe approximation use the same weights.

/// Schlick's approximation of the Fresnel reflectance: `F0` at normal
/// incidence rising to 1 at grazing, `F0 + (1 − F0)(1 − cos θ)^5`.
#[inline]
pub fn schlick(f0: f32, cos: f32) -> f32 {
    let c = 1.0 - cos.clamp(0.0, 1.0);
    let c2 = c * c;
    f0 + (1.0 - f0) * c2 * c2 * c
}

/// The reflectance at normal incidence of a dielectric of index `n` in
/// air, `((n − 1)/(n + 1))²`.
#[inline]
pub fn dielectric_f0(n: f32) -> f32 {
    ((n - 1.0) / (n + 1.0)).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schlick_runs_from_f0_to_one() {
        assert_eq!(schlick(0.04, 1.0), 0.04);
        assert_eq!(schlick(0.04, 0.0), 1.0);
        assert!((dielectric_f0(1.5) - 0.04).abs() < 1e-7);
        // Monotone in the angle.
        let f: Vec<f32> = (0..=10).map(|k| schlick(0.2, k as f32 / 10.0)).collect();
        assert!(f.windows(2).all(|w| w[0] >= w[1]), "{f:?}");
    }
}
