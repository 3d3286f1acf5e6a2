//! Distance between a surface and a plane.
//!
//! With f = d / W the signed distance (see
//! [`crate::query::extrema::extrema_surface_plane`]):
//!
//! 1. **Sign test.** When every patch's d - tol·W has coefficients of one
//!    sign beyond their roundoff (the same sign on every patch), |f| > tol on
//!    the whole surface: no contact, and the distance is the least |f| over
//!    the stationary points and edges (the global min of f, or -max).
//! 2. Otherwise the edges are tried first: where an edge curve meets the
//!    plane ([`meetings`]), the distance is 0 there.
//! 3. Else each patch's min and max of f decide: both of one sign beyond
//!    the tolerance is no contact on that patch (the sign test was merely
//!    inconclusive; the least |f| is its min, or -max); otherwise the patch
//!    crosses (or touches) the plane inside.
//!    A touching is the extremum itself (|f| <= tol there); a crossing has
//!    an extremum of the sign opposite to the patch's edges, and the
//!    iso-curves through it cross the plane: a meeting on one of them is
//!    the closest place (|f| <= tol). (Should none meet, the crossing is
//!    still certain by continuity; the extremum of least |f| is reported
//!    with distance 0: its |f| then exceeds the tolerance.)

use crate::curve::Curve;
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::extrema::extrema_surface_plane::{surface_plane_stationary, PlaneCandidate, PlaneSystem};
use crate::query::extrema::extrema_surface_point::{patch_edges, place_on_patch};
use crate::query::linear::{meetings, Flat};
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Plane;
use crate::surface::Surface;

/// `distance` between a surface and a plane (see the module doc):
/// 0 and `intersects` where the surface meets the plane, else the least
/// |n·(S - o)|; `closest.a` in surface parameters, `closest.b` its foot on
/// the plane.
///
/// # Errors
/// The solver's caps; [`QueryError::Unsupported`] for a surface without
/// patches.
pub fn distance_surface_plane(
    surface: &Surface,
    plane: &Plane,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    if surface.patches.is_empty() {
        return Err(QueryError::Unsupported { op: "distance".into(), a: "surface without patches".into(), b: "plane".into() });
    }
    let tol = opts.tolerance;
    let normal = plane.unit_normal();
    let origin = plane.origin;
    let flat = Flat::Hyperplane { normal, origin };
    let foot = |p: &Place| Place::at(flat.foot(&p.point));
    let finish = |gap: f64, mut a: Place| {
        a.kind = None;
        a.param_interval = None;
        a.tangent = None;
        let b = foot(&a);
        result_from_gap(gap, a, b, opts, None)
    };
    // 1. Sign test: +1 / -1 where every coefficient of d ∓ tol·W is beyond
    //    its roundoff, 0 where undecided.
    let signs: Vec<i32> = surface
        .patches
        .iter()
        .map(|p| {
            let sys = PlaneSystem::new(&p.bezier, &normal, &origin, tol);
            let e = sys.d_roundoff();
            let w = p.bezier.weight();
            let above = sys.d.add_scaled(w, -tol);
            let below = sys.d.add_scaled(w, tol);
            if above.coeffs().iter().all(|&c| c > e) {
                1
            } else if below.coeffs().iter().all(|&c| c < -e) {
                -1
            } else {
                0
            }
        })
        .collect();
    let proven = signs.iter().all(|&s| s == 1) || signs.iter().all(|&s| s == -1);
    if !proven {
        // 2. The edges.
        for patch in &surface.patches {
            for (curve, map) in patch_edges(&patch.bezier) {
                let hits = meetings(&curve, &flat, opts, stats)?;
                if let Some(h) = hits.first() {
                    let (s, t) = map(h.param[0]);
                    return Ok(finish(0.0, place_on_patch(patch, s, t)));
                }
            }
        }
    }
    // 3. The extrema of f, patch by patch (a many-patch model need not be
    //    connected: one patch above and one below the plane do not meet).
    let st = surface_plane_stationary(surface, plane, opts, stats)?;
    let mut gap: Option<&PlaneCandidate> = None;
    let mut unresolved: Option<&PlaneCandidate> = None;
    for k in 0..surface.patches.len() {
        let on_k = || st.points.iter().chain(&st.stretches).chain(&st.edge_extremes).filter(|c| c.patch == k);
        let (Some(min), Some(max)) = (on_k().min_by(|a, b| a.value.total_cmp(&b.value)), on_k().max_by(|a, b| a.value.total_cmp(&b.value)))
        else {
            continue;
        };
        // The least |f| on the patch when it keeps one sign.
        let nearest = if min.value > tol {
            Some(min)
        } else if max.value < -tol {
            Some(max)
        } else {
            None
        };
        if let Some(c) = nearest {
            if gap.is_none_or(|g| c.value.abs() < g.value.abs()) {
                gap = Some(c);
            }
            continue;
        }
        // The patch touches or crosses the plane.
        if min.value.abs() <= tol {
            return Ok(finish(0.0, min.place.clone()));
        }
        if max.value.abs() <= tol {
            return Ok(finish(0.0, max.place.clone()));
        }
        for c in [min, max] {
            if let Some(p) = crossing_through(surface, &flat, c, opts, stats)? {
                return Ok(finish(0.0, p));
            }
        }
        // f < -tol and f > tol on one patch: it crosses (continuity), but
        // no iso-curve through its extrema met the plane.
        unresolved = Some(if min.value.abs() <= max.value.abs() { min } else { max });
    }
    if let Some(c) = unresolved {
        return Ok(finish(0.0, c.place.clone()));
    }
    let c = gap.expect("a surface has patches");
    Ok(finish(c.value.abs(), c.place.clone()))
}

/// A meeting with the plane on the iso-curves u = s and v = t through the
/// candidate's local (s, t) on its patch.
fn crossing_through(
    surface: &Surface,
    flat: &Flat,
    c: &PlaneCandidate,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<Place>, QueryError> {
    let patch = &surface.patches[c.patch];
    let (s, t) = c.local;
    let along_v = Curve::from_bezier(patch.bezier.iso_u(s));
    if let Some(h) = meetings(&along_v, flat, opts, stats)?.first() {
        let p = place_on_patch(patch, s, h.param[0]);
        if flat.distance_of(&p.point).abs() <= opts.tolerance {
            return Ok(Some(p));
        }
    }
    let along_u = Curve::from_bezier(patch.bezier.iso_v(t));
    if let Some(h) = meetings(&along_u, flat, opts, stats)?.first() {
        let p = place_on_patch(patch, h.param[0], t);
        if flat.distance_of(&p.point).abs() <= opts.tolerance {
            return Ok(Some(p));
        }
    }
    Ok(None)
}
