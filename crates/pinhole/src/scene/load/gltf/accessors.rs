//! Bounds-checked reads of glTF accessors: buffer views, float
//! attributes (normalised integers, sparse substitutions), index lists,
//! every byte checked against the bytes present, so no file can make the
//! loader read out of bounds or panic.
//!
//! Reads the buffers `document.rs` loaded; consumed by the mesh builder
//! (`mesh.rs`) and the node walk.

use gltf::accessor::{DataType, Dimensions};

use super::Loader;
use crate::error::{Error, Result};

impl Loader {
    /// The bytes of a buffer view, bounds-checked.
    pub(super) fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8]> {
        let data = &self.buffers[view.buffer().index()];
        view.offset()
            .checked_add(view.length())
            .and_then(|end| data.get(view.offset()..end))
            .ok_or_else(|| {
                self.parse(format!(
                    "buffer view {}: bytes {}..+{} lie outside buffer {} ({} bytes)",
                    view.index(),
                    view.offset(),
                    view.length(),
                    view.buffer().index(),
                    data.len()
                ))
            })
    }

    /// An accessor without a buffer view (zeros, or sparse values only)
    /// may not have more elements than [`MAX_VERTICES`](crate::scene::load::MAX_VERTICES).
    fn check_viewless(&self, what: &str, count: usize) -> Result<()> {
        if count > crate::scene::load::MAX_VERTICES {
            return Err(Error::Limits(format!(
                "{}: {what}: {count} elements without a buffer view exceed the limit of {}",
                self.path.display(),
                crate::scene::load::MAX_VERTICES
            )));
        }
        Ok(())
    }

    /// Reads an accessor as `count × width` floats (integer components
    /// normalised where the accessor says so), every byte bounds-checked,
    /// sparse substitutions applied.
    pub(super) fn read_floats(&self, acc: &gltf::Accessor, width: usize) -> Result<Vec<f32>> {
        let what = format!("accessor {}", acc.index());
        let dims = acc.dimensions().multiplicity();
        if !matches!(
            acc.dimensions(),
            Dimensions::Scalar | Dimensions::Vec2 | Dimensions::Vec3 | Dimensions::Vec4
        ) || dims < width
        {
            return Err(self.parse(format!(
                "{what}: type {:?}, expected at least {width} components",
                acc.dimensions()
            )));
        }
        let count = acc.count();
        // The count is checked against its buffer view (or, without one,
        // the vertex limit) before the output is allocated.
        let elements = match acc.view() {
            Some(view) => Some(self.elements(acc, &view, count)?),
            None => {
                self.check_viewless(&what, count)?;
                None
            }
        };
        let mut out = vec![
            0.0f32;
            count.checked_mul(width).ok_or_else(
                || self.parse(format!("{what}: count {count} too large"))
            )?
        ];
        if let Some(elements) = elements {
            let size = acc.data_type().size();
            let normalized = acc.normalized();
            for i in 0..count {
                let base = elements.start + i * elements.stride;
                for c in 0..width {
                    out[i * width + c] =
                        component(elements.bytes, base + c * size, acc.data_type(), normalized);
                }
            }
        }
        if let Some(sparse) = acc.sparse() {
            let indices = self.sparse_indices(&what, &sparse, count)?;
            let values = sparse.values();
            let view = values.view();
            let bytes = self.view_bytes(&view)?;
            let size = acc.data_type().size();
            let elem = size * dims;
            let need = values
                .offset()
                .saturating_add(indices.len().saturating_mul(elem));
            if need > bytes.len() {
                return Err(self.parse(format!(
                    "{what}: sparse values need {need} bytes, buffer view {} has {}",
                    view.index(),
                    bytes.len()
                )));
            }
            for (k, &i) in indices.iter().enumerate() {
                for c in 0..width {
                    out[i * width + c] = component(
                        bytes,
                        values.offset() + k * elem + c * size,
                        acc.data_type(),
                        acc.normalized(),
                    );
                }
            }
        }
        Ok(out)
    }

    /// The indices of primitive `prim` of `n` vertices, each checked to
    /// name one of them; without an index accessor, `0..n`.
    pub(super) fn primitive_indices(
        &self,
        prim: &gltf::Primitive,
        n: usize,
        what: &str,
    ) -> Result<Vec<u32>> {
        match prim.indices() {
            Some(a) => {
                let ix = self.read_indices(&a)?;
                if let Some(&bad) = ix.iter().find(|&&i| i as usize >= n) {
                    return Err(self.parse(format!(
                        "{what}: index {bad} out of range: the primitive has {n} vertices"
                    )));
                }
                Ok(ix)
            }
            None => {
                let n32 = u32::try_from(n).map_err(|_| {
                    Error::Limits(format!("{}: {what}: {n} vertices", self.path.display()))
                })?;
                Ok((0..n32).collect())
            }
        }
    }

    /// Reads an accessor of unsigned integers (indices).
    pub(super) fn read_indices(&self, acc: &gltf::Accessor) -> Result<Vec<u32>> {
        let what = format!("accessor {}", acc.index());
        if acc.dimensions() != Dimensions::Scalar
            || !matches!(
                acc.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            )
        {
            return Err(self.parse(format!(
                "{what}: indices must be unsigned scalars, not {:?} {:?}",
                acc.data_type(),
                acc.dimensions()
            )));
        }
        let count = acc.count();
        let elements = match acc.view() {
            Some(view) => Some(self.elements(acc, &view, count)?),
            None => {
                self.check_viewless(&what, count)?;
                None
            }
        };
        let mut out = vec![0u32; count];
        if let Some(el) = elements {
            for (i, o) in out.iter_mut().enumerate() {
                *o = uint(el.bytes, el.start + i * el.stride, acc.data_type());
            }
        }
        if let Some(sparse) = acc.sparse() {
            let indices = self.sparse_indices(&what, &sparse, count)?;
            let values = sparse.values();
            let bytes = self.view_bytes(&values.view())?;
            let size = acc.data_type().size();
            if values.offset() + indices.len() * size > bytes.len() {
                return Err(self.parse(format!("{what}: sparse values outside their view")));
            }
            for (k, &i) in indices.iter().enumerate() {
                out[i] = uint(bytes, values.offset() + k * size, acc.data_type());
            }
        }
        Ok(out)
    }

    pub(super) fn sparse_indices(
        &self,
        what: &str,
        sparse: &gltf::accessor::sparse::Sparse,
        count: usize,
    ) -> Result<Vec<usize>> {
        use gltf::accessor::sparse::IndexType;
        let idx = sparse.indices();
        let bytes = self.view_bytes(&idx.view())?;
        let (ty, size) = match idx.index_type() {
            IndexType::U8 => (DataType::U8, 1),
            IndexType::U16 => (DataType::U16, 2),
            IndexType::U32 => (DataType::U32, 4),
        };
        let n = sparse.count();
        if n > count
            || idx
                .offset()
                .checked_add(n.saturating_mul(size))
                .is_none_or(|end| end > bytes.len())
        {
            return Err(self.parse(format!(
                "{what}: {n} sparse indices do not fit their buffer view or exceed the count {count}"
            )));
        }
        (0..n)
            .map(|k| {
                let i = uint(bytes, idx.offset() + k * size, ty) as usize;
                if i < count {
                    Ok(i)
                } else {
                    Err(self.parse(format!(
                        "{what}: sparse index {i} out of range (count {count})"
                    )))
                }
            })
            .collect()
    }

    /// Checks that `count` elements of `acc` lie inside `view` and returns
    /// where they are.
    pub(super) fn elements<'b>(
        &'b self,
        acc: &gltf::Accessor,
        view: &gltf::buffer::View,
        count: usize,
    ) -> Result<Elements<'b>> {
        let bytes = self.view_bytes(view)?;
        let size = acc.size();
        let stride = view.stride().unwrap_or(size);
        if stride < size {
            return Err(self.parse(format!(
                "buffer view {}: byteStride {stride} is smaller than accessor {}'s element of {size} bytes",
                view.index(),
                acc.index()
            )));
        }
        if count > 0 {
            let end = (count as u64 - 1)
                .checked_mul(stride as u64)
                .and_then(|x| x.checked_add(size as u64))
                .and_then(|x| x.checked_add(acc.offset() as u64));
            if end.is_none_or(|e| e > bytes.len() as u64) {
                return Err(self.parse(format!(
                    "accessor {}: {count} elements of {size} bytes (stride {stride}) from byte {} overrun buffer view {} of {} bytes",
                    acc.index(),
                    acc.offset(),
                    view.index(),
                    bytes.len()
                )));
            }
        }
        Ok(Elements {
            bytes,
            start: acc.offset(),
            stride,
        })
    }
}

/// Where an accessor's elements are: bytes of its view, the first
/// element's offset and the stride.
pub(super) struct Elements<'b> {
    bytes: &'b [u8],
    start: usize,
    stride: usize,
}

/// One component as a float; the caller has bounds-checked `at`.
pub(super) fn component(bytes: &[u8], at: usize, ty: DataType, normalized: bool) -> f32 {
    let b = &bytes[at..];
    match ty {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::I8 => {
            let v = b[0] as i8 as f32;
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = b[0] as f32;
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

/// One unsigned integer; the caller has bounds-checked `at`.
pub(super) fn uint(bytes: &[u8], at: usize, ty: DataType) -> u32 {
    let b = &bytes[at..];
    match ty {
        DataType::U8 => b[0] as u32,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}
