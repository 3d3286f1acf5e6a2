//! Projectiles and bouncing balls (the paper's figure 9).
//!
//! A ball launched from x₀ with velocity v under constant gravity g
//! follows x(t) = x₀ + v·t + g·t²/2 exactly; over \[0, T\] that is the
//! quadratic Bézier curve with control points
//!
//! ```text
//! P0 = x₀,   P1 = x₀ + v·T/2,   P2 = x₀ + v·T + g·T²/2
//! ```
//!
//! ((1-s)²P0 + 2s(1-s)P1 + s²P2 = x(sT)), whose curve parameter runs over
//! the physical time \[t₀, t₀ + T\] ([`parabola`]). A bouncing ball
//! ([`simulate_bounces`]) is a sequence of such flights: each flight's
//! first contact with the obstacles (`first_contact`, exact to the
//! tolerance, see [`crate::query::first_contact`]), the reflection of the
//! velocity about the contact normal n (the unit vector from the contact
//! point to the center) with restitution e on the normal part,
//!
//! ```text
//! v⁺ = v⁻ - (1 + e)(v⁻·n) n,
//! ```
//!
//! (the tangential part is kept: frictionless), then the next parabola
//! from the contact. Between contacts the energy |v|²/2 - g·x is exactly
//! conserved; at a contact it drops by (1 - e²)(v⁻·n)²/2.
//!
//! The simulation stops at the time limit, after the most bounces, when
//! the normal speed after a bounce falls below the rest speed (the ball
//! comes to rest), or when the ball cannot leave a contact (wedged).

use crate::curve::{Curve, CurvePiece, RationalBezierCurve};
use crate::math::{self, Vec3};
use crate::query::dispatch::{self, Answer, Op};
use crate::query::first_contact::SweptPlace;
use crate::query::{QueryError, QueryOptions, QueryStats};
use crate::shape::{Shape, SweptSphere};

/// The exact flight x(t) = x₀ + v·(t - t₀) + g·(t - t₀)²/2 for t in
/// \[t₀, t₀ + T\] as a quadratic Bézier curve whose parameter is the time.
///
/// ```
/// use bezclip::motion::parabola;
/// let c = parabola(&[0.0, 0.0, 1.0], &[2.0, 0.0, 3.0], &[0.0, 0.0, -10.0], 0.0, 0.5, 3);
/// let p = c.eval(0.25); // x(0.25) = (0.5, 0, 1 + 0.75 - 0.3125)
/// assert!((p[0] - 0.5).abs() < 1e-15 && (p[2] - 1.4375).abs() < 1e-15);
/// ```
pub fn parabola(start: &Vec3, velocity: &Vec3, gravity: &Vec3, t0: f64, duration: f64, dim: usize) -> Curve {
    let t = duration;
    let p1 = math::add_scaled(start, velocity, 0.5 * t);
    let p2 = math::add_scaled(&math::add_scaled(start, velocity, t), gravity, 0.5 * t * t);
    let bezier = RationalBezierCurve::new(&[*start, p1, p2], None, dim);
    Curve { pieces: vec![CurvePiece { bezier, t0, t1: t0 + t }] }
}

/// The launch velocity from a speed and angles in degrees: `elevation`
/// above the horizontal, `azimuth` about the vertical from the x axis (3D);
/// in 2D the horizontal is x and the vertical y.
pub fn launch_velocity(speed: f64, elevation_deg: f64, azimuth_deg: f64, dim: usize) -> Vec3 {
    let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
    if dim == 2 {
        [speed * e.cos(), speed * e.sin(), 0.0]
    } else {
        [speed * e.cos() * a.cos(), speed * e.cos() * a.sin(), speed * e.sin()]
    }
}

