//! Small vector helpers on `[f64; 3]` (2D points carry z = 0).

/// A point or vector; 2D ones have z = 0.
pub type Vec3 = [f64; 3];

/// a - b.
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + s·b.
pub fn add_scaled(a: &Vec3, b: &Vec3, s: f64) -> Vec3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// a · b.
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// |a|.
pub fn norm(a: &Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// |a - b|.
pub fn dist(a: &Vec3, b: &Vec3) -> f64 {
    norm(&sub(a, b))
}

/// s·a.
pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// (a + b) / 2 (the middle of a box from its corners).
pub fn midpoint(a: &Vec3, b: &Vec3) -> Vec3 {
    scale(&add_scaled(a, b, 1.0), 0.5)
}

/// The point at fraction t of the interval \[a, b\]: a + (b - a) t (a
/// parameter of a sub-interval mapped back to its parent's).
pub fn lerp([a, b]: [f64; 2], t: f64) -> f64 {
    a + (b - a) * t
}

/// a / |a| (a must be non-zero).
pub fn normalize(a: &Vec3) -> Vec3 {
    scale(a, 1.0 / norm(a))
}

/// The axis-aligned box (min corner, max corner) of a non-empty point list.
pub fn bounding_box(points: &[Vec3]) -> (Vec3, Vec3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    (lo, hi)
}

/// Distance from q to the box \[lo, hi\] (0 inside).
pub fn box_distance(lo: &Vec3, hi: &Vec3, q: &Vec3) -> f64 {
    let mut s = 0.0;
    for c in 0..3 {
        let d = (lo[c] - q[c]).max(q[c] - hi[c]).max(0.0);
        s += d * d;
    }
    s.sqrt()
}

/// Orders a struct by one `f64` field, reversed, so that std's max-heap
/// `BinaryHeap` pops the smallest key first (the frontier of a best-first
/// search). Keys compare with `total_cmp`; equality is equality of keys.
macro_rules! min_first_by {
    ($node:ty, $key:ident) => {
        impl PartialEq for $node {
            fn eq(&self, other: &Self) -> bool {
                self.$key == other.$key
            }
        }
        impl Eq for $node {}
        impl PartialOrd for $node {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }
        impl Ord for $node {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                other.$key.total_cmp(&self.$key)
            }
        }
    };
}
pub(crate) use min_first_by;
