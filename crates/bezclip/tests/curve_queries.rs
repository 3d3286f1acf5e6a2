//! Curve kernels (point, sphere, plane, line, segment) against independent
//! references (tests/support): closed forms and seeded random properties.
//!
//! Conventions:
//! - tolerance = 1e-9 × the diagonal of the curve's control box (FORMAT.md's
//!   default); `size` is that diagonal.
//! - Near-tangent places (the curve within 1e-7 × size of touching, the
//!   workloads README's rule) accept 0, 1 or 2 points (see
//!   `support::roots`); everything else is matched one to one.
//! - Random cases are seeded (ChaCha8, seed printed with each failure) so a
//!   failure reproduces exactly.

mod support;

use bezclip::curve::Curve;
use bezclip::query::dispatch::{run, Answer, Op};
use bezclip::query::{DistanceResult, ExtremaResult, ExtremumKind, IntersectResult, QueryOptions, QueryStats, TouchesResult};
use bezclip::shape::{Line, Plane, Point, Segment, Shape, Sphere};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::*;

// ---------------------------------------------------------------------------
// Calling the kernels.

fn tol_of(path: &dyn RefPath) -> f64 {
    1e-9 * path.size()
}

fn call(op: Op, curve: &Curve, b: &Shape, tol: f64) -> Result<(Answer, QueryStats), String> {
    let mut stats = QueryStats::default();
    let ans = run(op, &Shape::Curve(curve.clone()), b, &QueryOptions::with_tolerance(tol), &mut stats)
        .map_err(|e| format!("{op:?} failed: {e}"))?;
    // Sanity only (no timing): the counters are recorded and sane.
    if stats.subdivisions > 1 << 24 || stats.clips > 1 << 28 {
        return Err(format!("absurd stats {stats:?}"));
    }
    Ok((ans, stats))
}

fn distance(curve: &Curve, b: &Shape, tol: f64) -> Result<(DistanceResult, QueryStats), String> {
    match call(Op::Distance, curve, b, tol)? {
        (Answer::Distance(d), s) => Ok((d, s)),
        (a, _) => Err(format!("wrong answer kind {a:?}")),
    }
}

fn intersect(curve: &Curve, b: &Shape, tol: f64) -> Result<(IntersectResult, QueryStats), String> {
    match call(Op::Intersect, curve, b, tol)? {
        (Answer::Intersect(d), s) => Ok((d, s)),
        (a, _) => Err(format!("wrong answer kind {a:?}")),
    }
}

fn extrema(curve: &Curve, b: &Shape, tol: f64) -> Result<(ExtremaResult, QueryStats), String> {
    match call(Op::Extrema, curve, b, tol)? {
        (Answer::Extrema(d), s) => Ok((d, s)),
        (a, _) => Err(format!("wrong answer kind {a:?}")),
    }
}

fn touches(curve: &Curve, b: &Shape, tol: f64) -> Result<TouchesResult, String> {
    match call(Op::Touches, curve, b, tol)? {
        (Answer::Touches(d), _) => Ok(d),
        (a, _) => Err(format!("wrong answer kind {a:?}")),
    }
}

fn point(at: V3) -> Shape {
    Shape::Point(Point { at })
}
fn sphere(center: V3, radius: f64) -> Shape {
    Shape::Sphere(Sphere { center, radius })
}
fn plane(origin: V3, normal: V3) -> Shape {
    Shape::Plane(Plane { origin, normal })
}
fn line(origin: V3, direction: V3) -> Shape {
    Shape::Line(Line { origin, direction })
}
fn segment(from: V3, to: V3) -> Shape {
    Shape::Segment(Segment { from, to })
}

/// Reference accuracy slack: far below any tolerance.
fn slack(path: &dyn RefPath, extra: &V3) -> f64 {
    let (lo, hi) = bbox(&path.control_points());
    256.0 * EPS * (norm(&lo).max(norm(&hi)) + norm(extra) + path.size())
}

// ---------------------------------------------------------------------------
// Checks shared by closed forms and properties: each returns its problems.

/// Reported places: param in the domain, point = P(param) within tol.
fn check_places(path: &dyn RefPath, params: &[(f64, V3)], tol: f64, what: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (t0, t1) = path.domain();
    for w in params.windows(2) {
        if w[1].0 < w[0].0 {
            out.push(format!("{what}: not sorted by parameter ({} before {})", w[0].0, w[1].0));
        }
    }
    for &(t, p) in params {
        if !(t >= t0 && t <= t1) {
            out.push(format!("{what}: parameter {t} outside [{t0}, {t1}]"));
            continue;
        }
        let d = dist(&path.eval(t), &p);
        if d > tol + slack(path, &p) {
            out.push(format!("{what}: point {p:?} is {d:e} from P({t}) (tol {tol:e})"));
        }
    }
    out
}

fn fmt_matching(m: &Matching) -> String {
    format!(
        "missed {:?} extra {:?} dup {:?} off (reported, ref, dist, allowed) {:?} spot_over {:?}",
        m.missed, m.extra, m.dup, m.off, m.spot_over
    )
}

/// Point `distance` against the reference global minimum.
fn check_point_distance(path: &dyn RefPath, curve: &Curve, s: &Samples, q: &V3) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, q);
    let band = band_of(path.size());
    let st = point_stationary(path, s, q, band, tol);
    let ((dmin, tmin), _) = point_min_max(path, s, &st, q);
    let (res, _) = match distance(curve, &point(*q), tol) {
        Ok(r) => r,
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    if res.distance == 0.0 {
        if dmin > tol + sl {
            out.push(format!("distance 0 but the reference minimum is {dmin:e} at t={tmin} (tol {tol:e})"));
        }
    } else if (res.distance - dmin).abs() > tol + sl {
        out.push(format!("distance {} but reference {} at t={} (diff {:e}, tol {:e})", res.distance, dmin, tmin, res.distance - dmin, tol));
    }
    if res.intersects != (res.distance == 0.0) {
        out.push(format!("intersects {} with distance {}", res.intersects, res.distance));
    }
    match &res.closest {
        Some((a, b)) => {
            out.extend(check_places(path, &[(a.param[0], a.point)], tol, "closest.a"));
            if dist(&b.point, q) > sl {
                out.push(format!("closest.b {:?} is not the point {q:?}", b.point));
            }
            if res.distance > 0.0 && (dist(&a.point, q) - res.distance).abs() > tol + sl {
                out.push(format!("closest.a is {} from q, distance says {}", dist(&a.point, q), res.distance));
            }
        }
        None if res.distance > 0.0 => out.push("no closest pair with distance > 0".into()),
        None => {}
    }
    out
}

/// Point `extrema`: stationary points one to one, kinds, global min / max.
fn check_point_extrema(path: &dyn RefPath, curve: &Curve, s: &Samples, q: &V3) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, q);
    let band = band_of(path.size());
    let st = point_stationary(path, s, q, band, tol);
    let ((dmin, _), (dmax, _)) = point_min_max(path, s, &st, q);
    let (res, _) = match extrema(curve, &point(*q), tol) {
        Ok(r) => r,
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    let params: Vec<(f64, V3)> = res.extrema.iter().map(|p| (p.param[0], p.point)).collect();
    out.extend(check_places(path, &params, tol, "extrema"));
    for p in &res.extrema {
        if let Some(iv) = p.param_interval {
            if st.in_spot(iv[0]).is_none() {
                out.push(format!("unexpected stretch {iv:?} (reference finds isolated stationary points)"));
            }
        }
    }
    let ts: Vec<f64> = params.iter().map(|p| p.0).collect();
    let m = match_params(path, &ts, &st);
    if !m.ok() {
        out.push(format!(
            "stationary points: {}; reference {:?}; spots {:?}",
            fmt_matching(&m),
            st.zeros.iter().map(|z| z.t).collect::<Vec<_>>(),
            st.spots
        ));
    }
    for &(ki, zi) in &m.pairs {
        let want = if st.zeros[zi].rising { ExtremumKind::Min } else { ExtremumKind::Max };
        let got = res.extrema[ki].kind;
        if got != Some(want) {
            out.push(format!("stationary point at t={} is a {:?}, reported {:?}", st.zeros[zi].t, want, got));
        }
    }
    let dm = dist(&res.min.point, q);
    if (dm - dmin).abs() > tol + sl {
        out.push(format!("global min {dm} but reference {dmin}"));
    }
    let dx = dist(&res.max.point, q);
    if (dx - dmax).abs() > tol + sl {
        out.push(format!("global max {dx} but reference {dmax}"));
    }
    out.extend(check_places(path, &[(res.min.param[0], res.min.point)], tol, "min"));
    out.extend(check_places(path, &[(res.max.param[0], res.max.point)], tol, "max"));
    out
}

/// Sphere `intersect`: crossings one to one, tangent flags, every point on
/// the sphere, inside intervals against the sign of e, `intersects`.
fn check_sphere_intersect(path: &dyn RefPath, curve: &Curve, s: &Samples, c: &V3, r: f64) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, c) + 4.0 * EPS * r;
    let band = band_of(path.size());
    let rr = sphere_crossings(path, s, c, r, band, tol);
    let (res, _) = match intersect(curve, &sphere(*c, r), tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    let params: Vec<(f64, V3)> = res.points.iter().map(|p| (p.param[0], p.point)).collect();
    out.extend(check_places(path, &params, tol, "points"));
    for &(t, _) in &params {
        let g = dist(&path.eval(t), c) - r;
        if g.abs() > tol + sl {
            out.push(format!("point at t={t} is {g:e} off the sphere (tol {tol:e})"));
        }
    }
    let ts: Vec<f64> = params.iter().map(|p| p.0).collect();
    let m = match_params(path, &ts, &rr);
    if !m.ok() {
        out.push(format!(
            "crossings: {}; reference {:?}; spots {:?}",
            fmt_matching(&m),
            rr.zeros.iter().map(|z| z.t).collect::<Vec<_>>(),
            rr.spots
        ));
    }
    for &(ki, zi) in &m.pairs {
        if res.points[ki].tangent != Some(false) {
            out.push(format!("crossing at t={} reported tangent {:?}", rr.zeros[zi].t, res.points[ki].tangent));
        }
    }
    out.extend(check_inside(path, &res.inside, &rr, c, r, band));
    // intersects.
    let st = point_stationary(path, s, c, band, tol);
    let ((dmin, tmin), _) = point_min_max(path, s, &st, c);
    let want = if dmin < r - tol - sl {
        Some(true)
    } else if dmin > r + 2.0 * tol + sl {
        Some(false)
    } else {
        None
    };
    if want.is_some_and(|w| w != res.intersects) {
        out.push(format!("intersects {} but the closest curve point to the center is at {dmin} (t={tmin}), radius {r}", res.intersects));
    }
    if res.intersects != (!res.points.is_empty() || !res.inside.is_empty()) {
        out.push(format!("intersects {} inconsistent with points {} / inside {:?}", res.intersects, res.points.len(), res.inside));
    }
    out
}

