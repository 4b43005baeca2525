//! Intersection tests of the notes (ray–plane, ray–triangle by barycentric
//! coordinates, ray–sphere) plus the watertight ray–triangle test used for
//! meshes and the ray–box slab test used by the acceleration structures.
