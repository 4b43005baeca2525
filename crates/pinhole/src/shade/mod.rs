//! Shading: the illumination equation shared by both renderers.
