//! `touches_curve_metaballs`.
