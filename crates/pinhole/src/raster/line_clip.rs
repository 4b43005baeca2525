//! Line clipping.
