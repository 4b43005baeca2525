//! Viewing and projection: look-at views, projections, viewport.