/// Settings of a bounce simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceOptions {
    /// Ball radius (> 0), model units.
    pub radius: f64,
    /// Gravity vector (model units per time²), e.g. (0, 0, -9.81).
    pub gravity: Vec3,
    /// Restitution e in \[0, 1\]: the normal speed after a bounce is e times
    /// the one before.
    pub restitution: f64,
    /// Most contacts before the simulation stops.
    pub max_bounces: usize,
    /// Time limit of the whole simulation (> 0).
    pub duration: f64,
    /// Normal speed after a bounce below which the ball is at rest.
    pub rest_speed: f64,
}

/// One flight: the exact parabola between two events.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    /// Start time.
    pub t0: f64,
    /// End time (a contact, or the time limit).
    pub t1: f64,
    /// Center and velocity at `t0`.
    pub start: Vec3,
    /// Velocity at `t0`.
    pub velocity: Vec3,
    /// The quadratic Bézier control points of the flight on \[t0, t1\].
    pub control_points: [Vec3; 3],
}

impl Flight {
    /// The center at time t.
    pub fn position(&self, t: f64, gravity: &Vec3) -> Vec3 {
        let dt = t - self.t0;
        math::add_scaled(&math::add_scaled(&self.start, &self.velocity, dt), gravity, 0.5 * dt * dt)
    }

    /// The velocity at time t.
    pub fn velocity_at(&self, t: f64, gravity: &Vec3) -> Vec3 {
        math::add_scaled(&self.velocity, gravity, t - self.t0)
    }

    /// `n + 1` evenly timed samples (t, center) for plotting (n >= 1).
    pub fn samples(&self, n: usize, gravity: &Vec3) -> Vec<(f64, Vec3)> {
        let n = n.max(1);
        (0..=n)
            .map(|i| {
                let t = if i == n { self.t1 } else { self.t0 + (self.t1 - self.t0) * i as f64 / n as f64 };
                (t, self.position(t, gravity))
            })
            .collect()
    }
}

/// One bounce.
#[derive(Clone, Debug, PartialEq)]
pub struct BounceContact {
    /// Index of the obstacle hit.
    pub obstacle: usize,
    /// Where and when: time, ball center, place on the obstacle.
    pub place: SweptPlace,
    /// Unit normal at the contact (from the obstacle toward the center).
    pub normal: Vec3,
    /// Velocity just before.
    pub velocity_in: Vec3,
    /// Velocity just after.
    pub velocity_out: Vec3,
}

/// Why a simulation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BounceStop {
    /// The time limit was reached in flight.
    TimeLimit,
    /// `max_bounces` contacts were made.
    MaxBounces,
    /// The normal speed after a bounce fell below the rest speed.
    Rest,
    /// The ball could not leave a contact (wedged, or moving into the obstacle).
    Stuck,
}

impl BounceStop {
    /// A short name for output.
    pub fn as_str(&self) -> &'static str {
        match self {
            BounceStop::TimeLimit => "time_limit",
            BounceStop::MaxBounces => "max_bounces",
            BounceStop::Rest => "rest",
            BounceStop::Stuck => "stuck",
        }
    }
}

/// The flights and contacts of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounces {
    /// The flights in time order; flight k ends at contact k (the last may
    /// end at the time limit).
    pub flights: Vec<Flight>,
    /// The contacts in time order.
    pub contacts: Vec<BounceContact>,
    /// Why it stopped.
    pub stop: BounceStop,
}

/// How many times the start of a flight is pushed later (by a factor of
/// 4 each) to get clear of the contact it leaves.
const LEAVE_TRIES: usize = 16;

