//! The subdivision engine of `first_contact` against shapes without a
//! one-polynomial formulation (curves, surfaces, meshes, metaballs).
//!
//! # How it works
//!
//! The path piece on an s-interval \[a, b\] lies in the ball of its
//! control points (center m = the middle of their box, radius ρ = the
//! largest distance from m to one of them; rational pieces with positive
//! weights stay in their convex hull). The target is held as *parts*
//! (`SweepTarget::Part`): sub-curves, sub-patches, triangles, balls.
//! Each part still alive is tested against the ball B(m, r + ρ) grown by
//! the tolerance (`SweepTarget::may_meet`: the sign test of equation 9 or
//! 11, a closed form, a field bound); "no" is a proof that the ball never
//! comes within tol of that part on \[a, b\]. A part that fails the test
//! and is larger than the cap scale h = 2·sqrt(r·max(ρ, tol)) (the size of
//! the region of the target a ball of radius r can come within ρ of) is
//! split and its pieces tested again, so the tests stay sharp where the
//! ball nears the target. An interval with no part left is clear; the
//! rest is split, left half first.
//!
//! When ρ <= tol/4 the exact distance from C(a) to the surviving parts
//! (`SweepTarget::distance`, the existing point-distance kernels) decides:
//! a part that was dropped is farther than r + tol from every center on
//! the interval, so if the survivors' distance is <= r + tol it is the true
//! one. g(a) <= tol is the first contact (every earlier interval was proven
//! clear); otherwise g > tol - 2ρ > 0 on the whole leaf and it is dropped.
//!
//! # Conservative advancement
//!
//! Halving s until ρ <= tol/4 costs about log2(size/tol) levels near a
//! contact, each forming sphere tests of ever smaller parts. Where the
//! target's distance kernel is a certified global minimum
//! (`SweepTarget::certified_distance`), an interval with live parts is
//! first walked from its start a instead (Mirtich's conservative
//! advancement, here on the exact gap): with g = dist(C(a), live) - r,
//! every C(s) within g - tol/2 of C(a) has a true gap >= -tol/2 (the
//! kernel is exact to the tolerance, and the dropped parts are farther
//! than r + tol from every center on the interval), so the walk jumps to
//! the last s' whose sub-path \[a, s'\] lies in the ball of that radius
//! about C(a) (its control points do: the hull holds the sub-path). It
//! stops at a hit (g <= tol: every earlier s was proven clear), at b (the
//! interval is clear), or when a step removes less than
//! `ADVANCE_MIN_GAIN` of the gap (a grazing approach, where the gap
//! shrinks slowly): the rest \[a', b\] is then split as before, and its
//! halves walk again only `RE_WALK_LEVELS` levels further down. Every step is a proof, so a thin wall is
//! never stepped over; a head-on approach reaches the tolerance in a few
//! steps instead of some thirty halvings.
//!
//! `min_gap_sweep` is the branch and bound for the clearance: the same
//! parts, tested against B(m, ρ + best - tol), an interval also dropped
//! when the exact gap at its middle point minus 2ρ is no better than the
//! best so far, and each leaf finished by a golden-section search.
//!
//! # Limits
//! [`MAX_DEPTH`] levels of s and [`MAX_PARTS`] live parts per interval;
//! past them the interval is decided by the exact distance at its ends
//! (never silently dropped). At most [`MAX_NODES`] intervals per sweep:
//! a path grazing the target at a gap of a few tolerances over a long
//! stretch needs intervals that small to be cleared, and gets a
//! [`SolveError::TooManyPieces`] error past the cap.

use crate::clip::SolveError;
use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::distance::distance_curve_ellipsoid::hull_radius_about;
use crate::query::{Place, QueryError, QueryOptions, QueryStats};
use crate::shape::Sphere;

use super::SweptPlace;

/// Most halvings of an s-interval: 2^-60 of a piece is below any
/// parameter tolerance of a finite path.
pub const MAX_DEPTH: usize = 60;

