//! Writing query answers as FORMAT.md results.
//!
//! Every number goes through [`Writer::num`], which refuses NaN and the
//! infinities: an answer holding one is turned into an error result by the
//! caller instead of reaching the output (JSON has no such numbers, and a
//! silently wrong answer is a defect).

use serde_json::{Map, Value};

use crate::query::dispatch::Answer;
use crate::query::first_contact::FirstContactResult;
use crate::query::{DistanceResult, ExtremaResult, IntersectResult, Place, SurfaceIntersectResult, TouchesResult};

/// Converts answers to JSON for one query; remembers the first non-finite
/// number met.
pub(crate) struct Writer {
    /// 2 or 3: how many coordinates a point gets.
    pub(crate) dim: usize,
    /// Tolerance, for the sign check of distances.
    pub(crate) tolerance: f64,
    /// The first field that held a non-finite (or otherwise impossible) value.
    pub(crate) bad: Option<String>,
}

impl Writer {
    fn flag(&mut self, what: &str) {
        if self.bad.is_none() {
            self.bad = Some(what.to_string());
        }
    }

    /// A finite number (-0 written as 0); a non-finite one is flagged.
    pub(crate) fn num(&mut self, x: f64, what: &str) -> Value {
        if x.is_finite() {
            Value::from(x + 0.0)
        } else {
            self.flag(what);
            Value::Null
        }
    }

    fn nums(&mut self, xs: &[f64], what: &str) -> Value {
        Value::Array(xs.iter().map(|&x| self.num(x, what)).collect())
    }

    /// A distance: finite and >= 0; a rounding-sized negative value (within
    /// the tolerance) is written as 0, a larger one is flagged.
    fn distance(&mut self, d: f64, what: &str) -> Value {
        if d.is_finite() && d < 0.0 {
            if d >= -self.tolerance {
                return Value::from(0.0);
            }
            self.flag(&format!("{what} (negative: {d})"));
            return Value::Null;
        }
        self.num(d, what)
    }

    /// A PLACE.
    pub(crate) fn place(&mut self, p: &Place, what: &str) -> Value {
        let mut m = Map::new();
        if !p.param.is_empty() {
            m.insert("param".into(), self.nums(&p.param, &format!("{what}.param")));
        }
        m.insert("point".into(), self.nums(&p.point[..self.dim], &format!("{what}.point")));
        if let Some(t) = p.tangent {
            m.insert("tangent".into(), Value::Bool(t));
        }
        if let Some(k) = p.kind {
            m.insert("kind".into(), Value::from(k.as_str()));
        }
        if let Some(pb) = &p.param_b {
            m.insert("param_b".into(), self.nums(pb, &format!("{what}.param_b")));
        }
        if let Some(iv) = &p.param_interval {
            m.insert("param_interval".into(), self.nums(iv, &format!("{what}.param_interval")));
        }
        Value::Object(m)
    }

    fn places(&mut self, ps: &[Place], what: &str) -> Value {
        Value::Array(ps.iter().enumerate().map(|(i, p)| self.place(p, &format!("{what}[{i}]"))).collect())
    }

    /// `first_contact`: `hit`, then `time`, `center`, `at` for a hit, or
    /// `clearance` with `clearance_time`, `clearance_center` and
    /// `clearance_at` (where the smallest gap occurs) for a miss; an empty
    /// metaball solid has no clearance field.
    fn first_contact(&mut self, fc: &FirstContactResult, m: &mut Map<String, Value>) {
        m.insert("hit".into(), Value::Bool(fc.is_hit()));
        if let Some(c) = &fc.contact {
            m.insert("time".into(), self.num(c.time, "time"));
            m.insert("at".into(), self.place(&c.at, "at"));
            m.insert("center".into(), self.nums(&c.center[..self.dim], "center"));
        }
        if let Some((gap, c)) = &fc.clearance {
            m.insert("clearance".into(), self.distance(*gap, "clearance"));
            m.insert("clearance_time".into(), self.num(c.time, "clearance_time"));
            m.insert("clearance_center".into(), self.nums(&c.center[..self.dim], "clearance_center"));
            m.insert("clearance_at".into(), self.place(&c.at, "clearance_at"));
        }
    }

