//! Reading one FORMAT.md shape: every field checked, then the kernel-ready
//! [`Shape`] built.

use serde_json::{Map, Value};

use super::check::{got, index, join, Checker, AXES_TOLERANCE, MAX_DEGREE};
use crate::curve::{nurbs, Curve, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::shape::{Ball, Ellipsoid, Line, Metaballs, Plane, Point, Ray, Segment, Shape, Sphere, SweptSphere, TriangleMesh};
use crate::surface::{RationalBezierSurface, Surface};

/// Every FORMAT.md shape type.
pub const SHAPE_TYPES: [&str; 14] = [
    "point",
    "line",
    "segment",
    "ray",
    "plane",
    "bezier_curve",
    "bezier_surface",
    "nurbs_curve",
    "nurbs_surface",
    "sphere",
    "ellipsoid",
    "metaballs",
    "triangle_mesh",
    "swept_sphere",
];

/// A checked shape and what the document needs to know about it.
pub(crate) struct ParsedShape {
    pub(crate) shape: Shape,
    /// 2 or 3.
    pub(crate) dim: usize,
    /// Control points (curves, surfaces, swept paths) and mesh vertices: the
    /// points the default tolerance is measured on.
    pub(crate) control_points: Vec<Vec3>,
    /// Other defining points (centers, origins, end points), used for the
    /// default tolerance only when no shape has control points.
    pub(crate) other_points: Vec<Vec3>,
}

impl ParsedShape {
    fn new(shape: Shape, dim: usize, control_points: Vec<Vec3>, other_points: Vec<Vec3>) -> Self {
        Self { shape, dim, control_points, other_points }
    }
}

/// Which types a place accepts.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Allowed {
    /// Any shape (an entry of `shapes`).
    Any,
    /// A `bezier_curve` or `nurbs_curve` (a swept sphere's path).
    CurveOnly,
}

impl Checker {
    /// Checks the shape `v` at `place` ("shapes.c1"); `None` when it has a
    /// problem (all of them reported).
    pub(crate) fn shape(&mut self, v: &Value, place: &str, allowed: Allowed) -> Option<ParsedShape> {
        let obj = self.object(v, place, "a shape: an object with a \"type\" field")?;
        let ty_place = join(place, "type");
        let expected_types = match allowed {
            Allowed::Any => SHAPE_TYPES.join(", "),
            Allowed::CurveOnly => "bezier_curve, nurbs_curve".to_string(),
        };
        let ty = self.required(obj, place, "type", &format!("one of {expected_types}"))?;
        let ty = self.string(ty, &ty_place)?;
        if allowed == Allowed::CurveOnly && SHAPE_TYPES.contains(&ty) && ty != "bezier_curve" && ty != "nurbs_curve" {
            self.report(&ty_place, format!("a swept_sphere path must be a bezier_curve or nurbs_curve (got {})", got(&Value::from(ty))));
            return None;
        }
        match ty {
            "point" => {
                let at = self.required(obj, place, "at", "a point")?;
                let (at, dim) = self.point(at, &join(place, "at"))?;
                Some(ParsedShape::new(Shape::Point(Point { at }), dim, vec![], vec![at]))
            }
            "line" | "ray" => {
                let (origin, direction, dim) = self.origin_and_vector(obj, place, "origin", "direction")?;
                let shape = if ty == "line" { Shape::Line(Line { origin, direction }) } else { Shape::Ray(Ray { origin, direction }) };
                Some(ParsedShape::new(shape, dim, vec![], vec![origin]))
            }
            "plane" => {
                let (origin, normal, dim) = self.origin_and_vector(obj, place, "origin", "normal")?;
                if dim != 3 {
                    self.report(join(place, "origin"), format!("a plane is 3D only (origin has {dim} coordinates)"));
                    return None;
                }
                Some(ParsedShape::new(Shape::Plane(Plane { origin, normal }), dim, vec![], vec![origin]))
            }
            "segment" => self.segment(obj, place),
            "bezier_curve" => self.bezier_curve(obj, place),
            "nurbs_curve" => self.nurbs_curve(obj, place),
            "bezier_surface" => self.bezier_surface(obj, place),
            "nurbs_surface" => self.nurbs_surface(obj, place),
            "sphere" => {
                let c = self.required(obj, place, "center", "a point");
                let r = self.required(obj, place, "radius", "a number > 0");
                let center = c.and_then(|c| self.point(c, &join(place, "center")));
                let radius = r.and_then(|r| self.positive(r, &join(place, "radius"), "radius"));
                let ((center, dim), radius) = (center?, radius?);
                Some(ParsedShape::new(Shape::Sphere(Sphere { center, radius }), dim, vec![], vec![center]))
            }
            "ellipsoid" => self.ellipsoid(obj, place),
            "metaballs" => self.metaballs(obj, place),
            "triangle_mesh" => self.triangle_mesh(obj, place),
            "swept_sphere" => {
                let r = self.required(obj, place, "radius", "a number > 0");
                let p = self.required(obj, place, "path", "an inline bezier_curve or nurbs_curve shape");
                let radius = r.and_then(|r| self.positive(r, &join(place, "radius"), "radius"));
                let path = p.and_then(|p| self.shape(p, &join(place, "path"), Allowed::CurveOnly));
                let (radius, path) = (radius?, path?);
                let Shape::Curve(curve) = path.shape else { unreachable!("a CurveOnly place yields a curve") };
                Some(ParsedShape::new(Shape::SweptSphere(SweptSphere { radius, path: curve }), path.dim, path.control_points, vec![]))
            }
            other => {
                self.report(&ty_place, format!("unknown shape type {} (expected one of {expected_types})", got(&Value::from(other))));
                None
            }
        }
    }

