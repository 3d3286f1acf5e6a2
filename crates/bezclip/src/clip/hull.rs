//! Convex-hull clipping of a Bernstein control polygon against the t axis.
//!
//! The graph of p(t) = Σ c_k B_k^n(t) lies in the convex hull of the control
//! points (k/n, c_k). At abscissa x the hull spans \[lower(x), upper(x)\]
//! where `lower` is the convex lower chain and `upper` the concave upper
//! chain. Every t with |p(t)| <= band therefore satisfies
//! `lower(t) <= band` and `upper(t) >= -band`; each condition holds on an
//! interval (a sublevel set of a convex function), and their intersection is
//! the clipped interval. With `band = 0` this is Nishita's clipping against
//! the axis; a positive band keeps near-zeros (touchings within tolerance).

/// Hull vertex indices, on the stack (up to 256 control points).
struct Chain {
    idx: [u8; 256],
    len: usize,
}

impl Chain {
    fn as_slice(&self) -> &[u8] {
        &self.idx[..self.len]
    }
}

/// The turn of (o, a, b), abscissae in index units (the common factor 1/n²
/// does not change the sign); > 0 turns left.
#[inline]
fn cross(c: &[f64], o: usize, a: usize, b: usize) -> f64 {
    (a - o) as f64 * (c[b] - c[o]) - (c[a] - c[o]) * (b - o) as f64
}

/// Lower (`lower = true`) or upper chain of the points (k/n, c_k), left to right.
fn chain(c: &[f64], lower: bool) -> Chain {
    let mut h = Chain { idx: [0; 256], len: 0 };
    for k in 0..c.len() {
        while h.len >= 2 {
            let z = cross(c, h.idx[h.len - 2] as usize, h.idx[h.len - 1] as usize, k);
            if (lower && z <= 0.0) || (!lower && z >= 0.0) {
                h.len -= 1;
            } else {
                break;
            }
        }
        h.idx[h.len] = k as u8;
        h.len += 1;
    }
    h
}

/// The interval of x where the chain satisfies y <= level (lower chain,
/// convex) or y >= level (upper chain, concave): one interval either way.
fn sublevel(c: &[f64], h: &Chain, level: f64, lower: bool) -> Option<(f64, f64)> {
    let h = h.as_slice();
    let n = (c.len() - 1) as f64;
    let ok = |k: u8| if lower { c[k as usize] <= level } else { c[k as usize] >= level };
    let first = h.iter().position(|&k| ok(k))?;
    let last = h.iter().rposition(|&k| ok(k))?;
    let cross_at = |i: usize, j: usize| {
        let (ki, kj) = (h[i] as usize, h[j] as usize);
        let s = (c[ki] - level) / (c[ki] - c[kj]);
        (ki as f64 + s.clamp(0.0, 1.0) * (kj as f64 - ki as f64)) / n
    };
    let lo = if first == 0 { 0.0 } else { cross_at(first - 1, first) };
    let hi = if last == h.len() - 1 { 1.0 } else { cross_at(last + 1, last) };
    Some((lo, hi))
}

/// The sub-interval of \[0, 1\] where the convex hull of the control polygon
/// meets the band |y| <= `band`, or `None` when it misses it (a proof that
/// |p| > band on \[0, 1\]).
///
/// # Panics
/// For more than 256 coefficients (degree 255; far beyond any query).
pub fn clip_to_band(c: &[f64], band: f64) -> Option<(f64, f64)> {
    assert!(c.len() <= 256, "hull clipping supports degree up to 255");
    if c.len() == 1 {
        return if c[0].abs() <= band { Some((0.0, 1.0)) } else { None };
    }
    if c.len() <= WALK_MAX {
        return clip_to_band_walk(c, band);
    }
    // Only the chain that can reach the band matters on each side: when every
    // coefficient is >= -band the upper condition holds everywhere.
    let (lo_c, hi_c) = crate::bernstein::coeff_bounds(c);
    let (a0, a1) = if hi_c <= band { (0.0, 1.0) } else { sublevel(c, &chain(c, true), band, true)? };
    let (b0, b1) = if lo_c >= -band { (0.0, 1.0) } else { sublevel(c, &chain(c, false), -band, false)? };
    let lo = a0.max(b0);
    let hi = a1.min(b1);
    // The two chains' crossings of one edge may differ by an ulp: touching
    // intervals are not empty.
    if lo <= hi + 4.0 * f64::EPSILON {
        Some((lo.min(hi), lo.max(hi)))
    } else {
        None
    }
}

/// Up to this many coefficients the hull is walked from its ends
/// ([`reach_from_start`]) instead of built as chains.
const WALK_MAX: usize = 16;

/// 1/k for the slopes of the walk.
const INVERSE: [f64; WALK_MAX] = {
    let mut t = [0.0; WALK_MAX];
    let mut k = 1;
    while k < WALK_MAX {
        t[k] = 1.0 / k as f64;
        k += 1;
    }
    t
};

