//! First contact of a swept sphere with a plane.
//!
//! With n the unit normal and o a point of the plane, the signed distance
//! of the center is d(s) = n·(C(s) - o) = Σ_c n_c Y_c / W (equation 6); the
//! ball touches the plane when |d(s)| = r, i.e. where the center meets one
//! of the two parallel planes through o ± r·n. The first contact is the
//! path start when |d(start)| <= r (within the tolerance), else the
//! earliest meeting with either offset plane (each the zeros of one
//! degree-n numerator, by the clipping solver). The contact place is the
//! foot of the center on the plane.
//!
//! No hit: the path stays on one side farther than r; the clearance is the
//! curve–plane distance (its stationary points and ends, equation 7)
//! minus r.

use crate::math;
use crate::query::distance::distance_curve_plane::distance_curve_flat;
use crate::query::linear::{meetings, Flat};
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::{Plane, SweptSphere};

use super::{FirstContactResult, SweptPlace};

/// `first_contact` of a swept sphere with a plane.
///
/// # Errors
/// The clipping solver's caps.
pub fn first_contact_plane(
    swept: &SweptSphere,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<FirstContactResult, QueryError> {
    let path = &swept.path;
    let r = swept.radius;
    let n = plane.unit_normal();
    let flat = Flat::Hyperplane { normal: n, origin: plane.origin };
    let foot = |x: &math::Vec3| Place::at(flat.foot(x));
    let (t_start, _) = path.domain();
    let start = path.eval(t_start);
    if flat.distance_of(&start).abs() <= r + opts.tolerance {
        return Ok(FirstContactResult::hit(SweptPlace { time: t_start, center: start, at: foot(&start) }));
    }
    let mut first: Option<f64> = None;
    for side in [1.0, -1.0] {
        let offset = Flat::Hyperplane { normal: n, origin: math::add_scaled(&plane.origin, &n, side * r) };
        if let Some(p) = meetings(path, &offset, opts, stats)?.first() {
            let t = p.param[0];
            first = Some(first.map_or(t, |f: f64| f.min(t)));
        }
    }
    if let Some(t) = first {
        let center = path.eval(t);
        return Ok(FirstContactResult::hit(SweptPlace { time: t, center, at: foot(&center) }));
    }
    let d = distance_curve_flat(path, &flat, opts, stats)?;
    let (a, _) = d.closest.expect("the flat kernel reports the closest pair");
    let center = a.point;
    let gap = flat.distance_of(&center).abs() - r;
    Ok(FirstContactResult::miss(gap.max(0.0), SweptPlace { time: a.param[0], center, at: foot(&center) }))
}