    /// The answer's fields, added to `m`. `a_is_curve` decides whether an
    /// intersection carries `inside` (curves do, surfaces do not).
    pub(crate) fn answer(&mut self, answer: &Answer, a_is_curve: bool, m: &mut Map<String, Value>) {
        match answer {
            Answer::Distance(DistanceResult { distance, intersects, closest, signed_distance }) => {
                m.insert("distance".into(), self.distance(*distance, "distance"));
                m.insert("intersects".into(), Value::Bool(*intersects));
                if let Some((a, b)) = closest {
                    let mut c = Map::new();
                    c.insert("a".into(), self.place(a, "closest.a"));
                    c.insert("b".into(), self.place(b, "closest.b"));
                    m.insert("closest".into(), Value::Object(c));
                }
                if let Some(s) = signed_distance {
                    m.insert("signed_distance".into(), self.num(*s, "signed_distance"));
                }
            }
            Answer::Intersect(IntersectResult { intersects, points, inside }) => {
                m.insert("intersects".into(), Value::Bool(*intersects));
                m.insert("points".into(), self.places(points, "points"));
                if a_is_curve {
                    let iv = inside.iter().enumerate().map(|(i, iv)| self.nums(iv, &format!("inside[{i}]"))).collect();
                    m.insert("inside".into(), Value::Array(iv));
                }
            }
            Answer::SurfaceIntersect(SurfaceIntersectResult { intersects, points, curves }) => {
                m.insert("intersects".into(), Value::Bool(*intersects));
                let cs = curves
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        let mut o = Map::new();
                        let uv = c.uv.iter().enumerate().map(|(k, p)| self.nums(p, &format!("curves[{i}].uv[{k}]"))).collect();
                        let xyz = c.xyz.iter().enumerate().map(|(k, p)| self.nums(p, &format!("curves[{i}].xyz[{k}]"))).collect();
                        o.insert("uv".into(), Value::Array(uv));
                        o.insert("xyz".into(), Value::Array(xyz));
                        o.insert("closed".into(), Value::Bool(c.closed));
                        Value::Object(o)
                    })
                    .collect();
                m.insert("curves".into(), Value::Array(cs));
                m.insert("points".into(), self.places(points, "points"));
            }
            Answer::Extrema(ExtremaResult { extrema, min, max }) => {
                m.insert("extrema".into(), self.places(extrema, "extrema"));
                m.insert("min".into(), self.place(min, "min"));
                m.insert("max".into(), self.place(max, "max"));
            }
            Answer::Touches(TouchesResult { maybe }) => {
                m.insert("maybe".into(), Value::Bool(*maybe));
            }
            Answer::FirstContact(fc) => self.first_contact(fc, m),
            Answer::Raycast(r) => {
                m.insert("hit".into(), Value::Bool(r.first.is_some()));
                if let Some(h) = &r.first {
                    m.insert("distance".into(), self.distance(h.distance, "distance"));
                    m.insert("at".into(), self.place(&h.at, "at"));
                }
                if let Some(all) = &r.all {
                    let hs = all
                        .iter()
                        .enumerate()
                        .map(|(i, h)| {
                            let mut o = Map::new();
                            o.insert("distance".into(), self.distance(h.distance, &format!("hits[{i}].distance")));
                            o.insert("at".into(), self.place(&h.at, &format!("hits[{i}].at")));
                            Value::Object(o)
                        })
                        .collect();
                    m.insert("hits".into(), Value::Array(hs));
                }
            }
            #[allow(unreachable_patterns)]
            _ => self.flag("an answer kind the document writer does not know yet"),
        }
    }
}