/// Where the lower chain of the points (k, y_k), k < `n1`, walked from
/// k = 0, first reaches y <= `level`, in index units (0 when y_0 does), or
/// `None` when no point reaches it. The chain's next vertex from vertex i
/// is the point of least slope to its right (the farthest of equal ones);
/// the first edge that ends at or below the level crosses it. Typically
/// one edge: n multiplications and one division, where the pairwise
/// extent of every crossing segment costs a division per pair.
fn reach_from_start(n1: usize, y: impl Fn(usize) -> f64, level: f64) -> Option<f64> {
    let (mut i, mut yi) = (0, y(0));
    if yi <= level {
        return Some(0.0);
    }
    loop {
        let (mut next, mut least) = (None, 0.0);
        for j in i + 1..n1 {
            let slope = (y(j) - yi) * INVERSE[j - i];
            if slope < least || (next.is_some() && slope == least) {
                (next, least) = (Some(j), slope);
            }
        }
        // No point to the right lies lower: the chain never descends again.
        let j = next?;
        let yj = y(j);
        if yj <= level {
            return Some(i as f64 + (yi - level) / (yi - yj) * (j - i) as f64);
        }
        (i, yi) = (j, yj);
    }
}

/// [`hull_sublevel`] for at most [`WALK_MAX`] coefficients, in index
/// units: the lower chain (or the upper one, as the lower chain of -c
/// against -level) walked from both ends.
fn sublevel_walk(c: &[f64], level: f64, lower: bool) -> Option<(f64, f64)> {
    let n = c.len() - 1;
    let sign = if lower { 1.0 } else { -1.0 };
    let lo = reach_from_start(n + 1, |k| sign * c[k], sign * level)?;
    let hi = n as f64 - reach_from_start(n + 1, |k| sign * c[n - k], sign * level)?;
    Some((lo, hi))
}

/// Where the hull of the points (k, y_k) first meets the strip
/// |y| <= `band`, walked from k = 0 (see [`clip_to_band_walk`]).
fn strip_from_start(n1: usize, y: impl Fn(usize) -> f64, band: f64) -> Option<f64> {
    let y0 = y(0);
    if y0.abs() <= band {
        Some(0.0)
    } else if y0 > band {
        reach_from_start(n1, y, band)
    } else {
        reach_from_start(n1, |k| -y(k), band)
    }
}

/// [`clip_to_band`] by walking the hull from its ends: at each end the
/// clip starts where the hull first meets the strip |y| <= band, which
/// for an end point above the strip is where the lower chain first
/// reaches `band` (the upper chain is above it there), for one below
/// where the upper chain first reaches `-band`.
fn clip_to_band_walk(c: &[f64], band: f64) -> Option<(f64, f64)> {
    debug_assert!(c.len() <= WALK_MAX);
    let n = c.len() - 1;
    let lo = strip_from_start(n + 1, |k| c[k], band)?;
    let hi = n as f64 - strip_from_start(n + 1, |k| c[n - k], band)?;
    let nf = n as f64;
    if lo <= hi + 4.0 * f64::EPSILON * nf {
        Some(((lo.min(hi) / nf).clamp(0.0, 1.0), (lo.max(hi) / nf).clamp(0.0, 1.0)))
    } else {
        None
    }
}

