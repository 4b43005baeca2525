//! Emissive surfaces as area lights: the mesh triangles of a draw list
//! whose material emits (MTL `Ke`, glTF emissive × strength), gathered
//! with their areas so that points can be drawn on them in proportion to
//! area.
//!
//! Produced from a [`DrawList`]; consumed by the ray tracer (stratified
//! shadow rays to points on the emitters, `trace::whitted`) and by the
//! render facade, which stands a few spot lights on them for the
//! rasterizer ([`Emitters::spot_lights`]). The emitted colour is read as
//! radiance `L_e`: a point `p` with normal `N` receives from an element
//! `dA` at distance `d` the notes' light intensity
//! `I = L_e cos θ_e dA / (π d²)` along `L` (`θ_e` the angle at the
//! emitter), so a white Lambertian surface under a large emitter of
//! `L_e = 1` shows 1, as it shows the emitter itself.

use glam::Vec3;

use super::{DrawList, Light, LightKind, Scene};

/// Whether some mesh object of `scene` has an emitting material (what
/// makes it lit by its own surfaces: no automatic lights, and the
/// rasterizer's stand-in spot lights).
pub fn has_emitters(scene: &Scene) -> bool {
    scene
        .objects
        .iter()
        .any(|o| o.materials.iter().any(super::Material::emits))
}

/// `scene` with the rasterizer's stand-ins for its emitters added to its
/// lights ([`Emitters::spot_lights`], `n` of them, lifted off the surface
/// by a ten-thousandth of the scene's size); `None` when it has no
/// emitter.
pub fn with_emitter_lights(scene: &Scene, n: u32) -> Option<Scene> {
    if !has_emitters(scene) {
        return None;
    }
    let mut lit = scene.clone();
    lit.lights.extend(emitter_stand_ins(scene, n));
    Some(lit)
}

/// The stand-in lights [`with_emitter_lights`] adds to `scene` (none
/// when it has no emitter).
pub fn emitter_stand_ins(scene: &Scene, n: u32) -> Vec<super::Light> {
    if !has_emitters(scene) {
        return Vec::new();
    }
    let emitters = Emitters::from_draw(&DrawList::from_scene(scene));
    let b = scene.bounds();
    let lift = 1e-4 * (b.max - b.min).max_element().max(1e-6);
    emitters.spot_lights(n, lift)
}

/// One emitting triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emitter {
    /// A corner.
    pub a: Vec3,
    /// The edge from `a` to the second corner.
    pub e1: Vec3,
    /// The edge from `a` to the third corner.
    pub e2: Vec3,
    /// The unit normal of its front face.
    pub normal: Vec3,
    /// Its area.
    pub area: f32,
    /// Its radiance `L_e` (the material's emissive colour).
    pub radiance: Vec3,
    /// Whether it emits from both sides (a double-sided material).
    pub double_sided: bool,
}

impl Emitter {
    /// The point at `(u, v)` of the unit square, mapped uniformly onto the
    /// triangle (the square's upper half folded onto the lower).
    pub fn point(&self, u: f32, v: f32) -> Vec3 {
        let (u, v) = if u + v > 1.0 {
            (1.0 - u, 1.0 - v)
        } else {
            (u, v)
        };
        self.a + self.e1 * u + self.e2 * v
    }

    /// `cos θ_e`, the cosine of the angle at the emitter towards a point
    /// in direction `to` (unit) from it; 0 behind a one-sided emitter.
    pub fn cos_towards(&self, to: Vec3) -> f32 {
        let c = self.normal.dot(to);
        if self.double_sided {
            c.abs()
        } else {
            c.max(0.0)
        }
    }
}

/// Every emitting mesh triangle of a draw list, with the cumulative areas
/// that pick one in proportion to its area.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Emitters {
    /// The triangles.
    pub triangles: Vec<Emitter>,
    /// `cumulative[i]`: the area of triangles `0..=i`.
    cumulative: Vec<f32>,
}

impl Emitters {
    /// The emitting mesh triangles of `draw` (those whose material
    /// [`emits`](super::Material::emits): a uniform emissive colour, not
    /// black, without an emissive texture). Degenerate triangles are left
    /// out.
    pub fn from_draw(draw: &DrawList) -> Emitters {
        let mut out = Emitters::default();
        let mut total = 0.0;
        for (i, tri) in draw.triangles[..draw.mesh_triangles].iter().enumerate() {
            let m = &draw.materials[draw.triangle_material[i] as usize];
            if !m.emits() {
                continue;
            }
            let [a, b, c] = tri.map(|v| draw.positions[v as usize]);
            let cross = (b - a).cross(c - a);
            let area = 0.5 * cross.length();
            if !(area > 0.0 && area.is_finite()) {
                continue;
            }
            total += area;
            out.triangles.push(Emitter {
                a,
                e1: b - a,
                e2: c - a,
                normal: cross / (2.0 * area),
                area,
                radiance: m.emissive,
                double_sided: m.double_sided,
            });
            out.cumulative.push(total);
        }
        out
    }

    /// Whether there is no emitter.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The emitters' total area.
    pub fn total_area(&self) -> f32 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// The triangle that covers the fraction `u` in [0, 1) of the total
    /// area, in order.
    pub fn pick(&self, u: f32) -> &Emitter {
        let target = u * self.total_area();
        let i = self.cumulative.partition_point(|&c| c <= target);
        &self.triangles[i.min(self.triangles.len() - 1)]
    }

    /// The rasterizer's stand-in for the emitters: `per_emitter` spot
    /// lights on each connected group of emitting triangles of one
    /// radiance (here: on the whole set, stratified by area), each at a
    /// point of a stratified grid of the area, lifted off the surface by
    /// `lift` along its normal, pointing along the normal with a 90° cone
    /// and `cos θ` falloff (a Lambertian emitter), carrying the power of
    /// its share `A/n` of the area: intensity `L_e A / (π n)` with
    /// inverse-square attenuation. The notes' `f_att` is clamped to 1, so
    /// the attenuation is `1/(s d²)` with `s = 10⁶` and the intensity
    /// times `s`: the clamp bites only within a thousandth of a unit.
    pub fn spot_lights(&self, n: u32, lift: f32) -> Vec<Light> {
        const S: f32 = 1e6;
        if self.is_empty() || n == 0 {
            return Vec::new();
        }
        let grid = (n as f32).sqrt().ceil() as u32;
        (0..n)
            .map(|k| {
                // The k-th stratum of the area picks the triangle; a point
                // of a grid in it places the light.
                let u = (k as f32 + 0.5) / n as f32;
                let e = self.pick(u);
                let (gx, gy) = (k % grid, (k / grid) % grid);
                let (pu, pv) = (
                    (gx as f32 + 0.5) / grid as f32,
                    (gy as f32 + 0.5) / grid as f32,
                );
                let p = e.point(pu, pv) + e.normal * lift;
                let power = e.radiance * self.total_area() / (std::f32::consts::PI * n as f32);
                let spot = Light {
                    kind: LightKind::Spot {
                        position: p,
                        direction: e.normal,
                        cone_angle: std::f32::consts::FRAC_PI_2,
                        falloff: 1.0,
                    },
                    color: power * S,
                    attenuation: [0.0, 0.0, S],
                };
                if e.double_sided {
                    Light {
                        kind: LightKind::Point { position: p },
                        ..spot
                    }
                } else {
                    spot
                }
            })
            .collect()
    }
}
