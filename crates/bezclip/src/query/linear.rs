//! Curves against flat things: planes, lines and segments (equations 2, 3,
//! 6 and 7 of the paper), shared by the distance, intersection and extrema
//! kernels of those pairs.
//!
//! **Hyperplanes** (a plane in 3D, a line in 2D), unit normal n through o:
//! the signed distance is f(t) = n·(P(t) - o) = d(t)/W(t) with
//! d = Σ_c n_c Y_c (degree n, equation 6); its stationary points are the
//! zeros of d'W - dW' (degree 2n - 1, equation 7).
//!
//! **Lines in 3D**, unit direction u through o: the squared distance is
//! L(t) = |Y × u|² / W², numerator degree 2n; it is >= 0, so every
//! meeting point is a double zero (found by the solver's touching logic)
//! and its stationary points are the zeros of the quotient-rule numerator.

use crate::bernstein::rational::quotient_rule_numerator;
use crate::bernstein::{abs_coeffs, dot, Bernstein};
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::curve_roots::{curve_breakpoints, dot_roundoff_envelope, roundoff_envelope, zeros_on_curve, CurveZero, FORMATION_ULPS};
use crate::query::extrema::extrema_curve_point::Candidate;
use crate::query::{ExtremumKind, Place, QueryError, QueryOptions, QueryStats};

/// A flat target: a hyperplane (signed) or a 3D line (unsigned).
#[derive(Clone, Copy, Debug)]
pub enum Flat {
    /// Unit normal and a point: a plane in 3D, a line in 2D.
    Hyperplane {
        /// Unit normal.
        normal: Vec3,
        /// A point on it.
        origin: Vec3,
    },
    /// A line in 3D: unit direction and a point.
    Line3 {
        /// Unit direction.
        direction: Vec3,
        /// A point on it.
        origin: Vec3,
    },
}

impl Flat {
    /// A line as a flat: a hyperplane in 2D, a [`Flat::Line3`] in 3D.
    pub fn from_line(origin: Vec3, direction: Vec3, dim: usize) -> Flat {
        let u = math::normalize(&direction);
        if dim == 2 {
            Flat::Hyperplane { normal: [-u[1], u[0], 0.0], origin }
        } else {
            Flat::Line3 { direction: u, origin }
        }
    }

    /// Signed distance of x (hyperplane) or distance (3D line).
    pub fn distance_of(&self, x: &Vec3) -> f64 {
        match self {
            Flat::Hyperplane { normal, origin } => math::dot(normal, &math::sub(x, origin)),
            Flat::Line3 { direction, origin } => {
                let y = math::sub(x, origin);
                math::norm(&math::cross(&y, direction))
            }
        }
    }

    /// The foot point of x on the flat.
    pub fn foot(&self, x: &Vec3) -> Vec3 {
        match self {
            Flat::Hyperplane { normal, .. } => math::add_scaled(x, normal, -self.distance_of(x)),
            Flat::Line3 { direction, origin } => math::add_scaled(origin, direction, math::dot(&math::sub(x, origin), direction)),
        }
    }

    /// The numerator whose zeros are the meeting points, and its envelope
    /// for geometric tolerance `tol` (tol·W for the signed distance d/W,
    /// tol²·W² for the squared distance L/W², plus formation roundoff).
    pub fn meeting_numerator(&self, piece: &RationalBezierCurve, tol: f64) -> (Bernstein, Bernstein) {
        match self {
            Flat::Hyperplane { normal, origin } => {
                let (d, bound) = signed_numerator(piece, normal, origin);
                let w = piece.weight().elevate_to(d.degree());
                (d, roundoff_envelope(&bound).add_scaled(&w, tol))
            }
            Flat::Line3 { direction, origin } => {
                let (l, round) = line_distance_numerator(piece, direction, origin);
                let w2 = piece.weight().square().elevate_to(l.degree());
                (l, round.add_scaled(&w2, tol * tol))
            }
        }
    }

    /// The numerator whose zeros are the stationary points of the (signed)
    /// distance, with its roundoff envelope.
    pub fn stationary_numerator(&self, piece: &RationalBezierCurve) -> (Bernstein, Bernstein) {
        let (f, bound, den) = match self {
            Flat::Hyperplane { normal, origin } => {
                let (d, bound) = signed_numerator(piece, normal, origin);
                (d, bound, piece.weight().clone())
            }
            Flat::Line3 { direction, origin } => {
                let (l, round) = line_distance_numerator(piece, direction, origin);
                // A term bound that reproduces the roundoff envelope.
                let bound = round.scale(1.0 / (FORMATION_ULPS * f64::EPSILON * (round.degree() as f64 + 1.0)));
                (l, bound, piece.weight().square())
            }
        };
        let q = quotient_rule_numerator(&f, &den);
        // |f'W - fW'| terms: bounded by (|f'| + n·|f|bound)·|W| + |f|bound·|W'|.
        let df = abs_coeffs(&f.derivative()).add(&bound.derivative_bound());
        let terms =
            if den.degree() == 0 { df.scale(den.coeffs()[0]) } else { df.mul(&den).add(&bound.mul(&abs_coeffs(&den.derivative()))) };
        let envelope = roundoff_envelope(&terms).elevate_to(q.degree());
        (q, envelope)
    }
}

