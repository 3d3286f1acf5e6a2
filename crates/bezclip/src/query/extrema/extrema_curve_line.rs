//! `extrema_curve_line`.
