//! `intersection_curve_plane`.
