//! Packets of coherent rays (placeholder).
