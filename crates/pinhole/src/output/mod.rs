//! Image and array writers.
