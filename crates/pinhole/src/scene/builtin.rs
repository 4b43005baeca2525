//! The built-in scenes, by name: what `pinhole render --builtin NAME`
//! draws and `pinhole.Scene.builtin(NAME)` returns.

use glam::Vec3;

use super::Scene;
use crate::error::{Error, Result};
use crate::geometry::Aabb;

/// The names of the built-in scenes, in the order the CLI lists them.
pub const NAMES: [&str; 4] = ["default", "field", "stadium", "lights"];

/// The built-in scene `name`:
///
/// - `default`: shapes on a floor (`scene/default.toml`);
/// - `field`: 50×50 instanced shapes in blocks of 5×5, framed on a corner
///   so most of it lies outside the view (the culling demo);
/// - `stadium`: the teapot in a stadium (the acceleration structures' test);
/// - `lights`: shapes under one light of each kind (the shadows' test).
pub fn builtin(name: &str) -> Result<Scene> {
    Ok(match name {
        "default" => super::default::scene(),
        "field" => {
            let mut s = super::field::instanced_field(50, 5)?;
            // Frame a corner: the camera stands over the field, most of it
            // behind or beside the view.
            let corner = 4.0 * super::field::SPACING;
            s.focus = Some(Aabb {
                min: Vec3::new(-1.5, 0.0, -1.5),
                max: Vec3::new(corner, 2.5, corner),
            });
            s
        }
        "stadium" => super::default::teapot_in_stadium(),
        "lights" => super::light_kinds::scene(),
        _ => {
            return Err(Error::invalid(format!(
                "unknown built-in scene '{name}' (expected one of {})",
                NAMES.join(", ")
            )))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_builds_and_others_are_refused() {
        for n in NAMES {
            let s = builtin(n).unwrap();
            assert!(s.triangle_count() > 0, "{n}");
        }
        let e = builtin("moon").unwrap_err().to_string();
        assert!(e.contains("'moon'") && e.contains("stadium"), "{e}");
    }
}