/// The interval of x ∈ \[0, 1\] where the hull of the control points
/// (k/n, c_k) reaches y <= `level` (`lower`: where the convex lower chain
/// is <= level) or y >= `level` (the concave upper chain >= level), or
/// `None` when no control point does (then neither does the hull): one
/// side of [`clip_to_band`], which the bivariate envelope clip needs for
/// each of its chains.
///
/// # Panics
/// For more than 256 coefficients (degree 255; far beyond any query).
pub fn hull_sublevel(c: &[f64], level: f64, lower: bool) -> Option<(f64, f64)> {
    assert!(c.len() <= 256, "hull clipping supports degree up to 255");
    if c.len() > WALK_MAX {
        return sublevel(c, &chain(c, lower), level, lower);
    }
    if c.len() == 1 {
        let reaches = if lower { c[0] <= level } else { c[0] >= level };
        return reaches.then_some((0.0, 1.0));
    }
    let n = (c.len() - 1) as f64;
    let (lo, hi) = sublevel_walk(c, level, lower)?;
    Some(((lo / n).clamp(0.0, 1.0), (hi / n).clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_a_line_to_its_root() {
        let (lo, hi) = clip_to_band(&[-1.0, 0.0, 1.0], 0.0).unwrap();
        assert!((lo - 0.5).abs() < 1e-15 && (hi - 0.5).abs() < 1e-15);
    }

    #[test]
    fn the_leftmost_crossing_comes_from_the_hull_not_the_first_point() {
        // Points (0,10), (0.5,1), (1,-1): the lower edge (0.5,1)-(1,-1) crosses at 0.75,
        // the upper edge (0,10)-(1,-1) at 10/11.
        let (lo, hi) = clip_to_band(&[10.0, 1.0, -1.0], 0.0).unwrap();
        assert!((lo - 0.75).abs() < 1e-15, "{lo}");
        assert!((hi - 10.0 / 11.0).abs() < 1e-15, "{hi}");
    }

    #[test]
    fn one_side_of_the_hull_against_a_level() {
        // Lower chain of (0,10), (0.5,1), (1,-1) reaches y <= 0 from 0.75 on
        // (the edge (0.5,1)-(1,-1)); the upper chain reaches y >= 0 up to 10/11.
        let (lo, hi) = hull_sublevel(&[10.0, 1.0, -1.0], 0.0, true).unwrap();
        assert!((lo - 0.75).abs() < 1e-15 && hi == 1.0, "{lo} {hi}");
        let (lo, hi) = hull_sublevel(&[10.0, 1.0, -1.0], 0.0, false).unwrap();
        assert!(lo == 0.0 && (hi - 10.0 / 11.0).abs() < 1e-15, "{lo} {hi}");
        assert!(hull_sublevel(&[1.0, 0.2, 3.0], 0.1, true).is_none());
        assert_eq!(hull_sublevel(&[1.0, 0.2, 3.0], 3.0, true), Some((0.0, 1.0)));
        // A constant (degree 0) reaches the level everywhere or nowhere.
        assert_eq!(hull_sublevel(&[0.5], 1.0, true), Some((0.0, 1.0)));
        assert_eq!(hull_sublevel(&[0.5], 1.0, false), None);
        // Against the hull itself, sampled, on random polygons, both sides,
        // short (walked) and long (chains): x reaches the level where some
        // segment between two control points does at x.
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for len in [2usize, 3, 4, 7, 16, 17, 30] {
            for _ in 0..100 {
                let c: Vec<f64> = (0..len).map(|_| rnd()).collect();
                let level = 0.5 * rnd();
                let n = (len - 1) as f64;
                for lower in [true, false] {
                    let reaches = |x: f64| {
                        (0..len).any(|i| {
                            (0..len).any(|j| {
                                let (xi, xj) = (i as f64 / n, j as f64 / n);
                                if !(xi <= x && x <= xj) {
                                    return false;
                                }
                                let y = if xi == xj { c[i] } else { c[i] + (c[j] - c[i]) * (x - xi) / (xj - xi) };
                                if lower {
                                    y <= level
                                } else {
                                    y >= level
                                }
                            })
                        })
                    };
                    let got = hull_sublevel(&c, level, lower);
                    for step in 0..=200 {
                        let x = step as f64 / 200.0;
                        let inside = got.is_some_and(|(a, b)| a - 1e-12 <= x && x <= b + 1e-12);
                        let near_end = got.is_some_and(|(a, b)| (x - a).abs() < 6e-3 || (x - b).abs() < 6e-3);
                        assert!(inside == reaches(x) || near_end, "{c:?} level {level} lower {lower} at {x}: {got:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn misses_when_one_signed() {
        assert!(clip_to_band(&[1.0, 0.2, 3.0], 0.0).is_none());
        assert!(clip_to_band(&[1.0, 0.2, 3.0], 0.5).is_some());
    }

    #[test]
    fn walked_and_chain_clips_agree() {
        // A small deterministic generator: the two methods on random polygons.
        let mut seed = 0x9E3779B97F4A7C15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..20000 {
            let len = 2 + case % 15;
            let c: Vec<f64> = (0..len).map(|_| next()).collect();
            let band = if case % 3 == 0 { 0.0 } else { 0.1 * next().abs() };
            let chains = {
                let lower = chain(&c, true);
                let upper = chain(&c, false);
                match (sublevel(&c, &lower, band, true), sublevel(&c, &upper, -band, false)) {
                    (Some((a0, a1)), Some((b0, b1))) if a0.max(b0) <= a1.min(b1) + 4.0 * f64::EPSILON => Some((a0.max(b0), a1.min(b1))),
                    _ => None,
                }
            };
            let pairs = clip_to_band_walk(&c, band);
            match (chains, pairs) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    assert!((a.0.min(a.1) - b.0).abs() < 1e-12 && (a.0.max(a.1) - b.1).abs() < 1e-12, "{c:?} {band}: {a:?} vs {b:?}")
                }
                (a, b) => panic!("{c:?} {band}: {a:?} vs {b:?}"),
            }
        }
    }

    #[test]
    fn two_sided_polygon() {
        // 1, -1, -1, 1: roots near the ends; hull spans crossings at 1/6 and 5/6.
        let (lo, hi) = clip_to_band(&[1.0, -1.0, -1.0, 1.0], 0.0).unwrap();
        assert!((lo - 1.0 / 6.0).abs() < 1e-15 && (hi - 5.0 / 6.0).abs() < 1e-15);
    }
}
