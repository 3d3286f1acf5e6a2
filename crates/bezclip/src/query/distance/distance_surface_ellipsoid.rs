//! The true Euclidean distance between a surface and a solid ellipsoid (any
//! orientation), and the branch and bound over sub-patches that the
//! surface–metaballs distance shares.
//!
//! The affine map of the intersection kernel does not preserve distances,
//! so the distance is computed in model space:
//! dist(surface, E) = min_{u,v} g(S(u, v)), g(x) = dist(x, E).
//!
//! 1. **Point–ellipsoid distance** (Eberly's robust bisection, shared with
//!    the curve kernel, `point_ellipsoid_distance`): exact to the last
//!    bit, with the foot point z and the outward normal ν.
//! 2. **Branch and bound over (u, v)** (`surface_solid_distance`). A
//!    sub-patch (a [`RationalBezierSurface::restrict`] of a patch, with
//!    positive weights) lies in the convex hull of its control points P_k. With the probe
//!    at its center point m (distance d, foot z, normal ν), two rigorous
//!    lower bounds hold on it:
//!    - the solid lies in the half space ν·(x - z) <= 0 (z is the nearest
//!      point of a convex set), so g(x) >= min_k ν·(P_k - z), tight to
//!      second order in the sub-patch size;
//!    - g is 1-Lipschitz: g(x) >= d - max_k |P_k - m|.
//!
//!    Upper bounds are exact values of g at surface points (corners and
//!    every sub-patch center). Sub-patches are examined smallest lower bound
//!    first and split in four (two subdivisions) until the smallest lower
//!    bound is within tol/2 of the best upper bound.
//! 3. **Newton polish** of the best point: Newton's method on the
//!    stationary condition (ν·S_u, ν·S_v) = 0 (the envelope theorem: the
//!    foot's motion does not enter), with a central-difference Jacobian,
//!    each step kept only when it lowers g; it sharpens the reported place.
//!
//! **What is exact.** The reported distance is an exact value of g at a
//! surface point and the search stops only when every sub-patch is proven
//! no closer than that minus tol/2. A gap within the tolerance is a contact
//! (distance 0, `intersects`; solids as solids: a surface inside the
//! ellipsoid has g = 0 at its samples). The closest places are the surface
//! point (surface parameters) and its foot on the ellipsoid.

use std::collections::BinaryHeap;

use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_ellipsoid::{point_ellipsoid_distance, Probe};
use crate::query::distance::distance_curve_point::result_from_gap;
use crate::query::{DistanceResult, Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Ellipsoid;
use crate::surface::{RationalBezierSurface, Surface};

/// What [`surface_solid_distance`] needs to know about a solid.
pub(crate) trait SurfaceOracle {
    /// dist(x, solid) with a foot point (full method); None when no point
    /// of the solid was found.
    fn probe(&self, x: &Vec3, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError>;

    /// dist(x, solid) near a known probe of a nearby point (warm start); the
    /// full probe by default.
    fn refine(&self, x: &Vec3, near: &Probe, stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        let _ = near;
        self.probe(x, stats)
    }

    /// A rigorous lower bound of dist(sub-patch, solid), given the probe at
    /// its center point `mid`.
    fn lower_bound(&self, sub: &RationalBezierSurface, mid: &Vec3, probe: Option<&Probe>) -> f64;

    /// [`SurfaceOracle::lower_bound`] uses the probe at the center (else a
    /// sub-patch is probed only when its bound keeps it).
    const BOUND_USES_PROBE: bool = true;

    /// The limit of [`SurfaceOracle::lower_bound`] for a sub-patch shrinking
    /// to the point x: no subdivision near x proves more. The probe
    /// distance for an exact oracle (the default).
    fn point_lower_bound(&self, x: &Vec3, probe: Option<&Probe>) -> f64 {
        let _ = x;
        probe.map_or(0.0, |p| p.distance)
    }
}

/// Limits of the surface branch and bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PatchSearchLimits {
    /// Sub-patches at this depth (side 2^-depth) are leaves.
    pub max_depth: u32,
    /// Most sub-patches examined in all.
    pub max_nodes: usize,
    /// When set to a depth: from that depth on, a sub-patch whose center's
    /// [`SurfaceOracle::point_lower_bound`] is below the best distance (less
    /// tol/2) is a leaf (no subdivision can prove it), left to the polish.
    pub stall: Option<u32>,
}

/// The closest point found on a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SurfaceClosest {
    /// The distance (an exact value of the oracle at `point`).
    pub distance: f64,
    /// Patch index.
    pub patch: usize,
    /// Local (s, t) on the patch.
    pub local: [f64; 2],
    /// The surface point.
    pub point: Vec3,
    /// The nearest point of the solid.
    pub foot: Vec3,
    /// Every sub-patch was proven no closer than `distance - tol/2`.
    pub proved: bool,
}

