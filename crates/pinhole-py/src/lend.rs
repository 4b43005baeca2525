//! Frame arrays lent to numpy and taken back when numpy frees them.
//!
//! A render hands its buffers to numpy without a copy. Were numpy to own
//! them, every frame would allocate its arrays anew, and the fresh pages'
//! first touch (page faults, about 10 ms for a 1080p frame's outputs)
//! would cost more than some of the rendering. Instead each array's base
//! object is a [`Lent`] holding the Rust buffer: when the array (and every
//! view of it) is gone, the buffer goes back to the renderer's [`Pool`],
//! and the next render of that size writes into it (the renderers write
//! every pixel, so nothing is cleared). A user who keeps every frame gets
//! new buffers each time, exactly as before.

use std::sync::{Arc, Mutex, Weak};

use glam::Vec3;
use numpy::ndarray::{ArrayView, Dimension, IntoDimension};
use numpy::{Element, PyArray};
use pyo3::prelude::*;

use pinhole::frame::{AuxBuffers, FrameBuffer};

/// A buffer of one of the element types the outputs use.
pub(crate) enum Buf {
    /// Depth, and colour, normals and albedo as flat floats.
    F32(Vec<f32>),
    /// Instance and triangle ids.
    I32(Vec<i32>),
    /// sRGB bytes.
    U8(Vec<u8>),
}

impl Buf {
    fn len(&self) -> usize {
        match self {
            Buf::F32(v) => v.len(),
            Buf::I32(v) => v.len(),
            Buf::U8(v) => v.len(),
        }
    }
}

/// Buffers given back by numpy, for the next renders. Bounded: beyond
/// [`Pool::MAX`] buffers the oldest are freed.
#[derive(Default)]
pub(crate) struct Pool {
    bufs: Mutex<Vec<Buf>>,
}

impl Pool {
    /// At most this many buffers are kept (two frames of every output).
    const MAX: usize = 12;

    fn put(&self, b: Buf) {
        if let Ok(mut bufs) = self.bufs.lock() {
            if bufs.len() == Self::MAX {
                bufs.remove(0);
            }
            bufs.push(b);
        }
    }

    /// The first kept buffer `pick` accepts, taken out.
    fn take<T>(&self, pick: impl Fn(&mut Buf) -> Option<Vec<T>>) -> Vec<T> {
        let Ok(mut bufs) = self.bufs.lock() else {
            return Vec::new();
        };
        for i in 0..bufs.len() {
            if let Some(v) = pick(&mut bufs[i]) {
                bufs.remove(i);
                return v;
            }
        }
        Vec::new()
    }

    fn take_f32(&self, len: usize) -> Vec<f32> {
        self.take(|b| match b {
            Buf::F32(v) if v.len() == len => Some(std::mem::take(v)),
            _ => None,
        })
    }

    fn take_i32(&self, len: usize) -> Vec<i32> {
        self.take(|b| match b {
            Buf::I32(v) if v.len() == len => Some(std::mem::take(v)),
            _ => None,
        })
    }

    /// An sRGB byte buffer of `len` bytes if one is kept, else empty.
    pub(crate) fn take_u8(&self, len: usize) -> Vec<u8> {
        self.take(|b| match b {
            Buf::U8(v) if v.len() == len => Some(std::mem::take(v)),
            _ => None,
        })
    }

    /// Whether any buffer is kept.
    pub(crate) fn is_empty(&self) -> bool {
        self.bufs.lock().map_or(true, |b| b.is_empty())
    }

    /// The kept buffers of a `width`×`height` frame for the arrays a
    /// render hands to numpy (`handed` says which, by output name; the
    /// others stay in the renderer's spare frame), as a frame buffer and
    /// auxiliary buffers whose other arrays are empty (for
    /// [`pinhole::render::SceneCache::give_back`]).
    pub(crate) fn frame(
        &self,
        width: u32,
        height: u32,
        handed: impl Fn(&str) -> bool,
    ) -> (FrameBuffer, AuxBuffers) {
        let n = width as usize * height as usize;
        let f32s = |name: &str, len: usize| match handed(name) {
            true => self.take_f32(len),
            false => Vec::new(),
        };
        let i32s = |name: &str| match handed(name) {
            true => self.take_i32(n),
            false => Vec::new(),
        };
        let fb = FrameBuffer {
            width,
            height,
            color: unflat_vec3(f32s("linear color", 3 * n)),
            depth: f32s("depth", n),
        };
        let aux = AuxBuffers {
            width,
            height,
            instance_id: i32s("instance_id"),
            triangle_id: i32s("triangle_id"),
            normal: unflat_vec3(f32s("normal", 3 * n)),
            albedo: unflat_vec3(f32s("albedo", 3 * n)),
        };
        (fb, aux)
    }
}

/// The base object of a lent array: holds its buffer, and gives it back
/// to the pool (if the renderer still exists) when numpy frees it.
#[pyclass(module = "pinhole._pinhole", name = "_Lent")]
pub(crate) struct Lent {
    buf: Option<Buf>,
    pool: Weak<Pool>,
}

