//! OBJ loader.
