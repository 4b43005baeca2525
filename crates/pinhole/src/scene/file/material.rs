//! The scene file's materials and textures: a `[material.NAME]` table as a
//! [`Material`], its texture (an image file, decoded once however many
//! materials use it, or a procedural checker or grid) with its sampler,
//! and the lookup of a material by name.
//!
//! Read from the schema's `RawMaterial` and `TextureSpec`; consumed by the
//! builder for nodes, spheres and planes.

use std::ops::Range;
use std::sync::Arc;

use glam::Vec3;
use toml::Spanned;

use super::build::Builder;
use super::list;
use super::schema::{AlphaName, RawMaterial, TextureSpec};
use super::values::in_range;
use crate::error::Result;
use crate::scene::{AlphaMode, Material, Texture, TextureMap};

impl Builder<'_> {
    pub(super) fn material(&mut self, name: &str, m: &RawMaterial) -> Result<Material> {
        let ctx = self.ctx;
        let base = m.color.or(m.diffuse).map_or(Vec3::splat(0.7), |c| c.0);
        let mut out = Material::plastic(base).named(name);
        if let Some(c) = m.ambient {
            out.ambient = c.0;
        }
        if let Some(c) = m.diffuse {
            out.diffuse = c.0;
        }
        if let Some(c) = m.specular {
            out.specular = c.0;
        }
        if let Some(s) = &m.shininess {
            out.shininess = in_range(ctx, s, "shininess", 0.0, f32::MAX)?;
        }
        if let Some(c) = m.emissive {
            out.emissive = c.0;
        }
        if let Some(o) = &m.opacity {
            out.opacity = in_range(ctx, o, "opacity", 0.0, 1.0)?;
        }
        if let Some(c) = m.reflectivity {
            out.reflectivity = c.0;
        }
        if let Some(i) = &m.ior {
            let ior = i.get_ref().0;
            if ior <= 0.0 {
                return Err(ctx.err(i.span(), format!("ior must be positive (got {ior})")));
            }
            out.ior = ior;
        }
        if let Some(d) = m.double_sided {
            out.double_sided = d;
        }
        let cutoff = match &m.alpha_cutoff {
            Some(c) => {
                if !matches!(m.alpha_mode, Some(AlphaName::Mask)) {
                    return Err(ctx.err(c.span(), "alpha_cutoff needs alpha_mode = \"mask\""));
                }
                in_range(ctx, c, "alpha_cutoff", 0.0, 1.0)?
            }
            None => 0.5,
        };
        out.alpha_mode = match m.alpha_mode {
            None | Some(AlphaName::Opaque) => AlphaMode::Opaque,
            Some(AlphaName::Mask) => AlphaMode::Mask(cutoff),
            Some(AlphaName::Blend) => AlphaMode::Blend,
        };
        if let Some(t) = &m.texture {
            out.diffuse_map = Some(self.texture(t)?);
        }
        Ok(out)
    }

    pub(super) fn texture(&mut self, t: &Spanned<TextureSpec>) -> Result<TextureMap> {
        let ctx = self.ctx;
        let (file, span, table) = match t.get_ref() {
            TextureSpec::File(f) => (Some(f.as_str()), t.span(), None),
            TextureSpec::Table(raw) => {
                let mut kinds: Vec<(&str, Range<usize>)> = Vec::new();
                if let Some(f) = &raw.file {
                    kinds.push(("file", f.span()));
                }
                if let Some(c) = &raw.checker {
                    kinds.push(("checker", c.span()));
                }
                if let Some(g) = &raw.grid {
                    kinds.push(("grid", g.span()));
                }
                kinds.sort_by_key(|k| k.1.start);
                match kinds.len() {
                    0 => {
                        return Err(ctx.err(
                            t.span(),
                            "a texture table needs one of 'file', 'checker', 'grid'",
                        ))
                    }
                    1 => {}
                    _ => {
                        return Err(ctx.err(
                            kinds[1].1.clone(),
                            format!(
                                "one image per texture: '{}' and '{}' are both given",
                                kinds[0].0, kinds[1].0
                            ),
                        ))
                    }
                }
                let span = kinds[0].1.clone();
                (
                    raw.file.as_ref().map(|f| f.get_ref().as_str()),
                    span,
                    Some(raw),
                )
            }
        };
        if file.is_none() && table.is_some_and(|r| r.srgb.is_some()) {
            return Err(ctx.err(span, "'srgb' applies to image files only"));
        }
        let texture = match (file, table) {
            (Some(file), _) => {
                let srgb = table.and_then(|r| r.srgb).unwrap_or(true);
                self.image(file, span, srgb)?
            }
            (None, Some(raw)) => {
                let made = if let Some(c) = &raw.checker {
                    let p = c.get_ref();
                    Texture::checker(p.squares, p.a.0, p.b.0, p.size)
                } else {
                    let g = raw.grid.as_ref().expect("one kind, checked above");
                    let p = g.get_ref();
                    Texture::grid(p.cells, p.line.0, p.background.0, p.size, p.line_width)
                };
                Arc::new(made.map_err(|e| ctx.err(span.clone(), e.to_string()))?)
            }
            (None, None) => unreachable!("a string texture is a file"),
        };
        let mut map = TextureMap::new(texture);
        if let Some(r) = table {
            if let Some(f) = r.filter {
                map.sampler.min_filter = f.0;
                map.sampler.mag_filter = f.0;
            }
            if let Some(f) = r.min_filter {
                map.sampler.min_filter = f.0;
            }
            if let Some(f) = r.mag_filter {
                map.sampler.mag_filter = f.0;
            }
            if let Some(w) = r.wrap {
                map.sampler.wrap_u = w.0;
                map.sampler.wrap_v = w.0;
            }
            if let Some(w) = r.wrap_u {
                map.sampler.wrap_u = w.0;
            }
            if let Some(w) = r.wrap_v {
                map.sampler.wrap_v = w.0;
            }
        }
        Ok(map)
    }

    /// An image file, decoded once however many materials use it.
    pub(super) fn image(
        &mut self,
        file: &str,
        span: Range<usize>,
        srgb: bool,
    ) -> Result<Arc<Texture>> {
        let path = self.ctx.path(file);
        if let Some(t) = self.textures.get(&(path.clone(), srgb)) {
            return Ok(t.clone());
        }
        let what = format!("texture '{file}'");
        let img = image::open(&path)
            .map_err(|e| {
                self.ctx
                    .err(span.clone(), format!("{what} ({}): {e}", path.display()))
            })?
            .to_rgba8();
        let texture = Texture::from_rgba8(file, img.width(), img.height(), img.as_raw(), srgb)
            .map_err(|e| self.ctx.wrap(span.clone(), &what, e))?;
        let texture = Arc::new(texture);
        self.textures.insert((path, srgb), texture.clone());
        Ok(texture)
    }

    pub(super) fn material_ref(&self, name: Option<&Spanned<String>>) -> Result<Material> {
        let Some(name) = name else {
            return Ok(Material::default());
        };
        self.materials.get(name.get_ref()).cloned().ok_or_else(|| {
            let mut known: Vec<_> = self.materials.keys().map(String::as_str).collect();
            known.sort();
            self.ctx.err(
                name.span(),
                format!(
                    "no material named '{}' (materials: {})",
                    name.get_ref(),
                    list(known.into_iter())
                ),
            )
        })
    }
}
