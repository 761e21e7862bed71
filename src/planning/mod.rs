//! Planning support: position probability map, tangent intermediate goals, Bezier smoothing.
pub mod bezier;
pub mod ppm;
pub mod tangent;
