//! The draw list: a scene flattened into world-space arrays.