/// Inside intervals: well formed, and on every piece of the domain cut at
/// their ends and at the reference crossings the midpoint is inside the
/// ball exactly when reported inside (skipping spots and points within the
/// band of the surface).
fn check_inside(path: &dyn RefPath, inside: &[[f64; 2]], rr: &RefRoots, c: &V3, r: f64, band: f64) -> Vec<String> {
    let mut out = Vec::new();
    let (t0, t1) = path.domain();
    for (i, iv) in inside.iter().enumerate() {
        if !(iv[0] <= iv[1] && iv[0] >= t0 && iv[1] <= t1) {
            out.push(format!("bad inside interval {iv:?}"));
        }
        if i > 0 && inside[i - 1][1] > iv[0] {
            out.push(format!("inside intervals overlap or unsorted: {inside:?}"));
        }
    }
    let mut cuts = vec![t0, t1];
    for iv in inside {
        cuts.push(iv[0]);
        cuts.push(iv[1]);
    }
    cuts.extend(rr.zeros.iter().map(|z| z.t));
    for sp in &rr.spots {
        cuts.push(sp.lo);
        cuts.push(sp.hi);
    }
    cuts.sort_by(|a, b| a.total_cmp(b));
    for w in cuts.windows(2) {
        if w[1] - w[0] <= 1e-13 * (t1 - t0) {
            continue;
        }
        let mid = 0.5 * (w[0] + w[1]);
        if rr.in_spot(mid).is_some() {
            continue;
        }
        let g = dist(&path.eval(mid), c) - r;
        if g.abs() <= band {
            continue;
        }
        let k_in = inside.iter().any(|iv| mid >= iv[0] && mid <= iv[1]);
        if k_in != (g < 0.0) {
            out.push(format!(
                "t={mid} (gap {g:e}) reported {} but is {}; inside {inside:?}",
                if k_in { "inside" } else { "outside" },
                if g < 0.0 { "inside" } else { "outside" }
            ));
            break;
        }
    }
    out
}

/// Sphere `distance` and `signed_distance`.
fn check_sphere_distance(path: &dyn RefPath, curve: &Curve, s: &Samples, c: &V3, r: f64) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, c) + 4.0 * EPS * r;
    let band = band_of(path.size());
    let st = point_stationary(path, s, c, band, tol);
    let ((dmin, tmin), _) = point_min_max(path, s, &st, c);
    let signed = dmin - r;
    let (res, _) = match distance(curve, &sphere(*c, r), tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    match res.signed_distance {
        Some(sd) if (sd - signed).abs() <= tol + sl => {}
        other => out.push(format!("signed_distance {other:?} but reference {signed} (t={tmin})")),
    }
    if signed > tol + sl {
        if (res.distance - signed).abs() > tol + sl || res.intersects {
            out.push(format!("distance {} intersects {} but reference gap {signed}", res.distance, res.intersects));
        }
    } else if signed < -tol - sl {
        if res.distance != 0.0 || !res.intersects {
            out.push(format!("distance {} intersects {} but the curve goes {} deep", res.distance, res.intersects, -signed));
        }
    } else if res.distance > 2.0 * tol {
        out.push(format!("distance {} but reference gap {signed} (within tolerance)", res.distance));
    }
    if let Some((a, _)) = &res.closest {
        out.extend(check_places(path, &[(a.param[0], a.point)], tol, "closest.a"));
    }
    out
}

/// Flat `intersect` (plane in 3D, line in 2D): crossings one to one.
fn check_flat_intersect(path: &dyn RefPath, curve: &Curve, s: &Samples, shape: &Shape, n: &V3, o: &V3) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, o);
    let band = band_of(path.size());
    let rr = flat_crossings(path, s, n, o, band, tol);
    let (res, _) = match intersect(curve, shape, tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    let params: Vec<(f64, V3)> = res.points.iter().map(|p| (p.param[0], p.point)).collect();
    out.extend(check_places(path, &params, tol, "points"));
    let nu = unit(n);
    for &(t, _) in &params {
        let g = dot(&nu, &sub(&path.eval(t), o));
        if g.abs() > tol + sl {
            out.push(format!("point at t={t} is {g:e} off the flat (tol {tol:e})"));
        }
    }
    let ts: Vec<f64> = params.iter().map(|p| p.0).collect();
    let m = match_params(path, &ts, &rr);
    if !m.ok() {
        out.push(format!(
            "crossings: {}; reference {:?}; spots {:?}",
            fmt_matching(&m),
            rr.zeros.iter().map(|z| z.t).collect::<Vec<_>>(),
            rr.spots
        ));
    }
    for &(ki, zi) in &m.pairs {
        if res.points[ki].tangent != Some(false) {
            out.push(format!("crossing at t={} reported tangent {:?}", rr.zeros[zi].t, res.points[ki].tangent));
        }
    }
    if res.intersects == res.points.is_empty() {
        out.push(format!("intersects {} with {} points", res.intersects, res.points.len()));
    }
    out
}

/// Flat `distance`.
fn check_flat_distance(path: &dyn RefPath, curve: &Curve, s: &Samples, shape: &Shape, n: &V3, o: &V3) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, o);
    let band = band_of(path.size());
    let rr = flat_crossings(path, s, n, o, band, tol);
    let (d, td) = flat_distance(path, &rr, n, o);
    let (res, _) = match distance(curve, shape, tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    check_distance_value(path, &res, d, td, tol, sl)
}

fn check_distance_value(path: &dyn RefPath, res: &DistanceResult, d: f64, td: f64, tol: f64, sl: f64) -> Vec<String> {
    let mut out = Vec::new();
    if res.distance == 0.0 {
        if d > tol + sl {
            out.push(format!("distance 0 but reference {d:e} at t={td} (tol {tol:e})"));
        }
    } else if (res.distance - d).abs() > tol + sl {
        out.push(format!("distance {} but reference {} at t={} (diff {:e}, tol {:e})", res.distance, d, td, res.distance - d, tol));
    }
    if res.intersects != (res.distance == 0.0) {
        out.push(format!("intersects {} with distance {}", res.intersects, res.distance));
    }
    match &res.closest {
        Some((a, _)) => out.extend(check_places(path, &[(a.param[0], a.point)], tol, "closest.a")),
        None if res.distance > 0.0 => out.push("no closest pair with distance > 0".into()),
        None => {}
    }
    out
}

/// 3D line `intersect` and `distance`.
fn check_line3_queries(path: &dyn RefPath, curve: &Curve, s: &Samples, o: &V3, dir: &V3, expect_at: Option<f64>) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, o);
    let u = unit(dir);
    let ldist = |t: f64| line_sq(&path.jet(t), o, &u).sqrt();
    let mut out = Vec::new();
    let (res, _) = match intersect(curve, &line(*o, *dir), tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    let params: Vec<(f64, V3)> = res.points.iter().map(|p| (p.param[0], p.point)).collect();
    out.extend(check_places(path, &params, tol, "points"));
    for &(t, _) in &params {
        if ldist(t) > tol + sl {
            out.push(format!("point at t={t} is {:e} from the line (tol {tol:e})", ldist(t)));
        }
    }
    // Two reported points joined by a stretch of curve within 2·tol of the line are one.
    for w in params.windows(2) {
        let (a, b) = (w[0].0, w[1].0);
        let far = (0..=64).any(|i| ldist(a + (b - a) * i as f64 / 64.0) > 2.0 * tol);
        if !far {
            out.push(format!("points at t={a} and t={b} are one meeting reported twice"));
        }
    }
    if let Some(t0) = expect_at {
        let found = params.iter().any(|&(t, _)| {
            let (a, b) = if t < t0 { (t, t0) } else { (t0, t) };
            (0..=64).all(|i| ldist(a + (b - a) * i as f64 / 64.0) <= 2.0 * tol)
        });
        if !found {
            out.push(format!(
                "the meeting at t={t0} (distance {:e}) is not reported; got {:?}",
                ldist(t0),
                params.iter().map(|p| p.0).collect::<Vec<_>>()
            ));
        }
    }
    let (dref, tref) = line_distance(path, s, o, dir);
    match distance(curve, &line(*o, *dir), tol) {
        Ok((d, _)) => out.extend(check_distance_value(path, &d, dref, tref, tol, sl)),
        Err(e) => out.push(e),
    }
    out
}

/// Segment `intersect` and `distance` (2D or 3D).
fn check_segment_queries(
    path: &dyn RefPath,
    curve: &Curve,
    s: &Samples,
    a: &V3,
    b: &V3,
    dim: usize,
    expect_at: Option<f64>,
) -> Vec<String> {
    let tol = tol_of(path);
    let sl = slack(path, a) + slack(path, b);
    let band = band_of(path.size());
    let sdist = |t: f64| {
        let p = path.eval(t);
        dist(&p, &closest_on_segment(a, b, &p))
    };
    let mut out = Vec::new();
    let (res, _) = match intersect(curve, &segment(*a, *b), tol) {
        Ok(x) => x,
        Err(e) => return vec![e],
    };
    let params: Vec<(f64, V3)> = res.points.iter().map(|p| (p.param[0], p.point)).collect();
    out.extend(check_places(path, &params, tol, "points"));
    for &(t, _) in &params {
        if sdist(t) > tol + sl {
            out.push(format!("point at t={t} is {:e} from the segment (tol {tol:e})", sdist(t)));
        }
    }
    if dim == 2 {
        // Crossings of the segment's line whose foot is well inside the segment.
        let d = sub(b, a);
        let n = [-d[1], d[0], 0.0];
        let mut rr = flat_crossings(path, s, &n, a, band, tol);
        let len = norm(&d);
        let ud = unit(&d);
        let mut extra_spots = Vec::new();
        rr.zeros.retain(|z| {
            let along = dot(&sub(&path.eval(z.t), a), &ud);
            if along < -band || along > len + band {
                return false;
            }
            if along < band || along > len - band {
                let sp = norm(&path.jet(z.t).d1).max(1e-300);
                let w = 10.0 * z.allow / sp + 1e-12;
                extra_spots.push(Spot { lo: z.t - w, hi: z.t + w, max_count: 2, gap: 0.0 });
            }
            true
        });
        rr.spots.extend(extra_spots);
        for z in &mut rr.zeros {
            z.spot = rr.spots.iter().position(|sp| z.t >= sp.lo && z.t <= sp.hi);
        }
        let ts: Vec<f64> = params.iter().map(|p| p.0).collect();
        let m = match_params(path, &ts, &rr);
        if !m.ok() {
            out.push(format!("crossings: {}; reference {:?}", fmt_matching(&m), rr.zeros.iter().map(|z| z.t).collect::<Vec<_>>()));
        }
    } else if let Some(t0) = expect_at {
        let found = params.iter().any(|&(t, _)| {
            let (x, y) = if t < t0 { (t, t0) } else { (t0, t) };
            (0..=64).all(|i| sdist(x + (y - x) * i as f64 / 64.0) <= 2.0 * tol)
        });
        if !found {
            out.push(format!(
                "the meeting at t={t0} (distance {:e}) is not reported; got {:?}",
                sdist(t0),
                params.iter().map(|p| p.0).collect::<Vec<_>>()
            ));
        }
    }
    let dref = segment_distance(path, s, a, b, band, tol);
    match distance(curve, &segment(*a, *b), tol) {
        Ok((d, _)) => out.extend(check_distance_value(path, &d, dref, f64::NAN, tol, sl)),
        Err(e) => out.push(e),
    }
    out
}

/// Collects failures of a seeded loop and panics with the first few.
struct Failures {
    name: &'static str,
    cases: usize,
    list: Vec<String>,
}

impl Failures {
    fn new(name: &'static str) -> Self {
        Self { name, cases: 0, list: Vec::new() }
    }
    fn case(&mut self, desc: impl FnOnce() -> String, problems: Vec<String>) {
        self.cases += 1;
        if !problems.is_empty() {
            self.list.push(format!("{}\n    {}", desc(), problems.join("\n    ")));
        }
    }
    fn finish(self) {
        if !self.list.is_empty() {
            let shown: Vec<&String> = self.list.iter().take(8).collect();
            panic!(
                "{}: {} of {} cases failed; first ones:\n{}",
                self.name,
                self.list.len(),
                self.cases,
                shown.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n")
            );
        }
    }
}

