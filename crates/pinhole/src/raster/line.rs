//! Scan conversion of lines: DDA, integer incremental, midpoint.
