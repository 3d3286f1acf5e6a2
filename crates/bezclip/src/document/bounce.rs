//! Bounce scenes: a FORMAT.md document (its shapes are the obstacles) with
//! a `bounce` object describing the launch, read and checked here and run
//! by [`crate::motion::simulate_bounces`].
//!
//! ```json
//! "bounce": {
//!   "radius": 0.1,                 ball radius (> 0)
//!   "from": [0, 0, 2],             launch point (its dimension is the scene's)
//!   "velocity": [2, 0, 3],         launch velocity, or instead:
//!   "speed": 4, "elevation": 45, "azimuth": 0,   (degrees; azimuth 3D only)
//!   "gravity": 9.81,               magnitude (down: -z in 3D, -y in 2D) or a vector
//!   "restitution": 0.8,            in [0, 1] (default 0.8)
//!   "bounces": 10,                 most contacts (default 10)
//!   "duration": 5,                 time limit (default 10)
//!   "rest_speed": 0.001,           normal speed below which the ball rests
//!   "samples": 16,                 plot samples per flight (default 16)
//!   "obstacles": ["floor", "bump"] shape names (any first_contact target)
//! }
//! ```
//!
//! The document's `queries` may be absent (or hold ordinary queries,
//! answered by `bezclip query` as usual). Problems are reported like every
//! other: one line per problem, naming its place (`bounce.radius: ...`).

use serde_json::{Map, Value};

use crate::math::Vec3;
use crate::motion::{launch_velocity, simulate_bounces, BounceOptions, Bounces};
use crate::query::dispatch::{self, Op};
use crate::query::{QueryOptions, QueryStats};
use crate::shape::{Shape, SweptSphere};

use super::check::{got, index, join, Checker};
use super::{parse_value, Document, InputErrors};

/// A checked bounce scene.
#[derive(Clone, Debug, PartialEq)]
pub struct BounceScene {
    /// The document (shapes, tolerance).
    pub doc: Document,
    /// Names of the obstacles, in the order given.
    pub obstacles: Vec<String>,
    /// Launch point.
    pub from: Vec3,
    /// Launch velocity.
    pub velocity: Vec3,
    /// 2 or 3.
    pub dim: usize,
    /// Simulation settings.
    pub options: BounceOptions,
    /// Plot samples per flight.
    pub samples: usize,
}

/// Parses and checks a bounce scene (see the module doc).
///
/// # Errors
/// [`InputErrors`] with the syntax error or every problem found.
pub fn parse_bounce(text: &str) -> Result<BounceScene, InputErrors> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut value: Value =
        serde_json::from_str(text).map_err(|e| InputErrors { syntax: Some(super::syntax_error(&e)), problems: Vec::new() })?;
    if let Some(obj) = value.as_object_mut() {
        obj.entry("queries").or_insert_with(|| Value::Array(Vec::new()));
    }
    let doc = parse_value(&value);
    let mut ck = Checker::default();
    let settings = value.as_object().and_then(|o| o.get("bounce"));
    let parsed = match settings {
        None => {
            ck.report("bounce", "missing (expected the launch: {\"radius\", \"from\", \"velocity\" or \"speed\", \"obstacles\", ...})");
            None
        }
        Some(v) => ck.object(v, "bounce", "an object {\"radius\", \"from\", ...}").and_then(|o| settings_of(&mut ck, o, doc.as_ref().ok())),
    };
    match (doc, parsed) {
        (Ok(doc), Some((obstacles, from, velocity, dim, options, samples))) if ck.problems.is_empty() => {
            Ok(BounceScene { doc, obstacles, from, velocity, dim, options, samples })
        }
        (doc, _) => {
            let mut errors = doc.err().unwrap_or_default();
            errors.problems.extend(ck.problems);
            Err(errors)
        }
    }
}

type Settings = (Vec<String>, Vec3, Vec3, usize, BounceOptions, usize);

fn optional<'a>(obj: &'a Map<String, Value>, key: &str) -> Option<&'a Value> {
    obj.get(key).filter(|v| !v.is_null())
}

