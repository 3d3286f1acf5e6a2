//! Every FORMAT.md question, one file per operand pair.
//!
//! Scheme: `query/<kind>/<kind>_<a>_<b>.rs` holds the kernel for shape `a`
//! (a curve or surface) against shape `b`; each kernel builds its Bernstein
//! function(s) with [`crate::bernstein`] and solves them with
//! [`crate::clip`]. [`dispatch`] routes a FORMAT.md query to its kernel and
//! answers [`QueryError::Unsupported`] for pairs without one.
//!
//! Kinds: [`distance`], [`intersection`], [`extrema`], [`touches`],
//! [`first_contact`], [`raycast`].
//! Adding a pair: the kernel file, its `mod` line, a branch in [`dispatch`],
//! tests against an independent reference, a bench row.

pub mod curve_roots;
pub mod dispatch;
pub mod distance;
pub mod extrema;
pub mod first_contact;
pub mod intersection;
pub mod linear;
pub mod param_pairs;
pub mod raycast;
pub mod surface_roots;
pub mod surface_tracing;
pub mod touches;

use crate::clip::{SolveError, SolveStats};
use crate::math::Vec3;

/// Options shared by all queries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QueryOptions {
    /// Absolute geometric tolerance in model units (> 0): every reported
    /// distance, time and point is within it of the true value.
    pub tolerance: f64,
    /// `raycast`: report every hit sorted by distance (FORMAT.md query field
    /// `"all": true`), not only the first. Other operations ignore it.
    pub all_hits: bool,
}

impl QueryOptions {
    /// Options with this tolerance.
    pub fn with_tolerance(tolerance: f64) -> Self {
        Self { tolerance, all_hits: false }
    }

    /// The same options, asking `raycast` for every hit (or only the first).
    pub fn with_all_hits(mut self, all: bool) -> Self {
        self.all_hits = all;
        self
    }
}

impl Default for QueryOptions {
    fn default() -> Self {
        Self::with_tolerance(1e-9)
    }
}

/// What kind of stationary point an extremum is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExtremumKind {
    /// A local minimum of the distance.
    Min,
    /// A local maximum.
    Max,
    /// Neither (a degenerate stationary point, or a saddle on a surface).
    Saddle,
}

impl ExtremumKind {
    /// The FORMAT.md name.
    pub fn as_str(&self) -> &'static str {
        match self {
            ExtremumKind::Min => "min",
            ExtremumKind::Max => "max",
            ExtremumKind::Saddle => "saddle",
        }
    }
}

/// Parameters of a place: \[t\] on a curve, \[u, v\] on a surface (inline,
/// no allocation).
pub type Params = smallvec::SmallVec<[f64; 2]>;

/// A place on a shape (FORMAT.md PLACE).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Place {
    /// Curve parameter \[t\] or surface parameters \[u, v\]; empty for shapes
    /// without one (points, spheres).
    pub param: Params,
    /// The point.
    pub point: Vec3,
    /// Where it is a touching rather than a crossing (intersections only).
    pub tangent: Option<bool>,
    /// Extremum kind (extrema only).
    pub kind: Option<ExtremumKind>,
    /// The parameter on `b` where `b` is itself a curve or surface.
    pub param_b: Option<Vec<f64>>,
    /// A whole stretch of equal distance \[t0, t1\] (extrema only).
    pub param_interval: Option<[f64; 2]>,
}

impl Place {
    /// A point with no parameter.
    pub fn at(point: Vec3) -> Self {
        Self { point, ..Default::default() }
    }

    /// A point at curve parameter t.
    pub fn on_curve(t: f64, point: Vec3) -> Self {
        Self { param: smallvec::smallvec![t], point, ..Default::default() }
    }
}

/// Answer of `distance`.
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceResult {
    /// Minimum Euclidean distance, solids as solids (0 when they meet).
    pub distance: f64,
    /// True when the shapes share a point.
    pub intersects: bool,
    /// The closest places on a and b (when distance > 0).
    pub closest: Option<(Place, Place)>,
    /// min over a of |x - center| - radius, where b is a sphere.
    pub signed_distance: Option<f64>,
}

/// Answer of `intersect`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct IntersectResult {
    /// True when the shapes share a point.
    pub intersects: bool,
    /// Crossing and touching points, sorted by parameter.
    pub points: Vec<Place>,
    /// Parameter intervals of a lying inside a solid b.
    pub inside: Vec<[f64; 2]>,
}

/// One intersection curve: a polyline on the surface, in parameters and in
/// space, vertex for vertex.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct IntersectionCurve {
    /// Surface parameters (u, v) of the vertices.
    pub uv: Vec<[f64; 2]>,
    /// The points S(u, v).
    pub xyz: Vec<Vec3>,
    /// True when the curve closes (the last vertex joins the first, which
    /// is not repeated).
    pub closed: bool,
}

/// Answer of `intersect` for a surface: curves and touching points.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SurfaceIntersectResult {
    /// True when the shapes share a point (a curve, a touching, or a part
    /// of the surface inside the ball).
    pub intersects: bool,
    /// Isolated touchings (`tangent: true`), sorted by (u, v).
    pub points: Vec<Place>,
    /// The intersection curves.
    pub curves: Vec<IntersectionCurve>,
}

impl SurfaceIntersectResult {
    /// The curve-style result: `intersects` and `points` (the curves are
    /// not carried).
    pub fn to_intersect_result(&self) -> IntersectResult {
        IntersectResult { intersects: self.intersects, points: self.points.clone(), inside: Vec::new() }
    }
}

/// Answer of `extrema`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremaResult {
    /// Every stationary point (stretches once), sorted by parameter.
    pub extrema: Vec<Place>,
    /// The global minimum (end points included).
    pub min: Place,
    /// The global maximum (end points included).
    pub max: Place,
}

/// Answer of `touches`: false is a proof of no contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TouchesResult {
    /// May the shapes meet at all.
    pub maybe: bool,
}

/// Why a query gave no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum QueryError {
    /// No kernel for this pair. How to fix: see FORMAT.md for the pairs each
    /// operation takes.
    #[error("operation {op} is not supported between {a} and {b}")]
    Unsupported {
        /// The operation.
        op: String,
        /// Type of a.
        a: String,
        /// Type of b.
        b: String,
    },
    /// The solver hit one of its iteration caps.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Work counters of one query.
pub type QueryStats = SolveStats;