/// Most live target parts per interval (a ball of radius r grazing a
/// surface meets a cap of parts of the cap scale: a few dozen at most).
pub const MAX_PARTS: usize = 256;

/// A clearance leaf is an interval whose path ball is this share of the
/// path's: small enough that the gap is unimodal on it in practice.
const LEAF_SHARE: f64 = 1.0 / 128.0;

/// Most s-intervals one sweep examines. A path that runs for a long
/// stretch at a gap of a few tolerances (a ball rolling just above a
/// surface) can only be cleared by intervals the size of that gap; past
/// this cap the query stops with [`SolveError::TooManyPieces`] instead of
/// running on (how to fix: a coarser tolerance).
pub const MAX_NODES: usize = 1 << 16;

/// Golden-section steps of one clearance leaf (0.618^64 of the leaf).
const GOLDEN_STEPS: usize = 64;

/// A conservative-advancement walk stops when one step leaves more than
/// this share of the gap (above tol/2): the approach is grazing, and
/// halving does better.
const ADVANCE_MIN_GAIN: f64 = 0.5;

/// Most steps of one walk (a cap; the gain test ends walks long before).
const MAX_ADVANCE_STEPS: usize = 64;

/// After a walk stalls, the halves of the rest walk again this many
/// levels further down (the path ball then 2^-levels as large), so a
/// grazing approach pays for a stalled walk only now and then.
const RE_WALK_LEVELS: usize = 12;

/// Tries at shrinking one step until its sub-path fits the clear ball.
const STEP_FIT_TRIES: usize = 16;

/// A target of the sweep: the shape split into parts that can be tested
/// against a ball.
pub(crate) trait SweepTarget {
    /// A piece of the target.
    type Part: Clone;
    /// The whole target as parts.
    fn parts(&self) -> Vec<Self::Part>;
    /// False proves that no point of `part` lies within `ball.radius + tol`
    /// of `ball.center`.
    fn may_meet(&self, part: &Self::Part, ball: &Sphere, tol: f64) -> bool;
    /// The part split in smaller ones (None where it is not split).
    fn split(&self, part: &Self::Part) -> Option<Vec<Self::Part>>;
    /// The part's size (the diagonal of its control box).
    fn size(&self, part: &Self::Part) -> f64;
    /// A proof over all live parts together (default: none): false proves
    /// that no point of the target lies within `ball.radius + tol`.
    fn all_may_meet(&self, _parts: &[Self::Part], _ball: &Sphere, _tol: f64) -> bool {
        true
    }
    /// True when [`SweepTarget::distance`] is the certified global
    /// minimum over the parts to the tolerance (it may then prove clear
    /// balls for conservative advancement; see the module doc).
    fn certified_distance(&self) -> bool {
        false
    }
    /// The exact distance from x to the union of `parts` and the nearest
    /// place (None when the parts are empty or hold no point).
    fn distance(
        &self,
        parts: &[Self::Part],
        x: &Vec3,
        opts: &QueryOptions,
        stats: &mut QueryStats,
    ) -> Result<Option<(f64, Place)>, QueryError>;
}

/// The ball of a path piece's control points on \[a, b\]: (piece, m, ρ).
fn piece_ball(piece: &RationalBezierCurve, a: f64, b: f64) -> (RationalBezierCurve, Vec3, f64) {
    let sub = piece.restrict(a, b);
    let (lo, hi) = sub.control_box();
    let mid = math::midpoint(&lo, &hi);
    let rho = hull_radius_about(&sub, &mid);
    (sub, mid, rho)
}