fn assert_ok(problems: Vec<String>, what: &str) {
    assert!(problems.is_empty(), "{what}:\n  {}", problems.join("\n  "));
}

// ---------------------------------------------------------------------------
// Closed forms.

const S2: f64 = std::f64::consts::FRAC_1_SQRT_2;

fn quarter_circle() -> RefBezier {
    RefBezier::new(&[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]], &[1.0, S2, 1.0], 2)
}

/// y = x² for x in [-1, 1]: x = 2t - 1.
fn parabola() -> RefBezier {
    RefBezier::polynomial(&[[-1.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 1.0, 0.0]], 2)
}

/// Cusp at t = 1/2: P = (1/2 + 4u³, 3/4 - 3u²), u = t - 1/2.
fn cusp() -> RefBezier {
    RefBezier::polynomial(&[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]], 2)
}

#[test]
fn reference_library_self_check() {
    // The reference itself against closed forms, so that a failing kernel
    // test cannot be blamed on it.
    let qc = quarter_circle();
    for i in 0..=50 {
        let t = i as f64 / 50.0;
        let j = qc.jet(t);
        assert!((norm(&j.p) - 1.0).abs() < 1e-15);
        assert!(dot(&j.p, &j.d1).abs() < 1e-14);
        // |P|² = 1 => P·P'' = -|P'|².
        assert!((dot(&j.p, &j.d2) + dot(&j.d1, &j.d1)).abs() < 1e-13);
        // Derivatives against central differences.
        let h = 1e-6;
        let (a, b) = (qc.eval(t - h), qc.eval(t + h));
        let (da, db) = (qc.jet(t - h).d1, qc.jet(t + h).d1);
        for c in 0..2 {
            assert!(((b[c] - a[c]) / (2.0 * h) - j.d1[c]).abs() < 1e-8, "P' at {t}");
            assert!(((db[c] - da[c]) / (2.0 * h) - j.d2[c]).abs() < 1e-7, "P'' at {t}");
        }
    }
    let p = parabola();
    let s = sample(&p);
    assert!(s.t.len() >= N_UNIFORM);
    let q = [0.0, 1.0, 0.0];
    let st = point_stationary(&p, &s, &q, band_of(p.size()), tol_of(&p));
    let ts: Vec<f64> = st.zeros.iter().map(|z| z.t).collect();
    let r = (0.5f64).sqrt();
    let want = [(1.0 - r) / 2.0, 0.5, (1.0 + r) / 2.0];
    assert_eq!(ts.len(), 3, "{ts:?}");
    for (a, b) in ts.iter().zip(want) {
        assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    }
    assert!(st.zeros[0].rising && !st.zeros[1].rising && st.zeros[2].rising);
    let ((dmin, _), (dmax, _)) = point_min_max(&p, &s, &st, &q);
    assert!((dmin - 0.75f64.sqrt()).abs() < 1e-15 && (dmax - 1.0).abs() < 1e-15);
    // Sphere crossings of the parabola with y = 1/4 circle... the disk of radius 1 at (0, 1).
    let rr = sphere_crossings(&p, &s, &[0.0, 1.0, 0.0], 1.0, band_of(p.size()), tol_of(&p));
    // x² + (x² - 1)² = 1 => x²(x² - 1) = 0 => x = 0 (inside? e = 0: tangent from inside) and x = ±1 (ends).
    assert!(rr.zeros.iter().all(|z| z.spot.is_some()), "{rr:?}");
    // A cusp: e has a triple zero where the sphere boundary crosses it.
    let cu = cusp();
    let sc = sample(&cu);
    let rr = sphere_crossings(&cu, &sc, &[0.6, 0.75, 0.0], 0.1, band_of(cu.size()), tol_of(&cu));
    let ts: Vec<f64> = rr.zeros.iter().map(|z| z.t).collect();
    assert_eq!(ts.len(), 2, "{ts:?}");
    assert!((ts[0] - 0.5).abs() < 1e-5, "{ts:?}");
    // Random curves: every sign change between samples was found by the
    // monotone-segment logic (the safety net never had to repair).
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..40 {
        let c = random_curve(&mut rng);
        let s = sample(&c);
        let q = c.eval(rng.gen_range(0.0..1.0));
        let center = axpy(&q, 0.3 * c.size(), &random_unit(&mut rng, c.dim));
        let rr = sphere_crossings(&c, &s, &center, 0.4 * c.size(), band_of(c.size()), tol_of(&c));
        assert_eq!(rr.repaired, 0, "{}", describe(&c));
        let st = point_stationary(&c, &s, &center, band_of(c.size()), tol_of(&c));
        assert_eq!(st.repaired, 0, "{}", describe(&c));
    }
}

#[test]
fn quarter_circle_from_its_center_is_one_stretch() {
    let qc = quarter_circle();
    let curve = qc.to_kernel();
    let tol = tol_of(&qc);
    let (res, stats) = extrema(&curve, &point([0.0, 0.0, 0.0]), tol).unwrap();
    assert_eq!(res.extrema.len(), 1, "expected one stretch, got {:?}", res.extrema);
    let iv = res.extrema[0].param_interval.expect("a param_interval stretch");
    assert!(iv[0] <= 1e-6 && iv[1] >= 1.0 - 1e-6, "stretch {iv:?} should cover [0, 1]");
    assert!((norm(&res.extrema[0].point) - 1.0).abs() <= tol);
    assert!((norm(&res.min.point) - 1.0).abs() <= tol && (norm(&res.max.point) - 1.0).abs() <= tol);
    let _ = stats.subdivisions;
}

#[test]
fn quarter_circle_from_its_center_distance_is_one() {
    let qc = quarter_circle();
    let tol = tol_of(&qc);
    let (res, _) = distance(&qc.to_kernel(), &point([0.0, 0.0, 0.0]), tol).unwrap();
    assert!((res.distance - 1.0).abs() <= tol, "distance {}", res.distance);
    assert!(!res.intersects);
    let (a, _) = res.closest.expect("closest pair");
    assert!((norm(&a.point) - 1.0).abs() <= tol);
    assert!(dist(&qc.eval(a.param[0]), &a.point) <= tol);
}

#[test]
fn quarter_circle_from_other_points() {
    let qc = quarter_circle();
    let curve = qc.to_kernel();
    let tol = tol_of(&qc);
    let s = sample(&qc);
    // The projection falls on the arc: distance | |q| - 1 |, one stationary point (a min) at q/|q|.
    for q in [[0.3, 0.4, 0.0], [0.1, 0.05, 0.0], [2.0, 1.5, 0.0], [0.5, 3.0, 0.0], [1e-3, 2e-3, 0.0], [0.999, 0.001, 0.0]] {
        let nq = norm(&q);
        let foot = scale(&q, 1.0 / nq);
        let (d, _) = distance(&curve, &point(q), tol).unwrap();
        assert!((d.distance - (nq - 1.0).abs()).abs() <= tol, "q {q:?}: distance {} want {}", d.distance, (nq - 1.0).abs());
        let (a, _) = d.closest.unwrap();
        assert!(dist(&a.point, &foot) <= 1e-6, "q {q:?}: closest {:?} want {foot:?}", a.point);
        let (e, _) = extrema(&curve, &point(q), tol).unwrap();
        assert_eq!(e.extrema.len(), 1, "q {q:?}: {:?}", e.extrema);
        assert_eq!(e.extrema[0].kind, Some(ExtremumKind::Min), "q {q:?}");
        assert!(dist(&e.extrema[0].point, &foot) <= 1e-6, "q {q:?}: {:?}", e.extrema[0].point);
        assert_ok(check_point_extrema(&qc, &curve, &s, &q), &format!("q {q:?}"));
    }
    // The projection misses the arc: the global min is an end point; the
    // one stationary point is a max at the antipode of q's direction.
    let q = [-0.5, -0.2, 0.0];
    let (d, _) = distance(&curve, &point(q), tol).unwrap();
    assert!((d.distance - (0.25f64 + 1.44).sqrt()).abs() <= tol, "distance {}", d.distance);
    let (e, _) = extrema(&curve, &point(q), tol).unwrap();
    assert_eq!(e.extrema.len(), 1, "{:?}", e.extrema);
    assert_eq!(e.extrema[0].kind, Some(ExtremumKind::Max));
    let anti = scale(&q, -1.0 / norm(&q));
    assert!(dist(&e.extrema[0].point, &anti) <= 1e-6);
    assert!((e.min.param[0] - 1.0).abs() <= 1e-12, "global min at the end t = 1, got {:?}", e.min);
    assert!((dist(&e.max.point, &q) - (1.0 + norm(&q))).abs() <= tol);
}

#[test]
fn parabola_closest_points() {
    let p = parabola();
    let curve = p.to_kernel();
    let tol = tol_of(&p);
    let s = sample(&p);
    // Above the vertex, below the center of curvature (0, 1/2): the vertex.
    let (d, _) = distance(&curve, &point([0.0, 0.25, 0.0]), tol).unwrap();
    assert!((d.distance - 0.25).abs() <= tol);
    assert!((d.closest.unwrap().0.param[0] - 0.5).abs() <= 1e-9);
    let (e, _) = extrema(&curve, &point([0.0, 0.25, 0.0]), tol).unwrap();
    assert_eq!(e.extrema.len(), 1, "{:?}", e.extrema);
    // Above the center of curvature: min, max (vertex), min at x = ±√½.
    let q = [0.0, 1.0, 0.0];
    let (d, _) = distance(&curve, &point(q), tol).unwrap();
    assert!((d.distance - 0.75f64.sqrt()).abs() <= tol, "{}", d.distance);
    let (e, _) = extrema(&curve, &point(q), tol).unwrap();
    let r = 0.5f64.sqrt();
    let want = [((1.0 - r) / 2.0, ExtremumKind::Min), (0.5, ExtremumKind::Max), ((1.0 + r) / 2.0, ExtremumKind::Min)];
    assert_eq!(e.extrema.len(), 3, "{:?}", e.extrema);
    for (got, (t, k)) in e.extrema.iter().zip(want) {
        assert!((got.param[0] - t).abs() <= 1e-9, "{:?} vs {t}", got.param);
        assert_eq!(got.kind, Some(k), "at {t}");
    }
    // Along the normal at x0 = 1/2 (foot (1/2, 1/4), t = 3/4), both sides.
    let foot = [0.5, 0.25, 0.0];
    let nrm = [-S2, S2, 0.0];
    for lam in [0.1, -0.3, 1e-6, -1e-6] {
        let q = axpy(&foot, lam, &nrm);
        let (d, _) = distance(&curve, &point(q), tol).unwrap();
        assert!((d.distance - lam.abs()).abs() <= tol, "lambda {lam}: {}", d.distance);
        assert!((d.closest.unwrap().0.param[0] - 0.75).abs() <= 1e-8, "lambda {lam}");
        assert_ok(check_point_distance(&p, &curve, &s, &q), &format!("lambda {lam}"));
        assert_ok(check_point_extrema(&p, &curve, &s, &q), &format!("lambda {lam}"));
    }
    // On the curve: distance 0, intersects.
    let (d, _) = distance(&curve, &point([0.25, 0.0625, 0.0]), tol).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(d.intersects);
}

