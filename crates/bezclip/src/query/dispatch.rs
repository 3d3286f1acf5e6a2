//! Routes a FORMAT.md operation on two shapes to its kernel.

use super::*;
use crate::shape::Shape;

/// A FORMAT.md operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// `distance`.
    Distance,
    /// `intersect`.
    Intersect,
    /// `extrema`.
    Extrema,
    /// `touches`.
    Touches,
    /// `first_contact`.
    FirstContact,
    /// `raycast`.
    Raycast,
}

impl Op {
    /// From the FORMAT.md name.
    pub fn parse(name: &str) -> Option<Op> {
        Some(match name {
            "distance" => Op::Distance,
            "intersect" => Op::Intersect,
            "extrema" => Op::Extrema,
            "touches" => Op::Touches,
            "first_contact" => Op::FirstContact,
            "raycast" => Op::Raycast,
            _ => return None,
        })
    }

    /// The FORMAT.md name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Op::Distance => "distance",
            Op::Intersect => "intersect",
            Op::Extrema => "extrema",
            Op::Touches => "touches",
            Op::FirstContact => "first_contact",
            Op::Raycast => "raycast",
        }
    }
}

/// The answer of one query.
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// Of `distance`.
    Distance(DistanceResult),
    /// Of `intersect` with a curve `a`.
    Intersect(IntersectResult),
    /// Of `intersect` with a surface `a`: curves and touching points.
    SurfaceIntersect(SurfaceIntersectResult),
    /// Of `extrema`.
    Extrema(ExtremaResult),
    /// Of `touches`.
    Touches(TouchesResult),
    /// Of `first_contact`.
    FirstContact(first_contact::FirstContactResult),
    /// Of `raycast`.
    Raycast(raycast::RaycastResult),
}

/// True when a kernel exists for `op` on (a, b); the document checker uses
/// it to refuse unsupported pairs before anything is computed.
pub fn supports(op: Op, a: &Shape, b: &Shape) -> bool {
    matches!(route(op, a, b, &QueryOptions::default(), &mut QueryStats::default(), true), Ok(None))
}

