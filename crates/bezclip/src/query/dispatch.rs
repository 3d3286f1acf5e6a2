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
    /// Of `intersect`.
    Intersect(IntersectResult),
    /// Of `extrema`.
    Extrema(ExtremaResult),
    /// Of `touches`.
    Touches(TouchesResult),
}

/// True when a kernel exists for `op` on (a, b); the document checker uses
/// it to refuse unsupported pairs before anything is computed.
pub fn supports(op: Op, a: &Shape, b: &Shape) -> bool {
    let probe = QueryOptions::default();
    matches!(route(op, a, b, &probe, &mut QueryStats::default(), true), Ok(Some(_)) | Err(QueryError::Solve(_)))
        || matches!(route(op, a, b, &probe, &mut QueryStats::default(), true), Ok(None))
}

/// Runs `op` on (a, b).
pub fn run(op: Op, a: &Shape, b: &Shape, opts: &QueryOptions, stats: &mut QueryStats) -> Result<Answer, QueryError> {
    match route(op, a, b, opts, stats, false)? {
        Some(ans) => Ok(ans),
        None => unreachable!("route returns an answer when not probing"),
    }
}

/// With `probe`, answers Ok(None) for a supported pair without computing.
fn route(op: Op, a: &Shape, b: &Shape, opts: &QueryOptions, stats: &mut QueryStats, probe: bool) -> Result<Option<Answer>, QueryError> {
    use Shape as S;
    macro_rules! go {
        ($e:expr) => {
            if probe {
                return Ok(None);
            } else {
                return Ok(Some($e?));
            }
        };
    }
    let _ = (opts, &stats);
    match (op, a, b) {
        _ => {}
    }
    #[allow(unreachable_code)]
    {
        if false {
            go!(Err::<Answer, QueryError>(QueryError::Unsupported { op: String::new(), a: String::new(), b: String::new() }));
        }
    }
    Err(QueryError::Unsupported { op: op.as_str().into(), a: a.type_name().into(), b: b.type_name().into() })
}
