//! First contact of a swept sphere with the metaball solid
//! S = { x : F(x) >= T }: the first s with dist(C(s), S) <= r.
//!
//! Subdivision in s ([`super::sweep`]) with the balls as parts: a ball of
//! the field is dropped for a path piece when its support B(c_i, R_i)
//! misses B(m, r + ρ + tol) (it adds nothing there), and the interval is
//! clear when the field cannot reach T anywhere in that ball:
//!
//! ```text
//! F(x) <= Σ_i q_i⁺ f(((|m - c_i| - r - ρ - tol)⁺ / R_i)²) < T,
//! ```
//!
//! f decreasing (FORMAT.md's profile). Leaves are decided by the
//! curve–metaballs distance kernel (at the one point C(a), over the balls
//! that reach it: the solid there is theirs alone).
//!
//! No hit: the clearance is the curve–metaballs distance of the path
//! minus r.

use crate::bernstein::Bernstein;
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_metaballs::distance_curve_metaballs;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Metaballs, Sphere, SweptSphere, METABALL_FIELD};

use super::sweep::{first_contact_sweep, SweepTarget};
use super::{FirstContactResult, SweptPlace};

/// Metaballs as a sweep target; parts are ball indices.
pub(crate) struct MetaballTarget<'a> {
    /// The field.
    pub metaballs: &'a Metaballs,
    /// Dimension of the path (2 or 3).
    pub dim: usize,
}

impl SweepTarget for MetaballTarget<'_> {
    type Part = usize;

    fn parts(&self) -> Vec<usize> {
        (0..self.metaballs.balls.len()).collect()
    }

    fn may_meet(&self, part: &usize, ball: &Sphere, tol: f64) -> bool {
        let b = &self.metaballs.balls[*part];
        math::dist(&b.center, &ball.center) <= b.radius + ball.radius + tol
    }

    fn all_may_meet(&self, parts: &[usize], ball: &Sphere, tol: f64) -> bool {
        let f = Bernstein::new(&METABALL_FIELD);
        let bound: f64 = parts
            .iter()
            .map(|&i| {
                let b = &self.metaballs.balls[i];
                let near = (math::dist(&b.center, &ball.center) - ball.radius - tol).max(0.0) / b.radius;
                let s = near * near;
                if b.strength > 0.0 && s <= 1.0 {
                    b.strength * f.eval(s)
                } else {
                    0.0
                }
            })
            .sum();
        bound >= self.metaballs.threshold
    }

    fn split(&self, _part: &usize) -> Option<Vec<usize>> {
        None
    }

    fn size(&self, _part: &usize) -> f64 {
        0.0
    }

    fn distance(&self, parts: &[usize], x: &Vec3, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Option<(f64, Place)>, QueryError> {
        let sub = Metaballs { balls: parts.iter().map(|&i| self.metaballs.balls[i]).collect(), threshold: self.metaballs.threshold };
        // The point x as a (constant) curve: the curve kernel's distance is
        // the point's.
        let point = Curve::from_bezier(RationalBezierCurve::new(&[*x, *x], None, self.dim));
        let d = distance_curve_metaballs(&point, &sub, opts, stats)?;
        Ok(d.closest.map(|(_, b)| (d.distance, b)))
    }
}

/// `first_contact` of a swept sphere with metaballs.
///
/// # Errors
/// The solver's caps; [`QueryError::Unsupported`] for a threshold <= 0
/// where the path lies in a hole (see the distance kernel).
pub fn first_contact_metaballs(
    swept: &SweptSphere,
    metaballs: &Metaballs,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let target = MetaballTarget { metaballs, dim: swept.path.dim() };
    if let Some(c) = first_contact_sweep(&swept.path, swept.radius, &target, opts, stats)? {
        return Ok(FirstContactResult::hit(c));
    }
    let d = distance_curve_metaballs(&swept.path, metaballs, opts, stats)?;
    let Some((a, b)) = d.closest else {
        // An empty solid (F < T everywhere): no hit and no finite clearance.
        return Ok(FirstContactResult { contact: None, clearance: None });
    };
    let gap = d.distance - swept.radius;
    Ok(FirstContactResult::miss(gap.max(0.0), SweptPlace { time: a.param[0], center: a.point, at: b }))
}