fn settings_of(ck: &mut Checker, obj: &Map<String, Value>, doc: Option<&Document>) -> Option<Settings> {
    let place = "bounce";
    let radius = ck.required(obj, place, "radius", "a number > 0").and_then(|v| ck.positive(v, &join(place, "radius"), "radius"));
    let from = ck.required(obj, place, "from", "a point").and_then(|v| ck.point(v, &join(place, "from")));
    let dim = from.map_or(3, |f| f.1);
    let velocity = match (optional(obj, "velocity"), optional(obj, "speed")) {
        (Some(v), None) => ck.point_of_dim(v, &join(place, "velocity"), dim, "bounce.from"),
        (None, Some(s)) => {
            let speed = ck.number(s, &join(place, "speed"));
            let elevation = optional(obj, "elevation").map_or(Some(0.0), |v| ck.number(v, &join(place, "elevation")));
            let azimuth = optional(obj, "azimuth").map_or(Some(0.0), |v| ck.number(v, &join(place, "azimuth")));
            match (speed, elevation, azimuth) {
                (Some(s), Some(e), Some(a)) => Some(launch_velocity(s, e, a, dim)),
                _ => None,
            }
        }
        (Some(_), Some(_)) => {
            ck.report(join(place, "speed"), "give either velocity or speed (with elevation, azimuth), not both");
            None
        }
        (None, None) => {
            ck.report(place, "missing velocity (or speed, elevation, azimuth)");
            None
        }
    };
    let gravity = match optional(obj, "gravity") {
        None => Some(down(9.81, dim)),
        Some(v) if v.is_number() => ck.number(v, &join(place, "gravity")).map(|g| down(g, dim)),
        Some(v) => ck.point_of_dim(v, &join(place, "gravity"), dim, "bounce.from"),
    };
    let restitution = optional(obj, "restitution").map_or(Some(0.8), |v| {
        let e = ck.number(v, &join(place, "restitution"))?;
        if (0.0..=1.0).contains(&e) {
            Some(e)
        } else {
            ck.report(join(place, "restitution"), format!("must lie in [0, 1] (got {})", got(v)));
            None
        }
    });
    let bounces = optional(obj, "bounces").map_or(Some(10), |v| ck.integer(v, &join(place, "bounces"), "bounces", 1, 100_000));
    let samples = optional(obj, "samples").map_or(Some(16), |v| ck.integer(v, &join(place, "samples"), "samples", 1, 10_000));
    let duration = optional(obj, "duration").map_or(Some(10.0), |v| ck.positive(v, &join(place, "duration"), "duration"));
    let rest_speed = optional(obj, "rest_speed").map_or(Some(1e-3), |v| {
        let s = ck.number(v, &join(place, "rest_speed"))?;
        if s >= 0.0 {
            Some(s)
        } else {
            ck.report(join(place, "rest_speed"), format!("must be >= 0 (got {})", got(v)));
            None
        }
    });
    let obstacles = ck.required(obj, place, "obstacles", "an array of shape names").and_then(|v| {
        let arr = ck.array(v, &join(place, "obstacles"), "an array of shape names")?;
        let names: Vec<String> =
            arr.iter().enumerate().filter_map(|(i, n)| ck.string(n, &index(&join(place, "obstacles"), i)).map(str::to_string)).collect();
        (names.len() == arr.len()).then_some(names)
    });
    let (radius, from, velocity, gravity, restitution, bounces, samples, duration, rest_speed, obstacles) =
        (radius?, from?, velocity?, gravity?, restitution?, bounces?, samples?, duration?, rest_speed?, obstacles?);
    if obstacles.is_empty() {
        ck.report(join(place, "obstacles"), "must name at least one shape");
        return None;
    }
    let doc = doc?;
    let probe = Shape::SweptSphere(SweptSphere { radius, path: crate::motion::parabola(&from.0, &velocity, &gravity, 0.0, 1.0, dim) });
    let mut ok = true;
    for (i, name) in obstacles.iter().enumerate() {
        let here = index(&join(place, "obstacles"), i);
        match doc.shapes.get(name) {
            None => {
                ck.report(here, format!("no shape named {}", got(&Value::from(name.as_str()))));
                ok = false;
            }
            Some(b) if doc.dim_of.get(name) != Some(&dim) => {
                ck.report(
                    here,
                    format!("shape {} is {}D but the launch point is {dim}D", got(&Value::from(name.as_str())), doc.dim_of[name]),
                );
                let _ = b;
                ok = false;
            }
            Some(b) if !std::panic::catch_unwind(|| dispatch::supports(Op::FirstContact, &probe, b)).unwrap_or(false) => {
                ck.report(here, format!("a ball cannot bounce on a {} (first_contact does not take it)", b.type_name()));
                ok = false;
            }
            Some(_) => {}
        }
    }
    if !ok {
        return None;
    }
    let options = BounceOptions { radius, gravity, restitution, max_bounces: bounces, duration, rest_speed };
    Some((obstacles, from.0, velocity, dim, options, samples))
}

