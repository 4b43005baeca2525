//! Colour: linear RGB inside, sRGB out.