#[test]
fn lone_tangent_circles_are_one_tangent_point() {
    // Segment y = 0 and the unit circle at (0, 1): e = (2t - 1)².
    let seg = RefBezier::polynomial(&[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 2);
    let tol = tol_of(&seg);
    let (res, _) = intersect(&seg.to_kernel(), &sphere([0.0, 1.0, 0.0], 1.0), tol).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(true));
    assert!((res.points[0].param[0] - 0.5).abs() <= 1e-8);
    assert!(res.intersects);
    // The parabola and circles tangent at its vertex, inside (r < 1/2) and outside.
    let p = parabola();
    let tol = tol_of(&p);
    for (c, r) in [([0.0, 0.25, 0.0], 0.25), ([0.0, 0.4, 0.0], 0.4), ([0.0, -0.4, 0.0], 0.4), ([0.0, -3.0, 0.0], 3.0)] {
        let (res, _) = intersect(&p.to_kernel(), &sphere(c, r), tol).unwrap();
        assert_eq!(res.points.len(), 1, "circle {c:?} {r}: {:?}", res.points);
        assert_eq!(res.points[0].tangent, Some(true), "circle {c:?} {r}");
        assert!((res.points[0].param[0] - 0.5).abs() <= 1e-6, "circle {c:?} {r}: {:?}", res.points[0].param);
        assert!(res.intersects);
        let (d, _) = distance(&p.to_kernel(), &sphere(c, r), tol).unwrap();
        assert_eq!(d.distance, 0.0);
        assert!(d.signed_distance.unwrap().abs() <= tol);
        assert!(touches(&p.to_kernel(), &sphere(c, r), tol).unwrap().maybe);
    }
}

#[test]
fn constructed_tangent_spheres() {
    // A sphere on the convex side of a random curve, tangent at t0 (up to the
    // rounding of its center): one touching (or, within what double
    // precision decides, two crossings at the spot), never none.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut f = Failures::new("constructed_tangent_spheres");
    let mut n = 0;
    while n < 120 {
        let c = random_curve(&mut rng);
        let t0 = rng.gen_range(0.05..0.95);
        let j = c.jet(t0);
        let sp = norm(&j.d1);
        if sp < 1e-3 * c.size() {
            continue;
        }
        let tan = scale(&j.d1, 1.0 / sp);
        // Curvature normal direction (P'' without its tangential part).
        let k = axpy(&j.d2, -dot(&j.d2, &tan), &tan);
        let nrm = if norm(&k) > 1e-9 * norm(&j.d2) {
            scale(&k, -1.0 / norm(&k))
        } else {
            let r = random_unit(&mut rng, c.dim);
            unit(&axpy(&r, -dot(&r, &tan), &tan))
        };
        let r = c.size() * rng.gen_range(0.01..0.3);
        let center = axpy(&j.p, r, &nrm);
        let s = sample(&c);
        let tol = tol_of(&c);
        let rr = sphere_crossings(&c, &s, &center, r, band_of(c.size()), tol);
        // Only lone tangencies: nothing else of the curve crosses the sphere.
        let spot = rr.in_spot(t0);
        if spot.is_none() || rr.zeros.iter().any(|z| z.spot != spot) || rr.spots.len() != 1 {
            continue;
        }
        n += 1;
        let curve = c.to_kernel();
        let mut problems = check_sphere_intersect(&c, &curve, &s, &center, r);
        match intersect(&curve, &sphere(center, r), tol) {
            Ok((res, _)) => {
                if res.points.is_empty() || res.points.len() > 2 {
                    problems.push(format!("{} points at a tangency (t0 = {t0}): {:?}", res.points.len(), res.points));
                }
                if res.points.len() == 1 && res.points[0].tangent != Some(true) {
                    problems.push(format!("the lone touching at t0 = {t0} is reported as a crossing: {:?}", res.points[0]));
                }
            }
            Err(e) => problems.push(e),
        }
        f.case(|| format!("tangent sphere center {center:?} radius {r} at t0 {t0}; {}", describe(&c)), problems);
    }
    f.finish();
}

#[test]
fn two_crossings_1e7_apart_are_both_found() {
    // A segment through the center of a disk of radius 5e-8: crossings at
    // t = 1/2 ± 5e-8. The depth 5e-8 is 50 × the tolerance: decidable.
    let seg = RefBezier::polynomial(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 2);
    let tol = tol_of(&seg);
    let (res, _) = intersect(&seg.to_kernel(), &sphere([0.5, 0.0, 0.0], 5e-8), tol).unwrap();
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    assert!((res.points[0].param[0] - (0.5 - 5e-8)).abs() <= 2e-9, "{:?}", res.points);
    assert!((res.points[1].param[0] - (0.5 + 5e-8)).abs() <= 2e-9, "{:?}", res.points);
    assert!(res.points.iter().all(|p| p.tangent == Some(false)));
    assert_eq!(res.inside.len(), 1);
    // A rational cubic in 3D through a tiny sphere centered on it, crossing
    // about 1e-7 apart in parameter.
    let c = RefBezier::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [2.0, -1.0, 1.0], [3.0, 0.5, -0.5]], &[1.0, 3.0, 0.5, 2.0], 3);
    let t0 = 0.37;
    let j = c.jet(t0);
    let r = 0.5e-7 * norm(&j.d1);
    let s = sample(&c);
    let tol = tol_of(&c);
    let rr = sphere_crossings(&c, &s, &j.p, r, 1e-3 * tol, tol);
    assert_eq!(rr.zeros.len(), 2, "reference {rr:?}");
    let (res, _) = intersect(&c.to_kernel(), &sphere(j.p, r), tol).unwrap();
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    for (p, z) in res.points.iter().zip(&rr.zeros) {
        assert!((p.param[0] - z.t).abs() <= 1e-9, "{:?} vs {}", p.param, z.t);
        assert_eq!(p.tangent, Some(false));
    }
    assert!((res.points[1].param[0] - res.points[0].param[0] - 1e-7).abs() < 1e-8);
}

#[test]
fn curve_lying_on_a_circle() {
    // The quarter circle on the unit circle: inside along all of it, no swarm.
    let qc = quarter_circle();
    let tol = tol_of(&qc);
    let (res, stats) = intersect(&qc.to_kernel(), &sphere([0.0, 0.0, 0.0], 1.0), tol).unwrap();
    assert!(res.intersects);
    assert!(res.points.len() <= 2, "a swarm of points: {:?}", res.points);
    assert_eq!(res.inside.len(), 1, "{:?}", res.inside);
    assert!(res.inside[0][0] <= 1e-9 && res.inside[0][1] >= 1.0 - 1e-9, "{:?}", res.inside);
    let _ = stats.subdivisions;
    let (d, _) = distance(&qc.to_kernel(), &sphere([0.0, 0.0, 0.0], 1.0), tol).unwrap();
    assert_eq!(d.distance, 0.0);
    assert!(d.intersects);
    assert!(d.signed_distance.unwrap().abs() <= tol);
    assert!(touches(&qc.to_kernel(), &sphere([0.0, 0.0, 0.0], 1.0), tol).unwrap().maybe);
    // Slightly larger: wholly inside; slightly smaller: wholly outside.
    let (res, _) = intersect(&qc.to_kernel(), &sphere([0.0, 0.0, 0.0], 1.0 + 1e-3), tol).unwrap();
    assert!(res.points.is_empty() && res.inside == vec![[0.0, 1.0]] && res.intersects, "{res:?}");
    let (res, _) = intersect(&qc.to_kernel(), &sphere([0.0, 0.0, 0.0], 1.0 - 1e-3), tol).unwrap();
    assert!(res.points.is_empty() && res.inside.is_empty() && !res.intersects, "{res:?}");
    // A 3D arc of radius 1 in the plane z = 1/2 lies on the sphere of radius √(5/4) at the origin.
    let arc = RefBezier::new(&[[1.0, 0.0, 0.5], [1.0, 1.0, 0.5], [0.0, 1.0, 0.5]], &[1.0, S2, 1.0], 3);
    let tol = tol_of(&arc);
    let big = 1.25f64.sqrt();
    let (res, _) = intersect(&arc.to_kernel(), &sphere([0.0, 0.0, 0.0], big), tol).unwrap();
    assert!(res.intersects && res.points.len() <= 2, "{res:?}");
    assert_eq!(res.inside.len(), 1, "{:?}", res.inside);
    assert!(res.inside[0][0] <= 1e-9 && res.inside[0][1] >= 1.0 - 1e-9, "{:?}", res.inside);
    let (d, _) = distance(&arc.to_kernel(), &point([0.0, 0.0, 0.5]), tol).unwrap();
    assert!((d.distance - 1.0).abs() <= tol);
}

#[test]
fn arc_in_3d_from_its_center_is_one_stretch() {
    let arc = RefBezier::new(&[[1.0, 0.0, 0.5], [1.0, 1.0, 0.5], [0.0, 1.0, 0.5]], &[1.0, S2, 1.0], 3);
    let tol = tol_of(&arc);
    let (e, _) = extrema(&arc.to_kernel(), &point([0.0, 0.0, 0.5]), tol).unwrap();
    assert_eq!(e.extrema.len(), 1, "expected one stretch, got {:?}", e.extrema);
    let iv = e.extrema[0].param_interval.expect("a param_interval stretch");
    assert!(iv[0] <= 1e-6 && iv[1] >= 1.0 - 1e-6, "stretch {iv:?} should cover [0, 1]");
}

#[test]
fn cusp_queries() {
    let c = cusp();
    let curve = c.to_kernel();
    let tol = tol_of(&c);
    let s = sample(&c);
    let tip = [0.5, 0.75, 0.0];
    assert!(dist(&c.eval(0.5), &tip) < 1e-15 && norm(&c.jet(0.5).d1) < 1e-14);
    // At the tip and above it (outside the cusp): the tip, at distance a.
    for a in [0.0, 1e-6, 0.1, 0.5] {
        let q = [0.5, 0.75 + a, 0.0];
        let (d, _) = distance(&curve, &point(q), tol).unwrap();
        let want = if a <= tol { 0.0 } else { a };
        assert!((d.distance - want).abs() <= tol, "a = {a}: {}", d.distance);
        assert_ok(check_point_distance(&c, &curve, &s, &q), &format!("a = {a}"));
        if a > 0.0 {
            assert_ok(check_point_extrema(&c, &curve, &s, &q), &format!("a = {a}"));
        }
    }
    // Below the tip, between the branches: min, max (the cusp), min.
    let b = 0.3;
    let q = [0.5, 0.75 - b, 0.0];
    let u2 = (-36.0 + (1296.0f64 + 4608.0 * b).sqrt()) / 192.0;
    let u = u2.sqrt();
    let dmin = (16.0 * u2 * u2 * u2 + (3.0 * u2 - b).powi(2)).sqrt();
    let (d, _) = distance(&curve, &point(q), tol).unwrap();
    assert!((d.distance - dmin).abs() <= tol, "{} vs {dmin}", d.distance);
    let (e, _) = extrema(&curve, &point(q), tol).unwrap();
    assert_eq!(e.extrema.len(), 3, "{:?}", e.extrema);
    let want = [(0.5 - u, ExtremumKind::Min), (0.5, ExtremumKind::Max), (0.5 + u, ExtremumKind::Min)];
    for (got, (t, k)) in e.extrema.iter().zip(want) {
        assert!((got.param[0] - t).abs() <= 1e-7, "{:?} vs {t}", got.param);
        assert_eq!(got.kind, Some(k), "at {t}");
    }
    assert_ok(check_point_extrema(&c, &curve, &s, &q), "below the tip");
    // A circle above the tip, touching it: e = 16u⁶ + 9u⁴ + 6Ru², one touching.
    let (res, _) = intersect(&curve, &sphere([0.5, 0.85, 0.0], 0.1), tol).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(true));
    assert!((res.points[0].param[0] - 0.5).abs() <= 1e-3, "{:?}", res.points);
}

