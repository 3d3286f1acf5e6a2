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
//! L(t) = (|Y|² - (u·Y)²) / W², numerator degree 2n; it is >= 0, so every
//! meeting point is a double zero (found by the solver's touching logic)
//! and its stationary points are the zeros of the quotient-rule numerator.

use crate::bernstein::rational::quotient_rule_numerator;
use crate::bernstein::{dot, Bernstein};
use crate::curve::{Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::curve_roots::{curve_breakpoints, zeros_on_curve, CurveZero};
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

    /// The numerator whose zeros are the meeting points, and its value
    /// tolerance for geometric tolerance `tol`.
    pub fn meeting_numerator(&self, piece: &RationalBezierCurve, tol: f64) -> (Bernstein, f64) {
        let (wmin, _) = piece.weight().bounds();
        match self {
            Flat::Hyperplane { normal, origin } => (signed_numerator(piece, normal, origin), tol * wmin),
            Flat::Line3 { direction, origin } => (line_distance_numerator(piece, direction, origin), tol * tol * wmin * wmin),
        }
    }

    /// The numerator whose zeros are the stationary points of the (signed)
    /// distance.
    pub fn stationary_numerator(&self, piece: &RationalBezierCurve) -> Bernstein {
        match self {
            Flat::Hyperplane { normal, origin } => quotient_rule_numerator(&signed_numerator(piece, normal, origin), piece.weight()),
            Flat::Line3 { direction, origin } => quotient_rule_numerator(&line_distance_numerator(piece, direction, origin), &piece.weight().square()),
        }
    }
}

/// d = Σ_c n_c (X_c - o_c W): the numerator of the signed distance (eq. 6).
pub fn signed_numerator(piece: &RationalBezierCurve, normal: &Vec3, origin: &Vec3) -> Bernstein {
    let y = piece.offset_numerators(origin);
    let d = piece.dim();
    let mut acc = y[0].scale(normal[0]);
    for c in 1..d {
        acc = acc.add_scaled(&y[c], normal[c]);
    }
    acc
}

/// |Y|² - (u·Y)²: the numerator of the squared distance to a 3D line.
pub fn line_distance_numerator(piece: &RationalBezierCurve, direction: &Vec3, origin: &Vec3) -> Bernstein {
    let y = piece.offset_numerators(origin);
    let along = y[0].scale(direction[0]).add_scaled(&y[1], direction[1]).add_scaled(&y[2], direction[2]);
    dot(&y, &y).sub(&along.square())
}

/// Meeting points of a curve with a flat.
pub fn meetings(curve: &Curve, flat: &Flat, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Vec<Place>, QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| flat.meeting_numerator(piece, opts.tolerance))?;
    let mut out: Vec<Place> = zeros.iter().map(|z| meeting_place(curve, flat, z)).collect();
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
pub fn stationary(curve: &Curve, flat: &Flat, opts: &QueryOptions, stats: &mut QueryStats) -> Result<(Vec<Candidate>, Vec<Candidate>), QueryError> {
    let (zeros, stretches) = zeros_on_curve(curve, opts.tolerance, false, stats, |piece| (flat.stationary_numerator(piece), 0.0))?;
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
    let ends = curve_breakpoints(curve).into_iter().map(|(t, p)| Candidate { distance: flat.distance_of(&p), place: Place::on_curve(t, p) }).collect();
    Ok((out, ends))
}
