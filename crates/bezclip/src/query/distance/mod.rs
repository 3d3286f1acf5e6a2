//! `distance` kernels.
pub mod distance_curve_curve;
pub mod distance_curve_ellipsoid;
pub mod distance_curve_line;
pub mod distance_curve_metaballs;
pub mod distance_curve_plane;
pub mod distance_curve_point;
pub mod distance_curve_sphere;