    /// A point field and a non-zero vector field of the same dimension.
    fn origin_and_vector(&mut self, obj: &Map<String, Value>, place: &str, pkey: &str, vkey: &str) -> Option<(Vec3, Vec3, usize)> {
        let o = self.required(obj, place, pkey, "a point");
        let v = self.required(obj, place, vkey, "a non-zero vector");
        let origin = o.and_then(|o| self.point(o, &join(place, pkey)));
        let vplace = join(place, vkey);
        let (origin, dim) = origin?;
        let v = v?;
        let vec = self.point_of_dim(v, &vplace, dim, pkey)?;
        self.nonzero(&vec, v, &vplace, vkey).then_some((origin, vec, dim))
    }

    fn segment(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let f = self.required(obj, place, "from", "a point");
        let t = self.required(obj, place, "to", "a point");
        let from = f.and_then(|f| self.point(f, &join(place, "from")));
        let (from, dim) = from?;
        let to_v = t?;
        let to = self.point_of_dim(to_v, &join(place, "to"), dim, "from")?;
        let d = math::sub(&to, &from);
        if !self.nonzero(&d, to_v, &join(place, "to"), "the segment's length (to - from)") {
            return None;
        }
        Some(ParsedShape::new(Shape::Segment(Segment { from, to }), dim, vec![], vec![from, to]))
    }

    /// `weights` (optional) for `n` control points.
    fn optional_weights(&mut self, obj: &Map<String, Value>, place: &str, n: Option<usize>) -> Result<Option<Vec<f64>>, ()> {
        match obj.get("weights") {
            None | Some(Value::Null) => Ok(None),
            Some(w) => match n {
                Some(n) => self.weights(w, &join(place, "weights"), n).map(Some).ok_or(()),
                None => {
                    // The points are bad; still check the weights' numbers.
                    let _ = self.weights(w, &join(place, "weights"), w.as_array().map_or(0, Vec::len));
                    Err(())
                }
            },
        }
    }

    fn bezier_curve(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let pplace = join(place, "points");
        let points = self.required(obj, place, "points", "an array of n+1 control points").and_then(|p| self.points(p, &pplace, 2));
        if let Some((pts, _)) = &points {
            if pts.len() > MAX_DEGREE + 1 {
                self.report(
                    &pplace,
                    format!(
                        "degree {} is above the supported maximum {MAX_DEGREE} (at most {} control points)",
                        pts.len() - 1,
                        MAX_DEGREE + 1
                    ),
                );
                return None;
            }
        }
        let weights = self.optional_weights(obj, place, points.as_ref().map(|(p, _)| p.len()));
        let (pts, dim) = points?;
        let weights = weights.ok()?;
        let curve = Curve::from_bezier(RationalBezierCurve::new(&pts, weights.as_deref(), dim));
        Some(ParsedShape::new(Shape::Curve(curve), dim, pts, vec![]))
    }

