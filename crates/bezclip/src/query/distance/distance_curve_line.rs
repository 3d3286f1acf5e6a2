//! `distance_curve_line`.