#[test]
fn cusp_crossing_at_the_tip_is_a_point() {
    let c = cusp();
    let curve = c.to_kernel();
    let tol = tol_of(&c);
    let s = sample(&c);
    // A circle beside the tip: e = u³(16u³ + 9u - 8R), a triple zero at the
    // cusp (a crossing: the curve enters the disk there) and a simple one at u1.
    let r = 0.1;
    let (res, _) = intersect(&curve, &sphere([0.6, 0.75, 0.0], r), tol).unwrap();
    let u1 = bisect(&|u: f64| 16.0 * u * u * u + 9.0 * u - 8.0 * r, 0.0, 0.5);
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    assert!((res.points[0].param[0] - 0.5).abs() <= 1e-4, "{:?}", res.points);
    assert!((res.points[1].param[0] - (0.5 + u1)).abs() <= 1e-9, "{:?}", res.points);
    assert!(res.points.iter().all(|p| p.tangent == Some(false)), "{:?}", res.points);
    assert_eq!(res.inside.len(), 1, "{:?}", res.inside);
    assert!((res.inside[0][0] - 0.5).abs() <= 1e-4 && (res.inside[0][1] - (0.5 + u1)).abs() <= 1e-9, "{:?}", res.inside);
    assert_ok(check_sphere_intersect(&c, &curve, &s, &[0.6, 0.75, 0.0], r), "beside the tip");
}

#[test]
fn degree_one_curves() {
    let seg = RefBezier::polynomial(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]], 3);
    let curve = seg.to_kernel();
    let tol = tol_of(&seg);
    let s = sample(&seg);
    // Crossings of the ball at (1, 1/2, 0), radius 1: 2t - 1 = ±√¾.
    let h = 0.75f64.sqrt();
    let (res, _) = intersect(&curve, &sphere([1.0, 0.5, 0.0], 1.0), tol).unwrap();
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    assert!((res.points[0].param[0] - (1.0 - h) / 2.0).abs() <= 1e-9 && (res.points[1].param[0] - (1.0 + h) / 2.0).abs() <= 1e-9);
    assert_eq!(res.inside.len(), 1);
    assert!((res.inside[0][0] - (1.0 - h) / 2.0).abs() <= 1e-9 && (res.inside[0][1] - (1.0 + h) / 2.0).abs() <= 1e-9);
    // Wholly inside, wholly outside.
    let (res, _) = intersect(&curve, &sphere([1.0, 0.0, 0.0], 5.0), tol).unwrap();
    assert!(res.points.is_empty() && res.inside == vec![[0.0, 1.0]] && res.intersects, "{res:?}");
    let (res, _) = intersect(&curve, &sphere([1.0, 3.0, 0.0], 1.0), tol).unwrap();
    assert!(res.points.is_empty() && res.inside.is_empty() && !res.intersects, "{res:?}");
    let (d, _) = distance(&curve, &sphere([1.0, 3.0, 0.0], 1.0), tol).unwrap();
    assert!((d.distance - 2.0).abs() <= tol && (d.signed_distance.unwrap() - 2.0).abs() <= tol);
    let (d, _) = distance(&curve, &sphere([1.0, 0.5, 0.0], 1.0), tol).unwrap();
    assert!(d.distance == 0.0 && (d.signed_distance.unwrap() + 0.5).abs() <= tol);
    // A rational segment (weights 1, 4): s = 4t / (1 + 3t) along the segment.
    let rs = RefBezier::new(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]], &[1.0, 4.0], 3);
    let (res, _) = intersect(&rs.to_kernel(), &sphere([1.0, 0.5, 0.0], 1.0), tol).unwrap();
    let back = |s: f64| s / (4.0 - 3.0 * s);
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    assert!((res.points[0].param[0] - back((1.0 - h) / 2.0)).abs() <= 1e-9, "{:?}", res.points);
    assert!((res.points[1].param[0] - back((1.0 + h) / 2.0)).abs() <= 1e-9, "{:?}", res.points);
    // Point: foot at t = 1/2, one min.
    let (d, _) = distance(&curve, &point([1.0, 1.0, 0.0]), tol).unwrap();
    assert!((d.distance - 1.0).abs() <= tol);
    let (e, _) = extrema(&curve, &point([1.0, 1.0, 0.0]), tol).unwrap();
    assert_eq!(e.extrema.len(), 1, "{:?}", e.extrema);
    assert!((e.extrema[0].param[0] - 0.5).abs() <= 1e-9 && e.extrema[0].kind == Some(ExtremumKind::Min));
    assert_ok(check_point_extrema(&seg, &curve, &s, &[1.0, 1.0, 0.0]), "segment extrema");
    // Foot beyond the end: no stationary point, min at t = 1.
    let (e, _) = extrema(&curve, &point([3.0, 1.0, 0.0]), tol).unwrap();
    assert!(e.extrema.is_empty(), "{:?}", e.extrema);
    assert!((e.min.param[0] - 1.0).abs() <= 1e-12 && (dist(&e.min.point, &[3.0, 1.0, 0.0]) - 2f64.sqrt()).abs() <= tol);
    // Plane z = 0 crossed at t = 1/4; the plane z = 5 at distance 2 from the end.
    let zs = RefBezier::polynomial(&[[0.0, 0.0, -1.0], [1.0, 1.0, 3.0]], 3);
    let tol = tol_of(&zs);
    let (res, _) = intersect(&zs.to_kernel(), &plane([0.0, 0.0, 0.0], [0.0, 0.0, 3.0]), tol).unwrap();
    assert_eq!(res.points.len(), 1);
    assert!((res.points[0].param[0] - 0.25).abs() <= 1e-12 && res.points[0].tangent == Some(false));
    let (d, _) = distance(&zs.to_kernel(), &plane([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]), tol).unwrap();
    assert!((d.distance - 2.0).abs() <= tol);
    // 2D line y = 1/2 crosses (0,0)-(1,1) at t = 1/2.
    let diag = RefBezier::polynomial(&[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]], 2);
    let tol = tol_of(&diag);
    let (res, _) = intersect(&diag.to_kernel(), &line([0.0, 0.5, 0.0], [1.0, 0.0, 0.0]), tol).unwrap();
    assert_eq!(res.points.len(), 1);
    assert!((res.points[0].param[0] - 0.5).abs() <= 1e-12);
    let (d, _) = distance(&diag.to_kernel(), &line([0.0, 2.0, 0.0], [1.0, 0.0, 0.0]), tol).unwrap();
    assert!((d.distance - 1.0).abs() <= tol);
}

#[test]
fn end_points_exactly_on_the_sphere() {
    let tol_case = |c: &RefBezier| tol_of(c);
    // Both ends on the circle, inside between.
    let s1 = RefBezier::polynomial(&[[2.0, 0.0, 0.0], [4.0, 0.0, 0.0]], 2);
    let (res, _) = intersect(&s1.to_kernel(), &sphere([3.0, 0.0, 0.0], 1.0), tol_case(&s1)).unwrap();
    let ts: Vec<f64> = res.points.iter().map(|p| p.param[0]).collect();
    assert_eq!(ts, vec![0.0, 1.0], "{:?}", res.points);
    assert_eq!(res.inside, vec![[0.0, 1.0]]);
    // Only the end t = 1 reaches the circle.
    let s2 = RefBezier::polynomial(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]], 2);
    let (res, _) = intersect(&s2.to_kernel(), &sphere([3.0, 0.0, 0.0], 1.0), tol_case(&s2)).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].param[0], 1.0);
    assert!(res.intersects);
    assert!(res.inside.iter().all(|iv| iv[0] >= 1.0 - 1e-9), "{:?}", res.inside);
    let (d, _) = distance(&s2.to_kernel(), &sphere([3.0, 0.0, 0.0], 1.0), tol_case(&s2)).unwrap();
    assert!(d.distance == 0.0 && d.intersects);
    // The end t = 0 on the circle, the rest inside.
    let s3 = RefBezier::polynomial(&[[2.0, 0.0, 0.0], [3.0, 0.0, 0.0]], 2);
    let (res, _) = intersect(&s3.to_kernel(), &sphere([3.0, 0.0, 0.0], 1.0), tol_case(&s3)).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].param[0], 0.0);
    assert_eq!(res.inside, vec![[0.0, 1.0]]);
}

#[test]
fn prop_end_points_on_the_sphere() {
    // Random rational curves with an end on a sphere (gap ~1e-16, far
    // within tolerance) and a non-grazing direction there: exactly one
    // point at that end.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut f = Failures::new("prop_end_points_on_the_sphere");
    let mut n = 0;
    while n < 150 {
        let c = random_curve(&mut rng);
        let end = if rng.gen_bool(0.5) { 0.0 } else { 1.0 };
        let j = c.jet(end);
        let center = axpy(&j.p, c.size() * rng.gen_range(0.05..0.5), &random_unit(&mut rng, c.dim));
        let r = dist(&j.p, &center);
        let radial = unit(&sub(&j.p, &center));
        if norm(&j.d1) == 0.0 || dot(&unit(&j.d1), &radial).abs() < 0.05 {
            continue;
        }
        let s = sample(&c);
        let tol = tol_of(&c);
        let rr = sphere_crossings(&c, &s, &center, r, band_of(c.size()), tol);
        // Only ends whose spot holds nothing else.
        let Some(sp) = rr.in_spot(end) else { continue };
        if rr.zeros.iter().filter(|z| z.spot == Some(sp)).count() > 1 {
            continue;
        }
        n += 1;
        let curve = c.to_kernel();
        let mut problems = check_sphere_intersect(&c, &curve, &s, &center, r);
        if let Ok((res, _)) = intersect(&curve, &sphere(center, r), tol) {
            let at_end = res.points.iter().filter(|p| rr.in_spot(p.param[0]) == Some(sp)).count();
            if at_end != 1 {
                problems.push(format!(
                    "{at_end} points at the end t = {end} on the sphere; got {:?}",
                    res.points.iter().map(|p| p.param[0]).collect::<Vec<_>>()
                ));
            }
        }
        f.case(|| format!("end {end} on sphere {center:?} r {r}; {}", describe(&c)), problems);
    }
    f.finish();
}

#[test]
fn crossing_at_a_joint_is_reported_once() {
    // (0,0)-(1,0) on [0,1], (1,0)-(1,1) on [1,2]; the circle at (2,1) of
    // radius √2 is entered exactly at the joint (1,0).
    let a = RefBezier::polynomial(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 2);
    let b = RefBezier::polynomial(&[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]], 2);
    let sp = RefSpline { pieces: vec![(a, 0.0, 1.0), (b, 1.0, 2.0)] };
    let curve = sp.to_kernel();
    let tol = tol_of(&sp);
    let c = [2.0, 1.0, 0.0];
    let r = 2f64.sqrt();
    let (res, _) = intersect(&curve, &sphere(c, r), tol).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert!((res.points[0].param[0] - 1.0).abs() <= 1e-9);
    assert_eq!(res.inside.len(), 1, "{:?}", res.inside);
    assert!((res.inside[0][0] - 1.0).abs() <= 1e-9 && res.inside[0][1] == 2.0, "{:?}", res.inside);
    let s = sample(&sp);
    assert_ok(check_point_distance(&sp, &curve, &s, &[1.5, -0.5, 0.0]), "joint point distance");
    let (d, _) = distance(&curve, &point([1.5, -0.5, 0.0]), tol).unwrap();
    assert!((d.distance - 0.5f64.sqrt()).abs() <= tol, "{}", d.distance);
}