fn down(g: f64, dim: usize) -> Vec3 {
    if dim == 2 {
        [0.0, -g, 0.0]
    } else {
        [0.0, 0.0, -g]
    }
}

/// Runs a scene: the flights and contacts of [`simulate_bounces`].
///
/// # Errors
/// A `first_contact` error, as its message.
pub fn simulate_scene(scene: &BounceScene) -> Result<Bounces, String> {
    let obstacles: Vec<Shape> = scene.obstacles.iter().map(|n| scene.doc.shapes[n].clone()).collect();
    let opts = QueryOptions::with_tolerance(scene.doc.tolerance);
    let mut stats = QueryStats::default();
    simulate_bounces(&obstacles, &scene.from, &scene.velocity, scene.dim, &scene.options, &opts, &mut stats).map_err(|e| e.to_string())
}

/// The result as JSON: `flights` (each with `t0`, `t1`, the quadratic
/// Bézier `control_points` and plot `samples` [t, x, y(, z)]), `contacts`
/// (`time`, `obstacle`, `center`, `at`, `normal`, velocities in and out),
/// `trajectory` (all samples in time order) and `stop` (why it ended).
pub fn bounces_json(scene: &BounceScene, b: &Bounces) -> Value {
    let d = scene.dim;
    let pt = |p: &Vec3| Value::from(p[..d].to_vec());
    let g = scene.options.gravity;
    let mut trajectory: Vec<Value> = Vec::new();
    let flights: Vec<Value> = b
        .flights
        .iter()
        .map(|f| {
            let samples: Vec<Value> = f
                .samples(scene.samples, &g)
                .into_iter()
                .map(|(t, p)| {
                    let mut row = vec![t];
                    row.extend_from_slice(&p[..d]);
                    Value::from(row)
                })
                .collect();
            if !trajectory.is_empty() && !samples.is_empty() {
                trajectory.pop(); // the joint sample is shared with the previous flight
            }
            trajectory.extend(samples.iter().cloned());
            let mut m = Map::new();
            m.insert("t0".into(), Value::from(f.t0));
            m.insert("t1".into(), Value::from(f.t1));
            m.insert("control_points".into(), Value::from(f.control_points.iter().map(pt).collect::<Vec<_>>()));
            m.insert("samples".into(), Value::from(samples));
            Value::Object(m)
        })
        .collect();
    let contacts: Vec<Value> = b
        .contacts
        .iter()
        .map(|c| {
            let mut m = Map::new();
            m.insert("time".into(), Value::from(c.place.time));
            m.insert("obstacle".into(), Value::from(scene.obstacles[c.obstacle].as_str()));
            m.insert("center".into(), pt(&c.place.center));
            m.insert("at".into(), pt(&c.place.at.point));
            if !c.place.at.param.is_empty() {
                m.insert("param".into(), Value::from(c.place.at.param.to_vec()));
            }
            m.insert("normal".into(), pt(&c.normal));
            m.insert("velocity_in".into(), pt(&c.velocity_in));
            m.insert("velocity_out".into(), pt(&c.velocity_out));
            Value::Object(m)
        })
        .collect();
    let mut m = Map::new();
    m.insert("version".into(), Value::from(1));
    m.insert("flights".into(), Value::from(flights));
    m.insert("contacts".into(), Value::from(contacts));
    m.insert("trajectory".into(), Value::from(trajectory));
    m.insert("stop".into(), Value::from(b.stop.as_str()));
    Value::Object(m)
}