    fn nurbs_curve(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let degree = self
            .required(obj, place, "degree", "an integer >= 1")
            .and_then(|d| self.integer(d, &join(place, "degree"), "degree", 1, MAX_DEGREE));
        let knots = self.required(obj, place, "knots", "an array of knots").and_then(|k| self.knots(k, &join(place, "knots")));
        let points =
            self.required(obj, place, "points", "an array of control points").and_then(|p| self.points(p, &join(place, "points"), 2));
        let weights = self.optional_weights(obj, place, points.as_ref().map(|(p, _)| p.len()));
        let (degree, knots, (pts, dim)) = (degree?, knots?, points?);
        let weights = weights.ok()?;
        if !self.knot_vector(degree, &knots, pts.len(), &join(place, "knots")) {
            return None;
        }
        let built = std::panic::catch_unwind(|| Curve::from_nurbs(degree, &knots, &pts, weights.as_deref(), dim));
        match built {
            Ok(curve) if !curve.pieces.is_empty() => Some(ParsedShape::new(Shape::Curve(curve), dim, pts, vec![])),
            _ => {
                self.report(place, "internal error: the NURBS curve could not be split into Bézier pieces (please report this input)");
                None
            }
        }
    }

    /// Checks one knot vector with [`nurbs::validate_nurbs_curve`], then (as
    /// a guard for the construction) that it is non-decreasing with a
    /// non-empty parameter range.
    fn knot_vector(&mut self, degree: usize, knots: &[f64], n_points: usize, place: &str) -> bool {
        if let Err(msg) = nurbs::validate_nurbs_curve(degree, knots, n_points) {
            self.report(place, msg);
            return false;
        }
        if n_points < degree + 1 {
            self.report(place, format!("degree {degree} needs at least {} control points (got {n_points})", degree + 1));
            return false;
        }
        if let Some(i) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
            self.report(index(place, i), format!("knots must be non-decreasing (got {} after {})", knots[i], knots[i - 1]));
            return false;
        }
        if knots.len() == n_points + degree + 1 && knots[degree] >= knots[n_points] {
            self.report(place, format!("the parameter range [knots[{degree}], knots[{n_points}]] is empty"));
            return false;
        }
        true
    }

    /// `weights` of a surface: optional, [rows][cols].
    fn optional_weight_grid(
        &mut self,
        obj: &Map<String, Value>,
        place: &str,
        shape: Option<(usize, usize)>,
    ) -> Result<Option<Vec<Vec<f64>>>, ()> {
        match (obj.get("weights"), shape) {
            (None | Some(Value::Null), _) => Ok(None),
            (Some(w), Some((r, c))) => self.weight_grid(w, &join(place, "weights"), r, c).map(Some).ok_or(()),
            (Some(_), None) => Err(()),
        }
    }

    fn bezier_surface(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let pplace = join(place, "points");
        let grid = self.required(obj, place, "points", "a [m+1][n+1][3] grid of control points").and_then(|p| self.grid(p, &pplace));
        if let Some(g) = &grid {
            let (m, n) = (g.len() - 1, g[0].len() - 1);
            if m > MAX_DEGREE || n > MAX_DEGREE {
                self.report(&pplace, format!("degree ({m}, {n}) is above the supported maximum {MAX_DEGREE} in each direction"));
                return None;
            }
        }
        let weights = self.optional_weight_grid(obj, place, grid.as_ref().map(|g| (g.len(), g[0].len())));
        let grid = grid?;
        let weights = weights.ok()?;
        let cps: Vec<Vec3> = grid.iter().flatten().copied().collect();
        let patch = RationalBezierSurface::new(&grid, weights.as_deref());
        Some(ParsedShape::new(Shape::Surface(Surface::from_bezier(patch)), 3, cps, vec![]))
    }

    fn nurbs_surface(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let du = self
            .required(obj, place, "degree_u", "an integer >= 1")
            .and_then(|d| self.integer(d, &join(place, "degree_u"), "degree_u", 1, MAX_DEGREE));
        let dv = self
            .required(obj, place, "degree_v", "an integer >= 1")
            .and_then(|d| self.integer(d, &join(place, "degree_v"), "degree_v", 1, MAX_DEGREE));
        let ku = self.required(obj, place, "knots_u", "an array of knots").and_then(|k| self.knots(k, &join(place, "knots_u")));
        let kv = self.required(obj, place, "knots_v", "an array of knots").and_then(|k| self.knots(k, &join(place, "knots_v")));
        let grid =
            self.required(obj, place, "points", "a [nu][nv][3] grid of control points").and_then(|p| self.grid(p, &join(place, "points")));
        let weights = self.optional_weight_grid(obj, place, grid.as_ref().map(|g| (g.len(), g[0].len())));
        let (du, dv, ku, kv, grid) = (du?, dv?, ku?, kv?, grid?);
        let weights = weights.ok()?;
        let ok_u = self.knot_vector(du, &ku, grid.len(), &join(place, "knots_u"));
        let ok_v = self.knot_vector(dv, &kv, grid[0].len(), &join(place, "knots_v"));
        if !(ok_u && ok_v) {
            return None;
        }
        let cps: Vec<Vec3> = grid.iter().flatten().copied().collect();
        let surface = crate::surface::nurbs::nurbs_surface_to_patches(du, dv, &ku, &kv, &grid, weights.as_deref());
        Some(ParsedShape::new(Shape::Surface(surface), 3, cps, vec![]))
    }

    fn ellipsoid(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let c = self.required(obj, place, "center", "a point");
        let r = self.required(obj, place, "radii", "an array of d numbers > 0");
        let (center, dim) = c.and_then(|c| self.point(c, &join(place, "center")))?;
        let rplace = join(place, "radii");
        let ra = self.array(r?, &rplace, "an array of semi-axis lengths, one per dimension");
        let radii = ra.and_then(|ra| {
            if ra.len() != dim {
                self.report(&rplace, format!("needs {dim} radii, one per dimension of center (got {})", ra.len()));
                return None;
            }
            let mut radii = [1.0; 3];
            let mut ok = true;
            for (i, x) in ra.iter().enumerate() {
                match self.positive(x, &index(&rplace, i), "radius") {
                    Some(x) => radii[i] = x,
                    None => ok = false,
                }
            }
            ok.then_some(radii)
        });
        let aplace = join(place, "axes");
        let axes = match obj.get("axes") {
            None | Some(Value::Null) => Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
            Some(a) => self.axes(a, &aplace, dim),
        };
        let (radii, axes) = (radii?, axes?);
        Some(ParsedShape::new(Shape::Ellipsoid(Ellipsoid { center, radii, axes, dim }), dim, vec![], vec![center]))
    }

    /// `dim` orthonormal rows of `dim` numbers; in 2D the third axis is z.
    fn axes(&mut self, v: &Value, place: &str, dim: usize) -> Option<[Vec3; 3]> {
        let rows = self.array(v, place, "an array of orthonormal axis vectors (rows)")?;
        if rows.len() != dim {
            self.report(place, format!("needs {dim} axes, one per dimension of center (got {})", rows.len()));
            return None;
        }
        let mut axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut ok = true;
        for (i, r) in rows.iter().enumerate() {
            match self.point_of_dim(r, &index(place, i), dim, "center") {
                Some(p) => axes[i] = p,
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        for i in 0..dim {
            let len = math::norm(&axes[i]);
            if (len - 1.0).abs() > AXES_TOLERANCE {
                self.report(index(place, i), format!("axes must be orthonormal: this one has length {len} (expected 1)"));
                ok = false;
            }
            for j in 0..i {
                let d = math::dot(&axes[i], &axes[j]);
                if d.abs() > AXES_TOLERANCE {
                    self.report(
                        index(place, i),
                        format!("axes must be orthonormal: this one has dot product {d} with axes[{j}] (expected 0)"),
                    );
                    ok = false;
                }
            }
        }
        ok.then_some(axes)
    }

    fn metaballs(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let bplace = join(place, "balls");
        let balls_v = self.required(obj, place, "balls", "an array of balls {center, radius, strength}");
        let threshold = match obj.get("threshold") {
            None | Some(Value::Null) => Some(0.5),
            Some(t) => self.positive(t, &join(place, "threshold"), "threshold"),
        };
        let arr = self.array(balls_v?, &bplace, "an array of balls {center, radius, strength}")?;
        if arr.is_empty() {
            self.report(&bplace, "needs at least one ball");
            return None;
        }
        let mut balls = Vec::with_capacity(arr.len());
        let mut centers = Vec::with_capacity(arr.len());
        let mut ok = true;
        let mut dim: Option<usize> = None;
        for (i, b) in arr.iter().enumerate() {
            let pl = index(&bplace, i);
            let Some(o) = self.object(b, &pl, "a ball: an object {center, radius, strength}") else {
                ok = false;
                continue;
            };
            let c = self.required(o, &pl, "center", "a point");
            let r = self.required(o, &pl, "radius", "a number > 0");
            let cplace = join(&pl, "center");
            let center = c.and_then(|c| match dim {
                None => self.point(c, &cplace).map(|(p, d)| {
                    dim = Some(d);
                    p
                }),
                Some(d) => self.point_of_dim(c, &cplace, d, "balls[0].center"),
            });
            let radius = r.and_then(|r| self.positive(r, &join(&pl, "radius"), "radius"));
            let strength = match o.get("strength") {
                None | Some(Value::Null) => Some(1.0),
                Some(s) => self.number(s, &join(&pl, "strength")),
            };
            match (center, radius, strength) {
                (Some(center), Some(radius), Some(strength)) => {
                    balls.push(Ball { center, radius, strength });
                    centers.push(center);
                }
                _ => ok = false,
            }
        }
        let threshold = threshold?;
        if !ok {
            return None;
        }
        Some(ParsedShape::new(Shape::Metaballs(Metaballs { balls, threshold }), dim?, vec![], centers))
    }

    fn triangle_mesh(&mut self, obj: &Map<String, Value>, place: &str) -> Option<ParsedShape> {
        let vplace = join(place, "vertices");
        let tplace = join(place, "triangles");
        let vertices = self.required(obj, place, "vertices", "a [k][3] array of points").and_then(|v| self.points(v, &vplace, 3));
        let vertices = vertices.and_then(|(v, d)| {
            if d != 3 {
                self.report(&vplace, format!("triangle_mesh vertices have 3 coordinates (got {d})"));
                None
            } else {
                Some(v)
            }
        });
        let tris_v = self.required(obj, place, "triangles", "a [f][3] array of vertex indices");
        let k = vertices.as_ref().map(Vec::len);
        let tris = tris_v.and_then(|t| self.triangles(t, &tplace, k));
        let (vertices, triangles) = (vertices?, tris?);
        Some(ParsedShape::new(Shape::TriangleMesh(TriangleMesh { vertices: vertices.clone(), triangles }), 3, vertices, vec![]))
    }

    /// Triangles of vertex indices below `k` (unchecked bound when the
    /// vertices are bad).
    fn triangles(&mut self, v: &Value, place: &str, k: Option<usize>) -> Option<Vec<[usize; 3]>> {
        let arr = self.array(v, place, "an array of triangles, each 3 vertex indices")?;
        if arr.is_empty() {
            self.report(place, "needs at least one triangle");
            return None;
        }
        let mut out = Vec::with_capacity(arr.len());
        let mut ok = true;
        for (i, t) in arr.iter().enumerate() {
            let pl = index(place, i);
            let Some(idx) = self.array(t, &pl, "a triangle: an array of 3 vertex indices") else {
                ok = false;
                continue;
            };
            if idx.len() != 3 {
                self.report(&pl, format!("a triangle has 3 vertex indices (got {})", idx.len()));
                ok = false;
                continue;
            }
            let mut tri = [0usize; 3];
            let mut tri_ok = true;
            for (j, x) in idx.iter().enumerate() {
                let ipl = index(&pl, j);
                match self.integer(x, &ipl, "a vertex index", 0, usize::MAX >> 1) {
                    Some(n) if k.is_none_or(|k| n < k) => tri[j] = n,
                    Some(n) => {
                        let k = k.unwrap_or(0);
                        self.report(
                            ipl,
                            format!("vertex index {n} is out of range: there are {k} vertices, indexed 0 to {}", k.saturating_sub(1)),
                        );
                        tri_ok = false;
                    }
                    None => tri_ok = false,
                }
            }
            if tri_ok && (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
                self.report(&pl, format!("a triangle needs 3 different vertices (got {})", got(t)));
                tri_ok = false;
            }
            if tri_ok {
                out.push(tri);
            } else {
                ok = false;
            }
        }
        ok.then_some(out)
    }
}
