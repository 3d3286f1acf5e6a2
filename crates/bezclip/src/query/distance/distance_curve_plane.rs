//! `distance_curve_plane`.
