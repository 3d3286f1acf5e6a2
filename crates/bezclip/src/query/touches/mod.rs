//! `touches` kernels.
pub mod touches_curve_ellipsoid;
pub mod touches_curve_metaballs;
pub mod touches_curve_sphere;
pub mod touches_surface_mesh;
pub mod touches_surface_sphere;
pub mod touches_surface_surface;
