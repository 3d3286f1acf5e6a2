//! `intersection` kernels.
pub mod intersection_curve_curve;
pub mod intersection_curve_ellipsoid;
pub mod intersection_curve_line;
pub mod intersection_curve_metaballs;
pub mod intersection_curve_plane;
pub mod intersection_curve_sphere;
pub mod intersection_surface_sphere;
