//! STL loader.
