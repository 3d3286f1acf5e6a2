//! `intersection_curve_line`.
