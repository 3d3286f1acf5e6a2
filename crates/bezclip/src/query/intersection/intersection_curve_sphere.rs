//! `intersection_curve_sphere`.