/// z(t) as a cubic in the Bernstein basis from its power coefficients.
fn cubic_bernstein(a: [f64; 4]) -> [f64; 4] {
    [a[0], a[0] + a[1] / 3.0, a[0] + 2.0 * a[1] / 3.0 + a[2] / 3.0, a[0] + a[1] + a[2] + a[3]]
}

#[test]
fn plane_closed_forms() {
    // z = (t - 0.2)(t - 0.5)(t - 0.9) = t³ - 1.6t² + 0.73t - 0.09.
    let z = cubic_bernstein([-0.09, 0.73, -1.6, 1.0]);
    let c = RefBezier::polynomial(&[[0.0, 0.0, z[0]], [1.0, 1.0, z[1]], [2.0, -1.0, z[2]], [3.0, 0.5, z[3]]], 3);
    let curve = c.to_kernel();
    let tol = tol_of(&c);
    let s = sample(&c);
    for nrm in [[0.0, 0.0, 1.0], [0.0, 0.0, -2.0]] {
        let (res, _) = intersect(&curve, &plane([5.0, -3.0, 0.0], nrm), tol).unwrap();
        let ts: Vec<f64> = res.points.iter().map(|p| p.param[0]).collect();
        assert_eq!(ts.len(), 3, "{ts:?}");
        for (t, w) in ts.iter().zip([0.2, 0.5, 0.9]) {
            assert!((t - w).abs() <= 1e-9, "{ts:?}");
        }
        assert!(res.points.iter().all(|p| p.tangent == Some(false)));
        assert_ok(check_flat_intersect(&c, &curve, &s, &plane([5.0, -3.0, 0.0], nrm), &nrm, &[5.0, -3.0, 0.0]), "cubic vs z = 0");
    }
    // Plane z = 0.5: the curve's highest point is the end z(1) = 0.04.
    let (d, _) = distance(&curve, &plane([0.0, 0.0, 0.5], [0.0, 0.0, 1.0]), tol).unwrap();
    assert!((d.distance - 0.46).abs() <= tol, "{}", d.distance);
    // Extrema of the signed distance: z' = 3t² - 3.2t + 0.73.
    let (e, _) = extrema(&curve, &plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), tol).unwrap();
    let disc = (3.2f64 * 3.2 - 12.0 * 0.73).sqrt();
    let want = [((3.2 - disc) / 6.0, ExtremumKind::Max), ((3.2 + disc) / 6.0, ExtremumKind::Min)];
    assert_eq!(e.extrema.len(), 2, "{:?}", e.extrema);
    for (got, (t, k)) in e.extrema.iter().zip(want) {
        assert!((got.param[0] - t).abs() <= 1e-8, "{:?} vs {t}", got.param);
        assert_eq!(got.kind, Some(k));
    }
    // z = (t - 1/2)²: touching at t = 1/2.
    let c2 = RefBezier::polynomial(&[[0.0, 0.0, 0.25], [1.0, 1.0, -0.25], [2.0, 0.0, 0.25]], 3);
    let (res, _) = intersect(&c2.to_kernel(), &plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), tol_of(&c2)).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(true));
    assert!((res.points[0].param[0] - 0.5).abs() <= 1e-8);
    let (d, _) = distance(&c2.to_kernel(), &plane([0.0, 0.0, -0.1], [0.0, 0.0, 1.0]), tol_of(&c2)).unwrap();
    assert!((d.distance - 0.1).abs() <= tol_of(&c2));
}

#[test]
fn line_and_segment_closed_forms() {
    let p = parabola();
    let curve = p.to_kernel();
    let tol = tol_of(&p);
    let s = sample(&p);
    // 2D line y = 1/4: x = ±1/2, t = 1/4, 3/4.
    let (res, _) = intersect(&curve, &line([0.0, 0.25, 0.0], [3.0, 0.0, 0.0]), tol).unwrap();
    let ts: Vec<f64> = res.points.iter().map(|p| p.param[0]).collect();
    assert_eq!(ts.len(), 2, "{ts:?}");
    assert!((ts[0] - 0.25).abs() <= 1e-9 && (ts[1] - 0.75).abs() <= 1e-9, "{ts:?}");
    // Tangent line y = 0.
    let (res, _) = intersect(&curve, &line([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), tol).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(true));
    let (d, _) = distance(&curve, &line([7.0, -1.0, 0.0], [-2.0, 0.0, 0.0]), tol).unwrap();
    assert!((d.distance - 1.0).abs() <= tol);
    // Segments.
    let (res, _) = intersect(&curve, &segment([-2.0, 0.25, 0.0], [2.0, 0.25, 0.0]), tol).unwrap();
    assert_eq!(res.points.len(), 2, "{:?}", res.points);
    let (res, _) = intersect(&curve, &segment([0.0, 0.25, 0.0], [2.0, 0.25, 0.0]), tol).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert!((res.points[0].param[0] - 0.75).abs() <= 1e-9);
    let (d, _) = distance(&curve, &segment([-0.5, -1.0, 0.0], [0.5, -1.0, 0.0]), tol).unwrap();
    assert!((d.distance - 1.0).abs() <= tol);
    assert_ok(check_segment_queries(&p, &curve, &s, &[2.0, 0.0, 0.0], &[3.0, 0.0, 0.0], 2, None), "segment (2,0)-(3,0)");
    assert_ok(check_segment_queries(&p, &curve, &s, &[-0.3, 2.0, 0.0], &[0.2, -0.5, 0.0], 2, None), "crossing segment");
    // 3D line through a point of a rational cubic.
    let c = RefBezier::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [2.0, -1.0, 1.0], [3.0, 0.5, -0.5]], &[1.0, 3.0, 0.5, 2.0], 3);
    let s3 = sample(&c);
    let j = c.jet(0.3);
    let dir = cross(&j.d1, &[0.0, 0.0, 1.0]);
    assert_ok(check_line3_queries(&c, &c.to_kernel(), &s3, &j.p, &dir, Some(0.3)), "3D line through P(0.3)");
    let (res, _) = intersect(&c.to_kernel(), &line(j.p, dir), tol_of(&c)).unwrap();
    assert_eq!(res.points.len(), 1, "{:?}", res.points);
    assert_eq!(res.points[0].tangent, Some(false));
    // Its distance to a line parallel to that one, 0.25 away along P'.
    let o = axpy(&j.p, 0.25, &unit(&j.d1));
    assert_ok(check_line3_queries(&c, &c.to_kernel(), &s3, &o, &dir, None), "3D line off the curve");
    // 3D segment through P(0.3), and one stopping short of it.
    let a = axpy(&j.p, -1.0, &unit(&dir));
    let b = axpy(&j.p, 1.0, &unit(&dir));
    assert_ok(check_segment_queries(&c, &c.to_kernel(), &s3, &a, &b, 3, Some(0.3)), "3D segment through P(0.3)");
    let b2 = axpy(&j.p, -0.1, &unit(&dir));
    assert_ok(check_segment_queries(&c, &c.to_kernel(), &s3, &a, &b2, 3, None), "3D segment short of P(0.3)");
}

#[test]
fn touches_closed_forms() {
    let qc = quarter_circle();
    let curve = qc.to_kernel();
    let tol = tol_of(&qc);
    // Control box far away: false.
    assert!(!touches(&curve, &sphere([5.0, 5.0, 0.0], 1.0), tol).unwrap().maybe);
    // The disk of radius 1/2 at the center: box overlaps, but e = 3/4 W² > 0: false (allowed, and sharp).
    // Contact: must be true.
    assert!(touches(&curve, &sphere([1.0, 1.0, 0.0], 0.5), tol).unwrap().maybe);
    assert!(touches(&curve, &sphere([0.0, 0.0, 0.0], 1.0), tol).unwrap().maybe);
    assert!(touches(&curve, &sphere([1.0, 0.0, 0.0], 1e-12), tol).unwrap().maybe);
    assert!(touches(&curve, &sphere([2.0, 0.0, 0.0], 1.0), tol).unwrap().maybe);
}

#[test]
fn stats_are_recorded() {
    let c = RefBezier::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [2.0, -1.0, 1.0], [3.0, 0.5, -0.5]], &[1.0, 3.0, 0.5, 2.0], 3);
    let curve = c.to_kernel();
    let tol = tol_of(&c);
    let mut total = QueryStats::default();
    for q in [[1.0, 0.0, 0.0], [1.5, 0.5, 0.2], [3.0, 3.0, 3.0]] {
        let (_, st) = extrema(&curve, &point(q), tol).unwrap();
        total.absorb(st);
        let (_, st) = intersect(&curve, &sphere(q, 1.0), tol).unwrap();
        total.absorb(st);
    }
    // Counters are plain sums of non-negative counts; queries that solve do clip.
    assert!(total.clips + total.subdivisions > 0, "{total:?}");
}

// ---------------------------------------------------------------------------
// Random properties.

/// A query point for a curve: on it, near it, at a control point or anywhere around.
fn random_query_point(rng: &mut ChaCha8Rng, c: &RefBezier) -> V3 {
    let size = c.size();
    let dirv = random_unit(rng, c.dim);
    match rng.gen_range(0..6) {
        0 => c.eval(rng.gen_range(0.0..1.0)),
        // Near an end: where a light end weight makes the curve race.
        5 => {
            let t = if rng.gen_bool(0.5) { log_uniform(rng, 1e-6, 0.05) } else { 1.0 - log_uniform(rng, 1e-6, 0.05) };
            axpy(&c.eval(t), size * log_uniform(rng, 1e-4, 0.3), &dirv)
        }
        1 => axpy(&c.eval(rng.gen_range(0.0..1.0)), size * log_uniform(rng, 1e-8, 1e-1), &dirv),
        2 => c.pts[rng.gen_range(0..c.pts.len())],
        _ => {
            let (lo, hi) = bbox(&c.pts);
            let mut q = [0.0; 3];
            for k in 0..c.dim {
                let m = 0.25 * (hi[k] - lo[k]) + 1e-3 * size;
                q[k] = rng.gen_range(lo[k] - m..hi[k] + m);
            }
            q
        }
    }
}

/// A sphere for a curve: through a curve point (a crossing there), around
/// an end, or random.
fn random_sphere(rng: &mut ChaCha8Rng, c: &RefBezier) -> (V3, f64) {
    let size = c.size();
    let center = random_query_point(rng, c);
    let r = match rng.gen_range(0..3) {
        0 => dist(&center, &c.eval(rng.gen_range(0.0..1.0))).max(1e-6 * size),
        1 => size * log_uniform(rng, 1e-3, 1.0),
        _ => dist(&center, &c.eval(rng.gen_range(0.0..1.0))) * (1.0 + rng.gen_range(-1e-3..1e-3)) + 1e-9 * size,
    };
    (center, r)
}

#[test]
fn prop_point_distance() {
    let mut rng = ChaCha8Rng::seed_from_u64(1001);
    let mut f = Failures::new("prop_point_distance");
    for i in 0..500 {
        let c = random_curve(&mut rng);
        let curve = c.to_kernel();
        let s = sample(&c);
        for _ in 0..2 {
            let q = random_query_point(&mut rng, &c);
            f.case(|| format!("case {i} q {q:?}; {}", describe(&c)), check_point_distance(&c, &curve, &s, &q));
        }
    }
    f.finish();
}

