//! First contact of a swept sphere with a curve.
//!
//! Subdivision in (s, t) ([`super::sweep`]): the parts are sub-curves of
//! the target; a part is tested against the ball B(m, r + ρ) of a path
//! piece by its control box and the sign test of equation 9 (every
//! coefficient of N_e = Σ_c (X_c - m_c W)² - (r + ρ + tol)² W² positive
//! proves the sub-curve outside the ball). Leaves are decided by the
//! curve–point distance kernel on the surviving sub-curves.
//!
//! No hit: the clearance is the curve–curve distance between the path and
//! the target minus r.

use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_curve::distance_curve_curve;
use crate::query::distance::distance_curve_point::closest_on_curve;
use crate::query::touches::touches_curve_sphere::sphere_test_numerator;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Sphere, SweptSphere};

use super::sweep::{first_contact_sweep, SweepTarget};
use super::{FirstContactResult, SweptPlace};

/// A sub-curve of the target, as a one-piece curve in the target's
/// parameters.
#[derive(Clone, Debug)]
pub(crate) struct SubCurve {
    curve: Curve,
    size: f64,
}

impl SubCurve {
    fn new(bezier: RationalBezierCurve, t0: f64, t1: f64) -> Self {
        let (lo, hi) = bezier.control_box();
        Self { size: math::dist(&lo, &hi), curve: Curve { pieces: vec![CurvePiece { bezier, t0, t1 }] } }
    }

    fn piece(&self) -> &CurvePiece {
        &self.curve.pieces[0]
    }
}

/// A curve as a sweep target.
pub(crate) struct CurveTarget<'a> {
    /// The curve.
    pub curve: &'a Curve,
}

impl SweepTarget for CurveTarget<'_> {
    type Part = SubCurve;

    /// The distance is a global minimum (exact to the tolerance).
    fn certified_distance(&self) -> bool {
        true
    }

    fn parts(&self) -> Vec<SubCurve> {
        self.curve.pieces.iter().map(|p| SubCurve::new(p.bezier.clone(), p.t0, p.t1)).collect()
    }

    fn may_meet(&self, part: &SubCurve, ball: &Sphere, tol: f64) -> bool {
        let grown = Sphere { center: ball.center, radius: ball.radius + tol };
        let b = &part.piece().bezier;
        let (lo, hi) = b.control_box();
        if math::box_distance(&lo, &hi, &grown.center) > grown.radius {
            return false;
        }
        sphere_test_numerator(b, &grown).bounds().0 <= 0.0
    }

    fn split(&self, part: &SubCurve) -> Option<Vec<SubCurve>> {
        let p = part.piece();
        let tm = 0.5 * (p.t0 + p.t1);
        Some(vec![SubCurve::new(p.bezier.restrict(0.0, 0.5), p.t0, tm), SubCurve::new(p.bezier.restrict(0.5, 1.0), tm, p.t1)])
    }

    fn size(&self, part: &SubCurve) -> f64 {
        part.size
    }

    fn distance(
        &self,
        parts: &[SubCurve],
        x: &Vec3,
        opts: &QueryOptions,
        stats: &mut QueryStats,
    ) -> Result<Option<(f64, Place)>, QueryError> {
        let mut best: Option<(f64, Place)> = None;
        for part in parts {
            let c = closest_on_curve(&part.curve, x, opts, stats)?;
            if best.as_ref().is_none_or(|b| c.distance < b.0) {
                best = Some((c.distance, c.place));
            }
        }
        Ok(best)
    }
}

/// `first_contact` of a swept sphere with a curve.
///
/// # Errors
/// The solver's caps.
pub fn first_contact_curve(
    swept: &SweptSphere,
    curve: &Curve,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let target = CurveTarget { curve };
    if let Some(c) = first_contact_sweep(&swept.path, swept.radius, &target, opts, stats)? {
        return Ok(FirstContactResult::hit(c));
    }
    let d = distance_curve_curve(&swept.path, curve, opts, stats)?;
    let (a, b) = d.closest.expect("the curve-curve kernel reports the closest pair");
    let gap = math::dist(&a.point, &b.point) - swept.radius;
    let mut at = b;
    if let Some(pb) = at.param_b.take() {
        at.param = crate::query::Params::from_slice(&pb);
    }
    Ok(FirstContactResult::miss(gap.max(0.0), SweptPlace { time: a.param[0], center: a.point, at }))
}
