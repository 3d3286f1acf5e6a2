//! `touches_curve_sphere`.