#[test]
fn prop_point_extrema() {
    let mut rng = ChaCha8Rng::seed_from_u64(1002);
    let mut f = Failures::new("prop_point_extrema");
    for i in 0..500 {
        let c = random_curve(&mut rng);
        let curve = c.to_kernel();
        let s = sample(&c);
        let q = random_query_point(&mut rng, &c);
        let mut problems = check_point_extrema(&c, &curve, &s, &q);
        problems.extend(check_point_distance(&c, &curve, &s, &q));
        f.case(|| format!("case {i} q {q:?}; {}", describe(&c)), problems);
    }
    f.finish();
}

/// The point distance alone on many more random cases (4,500: three query
/// points for each of 1,500 curves, near ends, on and off the curve), every
/// answer against the dense reference.
#[test]
fn prop_point_distance_many() {
    let mut rng = ChaCha8Rng::seed_from_u64(2002);
    let mut f = Failures::new("prop_point_distance_many");
    for i in 0..1500 {
        let c = random_curve(&mut rng);
        let curve = c.to_kernel();
        let s = sample(&c);
        for _ in 0..3 {
            let q = random_query_point(&mut rng, &c);
            f.case(|| format!("case {i} q {q:?}; {}", describe(&c)), check_point_distance(&c, &curve, &s, &q));
        }
    }
    f.finish();
}

#[test]
fn prop_sphere_intersect() {
    let mut rng = ChaCha8Rng::seed_from_u64(1003);
    let mut f = Failures::new("prop_sphere_intersect");
    for i in 0..400 {
        let c = random_curve(&mut rng);
        let curve = c.to_kernel();
        let s = sample(&c);
        for _ in 0..2 {
            let (center, r) = random_sphere(&mut rng, &c);
            f.case(|| format!("case {i} sphere {center:?} r {r}; {}", describe(&c)), check_sphere_intersect(&c, &curve, &s, &center, r));
        }
    }
    f.finish();
}

#[test]
fn prop_sphere_distance_and_touches() {
    let mut rng = ChaCha8Rng::seed_from_u64(1004);
    let mut f = Failures::new("prop_sphere_distance_and_touches");
    for i in 0..250 {
        let c = random_curve(&mut rng);
        let curve = c.to_kernel();
        let s = sample(&c);
        let tol = tol_of(&c);
        for _ in 0..2 {
            let (center, r) = random_sphere(&mut rng, &c);
            let mut problems = check_sphere_distance(&c, &curve, &s, &center, r);
            let st = point_stationary(&c, &s, &center, band_of(c.size()), tol);
            let ((dmin, tmin), _) = point_min_max(&c, &s, &st, &center);
            let (lo, hi) = bbox(&c.pts);
            match touches(&curve, &sphere(center, r), tol) {
                Ok(t) => {
                    if dmin <= r && !t.maybe {
                        problems.push(format!("touches false but P({tmin}) is {dmin} from the center (radius {r})"));
                    }
                    if box_distance(&lo, &hi, &center) > r + 2.0 * tol && t.maybe {
                        problems.push("touches true though the control box misses the ball".into());
                    }
                }
                Err(e) => problems.push(e),
            }
            f.case(|| format!("case {i} sphere {center:?} r {r}; {}", describe(&c)), problems);
        }
    }
    f.finish();
}

#[test]
fn prop_plane() {
    let mut rng = ChaCha8Rng::seed_from_u64(1005);
    let mut f = Failures::new("prop_plane");
    for i in 0..250 {
        let degree = rng.gen_range(1..=15);
        let c = random_curve_with(&mut rng, degree, 3);
        let curve = c.to_kernel();
        let s = sample(&c);
        let o = random_query_point(&mut rng, &c);
        let n = scale(&random_unit(&mut rng, 3), log_uniform(&mut rng, 0.1, 10.0));
        let shape = plane(o, n);
        let mut problems = check_flat_intersect(&c, &curve, &s, &shape, &n, &o);
        problems.extend(check_flat_distance(&c, &curve, &s, &shape, &n, &o));
        f.case(|| format!("case {i} plane o {o:?} n {n:?}; {}", describe(&c)), problems);
    }
    f.finish();
}

#[test]
fn prop_line_2d() {
    let mut rng = ChaCha8Rng::seed_from_u64(1006);
    let mut f = Failures::new("prop_line_2d");
    for i in 0..250 {
        let degree = rng.gen_range(1..=15);
        let c = random_curve_with(&mut rng, degree, 2);
        let curve = c.to_kernel();
        let s = sample(&c);
        let o = random_query_point(&mut rng, &c);
        let d = scale(&random_unit(&mut rng, 2), log_uniform(&mut rng, 0.1, 10.0));
        let n = [-d[1], d[0], 0.0];
        let shape = line(o, d);
        let mut problems = check_flat_intersect(&c, &curve, &s, &shape, &n, &o);
        problems.extend(check_flat_distance(&c, &curve, &s, &shape, &n, &o));
        f.case(|| format!("case {i} line o {o:?} d {d:?}; {}", describe(&c)), problems);
    }
    f.finish();
}

#[test]
fn prop_line_3d() {
    let mut rng = ChaCha8Rng::seed_from_u64(1007);
    let mut f = Failures::new("prop_line_3d");
    for i in 0..200 {
        let degree = rng.gen_range(1..=15);
        let c = random_curve_with(&mut rng, degree, 3);
        let curve = c.to_kernel();
        let s = sample(&c);
        // Through a curve point, transversal (a meeting there), or anywhere.
        let through = rng.gen_bool(0.5);
        let t0 = rng.gen_range(0.0..1.0);
        let j = c.jet(t0);
        let (o, d, expect) = if through && norm(&j.d1) > 0.0 {
            let r = random_unit(&mut rng, 3);
            let d = cross(&unit(&j.d1), &r);
            if norm(&d) < 0.1 {
                continue;
            }
            (j.p, d, Some(t0))
        } else {
            (random_query_point(&mut rng, &c), random_unit(&mut rng, 3), None)
        };
        f.case(
            || format!("case {i} line o {o:?} d {d:?} (through t0 {expect:?}); {}", describe(&c)),
            check_line3_queries(&c, &curve, &s, &o, &d, expect),
        );
    }
    f.finish();
}

#[test]
fn prop_segment() {
    let mut rng = ChaCha8Rng::seed_from_u64(1008);
    let mut f = Failures::new("prop_segment");
    for i in 0..200 {
        let dim = if rng.gen_bool(0.5) { 2 } else { 3 };
        let degree = rng.gen_range(1..=15);
        let c = random_curve_with(&mut rng, degree, dim);
        let curve = c.to_kernel();
        let s = sample(&c);
        let size = c.size();
        let t0 = rng.gen_range(0.0..1.0);
        let j = c.jet(t0);
        let (a, b, expect) = if dim == 3 && rng.gen_bool(0.5) && norm(&j.d1) > 0.0 {
            let d = cross(&unit(&j.d1), &random_unit(&mut rng, 3));
            if norm(&d) < 0.1 {
                continue;
            }
            let d = unit(&d);
            (axpy(&j.p, -size * rng.gen_range(0.01..0.5), &d), axpy(&j.p, size * rng.gen_range(0.01..0.5), &d), Some(t0))
        } else {
            let a = random_query_point(&mut rng, &c);
            let b = axpy(&a, size * log_uniform(&mut rng, 1e-3, 1.0), &random_unit(&mut rng, dim));
            (a, b, None)
        };
        f.case(|| format!("case {i} segment {a:?} -> {b:?}; {}", describe(&c)), check_segment_queries(&c, &curve, &s, &a, &b, dim, expect));
    }
    f.finish();
}

// ---------------------------------------------------------------------------
// Regressions: exact inputs of failures found by the properties above (kept
// failing until the kernels are fixed; see each comment for the diagnosis).

/// Heavy weights (564..855) then light ones at the end (0.0497, 0.0041): the
/// global minimum at t ≈ 0.99973 (distance 0.0239) lies where the g
/// numerator is ~1e-17 while the solver's roundoff floor, taken from the
/// largest coefficient (1e10), is 8e-5: the real zero is lost among
/// "touchings" and the distance comes out 0.32.
#[test]
fn regression_minimum_near_a_light_end_is_found() {
    let c = RefBezier::new(
        &[
            [-1.9333383465476541, -0.7092827834641247, 0.0],
            [-0.9487876008501972, -2.570438573537589, 0.0],
            [0.8328607311187373, -2.7163230890696584, 0.0],
            [0.4024101336159558, -0.9318201844011159, 0.0],
            [-1.712961152487636, -2.1573181055471573, 0.0],
            [-1.202672690824894, -2.190589607862433, 0.0],
            [0.9225054583142027, -2.9517100836186057, 0.0],
        ],
        &[
            564.4105995927728,
            855.245974618576,
            158.29042436114204,
            365.5379346989058,
            812.8632332740508,
            0.0496892012468687,
            0.004121169090887824,
        ],
        2,
    );
    let q = [0.4226509775962368, -2.8240728519803686, 0.0];
    let s = sample(&c);
    let mut problems = check_point_distance(&c, &c.to_kernel(), &s, &q);
    problems.extend(check_point_extrema(&c, &c.to_kernel(), &s, &q));
    assert_ok(problems, "light end");
}

/// w0 = 0.0044 next to weights up to 866: g(0)·W(0)³ = -4.4e-4 (accurate)
/// is below the global roundoff floor 1.0e-3, so the end t = 0 is reported
/// as a stationary point though the distance is not stationary there.
#[test]
fn regression_no_false_stationary_point_at_a_light_end() {
    let c = RefBezier::new(
        &[
            [5.246906618196945, 1.2994733953112312, 0.0],
            [5.250498475180615, 1.1184824955833044, 0.0],
            [2.4359785480292038, -2.317948291590616, 0.0],
            [4.915932353841514, -0.8945240254203434, 0.0],
            [5.171317739109377, -0.2730551639215524, 0.0],
            [5.866690850500559, -2.053402088322455, 0.0],
            [5.294951528087092, 1.7209071523042536, 0.0],
            [-0.145805077746326, 1.9877174973509995, 0.0],
            [1.5566230359052964, -1.8503222500193335, 0.0],
            [6.0606831632389895, 1.0944584799946973, 0.0],
            [-0.37986987122928406, -4.027725199139194, 0.0],
        ],
        &[
            0.004419280505406028,
            4.736244212805993,
            0.001644412004361714,
            0.0014423960136554584,
            0.028576212038702885,
            2.918774482666731,
            30.745545300814317,
            0.9145290984461387,
            341.69127443687364,
            169.48476475502477,
            866.5106040246212,
        ],
        2,
    );
    let s = sample(&c);
    assert_ok(check_point_extrema(&c, &c.to_kernel(), &s, &[6.816605998801352, -1.3016945203665102, 0.0]), "light start");
}

