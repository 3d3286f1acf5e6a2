//! `distance_curve_metaballs`.