/// The parts of `parts` that may meet `ball`, failing ones split down to
/// the size `h` (at most [`MAX_PARTS`]).
fn live_parts<T: SweepTarget>(target: &T, parts: &[T::Part], ball: &Sphere, h: f64, tol: f64) -> Vec<T::Part> {
    let mut work: Vec<T::Part> = parts.to_vec();
    let mut live: Vec<T::Part> = Vec::new();
    while let Some(p) = work.pop() {
        if !target.may_meet(&p, ball, tol) {
            continue;
        }
        if target.size(&p) > h && live.len() + work.len() < MAX_PARTS {
            if let Some(children) = target.split(&p) {
                work.extend(children);
                continue;
            }
        }
        live.push(p);
    }
    if !live.is_empty() && !target.all_may_meet(&live, ball, tol) {
        live.clear();
    }
    live
}

/// The cap scale: how large a part may stay when a ball of radius r is
/// within ρ of the target.
fn cap_scale(r: f64, rho: f64, tol: f64) -> f64 {
    4.0 * (r * rho.max(tol)).sqrt()
}

/// An s-interval of the first-contact sweep: (a, b, live parts, depth,
/// the least depth at which it may walk).
type Interval<P> = (f64, f64, Vec<P>, usize, usize);

/// The first time the ball of radius `r` on `path` comes within the
/// tolerance of `target`, with the place (None: it never does).
pub(crate) fn first_contact_sweep<T: SweepTarget>(
    path: &Curve,
    r: f64,
    target: &T,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<SweptPlace>, QueryError> {
    let tol = opts.tolerance;
    let roots = target.parts();
    let walk_from = if target.certified_distance() { 0 } else { usize::MAX };
    let mut nodes = 0usize;
    for piece in &path.pieces {
        let mut stack: Vec<Interval<T::Part>> = vec![(0.0, 1.0, roots.clone(), 0, walk_from)];
        while let Some((a, b, parts, depth, walk_from)) = stack.pop() {
            nodes += 1;
            if nodes > MAX_NODES {
                return Err(SolveError::TooManyPieces { pieces: MAX_NODES }.into());
            }
            let (_, mid, rho) = piece_ball(&piece.bezier, a, b);
            let ball = Sphere { center: mid, radius: r + rho };
            let live = live_parts(target, &parts, &ball, cap_scale(r, rho, tol), tol);
            if live.is_empty() {
                continue;
            }
            if depth >= walk_from && rho > 0.25 * tol {
                match advance(target, &live, piece, a, b, r, opts, stats)? {
                    Walk::Hit(place) => return Ok(Some(place)),
                    Walk::Clear => continue,
                    Walk::Stalled(a) => {
                        // The rest is split; its halves walk again only
                        // RE_WALK_LEVELS levels further down.
                        stats.subdivisions += 1;
                        let m = 0.5 * (a + b);
                        let again = depth + 1 + RE_WALK_LEVELS;
                        stack.push((m, b, live.clone(), depth + 1, again));
                        stack.push((a, m, live, depth + 1, again));
                        continue;
                    }
                }
            }
            if rho <= 0.25 * tol || depth >= MAX_DEPTH || b - a <= f64::EPSILON {
                let x = piece.bezier.eval(a);
                if let Some((d, place)) = target.distance(&live, &x, opts, stats)? {
                    if d - r <= tol {
                        return Ok(Some(SweptPlace { time: piece.to_curve_param(a), center: x, at: place }));
                    }
                }
                continue;
            }
            stats.subdivisions += 1;
            let m = 0.5 * (a + b);
            stack.push((m, b, live.clone(), depth + 1, walk_from));
            stack.push((a, m, live, depth + 1, walk_from));
        }
    }
    Ok(None)
}

/// How a conservative-advancement walk over one interval ended.
enum Walk {
    /// The ball touches at the place (every earlier s proven clear).
    Hit(SweptPlace),
    /// The whole interval is clear.
    Clear,
    /// The gap shrank too slowly; the interval from this s on is open.
    Stalled(f64),
}

/// Conservative advancement over \[a, b\] of one path piece against the
/// live parts (see the module doc): each step proves the sub-path within
/// g - tol/2 of C(s) clear.
#[allow(clippy::too_many_arguments)]
fn advance<T: SweepTarget>(
    target: &T,
    live: &[T::Part],
    piece: &CurvePiece,
    mut a: f64,
    b: f64,
    r: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Walk, QueryError> {
    let tol = opts.tolerance;
    let path = &piece.bezier;
    let mut last_reach = f64::INFINITY;
    for _ in 0..MAX_ADVANCE_STEPS {
        let x = path.eval(a);
        let Some((d, place)) = target.distance(live, &x, opts, stats)? else { return Ok(Walk::Clear) };
        let gap = d - r;
        if gap <= tol {
            return Ok(Walk::Hit(SweptPlace { time: piece.to_curve_param(a), center: x, at: place }));
        }
        let reach = gap - 0.5 * tol;
        if reach > ADVANCE_MIN_GAIN * last_reach {
            return Ok(Walk::Stalled(a));
        }
        // A step of length L along the path lowers the gap by about
        // L·sin θ, sin θ = -g'/|C'| (g' = C'·ν, ν the unit vector from the
        // foot to the center): an approach flatter than the gain asks for
        // stalls now rather than after one more distance.
        let place = SweptPlace { time: piece.to_curve_param(a), center: x, at: place };
        if let Some(n) = place.normal() {
            let velocity = path.derivative(a);
            let speed = math::norm(&velocity);
            if speed > 0.0 && 1.0 + math::dot(&velocity, &n) / speed > ADVANCE_MIN_GAIN {
                return Ok(Walk::Stalled(a));
            }
        }
        last_reach = reach;
        let fits = |s: f64| hull_radius_about(&path.restrict(a, s), &x);
        let whole = fits(b);
        if whole <= reach {
            return Ok(Walk::Clear);
        }
        // The sub-path's hull radius grows about linearly in s - a: aim at
        // the reach, then shrink in proportion until it fits.
        let mut step = (b - a) * reach / whole;
        let mut fitted = None;
        for _ in 0..STEP_FIT_TRIES {
            let h = fits(a + step);
            if h <= reach {
                fitted = Some(a + step);
                break;
            }
            step *= 0.9 * reach / h;
        }
        match fitted {
            Some(s) if s > a => a = s,
            _ => return Ok(Walk::Stalled(a)),
        }
    }
    Ok(Walk::Stalled(a))
}

/// The gap at curve parameter t: (g, place), over `parts`.
fn gap_at<T: SweepTarget>(
    target: &T,
    parts: &[T::Part],
    piece: &CurvePiece,
    s: f64,
    r: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<(f64, SweptPlace)>, QueryError> {
    let x = piece.bezier.eval(s);
    Ok(target
        .distance(parts, &x, opts, stats)?
        .map(|(d, place)| (d - r, SweptPlace { time: piece.to_curve_param(s), center: x, at: place })))
}

/// The smallest gap g(s) = dist(C(s), target) - r over the whole path and
/// where it occurs (None: the target holds no point), by branch and bound
/// (see the module doc); within the tolerance of the minimum. `seed` is a
/// gap already found (an upper bound that prunes from the start).
pub(crate) fn min_gap_sweep<T: SweepTarget>(
    path: &Curve,
    r: f64,
    target: &T,
    seed: Option<(f64, SweptPlace)>,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<(f64, SweptPlace)>, QueryError> {
    let tol = opts.tolerance;
    let roots = target.parts();
    let mut best: Option<(f64, SweptPlace)> = seed;
    let consider = |cand: Option<(f64, SweptPlace)>, best: &mut Option<(f64, SweptPlace)>| {
        if let Some(c) = cand {
            if best.as_ref().is_none_or(|b| c.0 < b.0) {
                *best = Some(c);
            }
        }
    };
    for piece in &path.pieces {
        for s in [0.0, 1.0] {
            let g = gap_at(target, &roots, piece, s, r, opts, stats)?;
            consider(g, &mut best);
        }
    }
    let Some(first) = &best else { return Ok(None) };
    let root_rho = path.pieces.iter().map(|p| piece_ball(&p.bezier, 0.0, 1.0).2).fold(first.0.abs(), f64::max);
    let leaf_rho = (LEAF_SHARE * root_rho).max(tol);
    let mut nodes = 0usize;
    for piece in &path.pieces {
        let mut stack: Vec<(f64, f64, Vec<T::Part>, usize)> = vec![(0.0, 1.0, roots.clone(), 0)];
        while let Some((a, b, parts, depth)) = stack.pop() {
            nodes += 1;
            if nodes > MAX_NODES {
                return Err(SolveError::TooManyPieces { pieces: MAX_NODES }.into());
            }
            let (sub, mid, rho) = piece_ball(&piece.bezier, a, b);
            let bound = best.as_ref().map_or(f64::INFINITY, |b| b.0);
            // Parts farther than r + best - tol from every center cannot
            // hold a better gap.
            let reach = (r + bound - 2.0 * tol).max(0.0) + rho;
            let ball = Sphere { center: mid, radius: reach.max(f64::MIN_POSITIVE) };
            // The ball that matters has radius r + best: the cap it can come
            // within ρ of is that much wider.
            let cap = cap_scale(reach - rho, rho, tol);
            let live = live_parts(target, &parts, &ball, cap, tol);
            if live.is_empty() {
                continue;
            }
            let c = 0.5 * (a + b);
            let at_mid = gap_at(target, &live, piece, c, r, opts, stats)?;
            let Some((g_mid, ref mid_place)) = at_mid else { continue };
            // |C(s) - C(c)| is at most the sub-path's hull radius about C(c)
            // on the interval: g(s) >= g(c) - that radius.
            let spread = hull_radius_about(&sub, &mid_place.center);
            consider(at_mid, &mut best);
            let bound = best.as_ref().map_or(f64::INFINITY, |b| b.0);
            if g_mid - spread >= bound - tol {
                continue;
            }
            if rho <= leaf_rho || depth >= MAX_DEPTH {
                let found = golden_section(target, &live, piece, a, b, r, opts, stats)?;
                consider(found, &mut best);
                continue;
            }
            stats.subdivisions += 1;
            stack.push((c, b, live.clone(), depth + 1));
            stack.push((a, c, live, depth + 1));
        }
    }
    Ok(best)
}

/// The minimum of g on \[a, b\] of one piece: an end where the slope g' has
/// one sign at both ends, else by golden-section search (g is unimodal on a
/// leaf this small in practice; the ends are compared too).
#[allow(clippy::too_many_arguments)]
fn golden_section<T: SweepTarget>(
    target: &T,
    parts: &[T::Part],
    piece: &CurvePiece,
    a: f64,
    b: f64,
    r: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<(f64, SweptPlace)>, QueryError> {
    let param_tol = piece.bezier.param_tolerance(opts.tolerance);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (a, b);
    let g = |s: f64, stats: &mut QueryStats| -> Result<f64, QueryError> {
        Ok(gap_at(target, parts, piece, s, r, opts, stats)?.map_or(f64::INFINITY, |x| x.0))
    };
    let ends = [
        gap_at(target, parts, piece, a, r, opts, stats)?,
        gap_at(target, parts, piece, 0.5 * (a + b), r, opts, stats)?,
        gap_at(target, parts, piece, b, r, opts, stats)?,
    ];
    let values: Vec<f64> = ends.iter().map(|e| e.as_ref().map_or(f64::INFINITY, |x| x.0)).collect();
    let (vmin, vmax) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if vmax - vmin <= opts.tolerance {
        // The gap is constant to the tolerance on the leaf (an arc about an
        // axis): its least sample is the minimum there.
        return Ok(ends.into_iter().flatten().min_by(|x, y| x.0.total_cmp(&y.0)));
    }
    // g'(s) = C'(s)·ν (ν the unit vector from the foot point to the center:
    // the envelope theorem). Rising at both ends (falling at both ends):
    // the leaf's minimum is its first (last) point.
    let slope = |e: &Option<(f64, SweptPlace)>, s: f64| {
        e.as_ref().and_then(|(_, p)| p.normal()).map(|n| math::dot(&piece.bezier.derivative(s), &n))
    };
    match (slope(&ends[0], a), slope(&ends[2], b)) {
        (Some(da), Some(db)) if da >= 0.0 && db >= 0.0 => return Ok(ends.into_iter().next().flatten()),
        (Some(da), Some(db)) if da <= 0.0 && db <= 0.0 => return Ok(ends.into_iter().nth(2).flatten()),
        (Some(da), Some(db)) => {
            // Falling at a, rising at b: the zero of g' between them by the
            // Illinois variant of regula falsi (superlinear, bracketed).
            if let Some(found) = slope_zero(target, parts, piece, (a, da), (b, db), r, param_tol, opts, stats)? {
                let best = ends.into_iter().flatten().chain(std::iter::once(found)).min_by(|x, y| x.0.total_cmp(&y.0));
                return Ok(best);
            }
        }
        _ => {}
    }
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let (mut f1, mut f2) = (g(x1, stats)?, g(x2, stats)?);
    for _ in 0..GOLDEN_STEPS {
        if hi - lo <= param_tol {
            break;
        }
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = g(x1, stats)?;
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = g(x2, stats)?;
        }
    }
    let mut best: Option<(f64, SweptPlace)> = None;
    for s in [a, 0.5 * (lo + hi), b] {
        if let Some(c) = gap_at(target, parts, piece, s, r, opts, stats)? {
            if best.as_ref().is_none_or(|b| c.0 < b.0) {
                best = Some(c);
            }
        }
    }
    Ok(best)
}

/// Most regula falsi steps on the slope of the gap in one leaf.
const SLOPE_STEPS: usize = 48;

/// The zero of the gap's slope g'(s) = C'(s)·ν between `lo` (g' < 0) and
/// `hi` (g' > 0), by the Illinois variant of regula falsi, to `param_tol`
/// in s: the place there (None when a slope cannot be taken, e.g. at a
/// foot point without a normal; the caller then searches by golden
/// sections).
#[allow(clippy::too_many_arguments)]
fn slope_zero<T: SweepTarget>(
    target: &T,
    parts: &[T::Part],
    piece: &CurvePiece,
    (mut lo, mut slo): (f64, f64),
    (mut hi, mut shi): (f64, f64),
    r: f64,
    param_tol: f64,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Option<(f64, SweptPlace)>, QueryError> {
    let mut best: Option<(f64, SweptPlace)> = None;
    let mut kept = 0i8;
    for _ in 0..SLOPE_STEPS {
        if hi - lo <= param_tol {
            break;
        }
        let s = (lo - slo * (hi - lo) / (shi - slo)).clamp(lo, hi);
        let Some(found) = gap_at(target, parts, piece, s, r, opts, stats)? else { return Ok(None) };
        let Some(n) = found.1.normal() else { return Ok(None) };
        let ds = math::dot(&piece.bezier.derivative(s), &n);
        if best.as_ref().is_none_or(|b| found.0 < b.0) {
            best = Some(found);
        }
        if ds == 0.0 || ds.is_nan() {
            break;
        }
        // Illinois: an end kept twice in a row has its slope halved, so the
        // next estimate moves past the zero and the bracket closes from
        // both sides.
        if ds < 0.0 {
            (lo, slo) = (s, ds);
            if kept == -1 {
                shi *= 0.5;
            }
            kept = -1;
        } else {
            (hi, shi) = (s, ds);
            if kept == 1 {
                slo *= 0.5;
            }
            kept = 1;
        }
    }
    Ok(best)
}
