//! Materials: the coefficients of the notes' illumination equation.
//!
//! Produced by the loaders (MTL `Ka Kd Ks Ns Ke d Tr Tf Ni illum`, see
//! `scene::load::illum`; glTF, see `scene::load::gltf::material`) and by
//! procedural scenes; consumed by `shade::illumination` and the ray
//! tracer's secondary rays.

use glam::Vec3;

use super::texture::TextureMap;

/// How a material's alpha (its `opacity` times the diffuse map's alpha)
/// is used, as glTF defines it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored: the surface is opaque (transmission still applies
    /// through `opacity`, the notes' `k_t`).
    #[default]
    Opaque,
    /// A fragment with alpha below the cutoff is discarded; others are opaque.
    Mask(f32),
    /// Alpha blends the surface over what lies behind it (the notes'
    /// interpolated transparency with `k_t = 1 − alpha`).
    Blend,
}

/// Which form of the illumination equation a surface takes (MTL `illum 0`
/// and `illum 10`; every other model is `Lit`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lighting {
    /// The notes' equation: ambient, diffuse, specular, emission.
    #[default]
    Lit,
    /// Colour only (MTL `illum 0`): the diffuse colour as it is, plus
    /// emission; no light source, no shadow.
    Constant,
    /// A shadow matte (MTL `illum 10`): the surface itself is not seen,
    /// only the shadows it receives darken what lies behind it (the ray
    /// tracer; the rasterizer shades it as `Lit`, a stated limit).
    ShadowMatte,
}

/// The surface coefficients of the total illumination equation, per RGB
/// channel. Each colour is the product the notes write as `k O`: a
/// coefficient times the object's colour (`k_a O_a`, `k_d O_d`, `k_s O_s`).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// A name for messages and statistics.
    pub name: String,
    /// `k_a O_a`: how much ambient light the surface reflects.
    pub ambient: Vec3,
    /// `k_d O_d`: the Lambert diffuse colour; also the base colour of
    /// `unlit` shading.
    pub diffuse: Vec3,
    /// `k_s O_s`: the Phong specular colour.
    pub specular: Vec3,
    /// The Phong exponent `n` of `(R·V)^n`.
    pub shininess: f32,
    /// Light the surface emits by itself, added unlit.
    pub emissive: Vec3,
    /// Opacity `d` from MTL, `1 − k_t` of the notes' transparency; 1 is opaque.
    pub opacity: f32,
    /// `k_r`: how much of a mirror-reflected ray's colour is added (the
    /// ray tracer's reflection rays; MTL has no standard key for it).
    pub reflectivity: Vec3,
    /// Index of refraction for the ray tracer's refracted rays (MTL `Ni`).
    pub ior: f32,
    /// The transmission filter of refraction (MTL `Tf` under `illum 6`
    /// and `7`, glTF `KHR_materials_transmission`): the refracted ray's
    /// colour is added times this and times the share reflection leaves
    /// (`1 − k_r`, or `1 − F` with [`Material::fresnel`]), without dimming
    /// the local colour. Zero: no refraction of this kind (the notes'
    /// interpolated transparency through `opacity` is separate).
    pub refraction: Vec3,
    /// Fresnel reflectance (Schlick's approximation): without
    /// `refraction`, the reflection weight rises from `k_r` at normal
    /// incidence to 1 at grazing, `k_r + (1 − k_r)(1 − cos θ)^5`; with it,
    /// reflected and refracted light are split by the dielectric's `F`
    /// with `F0 = ((n − 1)/(n + 1))²`.
    pub fresnel: bool,
    /// Whether reflection and refraction rays are traced; when off (MTL
    /// `illum 8` and `9`) they read the environment (or background) in
    /// their direction instead.
    pub trace_rays: bool,
    /// Which form of the equation the surface takes.
    pub lighting: Lighting,
    /// A texture whose colour multiplies `ambient` and `diffuse` (MTL
    /// `map_Kd`, glTF `baseColorTexture`); its alpha multiplies `opacity`.
    pub diffuse_map: Option<TextureMap>,
    /// A texture whose colour multiplies `emissive` (glTF `emissiveTexture`).
    pub emissive_map: Option<TextureMap>,
    /// A tangent-space normal map (glTF `normalTexture`), sampled linear:
    /// the shading normal is `normalize(T x + B y + N z)` with `(x, y, z)`
    /// the decoded texel, `x` and `y` times `normal_scale` (see
    /// `scene::normal_map`). Used only where the mesh has tangents.
    pub normal_map: Option<TextureMap>,
    /// The normal map's `scale` (glTF `normalTexture.scale`, default 1).
    pub normal_scale: f32,
    /// How alpha is used.
    pub alpha_mode: AlphaMode,
    /// Whether back faces are drawn and lit (with the normal flipped) even
    /// when back-face culling is on (glTF `doubleSided`).
    pub double_sided: bool,
}

