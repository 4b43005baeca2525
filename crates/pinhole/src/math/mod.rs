//! Vectors, matrices and the transforms of the notes.
//!
//! Vector and matrix types are glam's; the transforms are ours.

pub mod transform;
