//! The `Material` class: a surface's coefficients in the notes'
//! illumination equation, wrapping `pinhole::scene::Material`. Made by
//! Python code, consumed by the `Scene` methods that add geometry.

use pyo3::prelude::*;

use std::sync::Arc;

use pinhole::scene::texture::{Sampler, Texture, TextureMap};
use pinhole::scene::Material as RsMaterial;

use crate::convert::vec3;
use crate::errors::{err, settings_error};

/// A texture map from an H×W×3 or H×W×4 uint8 image (top row first; colour
/// channels sRGB-encoded), sampled as `sampler` says.
fn texture_map(image: &Bound<'_, PyAny>, what: &str, sampler: Sampler) -> PyResult<TextureMap> {
    let py = image.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (image,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if kind != "u" || arr.getattr("itemsize")?.extract::<usize>()? != 1 {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected a uint8 image, got dtype {}",
            arr.getattr("dtype")?.str()?
        )));
    }
    if shape.len() != 3 || !(shape[2] == 3 || shape[2] == 4) || shape[0] == 0 || shape[1] == 0 {
        return Err(settings_error(format!(
            "{what}: expected an image of shape (H, W, 3) or (H, W, 4), got {shape:?}"
        )));
    }
    let (h, w, c) = (shape[0], shape[1], shape[2]);
    let flat = np.call_method1(
        "ascontiguousarray",
        (arr.call_method1("reshape", ((h * w, c),))?,),
    )?;
    let a: numpy::PyReadonlyArray2<u8> = flat.extract()?;
    let src = a.as_slice()?;
    let rgba: Vec<u8> = if c == 4 {
        src.to_vec()
    } else {
        src.chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect()
    };
    let (wu, hu) = (
        u32::try_from(w).map_err(|_| settings_error(format!("{what}: too wide")))?,
        u32::try_from(h).map_err(|_| settings_error(format!("{what}: too tall")))?,
    );
    let texture = Texture::from_rgba8(what, wu, hu, &rgba, true).map_err(err)?;
    let mut map = TextureMap::new(Arc::new(texture));
    map.sampler = sampler;
    Ok(map)
}

/// A word of the library's (`nearest`, `repeat`, ...) parsed, naming `what`.
fn word<T: std::str::FromStr<Err = String>>(w: &str, what: &str) -> PyResult<T> {
    w.parse()
        .map_err(|e: String| settings_error(format!("{what}: {e}")))
}

/// A surface's coefficients in the illumination equation of the notes:
/// `I = I_a k_a O_a + Σ f_att I_p [k_d O_d (N·L) + k_s O_s (R·V)^n] + emission`.
///
/// `color` is the diffuse colour `k_d O_d` (linear RGB in [0, 1]);
/// `ambient` defaults to it; `specular` is `k_s O_s`, `shininess` the
/// exponent `n`; `opacity` below 1 lets the ray tracer refract with index
/// `ior`; `reflectivity` is the ray tracer's mirror weight `k_r`.
/// `texture` (an H×W×3|4 uint8 sRGB image, top row first, `v` = 0 at the
/// bottom) multiplies `ambient` and `color` (its alpha, `opacity`);
/// `emissive_texture` multiplies `emissive`. Both are sampled with
/// `min_filter` (nearest, bilinear or trilinear), `mag_filter` and
/// `wrap_u`, `wrap_v` (repeat, clamp or mirror).
#[pyclass(module = "pinhole._pinhole", name = "Material")]
#[derive(Clone)]
pub(crate) struct Material {
    pub(crate) inner: RsMaterial,
}

#[pymethods]
impl Material {
    #[new]
    #[pyo3(signature = (color=[0.7, 0.7, 0.7], *, ambient=None, specular=[0.4, 0.4, 0.4], shininess=32.0, emissive=[0.0, 0.0, 0.0], opacity=1.0, reflectivity=[0.0, 0.0, 0.0], ior=1.0, double_sided=false, name="material", texture=None, emissive_texture=None, min_filter="trilinear", mag_filter="bilinear", wrap_u="repeat", wrap_v="repeat"))]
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
        texture: Option<&Bound<'_, PyAny>>,
        emissive_texture: Option<&Bound<'_, PyAny>>,
        min_filter: &str,
        mag_filter: &str,
        wrap_u: &str,
        wrap_v: &str,
    ) -> PyResult<Self> {
        let sampler = Sampler {
            min_filter: word(min_filter, "min_filter")?,
            mag_filter: word(mag_filter, "mag_filter")?,
            wrap_u: word(wrap_u, "wrap_u")?,
            wrap_v: word(wrap_v, "wrap_v")?,
        };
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
        m.diffuse_map = texture
            .map(|t| texture_map(t, "texture", sampler))
            .transpose()?;
        m.emissive_map = emissive_texture
            .map(|t| texture_map(t, "emissive_texture", sampler))
            .transpose()?;
        Ok(Material { inner: m })
    }

    /// The Phong coefficients the glTF loader gives a metallic-roughness
    /// surface (`pinhole::scene::load::gltf::metallic_roughness`): a dict
    /// of `ambient`, `color` (diffuse), `specular` and `shininess`, to pass
    /// to `Material(...)`. `base` is the linear base colour.
    #[staticmethod]
    fn metallic_roughness<'py>(
        py: Python<'py>,
        base: [f64; 3],
        metallic: f64,
        roughness: f64,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let base = vec3(base, "base")?;
        if !(metallic.is_finite() && roughness.is_finite()) {
            return Err(settings_error("metallic and roughness must be finite"));
        }
        let c = pinhole::scene::load::gltf::metallic_roughness(
            base,
            (metallic as f32).clamp(0.0, 1.0),
            (roughness as f32).clamp(0.0, 1.0),
        );
        let d = pyo3::types::PyDict::new(py);
        let t = |v: glam::Vec3| (v.x as f64, v.y as f64, v.z as f64);
        d.set_item("ambient", t(c.ambient))?;
        d.set_item("color", t(c.diffuse))?;
        d.set_item("specular", t(c.specular))?;
        d.set_item("shininess", c.shininess as f64)?;
        Ok(d)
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
