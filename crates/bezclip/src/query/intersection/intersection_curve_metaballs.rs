//! `intersection_curve_metaballs`.
