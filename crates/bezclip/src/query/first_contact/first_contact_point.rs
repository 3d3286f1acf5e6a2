//! First contact of a swept sphere with a point: the ball of radius r
//! reaches Q when |C(s) - Q| = r, the first zero of the degree-2n
//! numerator |X - Q·W|² - r²W² (see [`mod@super::first_contact_sphere`], the
//! same function with R = 0). No hit: the clearance is the curve–point
//! distance minus r.

use crate::math::Vec3;
use crate::query::{QueryError, QueryOptions, QueryStats};
use crate::shape::SweptSphere;

use super::first_contact_sphere::first_contact_ball;
use super::FirstContactResult;

/// `first_contact` of a swept sphere with the point `q`.
///
/// # Errors
/// The clipping solver's caps.
pub fn first_contact_point(
    swept: &SweptSphere,
    q: &Vec3,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    first_contact_ball(swept, q, 0.0, opts, stats)
}