struct Node {
    lb: f64,
    patch: usize,
    u: [f64; 2],
    v: [f64; 2],
    depth: u32,
    probe: Option<Probe>,
    /// The bound stalled: a leaf when popped.
    stalled: bool,
}

impl Node {
    /// The probe distance at the center (the tie-break: among sub-patches
    /// with the same bound, e.g. 0 where they meet the solid, the one whose
    /// center is nearest goes first, a descent towards the contact).
    fn mid_value(&self) -> f64 {
        self.probe.map_or(f64::INFINITY, |p| p.distance)
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// Smallest lower bound first, then smallest center distance.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.lb.total_cmp(&self.lb).then(other.mid_value().total_cmp(&self.mid_value()))
    }
}

/// Most Newton steps of the polish.
const POLISH_STEPS: usize = 30;

/// Unproven leaves polished (the closest centers first).
const LOCAL_STARTS: usize = 8;

/// Central-difference step of the polish (share of the unit square).
const POLISH_H: f64 = 1e-6;

struct Search<'a, O: SurfaceOracle> {
    surface: &'a Surface,
    oracle: &'a O,
    best: SurfaceClosest,
}

impl<O: SurfaceOracle> Search<'_, O> {
    /// Probes patch `k` at local (s, t) (warm from `near`) and keeps the best.
    fn sample(
        &mut self,
        k: usize,
        s: f64,
        t: f64,
        near: Option<&Probe>,
        stats: &mut QueryStats,
    ) -> Result<(Vec3, Option<Probe>), QueryError> {
        let x = self.surface.patches[k].bezier.eval(s, t);
        let pr = match near {
            Some(n) => self.oracle.refine(&x, n, stats)?,
            None => self.oracle.probe(&x, stats)?,
        };
        if let Some(p) = pr {
            if p.distance < self.best.distance {
                self.best = SurfaceClosest { distance: p.distance, patch: k, local: [s, t], point: x, foot: p.foot, proved: false };
            }
        }
        Ok((x, pr))
    }

    /// Newton's method on (ν·S_u, ν·S_v) = 0 from local (s, t) of patch
    /// `k`, each step kept only when it lowers the distance found there.
    fn polish(&mut self, k: usize, start: [f64; 2], stats: &mut QueryStats) -> Result<(), QueryError> {
        if !(self.best.distance > 0.0 && self.best.distance.is_finite()) {
            return Ok(());
        }
        let bez = &self.surface.patches[k].bezier;
        let oracle = self.oracle;
        let grad = |u: f64, v: f64, near: &Probe, stats: &mut QueryStats| -> Result<Option<([f64; 2], Probe)>, QueryError> {
            let x = bez.eval(u, v);
            let Some(p) = oracle.refine(&x, near, stats)? else { return Ok(None) };
            if p.distance <= 0.0 {
                return Ok(None);
            }
            let (su, sv) = bez.partials(u, v);
            Ok(Some(([math::dot(&p.normal, &su), math::dot(&p.normal, &sv)], p)))
        };
        let [mut u, mut v] = start;
        let Some(mut here) = self.oracle.probe(&bez.eval(u, v), stats)? else { return Ok(()) };
        let mut current = here.distance;
        for _ in 0..POLISH_STEPS {
            let Some((g, p)) = grad(u, v, &here, stats)? else { break };
            let h = POLISH_H;
            let (ua, ub) = ((u - h).max(0.0), (u + h).min(1.0));
            let (va, vb) = ((v - h).max(0.0), (v + h).min(1.0));
            let (Some((gu1, _)), Some((gu0, _)), Some((gv1, _)), Some((gv0, _))) =
                (grad(ub, v, &p, stats)?, grad(ua, v, &p, stats)?, grad(u, vb, &p, stats)?, grad(u, va, &p, stats)?)
            else {
                break;
            };
            let j = [
                [(gu1[0] - gu0[0]) / (ub - ua), (gv1[0] - gv0[0]) / (vb - va)],
                [(gu1[1] - gu0[1]) / (ub - ua), (gv1[1] - gv0[1]) / (vb - va)],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det == 0.0 || !det.is_finite() {
                break;
            }
            let du = (g[0] * j[1][1] - g[1] * j[0][1]) / det;
            let dv = (g[1] * j[0][0] - g[0] * j[1][0]) / det;
            let (nu, nv) = ((u - du).clamp(0.0, 1.0), (v - dv).clamp(0.0, 1.0));
            let (_, pr) = self.sample(k, nu, nv, Some(&p), stats)?;
            let Some(pr) = pr else { break };
            if pr.distance >= current {
                break;
            }
            (u, v) = (nu, nv);
            current = pr.distance;
            here = pr;
            if du.abs().max(dv.abs()) <= 1e-14 {
                break;
            }
        }
        Ok(())
    }
}

