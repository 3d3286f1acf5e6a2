//! `intersection_curve_ellipsoid`.
