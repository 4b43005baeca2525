//! The transforms of the notes, in homogeneous coordinates.