/// Simulates a ball of radius `opts.radius` launched from `start` with
/// `velocity`, bouncing on `obstacles` (any shapes `first_contact` takes:
/// planes, surfaces, spheres, meshes, ...), see the module doc.
///
/// # Errors
/// A `first_contact` error (an unsupported obstacle, a solver cap).
pub fn simulate_bounces(
    obstacles: &[Shape],
    start: &Vec3,
    velocity: &Vec3,
    dim: usize,
    opts: &BounceOptions,
    query: &QueryOptions,
    stats: &mut QueryStats,
) -> Result<Bounces, QueryError> {
    let g = opts.gravity;
    let (mut t, mut x, mut v) = (0.0f64, *start, *velocity);
    let mut flights: Vec<Flight> = Vec::new();
    let mut contacts: Vec<BounceContact> = Vec::new();
    let mut leaving: Option<Vec3> = None; // the normal of the contact being left
    loop {
        let remaining = opts.duration - t;
        let flight_to = |t1: f64, x: &Vec3, v: &Vec3| {
            let c = parabola(x, v, &g, t, t1 - t, dim);
            let cp = c.pieces[0].bezier.control_points();
            Flight { t0: t, t1, start: *x, velocity: *v, control_points: [cp[0], cp[1], cp[2]] }
        };
        if remaining <= 0.0 {
            return Ok(Bounces { flights, contacts, stop: BounceStop::TimeLimit });
        }
        // Leave the last contact: start the search a little later, where
        // the gap has opened beyond the tolerance.
        let mut skip = 0.0;
        if let Some(n) = leaving {
            let vn = math::dot(&v, &n);
            if vn <= 0.0 {
                return Ok(Bounces { flights, contacts, stop: BounceStop::Stuck });
            }
            skip = (8.0 * query.tolerance / vn).min(0.5 * remaining);
        }
        let mut found: Option<(usize, SweptPlace)> = None;
        let mut cleared = false;
        for _ in 0..LEAVE_TRIES {
            let ts = t + skip;
            let xs = math::add_scaled(&math::add_scaled(&x, &v, skip), &g, 0.5 * skip * skip);
            let vs = math::add_scaled(&v, &g, skip);
            let swept = SweptSphere { radius: opts.radius, path: parabola(&xs, &vs, &g, ts, opts.duration - ts, dim) };
            let a = Shape::SweptSphere(swept);
            found = None;
            for (k, b) in obstacles.iter().enumerate() {
                let Answer::FirstContact(fc) = dispatch::run(Op::FirstContact, &a, b, query, stats)? else {
                    unreachable!("first_contact answers FirstContact")
                };
                if let Some(c) = fc.contact {
                    if found.as_ref().is_none_or(|(_, f)| c.time < f.time) {
                        found = Some((k, c));
                    }
                }
            }
            let at_start = found.as_ref().is_some_and(|(_, c)| c.time <= ts && leaving.is_some());
            if !at_start {
                cleared = true;
                break;
            }
            skip = (4.0 * skip).min(0.5 * remaining);
        }
        if !cleared {
            return Ok(Bounces { flights, contacts, stop: BounceStop::Stuck });
        }
        let Some((k, place)) = found else {
            flights.push(flight_to(opts.duration, &x, &v));
            return Ok(Bounces { flights, contacts, stop: BounceStop::TimeLimit });
        };
        let tc = place.time;
        flights.push(flight_to(tc, &x, &v));
        let v_in = math::add_scaled(&v, &g, tc - t);
        let Some(n) = place.normal() else {
            return Ok(Bounces { flights, contacts, stop: BounceStop::Stuck });
        };
        let vn = math::dot(&v_in, &n);
        let v_out = if vn < 0.0 { math::add_scaled(&v_in, &n, -(1.0 + opts.restitution) * vn) } else { v_in };
        let center = place.center;
        contacts.push(BounceContact { obstacle: k, place, normal: n, velocity_in: v_in, velocity_out: v_out });
        if contacts.len() >= opts.max_bounces {
            return Ok(Bounces { flights, contacts, stop: BounceStop::MaxBounces });
        }
        if math::dot(&v_out, &n) < opts.rest_speed {
            return Ok(Bounces { flights, contacts, stop: BounceStop::Rest });
        }
        (t, x, v) = (tc, center, v_out);
        leaving = Some(n);
    }
}
