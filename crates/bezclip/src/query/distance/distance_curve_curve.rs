//! `distance_curve_curve`.