/// min over the surface of the oracle's distance: best-first branch and
/// bound over the patches' parameters (module doc), then the Newton polish.
pub(crate) fn surface_solid_distance<O: SurfaceOracle>(
    surface: &Surface,
    oracle: &O,
    opts: &QueryOptions,
    stats: &mut QueryStats,
    limits: PatchSearchLimits,
) -> Result<SurfaceClosest, QueryError> {
    let margin = 0.5 * opts.tolerance;
    let mut search = Search {
        surface,
        oracle,
        best: SurfaceClosest { distance: f64::INFINITY, patch: 0, local: [0.0, 0.0], point: [0.0; 3], foot: [0.0; 3], proved: false },
    };
    let mut heap: BinaryHeap<Node> = BinaryHeap::new();
    let mut unproved = false;
    let mut leaves: Vec<Node> = Vec::new();
    for (k, patch) in surface.patches.iter().enumerate() {
        for (s, t) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            search.sample(k, s, t, None, stats)?;
        }
        let (mid, pr) = search.sample(k, 0.5, 0.5, None, stats)?;
        let lb = oracle.lower_bound(&patch.bezier, &mid, pr.as_ref());
        heap.push(Node { lb, patch: k, u: [0.0, 1.0], v: [0.0, 1.0], depth: 0, probe: pr, stalled: false });
    }
    let mut examined = 0usize;
    while let Some(node) = heap.pop() {
        if node.lb >= search.best.distance - margin {
            break;
        }
        examined += 1;
        if node.stalled || node.depth >= limits.max_depth || examined > limits.max_nodes {
            unproved = true;
            leaves.push(node);
            continue;
        }
        stats.subdivisions += 2;
        let bez = &surface.patches[node.patch].bezier;
        let (um, vm) = (0.5 * (node.u[0] + node.u[1]), 0.5 * (node.v[0] + node.v[1]));
        for (u, v) in [
            ([node.u[0], um], [node.v[0], vm]),
            ([um, node.u[1]], [node.v[0], vm]),
            ([node.u[0], um], [vm, node.v[1]]),
            ([um, node.u[1]], [vm, node.v[1]]),
        ] {
            let sub = bez.restrict(u[0], u[1], v[0], v[1]);
            let (s, t) = (0.5 * (u[0] + u[1]), 0.5 * (v[0] + v[1]));
            if !O::BOUND_USES_PROBE && oracle.lower_bound(&sub, &bez.eval(s, t), None) >= search.best.distance - margin {
                continue;
            }
            let (mid, pr) = search.sample(node.patch, s, t, node.probe.as_ref(), stats)?;
            let lb = oracle.lower_bound(&sub, &mid, pr.as_ref());
            let depth = node.depth + 1;
            let stalled = limits
                .stall
                .is_some_and(|from| depth >= from && oracle.point_lower_bound(&mid, pr.as_ref()) < search.best.distance - margin);
            if lb < search.best.distance - margin {
                heap.push(Node { lb, patch: node.patch, u, v, depth, probe: pr, stalled });
            }
        }
    }
    let best_before = search.best.distance;
    // The local phase: Newton from the best point and from the centers of
    // the most promising unproven leaves.
    leaves.extend(heap.into_iter().filter(|n| n.lb < best_before - margin));
    let proved = !unproved && leaves.is_empty();
    leaves.sort_by(|a, b| a.mid_value().total_cmp(&b.mid_value()));
    let (k, start) = (search.best.patch, search.best.local);
    search.polish(k, start, stats)?;
    for n in leaves.iter().take(LOCAL_STARTS) {
        search.polish(n.patch, [0.5 * (n.u[0] + n.u[1]), 0.5 * (n.v[0] + n.v[1])], stats)?;
    }
    let mut best = search.best;
    best.proved = proved;
    Ok(best)
}

