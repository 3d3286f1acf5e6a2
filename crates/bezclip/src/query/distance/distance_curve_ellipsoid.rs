//! `distance_curve_ellipsoid`.
