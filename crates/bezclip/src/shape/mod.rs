//! The round things and flat things that curves and surfaces are asked about.
//!
//! Plain data, validated at the document edge (radii > 0, directions
//! non-zero, axes orthonormal); the kernels trust them.

use crate::math::{self, Vec3};

/// A point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Where.
    pub at: Vec3,
}

/// An infinite line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// A point of the line.
    pub origin: Vec3,
    /// Its direction (non-zero, any length).
    pub direction: Vec3,
}

/// A segment from `from` to `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Start.
    pub from: Vec3,
    /// End.
    pub to: Vec3,
}

/// A plane (3D only); the signed side is the side of `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point of the plane.
    pub origin: Vec3,
    /// Its normal (non-zero, any length).
    pub normal: Vec3,
}

impl Plane {
    /// The unit normal.
    pub fn unit_normal(&self) -> Vec3 {
        math::normalize(&self.normal)
    }
}

/// A solid ball (a disk in 2D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Center.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f64,
}

/// A solid ellipsoid (an ellipse in 2D): { x : Σ_i ((x - c)·a_i / r_i)² <= 1 }.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// Center.
    pub center: Vec3,
    /// Semi-axis lengths r_i (> 0); in 2D the third is unused.
    pub radii: Vec3,
    /// Orthonormal axis directions a_i as rows; in 2D the third is (0, 0, 1).
    pub axes: [Vec3; 3],
    /// 2 or 3.
    pub dim: usize,
}

/// One ball of a metaball field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Center.
    pub center: Vec3,
    /// Radius of influence R (> 0).
    pub radius: f64,
    /// Strength q (the field at the center).
    pub strength: f64,
}

/// Metaballs: the solid { x : F(x) >= threshold } with
/// F(x) = Σ q_i f(|x - c_i|² / R_i²), f(s) = Σ_k d_k B_k³(s) for s <= 1 and 0
/// beyond, d = (1, 5/27, 0, 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Metaballs {
    /// The balls.
    pub balls: Vec<Ball>,
    /// The iso-level T.
    pub threshold: f64,
}

/// The Bernstein coefficients of one ball's field in s = (r/R)²
/// (FORMAT.md and equation 16 of the paper).
pub const METABALL_FIELD: [f64; 4] = [1.0, 5.0 / 27.0, 0.0, 0.0];

impl Metaballs {
    /// F(x).
    pub fn field(&self, x: &Vec3) -> f64 {
        let f = crate::bernstein::Bernstein::new(&METABALL_FIELD);
        self.balls
            .iter()
            .map(|b| {
                let s = math::dot(&math::sub(x, &b.center), &math::sub(x, &b.center)) / (b.radius * b.radius);
                if s <= 1.0 {
                    b.strength * f.eval(s)
                } else {
                    0.0
                }
            })
            .sum()
    }
}

/// A triangle mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[usize; 3]>,
}

/// A ball whose center moves along a path (the path parameter is time).
#[derive(Clone, Debug, PartialEq)]
pub struct SweptSphere {
    /// Ball radius (> 0).
    pub radius: f64,
    /// Path of the center.
    pub path: crate::curve::Curve,
}

/// A half line; its parameter is the distance along the unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start.
    pub origin: Vec3,
    /// Direction (non-zero, any length).
    pub direction: Vec3,
}

/// Any FORMAT.md shape, ready for the kernels.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// `point`.
    Point(Point),
    /// `line`.
    Line(Line),
    /// `segment`.
    Segment(Segment),
    /// `ray`.
    Ray(Ray),
    /// `plane`.
    Plane(Plane),
    /// `bezier_curve` or `nurbs_curve`.
    Curve(crate::curve::Curve),
    /// `bezier_surface` or `nurbs_surface` (rational Bézier patches).
    Surface(crate::surface::Surface),
    /// `sphere`.
    Sphere(Sphere),
    /// `ellipsoid`.
    Ellipsoid(Ellipsoid),
    /// `metaballs`.
    Metaballs(Metaballs),
    /// `triangle_mesh`.
    TriangleMesh(TriangleMesh),
    /// `swept_sphere`.
    SweptSphere(SweptSphere),
}

impl Shape {
    /// The FORMAT.md type family name, for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Shape::Point(_) => "point",
            Shape::Line(_) => "line",
            Shape::Segment(_) => "segment",
            Shape::Ray(_) => "ray",
            Shape::Plane(_) => "plane",
            Shape::Curve(_) => "curve",
            Shape::Surface(_) => "surface",
            Shape::Sphere(_) => "sphere",
            Shape::Ellipsoid(_) => "ellipsoid",
            Shape::Metaballs(_) => "metaballs",
            Shape::TriangleMesh(_) => "triangle_mesh",
            Shape::SweptSphere(_) => "swept_sphere",
        }
    }
}
