//! `extrema_curve_point`.