/// Runs `op` on (a, b).
///
/// # Errors
/// [`QueryError::Unsupported`] for a pair without a kernel, and the solver's
/// errors.
pub fn run(op: Op, a: &Shape, b: &Shape, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Answer, QueryError> {
    route(op, a, b, opts, stats, false).map(|ans| ans.expect("route answers when not probing"))
}

/// With `probe`, answers Ok(None) for a supported pair without computing.
fn route(op: Op, a: &Shape, b: &Shape, opts: &QueryOptions, stats: &mut QueryStats, probe: bool) -> Result<Option<Answer>, QueryError> {
    use super::distance::*;
    use super::extrema::*;
    use super::intersection::*;
    use super::touches::*;
    use Shape as S;
    macro_rules! go {
        ($variant:ident, $e:expr) => {{
            if probe {
                return Ok(None);
            }
            return Ok(Some(Answer::$variant($e?)));
        }};
    }
    macro_rules! quick {
        ($e:expr) => {{
            if probe {
                return Ok(None);
            }
            return Ok(Some(Answer::Touches($e)));
        }};
    }
    match (op, a, b) {
        (Op::Distance, S::Curve(c), S::Point(p)) => go!(Distance, distance_curve_point::distance_curve_point(c, &p.at, opts, stats)),
        (Op::Extrema, S::Curve(c), S::Point(p)) => go!(Extrema, extrema_curve_point::extrema_curve_point(c, &p.at, opts, stats)),
        (Op::Touches, S::Curve(c), S::Sphere(s)) => quick!(touches_curve_sphere::touches_curve_sphere(c, s, opts)),
        (Op::Intersect, S::Curve(c), S::Sphere(s)) => {
            go!(Intersect, intersection_curve_sphere::intersection_curve_sphere(c, s, opts, stats))
        }
        (Op::Distance, S::Curve(c), S::Sphere(s)) => go!(Distance, distance_curve_sphere::distance_curve_sphere(c, s, opts, stats)),
        (Op::Extrema, S::Curve(c), S::Plane(p)) => go!(Extrema, extrema_curve_plane::extrema_curve_plane(c, p, opts, stats)),
        (Op::Intersect, S::Curve(c), S::Plane(p)) => go!(Intersect, intersection_curve_plane::intersection_curve_plane(c, p, opts, stats)),
        (Op::Distance, S::Curve(c), S::Plane(p)) => go!(Distance, distance_curve_plane::distance_curve_plane(c, p, opts, stats)),
        (Op::Extrema, S::Curve(c), S::Line(l)) => go!(Extrema, extrema_curve_line::extrema_curve_line(c, l, opts, stats)),
        (Op::Intersect, S::Curve(c), S::Line(l)) => go!(Intersect, intersection_curve_line::intersection_curve_line(c, l, opts, stats)),
        (Op::Distance, S::Curve(c), S::Line(l)) => go!(Distance, distance_curve_line::distance_curve_line(c, l, opts, stats)),
        (Op::Intersect, S::Curve(c), S::Segment(l)) => {
            go!(Intersect, intersection_curve_line::intersection_curve_segment(c, l, opts, stats))
        }
        (Op::Distance, S::Curve(c), S::Segment(l)) => go!(Distance, distance_curve_line::distance_curve_segment(c, l, opts, stats)),
        (Op::Intersect, S::Curve(c), S::Curve(d)) => go!(Intersect, intersection_curve_curve::intersection_curve_curve(c, d, opts, stats)),
        (Op::Distance, S::Curve(c), S::Curve(d)) => go!(Distance, distance_curve_curve::distance_curve_curve(c, d, opts, stats)),
        (Op::Distance, S::Surface(f), S::Point(p)) => go!(Distance, distance_surface_point::distance_surface_point(f, &p.at, opts, stats)),
        (Op::Extrema, S::Surface(f), S::Point(p)) => go!(Extrema, extrema_surface_point::extrema_surface_point(f, &p.at, opts, stats)),
        (Op::Distance, S::Surface(f), S::Sphere(s)) => go!(Distance, distance_surface_sphere::distance_surface_sphere(f, s, opts, stats)),
        (Op::Extrema, S::Surface(f), S::Plane(p)) => go!(Extrema, extrema_surface_plane::extrema_surface_plane(f, p, opts, stats)),
        (Op::Distance, S::Surface(f), S::Plane(p)) => go!(Distance, distance_surface_plane::distance_surface_plane(f, p, opts, stats)),
        (Op::Touches, S::Surface(f), S::Sphere(s)) => quick!(touches_surface_sphere::touches_surface_sphere(f, s, opts)),
        (Op::Intersect, S::Surface(f), S::Sphere(s)) => {
            go!(SurfaceIntersect, intersection_surface_sphere::intersection_surface_sphere(f, s, opts, stats))
        }
        (Op::Intersect, S::Surface(f), S::Plane(p)) => {
            go!(SurfaceIntersect, intersection_surface_plane::intersection_surface_plane(f, p, opts, stats))
        }
        (Op::Touches, S::Surface(f), S::Ellipsoid(e)) => quick!(touches_surface_ellipsoid::touches_surface_ellipsoid(f, e, opts)),
        (Op::Intersect, S::Surface(f), S::Ellipsoid(e)) => {
            go!(SurfaceIntersect, intersection_surface_ellipsoid::intersection_surface_ellipsoid(f, e, opts, stats))
        }
        (Op::Distance, S::Surface(f), S::Ellipsoid(e)) => {
            go!(Distance, distance_surface_ellipsoid::distance_surface_ellipsoid(f, e, opts, stats))
        }
        (Op::Touches, S::Surface(f), S::Metaballs(m)) => quick!(touches_surface_metaballs::touches_surface_metaballs(f, m, opts)),
        (Op::Intersect, S::Surface(f), S::Metaballs(m)) => {
            go!(SurfaceIntersect, intersection_surface_metaballs::intersection_surface_metaballs(f, m, opts, stats))
        }
        (Op::Distance, S::Surface(f), S::Metaballs(m)) => {
            go!(Distance, distance_surface_metaballs::distance_surface_metaballs(f, m, opts, stats))
        }
        (Op::Touches, S::Curve(c), S::Ellipsoid(e)) => quick!(touches_curve_ellipsoid::touches_curve_ellipsoid(c, e, opts)),
        (Op::Intersect, S::Curve(c), S::Ellipsoid(e)) => {
            go!(Intersect, intersection_curve_ellipsoid::intersection_curve_ellipsoid(c, e, opts, stats))
        }
        (Op::Distance, S::Curve(c), S::Ellipsoid(e)) => {
            go!(Distance, distance_curve_ellipsoid::distance_curve_ellipsoid(c, e, opts, stats))
        }
        (Op::Touches, S::Curve(c), S::Metaballs(m)) => quick!(touches_curve_metaballs::touches_curve_metaballs(c, m, opts)),
        (Op::Intersect, S::Curve(c), S::Metaballs(m)) => {
            go!(Intersect, intersection_curve_metaballs::intersection_curve_metaballs(c, m, opts, stats))
        }
        (Op::Distance, S::Curve(c), S::Metaballs(m)) => {
            go!(Distance, distance_curve_metaballs::distance_curve_metaballs(c, m, opts, stats))
        }
        (Op::FirstContact, S::SweptSphere(w), S::Point(p)) => go!(FirstContact, first_contact::first_contact_point(w, &p.at, opts, stats)),
        (Op::FirstContact, S::SweptSphere(w), S::Sphere(s)) => go!(FirstContact, first_contact::first_contact_sphere(w, s, opts, stats)),
        (Op::FirstContact, S::SweptSphere(w), S::Plane(p)) => go!(FirstContact, first_contact::first_contact_plane(w, p, opts, stats)),
        (Op::FirstContact, S::SweptSphere(w), S::Curve(c)) => go!(FirstContact, first_contact::first_contact_curve(w, c, opts, stats)),
        (Op::FirstContact, S::SweptSphere(w), S::Surface(f)) => go!(FirstContact, first_contact::first_contact_surface(w, f, opts, stats)),
        (Op::FirstContact, S::SweptSphere(w), S::TriangleMesh(m)) => {
            go!(FirstContact, first_contact::first_contact_mesh(w, m, opts, stats))
        }
        (Op::FirstContact, S::SweptSphere(w), S::Metaballs(m)) => {
            go!(FirstContact, first_contact::first_contact_metaballs(w, m, opts, stats))
        }
        (Op::Intersect, S::Curve(c), S::Surface(f)) => {
            go!(Intersect, intersection_curve_surface::intersection_curve_surface(c, f, opts, stats))
        }
        (Op::Intersect, S::Surface(f), S::Curve(c)) => {
            go!(SurfaceIntersect, intersection_curve_surface::intersection_surface_curve(f, c, opts, stats))
        }
        (Op::Distance, S::Curve(c), S::Surface(f)) => go!(Distance, distance_curve_surface::distance_curve_surface(c, f, opts, stats)),
        (Op::Distance, S::Surface(f), S::Curve(c)) => go!(Distance, distance_curve_surface::distance_surface_curve(f, c, opts, stats)),
        (Op::Distance, S::Surface(f), S::Surface(g)) => {
            go!(Distance, distance_surface_surface::distance_surface_surface(f, g, opts, stats))
        }
        (Op::Touches, S::Surface(f), S::Surface(g)) => quick!(touches_surface_surface::touches_surface_surface(f, g, opts)),
        (Op::Intersect, S::Surface(f), S::TriangleMesh(m)) => {
            go!(SurfaceIntersect, intersection_surface_mesh::intersection_surface_mesh(f, m, opts, stats))
        }
        (Op::Distance, S::Surface(f), S::TriangleMesh(m)) => go!(Distance, distance_surface_mesh::distance_surface_mesh(f, m, opts, stats)),
        (Op::Distance, S::TriangleMesh(m), S::Surface(f)) => go!(Distance, distance_surface_mesh::distance_mesh_surface(m, f, opts, stats)),
        (Op::Touches, S::Surface(f), S::TriangleMesh(m)) => quick!(touches_surface_mesh::touches_surface_mesh(f, m, opts)),
        (Op::Raycast, S::Ray(r), t) if raycast::supports_target(t) => go!(Raycast, raycast::raycast(r, t, opts, stats)),
        _ => {}
    }
    Err(QueryError::Unsupported { op: op.as_str().into(), a: a.type_name().into(), b: b.type_name().into() })
}
