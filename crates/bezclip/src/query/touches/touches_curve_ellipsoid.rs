//! `touches_curve_ellipsoid`.
