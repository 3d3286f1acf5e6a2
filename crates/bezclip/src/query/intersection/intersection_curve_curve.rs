//! `intersection_curve_curve`.
