//! NURBS curves split into rational Bézier pieces by knot insertion.
//! (Being written; see the module's tests.)

use super::{CurvePiece, RationalBezierCurve};
use crate::math::Vec3;

/// The Bézier pieces of a NURBS curve, each mapped back to its knot span.
pub fn nurbs_to_bezier_pieces(degree: usize, knots: &[f64], control_points: &[Vec3], weights: Option<&[f64]>, dim: usize) -> Vec<CurvePiece> {
    let _ = (degree, knots);
    vec![CurvePiece { bezier: RationalBezierCurve::new(control_points, weights, dim), t0: 0.0, t1: 1.0 }]
}

/// Checks that a knot vector fits a degree and a control point count.
pub fn validate_nurbs_curve(degree: usize, knots: &[f64], n_points: usize) -> Result<(), String> {
    if knots.len() != n_points + degree + 1 {
        return Err(format!("knot vector needs {} knots (points + degree + 1), got {}", n_points + degree + 1, knots.len()));
    }
    Ok(())
}