impl Default for Material {
    /// A neutral light grey plastic.
    fn default() -> Self {
        Material::plastic(Vec3::splat(0.7))
    }
}

impl Material {
    /// A plastic-like material of the given base colour: ambient equal to the
    /// diffuse colour, a white highlight of strength 0.4 and exponent 32.
    pub fn plastic(color: Vec3) -> Self {
        Material {
            name: String::from("default"),
            ambient: color,
            diffuse: color,
            specular: Vec3::splat(0.4),
            shininess: 32.0,
            emissive: Vec3::ZERO,
            opacity: 1.0,
            reflectivity: Vec3::ZERO,
            ior: 1.0,
            refraction: Vec3::ZERO,
            fresnel: false,
            trace_rays: true,
            lighting: Lighting::Lit,
            diffuse_map: None,
            emissive_map: None,
            normal_map: None,
            normal_scale: 1.0,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
        }
    }

    /// The notes' transmission coefficient `k_t = 1 − opacity`.
    pub fn transmission(&self) -> f32 {
        1.0 - self.opacity
    }

    /// Whether the surface reflects or refracts light it receives from
    /// other surfaces (a mirror, glass): what the rasterizer approximates.
    pub fn is_specular_transport(&self) -> bool {
        self.reflectivity != Vec3::ZERO || self.refraction != Vec3::ZERO
    }

    /// Whether the surface is a light: it emits a uniform colour (no
    /// emissive texture: a glTF model's glowing details, such as
    /// DamagedHelmet's, stay unlit emission and light nothing).
    pub fn emits(&self) -> bool {
        self.emissive.max_element() > 0.0 && self.emissive_map.is_none()
    }

    /// Returns the material with a new name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
}

// The alpha policy both renderers follow: which pass a material's
// triangles take, and what a fragment's alpha is.

/// How a triangle's material takes part in the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlphaClass {
    /// Drawn in the opaque pass.
    Opaque,
    /// Composited in the transparent pass.
    Transparent,
    /// Never drawn (alpha mask below its cutoff).
    Hidden,
}

/// The alpha of a fragment: the material's opacity, times the diffuse
/// map's texel alpha (`texel_alpha`, 1 without a map) unless the alpha mode
/// is `Opaque`, as `Material::textured` does. Under `Mask(c)` the fragment
/// is all or nothing: 1 when that alpha reaches `c`, else 0 (discarded).
#[inline]
pub fn fragment_alpha(material: &Material, texel_alpha: f32) -> f32 {
    let alpha = match material.alpha_mode {
        AlphaMode::Opaque => material.opacity,
        _ => material.opacity * texel_alpha,
    }
    .clamp(0.0, 1.0);
    match material.alpha_mode {
        AlphaMode::Mask(cutoff) if alpha >= cutoff => 1.0,
        AlphaMode::Mask(_) => 0.0,
        _ => alpha,
    }
}

/// Sorts a material into the opaque pass, the transparent pass or neither.
/// `Blend`, or an opacity below 1, is transparent; an untextured `Mask(c)`
/// is opaque when its opacity reaches `c` and hidden otherwise. A textured
/// `Mask` is decided texel by texel, so it goes to the transparent pass,
/// where [`fragment_alpha`] keeps (alpha 1) or discards (alpha 0) each
/// fragment; its fragments do not write the depth buffer.
pub fn classify(material: &Material) -> AlphaClass {
    let alpha = fragment_alpha(material, 1.0);
    match material.alpha_mode {
        AlphaMode::Mask(_) if material.diffuse_map.is_some() => AlphaClass::Transparent,
        AlphaMode::Mask(_) if alpha == 0.0 => AlphaClass::Hidden,
        AlphaMode::Mask(_) => AlphaClass::Opaque,
        AlphaMode::Blend => AlphaClass::Transparent,
        AlphaMode::Opaque if alpha < 1.0 => AlphaClass::Transparent,
        AlphaMode::Opaque => AlphaClass::Opaque,
    }
}
