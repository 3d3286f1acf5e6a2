//! `distance_curve_point`.
