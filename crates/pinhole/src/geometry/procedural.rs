//! Procedural meshes (cube, sphere, torus, plane, cylinder, cone).
