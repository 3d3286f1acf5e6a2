//! `distance_curve_sphere`.
