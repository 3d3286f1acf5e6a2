//! `extrema` kernels.
pub mod extrema_curve_line;
pub mod extrema_curve_plane;
pub mod extrema_curve_point;
pub mod extrema_surface_plane;
pub mod extrema_surface_point;
