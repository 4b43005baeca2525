//! Vectors, matrices and the transforms of the notes, and the runtime
//! instruction-set dispatch ([`isa`]) the vector loops share.
//!
//! Vector and matrix types are glam's; the transforms are ours.

pub mod isa;
pub mod transform;
