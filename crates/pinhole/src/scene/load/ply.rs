//! PLY loader.
