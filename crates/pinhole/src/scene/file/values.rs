//! The scene file's value types that check themselves while they are
//! deserialized, so their errors carry the value's span: finite numbers
//! ([`Num`]), points and vectors ([`V3`]), colour or factor triples
//! ([`Triple`]); and [`in_range`], the range check done after parsing.
//!
//! Read by the schema (`schema.rs`, `transform.rs`, `render.rs`) and the
//! builder.

use std::fmt;

use glam::Vec3;
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::Ctx;
use crate::error::{parse_named, Named, Result};

/// A finite number (TOML integer or float).
#[derive(Clone, Copy, Debug)]
pub(super) struct Num(pub(super) f32);

pub(super) fn finite<E: de::Error>(x: f64) -> std::result::Result<f32, E> {
    let y = x as f32;
    if y.is_finite() {
        Ok(y)
    } else if x.is_finite() {
        Err(E::custom(format!(
            "the number {x:e} is too large (at most {:e})",
            f32::MAX
        )))
    } else {
        Err(E::custom(format!("the number {x} is not finite")))
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        finite(f64::deserialize(d)?).map(Num)
    }
}

/// Three finite numbers `[x, y, z]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct V3(pub(super) Vec3);

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let [x, y, z] = <[Num; 3]>::deserialize(d)?;
        Ok(V3(Vec3::new(x.0, y.0, z.0)))
    }
}

/// A colour or factor triple: one number (the same in all three channels)
/// or `[r, g, b]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Triple(pub(super) Vec3);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Triple;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an array of three numbers")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> std::result::Result<Triple, E> {
                Ok(Triple(Vec3::splat(finite(x)?)))
            }
            fn visit_i64<E: de::Error>(self, x: i64) -> std::result::Result<Triple, E> {
                self.visit_f64(x as f64)
            }
            fn visit_u64<E: de::Error>(self, x: u64) -> std::result::Result<Triple, E> {
                self.visit_f64(x as f64)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Triple, A::Error> {
                let mut v = [0.0; 3];
                for (i, c) in v.iter_mut().enumerate() {
                    *c = seq
                        .next_element::<Num>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?
                        .0;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Triple(Vec3::from_array(v)))
            }
        }
        d.deserialize_any(V)
    }
}

pub(super) fn in_range(ctx: &Ctx, v: &Spanned<Num>, what: &str, lo: f32, hi: f32) -> Result<f32> {
    let x = v.get_ref().0;
    if x < lo || x > hi {
        let range = if hi == f32::MAX {
            format!("at least {lo}")
        } else {
            format!("in [{lo}, {hi}]")
        };
        return Err(ctx.err(v.span(), format!("{what} must be {range} (got {x})")));
    }
    Ok(x)
}

/// A word of a [`Named`] enum (a projection, a texture filter or wrap),
/// read from a TOML string: the words are the enum's own, and an unknown
/// one is refused with its list ("unknown projection 'x' (expected …)").
#[derive(Clone, Copy, Debug)]
pub(super) struct Word<T>(pub(super) T);

impl<'de, T: Named> Deserialize<'de> for Word<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        parse_named(&s).map(Word).map_err(de::Error::custom)
    }
}