/// d = Σ_c n_c (X_c - o_c W): the numerator of the signed distance (eq. 6),
/// and a coefficientwise bound of its terms.
pub fn signed_numerator(piece: &RationalBezierCurve, normal: &Vec3, origin: &Vec3) -> (Bernstein, Bernstein) {
    let y = piece.offset_numerators(origin);
    let yb = piece.offset_term_bounds(origin);
    let d = piece.dim();
    let mut acc = y[0].scale(normal[0]);
    let mut bound = yb[0].scale(normal[0].abs());
    for c in 1..d {
        acc = acc.add_scaled(&y[c], normal[c]);
        bound = bound.add_scaled(&yb[c], normal[c].abs());
    }
    (acc, bound)
}

/// |Y × u|²: the numerator of the squared distance to a 3D line (a sum of
/// squares, so it does not cancel near the line), and its roundoff envelope.
pub fn line_distance_numerator(piece: &RationalBezierCurve, direction: &Vec3, origin: &Vec3) -> (Bernstein, Bernstein) {
    let y = piece.offset_numerators(origin);
    let yb = piece.offset_term_bounds(origin);
    let u = direction;
    let cross =
        [y[1].scale(u[2]).add_scaled(&y[2], -u[1]), y[2].scale(u[0]).add_scaled(&y[0], -u[2]), y[0].scale(u[1]).add_scaled(&y[1], -u[0])];
    let cross_bound = [
        yb[1].scale(u[2].abs()).add_scaled(&yb[2], u[1].abs()),
        yb[2].scale(u[0].abs()).add_scaled(&yb[0], u[2].abs()),
        yb[0].scale(u[1].abs()).add_scaled(&yb[1], u[0].abs()),
    ];
    let envelope = dot_roundoff_envelope(&cross, &cross_bound, &cross, &cross_bound);
    (dot(&cross, &cross), envelope)
}

/// Meeting points of a curve with a flat.
pub fn meetings(curve: &Curve, flat: &Flat, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Vec<Place>, QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| {
        let (p, e) = flat.meeting_numerator(piece, opts.tolerance);
        (p, Some(e))
    })?;
    let mut out: Vec<Place> = Vec::with_capacity(zeros.len());
    for z in &zeros {
        let p = meeting_place(curve, flat, z);
        if let Flat::Line3 { .. } = flat {
            // The squared distance cannot resolve gaps below about √ε of the
            // curve's size: a meeting must also hold for the distance itself,
            // and meetings found twice across one touching are one.
            if flat.distance_of(&p.point) > opts.tolerance {
                continue;
            }
            if out.last().is_some_and(|q: &Place| crate::math::dist(&q.point, &p.point) <= 2.0 * opts.tolerance) {
                continue;
            }
        }
        out.push(p);
    }
    // A curve lying in the flat along a stretch: its two ends.
    for s in &stretches {
        for t in [s.t0, s.t1] {
            let mut p = Place::on_curve(t, curve.eval(t));
            p.tangent = Some(true);
            out.push(p);
        }
    }
    out.sort_by(|a, b| a.param[0].total_cmp(&b.param[0]));
    Ok(out)
}

fn meeting_place(curve: &Curve, flat: &Flat, z: &CurveZero) -> Place {
    let b = &curve.pieces[z.piece].bezier;
    let mut p = Place::on_curve(z.t, b.eval(z.s));
    let tangent = match flat {
        Flat::Hyperplane { .. } => z.tangent,
        Flat::Line3 { direction, .. } => {
            // Every meeting with a 3D line is a double zero of L; it is a
            // touching only where the curve runs along the line.
            let d = b.derivative(z.s);
            let len = math::norm(&d);
            len == 0.0 || math::norm(&math::cross(&d, direction)) <= 1e-9 * len
        }
    };
    p.tangent = Some(tangent);
    p
}

/// Stationary points of the (signed) distance to a flat, classified on the
/// distance, and the end points / joints.
pub fn stationary(
    curve: &Curve,
    flat: &Flat,
    opts: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<(Vec<Candidate>, Vec<Candidate>), QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| {
        let (p, e) = flat.stationary_numerator(piece);
        (p, Some(e))
    })?;
    let value = |t: f64| flat.distance_of(&curve.eval(t));
    let (t_start, t_end) = curve.domain();
    let h = (t_end - t_start) * 1e-4;
    let mut out = Vec::new();
    for z in &zeros {
        let p = curve.pieces[z.piece].bezier.eval(z.s);
        let v = flat.distance_of(&p);
        let l = (z.t - h >= t_start).then(|| value(z.t - h) - v);
        let r = (z.t + h <= t_end).then(|| value(z.t + h) - v);
        let eps = opts.tolerance * 1e-3;
        let kind = if l.is_none_or(|x| x > eps) && r.is_none_or(|x| x > eps) {
            ExtremumKind::Min
        } else if l.is_none_or(|x| x < -eps) && r.is_none_or(|x| x < -eps) {
            ExtremumKind::Max
        } else {
            ExtremumKind::Saddle
        };
        let mut place = Place::on_curve(z.t, p);
        place.kind = Some(kind);
        out.push(Candidate { place, distance: v });
    }
    for s in &stretches {
        let p = curve.eval(s.t0);
        let mut place = Place::on_curve(s.t0, p);
        place.param_interval = Some([s.t0, s.t1]);
        place.kind = Some(ExtremumKind::Saddle);
        out.push(Candidate { place, distance: flat.distance_of(&p) });
    }
    let ends = curve_breakpoints(curve)
        .into_iter()
        .map(|(t, p)| Candidate { distance: flat.distance_of(&p), place: Place::on_curve(t, p) })
        .collect();
    Ok((out, ends))
}