/// A sphere tangent (gap 3.7e-16) where W = 114 is far above min W = 0.016:
/// the value tolerance 2·R·tol·(min W)² = 1e-14 is 50 000 times smaller than
/// the numerator's own roundoff there (1.2e-12), so the touching is missed.
#[test]
fn regression_tangent_where_the_weight_is_large() {
    let c = RefBezier::new(
        &[
            [-4.417384050891207, 1.6697095385063703, 0.0],
            [-4.624551963199744, 1.5346514572008325, 0.0],
            [-4.592080978945064, 1.634285996284552, 0.0],
            [-4.461598603888014, 1.5882456217600323, 0.0],
            [-4.589515497175379, 1.5968242509963855, 0.0],
            [-4.542465842472383, 1.5965264952125782, 0.0],
            [-4.653088578772696, 1.8189425803339432, 0.0],
            [-4.531279387848726, 1.8074259305815947, 0.0],
            [-4.573236376388899, 1.5594215648877425, 0.0],
            [-4.517687362119572, 1.6651160438373442, 0.0],
            [-4.699230075031899, 1.8040332473058636, 0.0],
            [-4.4246967813574845, 1.7498733374491893, 0.0],
        ],
        &[
            3.481719323044621,
            0.9657940112252381,
            140.99171522639358,
            5.188627975577168,
            998.5427820162299,
            0.06647200002561018,
            0.01620223102084535,
            0.036620055434544795,
            101.45758236163277,
            0.05030062293078435,
            1.1801351959511253,
            0.45532273063182044,
        ],
        2,
    );
    let center = [-4.633774865727446, 1.5741075094912724, 0.0];
    let r = 0.05003479007161011;
    let t0 = 0.5666000794164213;
    assert!((dist(&c.eval(t0), &center) - r).abs() < 1e-14);
    let tol = tol_of(&c);
    let (res, _) = intersect(&c.to_kernel(), &sphere(center, r), tol).unwrap();
    assert!(!res.points.is_empty() && res.intersects, "the touching at t0 = {t0} is missed: {res:?}");
    let (d, _) = distance(&c.to_kernel(), &sphere(center, r), tol).unwrap();
    assert_eq!(d.distance, 0.0);
}

/// The end t = 0 (weight 272, min weight 0.0053) lies on the sphere (gap
/// ~1e-17): the end coefficient 2.3e-13 exceeds the value tolerance 4.2e-15
/// scaled by (min W)², so the end touching is not reported.
#[test]
fn regression_end_on_the_sphere_where_the_weight_is_large() {
    let c = RefBezier::new(
        &[
            [-5.030538371968958, -2.692741700768197, -3.7179162846027256],
            [-3.890614919529861, -2.623967206480057, -3.636277707856257],
            [-4.184553403395314, -2.296445608993063, -3.576737372841671],
        ],
        &[272.41154226274483, 0.025271427736244693, 0.005335932141254104],
        3,
    );
    let center = [-5.0623857200915925, -2.7438235133969453, -3.708388723225378];
    let r = 0.06094571018276798;
    let (res, _) = intersect(&c.to_kernel(), &sphere(center, r), tol_of(&c)).unwrap();
    assert_eq!(res.points.len(), 1, "{res:?}");
    assert_eq!(res.points[0].param[0], 0.0);
}

/// A 3D line 7.8e-8 (19 × tol) from the curve is reported as meeting it:
/// L·W² = 9.3e-14 there (accurately computed) is below the solver's global
/// roundoff floor 9.8e-11 (from max coefficient 8.2e3), which then acts as
/// the value tolerance.
#[test]
fn regression_line3_no_meeting_19_tol_away() {
    let c = RefBezier::new(
        &[
            [-3.4868578563182075, -4.946765973913266, 2.584990933387455],
            [-3.5468202651705174, -5.5940457320777774, 3.1007464491915075],
            [-5.750884461705608, -5.006167271718004, 3.101816292866239],
            [-5.71391910812247, -5.284318835657315, 4.101799129928361],
            [-5.336820796360592, -4.552571308182086, 3.9969796635799844],
            [-4.874876540124798, -4.758414857797793, 2.1334808249377177],
            [-3.8608477684892097, -3.3069794712361587, 3.7945628552259767],
            [-4.845976180988604, -3.493396962105545, 2.1329358908472438],
            [-5.274200226208798, -5.320817284703736, 3.492948571337688],
            [-5.000472022076321, -4.139412784008596, 3.5541066963428616],
            [-3.445337439055063, -3.7862065791906176, 1.8728506848951019],
            [-3.5219424931789103, -4.793579399045459, 3.411565736285759],
            [-5.08047534667648, -3.806249908588391, 4.252447488431751],
            [-5.183244711386387, -5.173652213296021, 2.2557696202080835],
        ],
        &[
            1.3203798391068766,
            2.2196744654511416,
            0.005746307384460778,
            0.05076446310206721,
            0.02257588576792022,
            43.694758047059196,
            0.09612504013412122,
            0.0019951163474292923,
            14.721446484859134,
            109.14594796125691,
            14.162388547809174,
            0.002100958064785202,
            54.91056832486365,
            232.6220956045581,
        ],
        3,
    );
    let o = [-4.734051838419306, -4.839393325045836, 2.256287149374712];
    let d = [-0.5894881871675253, -0.8068479900830945, 0.03872980878878037];
    let s = sample(&c);
    assert_ok(check_line3_queries(&c, &c.to_kernel(), &s, &o, &d, None), "line 19 tol away");
}

/// 3D segments through a curve point (the meeting is exact up to rounding).
/// L = |Y|² - (u·Y)² cancels: its roundoff ε·|Y|²·W² is, in distance,
/// √ε·|P - origin| ≈ 1.5e-8·|P - origin|, far above tol: the meeting is
/// missed (first case), or the noisy negative minimum is split into two
/// fake crossings ~√noise = 1.7e-9 (3 × tol) from the line (second case).
#[test]
fn regression_segment3_meetings() {
    type Case = ([V3; 3], [f64; 3], V3, V3, f64);
    let cases: [Case; 2] = [
        (
            [
                [-2.8331138224899983, 2.648039670630486, 2.2887723821380908],
                [-2.676777414921162, 2.666153160241773, 2.2037728114010613],
                [-2.7835046576553895, 2.821742189042786, 2.4228153686923686],
            ],
            [0.0015124356904499963, 80.26037308089157, 1.3222955741090936],
            [-2.6549843497694217, 2.621973583619416, 2.2493491980103673],
            [-2.7187191414422496, 2.749580580546622, 2.1276428383247032],
            0.5342312250892738,
        ),
        (
            [
                [1.8789288526114971, -4.415380946036316, 1.373061574055399],
                [2.0618922927451933, -4.259507149586615, 0.8602233887193359],
                [2.0908981275381215, -4.245119765786371, 1.2389668643021354],
            ],
            [0.046619423589807654, 41.05057887414672, 0.016876680954721075],
            [2.171594274038632, -4.29419910913217, 0.8361681681071368],
            [2.047909509507359, -4.255107174842054, 0.8636806645628574],
            0.7719604642850391,
        ),
    ];
    let mut problems = Vec::new();
    for (pts, w, a, b, t0) in cases {
        let c = RefBezier::new(&pts, &w, 3);
        let s = sample(&c);
        problems.extend(check_segment_queries(&c, &c.to_kernel(), &s, &a, &b, 3, Some(t0)).into_iter().map(|p| format!("t0 {t0}: {p}")));
        let (res, _) = intersect(&c.to_kernel(), &segment(a, b), tol_of(&c)).unwrap();
        if res.points.len() != 1 {
            problems.push(format!("t0 {t0}: {} points for one meeting", res.points.len()));
        }
    }
    assert_ok(problems, "3D segment meetings");
}

/// Weights 0.0022..560: near t = 0.99979 (W = 0.0023) the curve runs through
/// a ball of radius 0.0286 (crossings at 0.9997808 and 0.9998043), where
/// e·W² = -4.4e-9 is computed to 13 digits, but the solver's global roundoff
/// floor (from max coefficient 8.1e6) is 9.0e-8: the traversal is reported
/// as one touching 0.0247 inside the ball, with no inside interval.
#[test]
fn regression_ball_traversal_near_a_light_end() {
    let c = RefBezier::new(
        &[
            [0.7325730231580918, 2.169239003113226, -3.95555049277361],
            [-1.7936548906595045, -1.8447976958055583, -3.6928608192335783],
            [-2.1774383836777154, 4.861809436877969, -3.8432165838330414],
            [-1.6199116088855843, 2.1442061116645723, -2.9351136143621104],
            [-4.136191410132943, -0.6801641097665863, -4.2188593277571185],
            [-0.2335146918085993, -0.3197460097497016, -2.1037332470679804],
            [-1.8429983937558299, 2.5945340521684805, -7.253410581756288],
            [-1.505837928208565, 3.171521981191245, 0.13385246548100538],
            [-2.246681768575372, 1.1601520528347637, -1.6138188601985684],
            [-4.178609012751887, -1.4775790057902776, 0.6119077263170829],
            [-3.8051809378506904, -1.608721305866975, -0.1747637428707387],
            [-5.3788381570700174, -1.1037472286507608, 1.1283488179981354],
            [-6.205029249169772, -1.7591576649126495, -6.315769654005752],
        ],
        &[
            15.948942155351505,
            0.6807437569578954,
            0.00322125638003992,
            1.360058189247812,
            12.697054204699702,
            0.13927606069909693,
            370.2920343331082,
            560.409157310983,
            10.898506703349186,
            0.007821832912600671,
            1.5370307580793692,
            0.06435687845194808,
            0.002178540888543204,
        ],
        3,
    );
    let center = [-6.141543600799062, -1.7170249920664844, -5.795368826791278];
    let r = 0.028595473194069222;
    let s = sample(&c);
    assert_ok(check_sphere_intersect(&c, &c.to_kernel(), &s, &center, r), "ball traversal");
}

/// A 3D line 1.0e-3 (6e4 × tol) from the curve near t = 1.4e-4 is reported
/// as meeting it and the distance comes out 0: L·W² = 8.3e-10 there
/// (accurate to 10 digits) is below the global roundoff floor 2.2e-7.
#[test]
fn regression_line3_no_meeting_1e3_away() {
    let c = RefBezier::new(
        &[
            [2.215768173977102, -1.3844577819464288, -4.970298653957612],
            [3.6985362549134795, 2.519311976790359, 2.2086321493915024],
            [-1.3859530734178183, 3.8515325260013613, 1.9506091606796332],
            [-2.8121538039085276, 5.995545090789018, 0.014189994563299058],
            [-3.6159777501523824, 0.9689305319565207, 0.148596902939373],
            [2.6741234588658873, 6.816306909050231, -3.6117335808059305],
            [2.7743465861906884, 3.6039196164486347, 0.8716629262898574],
            [-5.416163967966728, 3.4657110515989107, -6.501652801210335],
            [-2.839660659413071, 6.570439952326146, -4.21976608364297],
            [-5.211579804383528, 4.076986862352539, -1.8187232379902898],
            [2.859644516320364, 3.471487347524156, -5.828033648965461],
            [-5.246731693132832, 4.7866029987465275, -3.6959867773721897],
            [-1.8636669157435692, -2.170238954430096, 2.7973095748100656],
            [2.2446641741336846, 5.86144717357775, -4.335966348499882],
            [-5.858718210813397, 2.793824952409882, -3.63728250878703],
            [3.617295163281381, 2.054416829560898, -4.505330920134827],
        ],
        &[
            0.0257193616384063,
            1.3820924959930092,
            6.582285065526591,
            0.12359208997023875,
            1.2859078113693907,
            0.05181153440218543,
            173.8226602016627,
            952.2054992181384,
            0.07915802450654456,
            25.92659939023493,
            0.009311859497123154,
            36.065300321453556,
            52.60689773345555,
            1.7337390302355575,
            1.2275877548357952,
            0.12595047336658038,
        ],
        3,
    );
    let o = [2.3636392805369835, -1.5829015988689517, -4.165296694464736];
    let d = [-0.0050302801860228116, 0.9891343962043675, -0.14692801818125525];
    let s = sample(&c);
    assert_ok(check_line3_queries(&c, &c.to_kernel(), &s, &o, &d, None), "line 1e-3 away");
}
