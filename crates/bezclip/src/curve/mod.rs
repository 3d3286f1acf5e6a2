//! Curves: rational Bézier curves and piecewise curves (NURBS split into
//! Bézier pieces by knot insertion).
//!
//! Every query works on a [`Curve`]: a list of [`CurvePiece`]s, each a
//! rational Bézier curve on \[0, 1\] with the map s ↦ t0 + s·(t1 - t0) back
//! to the caller's parameter (the knot range for a NURBS curve).

pub mod bezier;
pub mod nurbs;

pub use bezier::RationalBezierCurve;

use crate::math::Vec3;

/// One Bézier piece of a curve, and where it sits in the curve's parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvePiece {
    /// The piece, parametrized on \[0, 1\].
    pub bezier: RationalBezierCurve,
    /// Curve parameter at local s = 0.
    pub t0: f64,
    /// Curve parameter at local s = 1.
    pub t1: f64,
}

impl CurvePiece {
    /// Curve parameter of local s.
    pub fn to_curve_param(&self, s: f64) -> f64 {
        if s >= 1.0 {
            self.t1
        } else {
            self.t0 + s * (self.t1 - self.t0)
        }
    }
}

/// A curve made of rational Bézier pieces joined end to end.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The pieces in parameter order.
    pub pieces: Vec<CurvePiece>,
}

impl Curve {
    /// A single rational Bézier curve on \[0, 1\].
    pub fn from_bezier(bezier: RationalBezierCurve) -> Self {
        Self { pieces: vec![CurvePiece { bezier, t0: 0.0, t1: 1.0 }] }
    }

    /// A NURBS curve (input trusted: validated by
    /// [`nurbs::validate_nurbs_curve`]).
    pub fn from_nurbs(degree: usize, knots: &[f64], control_points: &[Vec3], weights: Option<&[f64]>, dim: usize) -> Self {
        Self { pieces: nurbs::nurbs_to_bezier_pieces(degree, knots, control_points, weights, dim) }
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        self.pieces[0].bezier.dim()
    }

    /// The parameter range \[t_start, t_end\].
    pub fn domain(&self) -> (f64, f64) {
        (self.pieces[0].t0, self.pieces[self.pieces.len() - 1].t1)
    }

    /// The piece holding curve parameter t, and its local parameter.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        for (i, p) in self.pieces.iter().enumerate() {
            if t <= p.t1 || i + 1 == self.pieces.len() {
                let s = if p.t1 > p.t0 { ((t - p.t0) / (p.t1 - p.t0)).clamp(0.0, 1.0) } else { 0.0 };
                return (i, s);
            }
        }
        unreachable!("a curve has at least one piece")
    }

    /// P(t) at curve parameter t.
    pub fn eval(&self, t: f64) -> Vec3 {
        let (i, s) = self.locate(t);
        self.pieces[i].bezier.eval(s)
    }

    /// All control points of all pieces.
    pub fn control_points(&self) -> Vec<Vec3> {
        self.pieces.iter().flat_map(|p| p.bezier.control_points()).collect()
    }
}
