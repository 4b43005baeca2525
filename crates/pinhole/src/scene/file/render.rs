//! The scene file's `[render]` table, returned as data: the image size
//! (a frame parameter) and every other key with its value
//! and its place in the file. The settings table (`render::settings`)
//! checks and applies the entries; the scene layer names no renderer
//! setting.
//!
//! Produced from the parsed file by the builder; consumed by the front
//! ends through `render::settings::file_settings`, which take the entries
//! as defaults their own options override.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::Ctx;
use crate::error::Result;

/// The `[render]` table: the image size, and the other keys for the
/// settings table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderTable {
    /// Image width and height in pixels (`size`), unchecked against the
    /// frame's limits (`render::settings::file_settings` checks them).
    pub size: Option<(u32, u32)>,
    /// The 1-based line and column of the size's value.
    pub size_at: (usize, usize),
    /// The file the table is in, as its errors name it.
    pub file: std::path::PathBuf,
    /// Every other key, in key order, unchecked.
    pub entries: Vec<RenderEntry>,
}

impl RenderTable {
    /// The entry of `key`, if the file gives it.
    pub fn get(&self, key: &str) -> Option<&RawValue> {
        self.entries.iter().find(|e| e.key == key).map(|e| &e.value)
    }
}

/// One key of `[render]` other than `size`.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderEntry {
    /// The key.
    pub key: String,
    /// Its value.
    pub value: RawValue,
    /// The 1-based line and column of the key.
    pub key_at: (usize, usize),
    /// The 1-based line and column of the value.
    pub value_at: (usize, usize),
}

/// A TOML value as a setting takes it.
#[derive(Clone, Debug, PartialEq)]
pub enum RawValue {
    /// A string.
    Text(String),
    /// A boolean.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A float.
    Real(f64),
    /// An array of numbers.
    List(Vec<f64>),
    /// Anything else (a table, a date, a mixed array): its TOML type name.
    Other(&'static str),
}

impl From<&toml::Value> for RawValue {
    fn from(v: &toml::Value) -> RawValue {
        match v {
            toml::Value::String(s) => RawValue::Text(s.clone()),
            toml::Value::Boolean(b) => RawValue::Bool(*b),
            toml::Value::Integer(i) => RawValue::Int(*i),
            toml::Value::Float(x) => RawValue::Real(*x),
            toml::Value::Array(a) => a
                .iter()
                .map(|x| match x {
                    toml::Value::Integer(i) => Some(*i as f64),
                    toml::Value::Float(f) => Some(*f),
                    _ => None,
                })
                .collect::<Option<Vec<f64>>>()
                .map_or(RawValue::Other("array"), RawValue::List),
            other => RawValue::Other(other.type_str()),
        }
    }
}

/// The `[render]` table as TOML gives it.
pub(super) type RawRender = BTreeMap<Spanned<String>, Spanned<toml::Value>>;

/// An image size: `"WIDTHxHEIGHT"` or `[width, height]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Size(pub(super) u32, pub(super) u32);

impl<'de> Deserialize<'de> for Size {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Size;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a size \"WIDTHxHEIGHT\" or [width, height]")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<Size, E> {
                let bad = || E::custom(format!("size '{s}' is not WIDTHxHEIGHT, e.g. 1280x720"));
                let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
                let w = w.trim().parse().map_err(|_| bad())?;
                let h = h.trim().parse().map_err(|_| bad())?;
                Ok(Size(w, h))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Size, A::Error> {
                let w = seq
                    .next_element::<u32>()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let h = seq
                    .next_element::<u32>()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(Size(w, h))
            }
        }
        d.deserialize_any(V)
    }
}

/// The table's entries with their places.
pub(super) fn render_table(ctx: &Ctx, r: &RawRender) -> Result<RenderTable> {
    let mut table = RenderTable {
        file: ctx.file.to_path_buf(),
        ..RenderTable::default()
    };
    for (key, value) in r {
        if key.get_ref() == "size" {
            let Size(w, h) = Size::deserialize(value.get_ref().clone())
                .map_err(|e| ctx.err(value.span(), e.message().to_string()))?;
            table.size = Some((w, h));
            table.size_at = super::line_column(ctx.text, value.span().start);
            continue;
        }
        table.entries.push(RenderEntry {
            key: key.get_ref().clone(),
            value: RawValue::from(value.get_ref()),
            key_at: super::line_column(ctx.text, key.span().start),
            value_at: super::line_column(ctx.text, value.span().start),
        });
    }
    Ok(table)
}
