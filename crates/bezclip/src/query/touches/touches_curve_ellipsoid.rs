//! The quick test for a curve and a solid ellipsoid (an ellipse in 2D), and
//! the affine map that turns an ellipsoid into the unit ball.
//!
//! # The map (section 4 of the paper)
//!
//! With center c, orthonormal axis rows a_i and semi-axes r_i, the affine map
//!
//! ```text
//! x ↦ x',  x'_i = ((x - c) · a_i) / r_i
//! ```
//!
//! takes the ellipsoid Σ_i ((x - c)·a_i / r_i)² <= 1 onto the unit ball. An
//! affine map acts on a rational Bézier curve through its homogeneous
//! control points: with Y_c = X_c - c_c W (the numerators of P - c),
//!
//! ```text
//! X'_i = Σ_c a_{i,c} Y_c / r_i,   W' = W,
//! ```
//!
//! so the mapped curve X'/W is *exactly* the image of the curve, at the same
//! parameter (the weights are unchanged). Every sphere kernel then runs on
//! the mapped curve against the unit ball: the test function is
//! e'(t) = |P'(t)|² - 1 = N'(t)/W(t)² with N' = Σ_i X'_i² - W² (degree 2n),
//! the paper's "multiply the weights by the axis ratios".
//!
//! # Tolerances
//!
//! A model-space length δ becomes between δ / r_max and δ / r_min in the unit
//! frame. Conversely a unit-frame gap δ' is a model gap of at most
//! δ'·r_max. Hence:
//! - a *value* tolerance (what counts as touching) is tol / r_max in the
//!   unit frame: a touching within it is within tol in model units;
//! - `touches` grows the unit ball by tol / r_min, so it never says false
//!   where the curve comes within tol of the ellipsoid (it may say true
//!   more often, as a quick test may).

use crate::bernstein::Bernstein;
use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::touches::touches_curve_sphere::touches_curve_sphere;
use crate::query::{QueryOptions, TouchesResult};
use crate::shape::{Ellipsoid, Sphere};

/// The unit ball of the ellipsoid frame (center 0, radius 1).
pub(crate) const UNIT_BALL: Sphere = Sphere { center: [0.0, 0.0, 0.0], radius: 1.0 };

/// The largest semi-axis among the `dim` used ones.
pub(crate) fn max_radius(e: &Ellipsoid) -> f64 {
    e.radii[..e.dim].iter().fold(0.0f64, |m, &r| m.max(r))
}

/// The smallest semi-axis among the `dim` used ones.
pub(crate) fn min_radius(e: &Ellipsoid) -> f64 {
    e.radii[..e.dim].iter().fold(f64::INFINITY, |m, &r| m.min(r))
}

/// Coordinates of x in the ellipsoid frame before scaling: y_i = (x - c)·a_i.
pub(crate) fn frame_coords(e: &Ellipsoid, x: &Vec3) -> Vec3 {
    let d = math::sub(x, &e.center);
    let mut y = [0.0; 3];
    for i in 0..e.dim {
        y[i] = math::dot(&d, &e.axes[i]);
    }
    y
}

/// The point c + Σ_i y_i a_i of frame coordinates y.
pub(crate) fn from_frame(e: &Ellipsoid, y: &Vec3) -> Vec3 {
    let mut x = e.center;
    for i in 0..e.dim {
        x = math::add_scaled(&x, &e.axes[i], y[i]);
    }
    x
}

/// Σ_i (y_i / r_i)² - 1 at model point x: negative inside, zero on the
/// boundary (the implicit function of the solid).
pub(crate) fn implicit(e: &Ellipsoid, x: &Vec3) -> f64 {
    let y = frame_coords(e, x);
    (0..e.dim).map(|i| (y[i] / e.radii[i]).powi(2)).sum::<f64>() - 1.0
}

/// One Bézier piece mapped exactly into the frame where `e` is the unit
/// ball: X'_i = Σ_c a_{i,c} (X_c - c_c W) / r_i, W unchanged.
pub(crate) fn map_piece_to_unit_frame(piece: &RationalBezierCurve, e: &Ellipsoid) -> RationalBezierCurve {
    let y = piece.offset_numerators(&e.center);
    let d = piece.dim();
    let zero = Bernstein::constant(0.0, y[0].degree());
    let mut mapped = [zero.clone(), zero.clone(), zero];
    for i in 0..d {
        let mut acc = y[0].scale(e.axes[i][0] / e.radii[i]);
        for c in 1..d {
            acc = acc.add_scaled(&y[c], e.axes[i][c] / e.radii[i]);
        }
        mapped[i] = acc;
    }
    RationalBezierCurve::from_homogeneous(mapped, piece.weight().clone(), d)
}

/// The whole curve mapped into the unit-ball frame of `e` (same pieces,
/// same parameters).
pub(crate) fn map_curve_to_unit_frame(curve: &Curve, e: &Ellipsoid) -> Curve {
    Curve {
        pieces: curve.pieces.iter().map(|p| CurvePiece { bezier: map_piece_to_unit_frame(&p.bezier, e), t0: p.t0, t1: p.t1 }).collect(),
    }
}

/// Half extents of the ellipsoid's axis-aligned bounding box:
/// h_j = sqrt(Σ_i (r_i a_{i,j})²).
fn aabb_half_extents(e: &Ellipsoid) -> Vec3 {
    let mut h = [0.0; 3];
    for j in 0..e.dim {
        h[j] = (0..e.dim).map(|i| (e.radii[i] * e.axes[i][j]).powi(2)).sum::<f64>().sqrt();
    }
    h
}

/// `touches`: false proves that no point of the curve comes within the
/// tolerance of the solid ellipsoid.
///
/// Three proofs, any of which says false for a piece: the control box misses
/// the ellipsoid's bounding box grown by tol (model space); the mapped
/// control box misses the unit ball grown by tol / r_min; every coefficient
/// of the mapped sphere test N' (grown likewise) is positive.
pub fn touches_curve_ellipsoid(curve: &Curve, ellipsoid: &Ellipsoid, opts: &QueryOptions) -> TouchesResult {
    let h = aabb_half_extents(ellipsoid);
    let tol = opts.tolerance;
    let unit_opts = QueryOptions::with_tolerance(tol / min_radius(ellipsoid));
    let maybe = curve.pieces.iter().any(|p| {
        let (lo, hi) = p.bezier.control_box();
        let box_hit = (0..ellipsoid.dim).all(|j| lo[j] <= ellipsoid.center[j] + h[j] + tol && hi[j] >= ellipsoid.center[j] - h[j] - tol);
        if !box_hit {
            return false;
        }
        let mapped = Curve::from_bezier(map_piece_to_unit_frame(&p.bezier, ellipsoid));
        touches_curve_sphere(&mapped, &UNIT_BALL, &unit_opts).maybe
    });
    TouchesResult { maybe }
}