impl Drop for Lent {
    fn drop(&mut self) {
        if let (Some(b), Some(pool)) = (self.buf.take(), self.pool.upgrade()) {
            if b.len() > 0 {
                pool.put(b);
            }
        }
    }
}

/// `v` as a numpy array of `shape` (its elements in row-major order)
/// whose memory returns to `pool` when numpy frees it.
pub(crate) fn lend<'py, T: Element, D: Dimension>(
    py: Python<'py>,
    v: Vec<T>,
    shape: impl IntoDimension<Dim = D>,
    pool: &Arc<Pool>,
    wrap: fn(Vec<T>) -> Buf,
) -> PyResult<Bound<'py, PyArray<T, D>>> {
    let shape = shape.into_dimension();
    assert_eq!(shape.size(), v.len(), "the shape covers the buffer");
    let ptr = v.as_ptr();
    let lent = Bound::new(
        py,
        Lent {
            buf: Some(wrap(v)),
            pool: Arc::downgrade(pool),
        },
    )?;
    // SAFETY: `ptr` is the start of the buffer `lent` now owns: `len`
    // initialised elements, contiguous, row-major for `shape` (asserted),
    // and it neither moves (a `Vec`'s heap block stays put when the `Vec`
    // is moved) nor is freed before `lent` is, which the array keeps alive
    // as its base object.
    Ok(unsafe {
        let view = ArrayView::from_shape_ptr(shape, ptr);
        PyArray::borrow_from_array(&view, lent.into_any())
    })
}

// glam's `Vec3` is `#[repr(C)] { x, y, z: f32 }`: 12 bytes, aligned as f32.
const _: () = assert!(std::mem::size_of::<Vec3>() == 12 && std::mem::align_of::<Vec3>() == 4);

/// `n` vectors as `3n` floats in the same allocation (handed to numpy
/// without a copy).
pub(crate) fn flat_vec3(v: Vec<Vec3>) -> Vec<f32> {
    let mut v = std::mem::ManuallyDrop::new(v);
    let (ptr, len, cap) = (v.as_mut_ptr(), v.len(), v.capacity());
    // SAFETY: a `Vec3` is three `f32`s with no padding and the alignment of
    // one (asserted above), so `len` vectors are `3·len` floats laid out
    // alike, and the allocation (`12·cap` bytes, aligned 4) is that of
    // `3·cap` floats, which the new `Vec` frees with the same layout. The
    // old `Vec` is not dropped.
    unsafe { Vec::from_raw_parts(ptr.cast::<f32>(), len * 3, cap * 3) }
}

/// The inverse of [`flat_vec3`]: `3n` floats as `n` vectors in the same
/// allocation (a buffer whose capacity is not a multiple of three, which
/// `flat_vec3` never makes, is dropped and an empty one returned).
fn unflat_vec3(v: Vec<f32>) -> Vec<Vec3> {
    if !v.len().is_multiple_of(3) || !v.capacity().is_multiple_of(3) {
        return Vec::new();
    }
    let mut v = std::mem::ManuallyDrop::new(v);
    let (ptr, len, cap) = (v.as_mut_ptr(), v.len(), v.capacity());
    // SAFETY: as in `flat_vec3`, read backwards: `3·cap` floats aligned 4
    // are the allocation of `cap` vectors, and every group of three
    // initialised floats is an initialised `Vec3`.
    unsafe { Vec::from_raw_parts(ptr.cast::<Vec3>(), len / 3, cap / 3) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_back_keep_the_allocation() {
        let v = vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)];
        let p = v.as_ptr() as usize;
        let f = flat_vec3(v);
        assert_eq!(f, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let back = unflat_vec3(f);
        assert_eq!(back.as_ptr() as usize, p);
        assert_eq!(back, [Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)]);
    }

    #[test]
    fn the_pool_gives_buffers_of_the_asked_length_once() {
        let pool = Pool::default();
        pool.put(Buf::F32(vec![0.5; 12]));
        pool.put(Buf::I32(vec![7; 4]));
        assert!(pool.take_f32(4).is_empty());
        // Only the arrays handed to numpy are taken.
        let (fb, aux) = pool.frame(2, 2, |name| name == "depth");
        assert!(fb.color.is_empty() && fb.depth.is_empty() && aux.instance_id.is_empty());
        let (fb, aux) = pool.frame(2, 2, |_| true);
        assert_eq!(fb.color.len(), 4);
        assert!(fb.depth.is_empty());
        assert_eq!(aux.instance_id, [7; 4]);
        assert!(aux.triangle_id.is_empty() && aux.normal.is_empty());
        assert!(pool.is_empty());
        for i in 0..Pool::MAX + 3 {
            pool.put(Buf::U8(vec![i as u8; 1]));
        }
        assert_eq!(pool.take_u8(1), [3]);
    }
}