/// The control points' bounding ball about `mid`: max_k |P_k - mid|.
pub(crate) fn patch_hull_radius_about(sub: &RationalBezierSurface, mid: &Vec3) -> f64 {
    sub.control_points().iter().flatten().fold(0.0f64, |r, p| r.max(math::dist(p, mid)))
}

struct EllipsoidOracle<'a> {
    e: &'a Ellipsoid,
}

impl SurfaceOracle for EllipsoidOracle<'_> {
    fn probe(&self, x: &Vec3, _stats: &mut QueryStats) -> Result<Option<Probe>, QueryError> {
        Ok(Some(point_ellipsoid_distance(self.e, x)))
    }

    fn lower_bound(&self, sub: &RationalBezierSurface, mid: &Vec3, probe: Option<&Probe>) -> f64 {
        let Some(p) = probe else { return 0.0 };
        if p.distance <= 0.0 {
            return 0.0;
        }
        let pts = sub.control_points();
        let half_space = pts.iter().flatten().fold(f64::INFINITY, |m, q| m.min(math::dot(&p.normal, &math::sub(q, &p.foot))));
        let lipschitz = p.distance - patch_hull_radius_about(sub, mid);
        half_space.max(lipschitz).max(0.0)
    }
}

/// The FORMAT.md answer from the closest point of a surface to a solid.
pub(crate) fn surface_result(surface: &Surface, best: &SurfaceClosest, opts: &QueryOptions) -> DistanceResult {
    let patch = &surface.patches[best.patch];
    let a = Place {
        param: crate::query::Params::from_slice(&patch.to_surface_params(best.local[0], best.local[1])),
        point: best.point,
        ..Default::default()
    };
    result_from_gap(best.distance, a, Place::at(best.foot), opts, None)
}

/// `distance` between a surface and a solid ellipsoid: the exact minimum
/// of the point–ellipsoid distance over the surface, proven to within the
/// tolerance; 0 and `intersects` when they meet (module doc).
///
/// # Errors
/// [`QueryError::Unsupported`] for a surface without patches.
pub fn distance_surface_ellipsoid(
    surface: &Surface,
    ellipsoid: &Ellipsoid,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<DistanceResult, QueryError> {
    if surface.patches.is_empty() {
        return Err(QueryError::Unsupported { op: "distance".into(), a: "surface without patches".into(), b: "ellipsoid".into() });
    }
    let oracle = EllipsoidOracle { e: ellipsoid };
    let best = surface_solid_distance(surface, &oracle, opts, stats, PatchSearchLimits { max_depth: 48, max_nodes: 1 << 16, stall: None })?;
    Ok(surface_result(surface, &best, opts))
}
