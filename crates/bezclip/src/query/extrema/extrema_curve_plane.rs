//! `extrema_curve_plane`.
