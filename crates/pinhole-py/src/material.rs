//! The `Material` class: a surface's coefficients in the notes'
//! illumination equation, wrapping `pinhole::scene::Material`. Made by
//! Python code, consumed by the `Scene` methods that add geometry.

use pyo3::prelude::*;

use pinhole::scene::Material as RsMaterial;

use crate::convert::vec3;
use crate::errors::settings_error;

/// A surface's coefficients in the illumination equation of the notes:
/// `I = I_a k_a O_a + Σ f_att I_p [k_d O_d (N·L) + k_s O_s (R·V)^n] + emission`.
///
/// `color` is the diffuse colour `k_d O_d` (linear RGB in [0, 1]);
/// `ambient` defaults to it; `specular` is `k_s O_s`, `shininess` the
/// exponent `n`; `opacity` below 1 lets the ray tracer refract with index
/// `ior`; `reflectivity` is the ray tracer's mirror weight `k_r`.
#[pyclass(module = "pinhole._pinhole", name = "Material")]
#[derive(Clone)]
pub(crate) struct Material {
    pub(crate) inner: RsMaterial,
}

#[pymethods]
impl Material {
    #[new]
    #[pyo3(signature = (color=[0.7, 0.7, 0.7], *, ambient=None, specular=[0.4, 0.4, 0.4], shininess=32.0, emissive=[0.0, 0.0, 0.0], opacity=1.0, reflectivity=[0.0, 0.0, 0.0], ior=1.0, double_sided=false, name="material"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        color: [f64; 3],
        ambient: Option<[f64; 3]>,
        specular: [f64; 3],
        shininess: f64,
        emissive: [f64; 3],
        opacity: f64,
        reflectivity: [f64; 3],
        ior: f64,
        double_sided: bool,
        name: &str,
    ) -> PyResult<Self> {
        let diffuse = vec3(color, "color")?;
        let mut m = RsMaterial::plastic(diffuse).named(name);
        m.ambient = match ambient {
            Some(a) => vec3(a, "ambient")?,
            None => diffuse,
        };
        m.specular = vec3(specular, "specular")?;
        m.emissive = vec3(emissive, "emissive")?;
        m.reflectivity = vec3(reflectivity, "reflectivity")?;
        if !(shininess.is_finite() && shininess >= 0.0) {
            return Err(settings_error(format!(
                "shininess {shininess} must be zero or positive"
            )));
        }
        if !(0.0..=1.0).contains(&opacity) {
            return Err(settings_error(format!(
                "opacity {opacity} must lie in [0, 1]"
            )));
        }
        if !(ior.is_finite() && ior > 0.0) {
            return Err(settings_error(format!("ior {ior} must be positive")));
        }
        m.shininess = shininess as f32;
        m.opacity = opacity as f32;
        m.ior = ior as f32;
        m.double_sided = double_sided;
        Ok(Material { inner: m })
    }

    /// The diffuse colour `k_d O_d`.
    #[getter]
    fn color(&self) -> (f32, f32, f32) {
        self.inner.diffuse.into()
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Material(color={:?}, specular={:?}, shininess={}, opacity={}, name={:?})",
            m.diffuse.to_array(),
            m.specular.to_array(),
            m.shininess,
            m.opacity,
            m.name
        )
    }
}
