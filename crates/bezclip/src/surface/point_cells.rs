//! What the point search needs of a patch that no point changes, formed
//! once per patch ([`crate::surface::Surface::point_cells`]): the control
//! boxes of the cells of a quadtree of depth [`CELL_DEPTH`] over the patch,
//! the surface's points at the centers of its leaves, and the net speeds.
//!
//! A leaf's box is the control box of the sub-patch on it (with weights > 0
//! the sub-patch lies in the convex hull of its control points, so in the
//! box), grown by a bound of the splits' roundoff; a parent's is the union
//! of its children's, which holds the parent's part of the patch and is no
//! larger than its own control box (the children's control points lie in
//! the parent's hull). A cell whose
//! box is farther from Q than r holds no point within r of Q: the point
//! search drops such cells before forming their distance nets.

use crate::bernstein::bivariate::{Bernstein2, TensorGrid};
use crate::math::{self, Vec3};
use crate::surface::{net_speeds, RationalBezierSurface};

/// Depth of the quadtree of boxes: 8 × 8 leaves, 85 boxes in all.
pub const CELL_DEPTH: usize = 3;

/// Leaves per side, 2^[`CELL_DEPTH`].
const LEAVES: usize = 1 << CELL_DEPTH;

/// A patch's quadtree of cell boxes, its leaves' center points and its net
/// speeds (see the module doc).
#[derive(Clone, Debug)]
pub struct PatchCells {
    /// Boxes (lo, hi) level by level (level l holds 4^l cells, row-major in
    /// (u index, v index)).
    boxes: Vec<(Vec3, Vec3)>,
    /// S at the centers of the leaves, row-major in (u index, v index).
    centers: Vec<Vec3>,
    /// [`net_speeds`] of the patch.
    speeds: (f64, f64),
}

impl PatchCells {
    /// The cells of `patch`: its homogeneous nets cut into 8 strips in u
    /// and each strip into 8 in v, by chains of de Casteljau splits (72
    /// splits of each net, where 64 restrictions would take 256), in
    /// storage formed once.
    pub fn new(patch: &RationalBezierSurface) -> Self {
        let x = patch.numerators();
        let w = patch.weight();
        let polynomial = patch.is_polynomial();
        let mut nets: Vec<Bernstein2> = x.to_vec();
        if !polynomial {
            nets.push(w.clone());
        }
        let error = SplitError::of(patch);
        let mut leaves = vec![([0.0; 3], [0.0; 3]); LEAVES * LEAVES];
        split_chain(&nets, true, |i, strip| {
            split_chain(strip, false, |j, leaf| {
                let weights = if polynomial { w.coeffs() } else { leaf[3].coeffs() };
                leaves[i * LEAVES + j] = error.grown_box([leaf[0].coeffs(), leaf[1].coeffs(), leaf[2].coeffs()], weights);
            });
        });
        Self { boxes: parent_levels(leaves), centers: leaf_centers(patch), speeds: net_speeds(patch) }
    }

    /// The box of the cell at `depth` (0 the whole patch) holding (u, v)'s
    /// lower corner, for a cell of the dyadic quadtree (`u0` = i / 2^depth,
    /// `v0` = j / 2^depth); `None` below [`CELL_DEPTH`].
    pub fn cell_box(&self, depth: usize, u0: f64, v0: f64) -> Option<&(Vec3, Vec3)> {
        if depth > CELL_DEPTH {
            return None;
        }
        let side = 1usize << depth;
        let index = |t: f64| ((t * side as f64) as usize).min(side - 1);
        let offset = ((1usize << (2 * depth)) - 1) / 3;
        self.boxes.get(offset + index(u0) * side + index(v0))
    }

    /// The distance from `q` to the box of the cell at `depth` with lower
    /// corner (u0, v0) (see [`PatchCells::cell_box`]; 0 below
    /// [`CELL_DEPTH`], where there is no box), or `None` when that proves
    /// the cell farther than `r` from q: the (grown) box's distance exceeds
    /// r by more than a few ulps of q and the box.
    pub fn cell_gap(&self, depth: usize, u0: f64, v0: f64, q: &Vec3, r: f64) -> Option<f64> {
        let Some((lo, hi)) = self.cell_box(depth, u0, v0) else {
            return Some(0.0);
        };
        let scale = (0..3).map(|k| q[k].abs().max(lo[k].abs()).max(hi[k].abs())).fold(0.0, f64::max);
        let gap = math::box_distance(lo, hi, q);
        (gap <= r + 8.0 * f64::EPSILON * scale).then_some(gap)
    }

    /// True when [`PatchCells::cell_gap`] proves the cell farther than `r`
    /// from `q`.
    pub fn cell_beyond(&self, depth: usize, u0: f64, v0: f64, q: &Vec3, r: f64) -> bool {
        self.cell_gap(depth, u0, v0, q, r).is_none()
    }

    /// True when some leaf's box is not beyond `r` from `q` (see
    /// [`PatchCells::cell_beyond`]), searched from the root down through
    /// the boxes that are not: false proves the patch farther than r.
    pub fn any_leaf_within(&self, q: &Vec3, r: f64) -> bool {
        fn descend(cells: &PatchCells, depth: usize, i: usize, j: usize, q: &Vec3, r: f64) -> bool {
            let h = 1.0 / (1usize << depth) as f64;
            if cells.cell_beyond(depth, i as f64 * h, j as f64 * h, q, r) {
                return false;
            }
            depth == CELL_DEPTH || (0..4).any(|k| descend(cells, depth + 1, 2 * i + k / 2, 2 * j + k % 2, q, r))
        }
        descend(self, 0, 0, 0, q, r)
    }

    /// The least distance from `q` to the leaves' center points, and the
    /// (u, v) of that center.
    pub fn nearest_center(&self, q: &Vec3) -> (f64, (f64, f64)) {
        let (mut best, mut at) = (f64::INFINITY, 0);
        for (k, p) in self.centers.iter().enumerate() {
            let e = math::sub(p, q);
            let d = math::dot(&e, &e);
            if d < best {
                (best, at) = (d, k);
            }
        }
        let h = 1.0 / LEAVES as f64;
        (best.sqrt(), ((at / LEAVES) as f64 * h + 0.5 * h, (at % LEAVES) as f64 * h + 0.5 * h))
    }

    /// The patch's [`net_speeds`].
    pub fn speeds(&self) -> (f64, f64) {
        self.speeds
    }
}

/// Every level's boxes from the leaves' (row-major), each parent the union
/// of its four children, concatenated from the root down.
fn parent_levels(leaves: Vec<(Vec3, Vec3)>) -> Vec<(Vec3, Vec3)> {
    let mut levels = vec![leaves];
    for side in (0..CELL_DEPTH).rev().map(|l| 1usize << l) {
        let child = levels.last().expect("the leaves");
        let union = |(a, b): (Vec3, Vec3), (c, d): &(Vec3, Vec3)| {
            (std::array::from_fn(|k| a[k].min(c[k])), std::array::from_fn(|k| b[k].max(d[k])))
        };
        let parent: Vec<(Vec3, Vec3)> = (0..side * side)
            .map(|k| {
                let (i, j) = (k / side, k % side);
                let kids = [(2 * i, 2 * j), (2 * i, 2 * j + 1), (2 * i + 1, 2 * j), (2 * i + 1, 2 * j + 1)];
                kids.iter().map(|&(a, b)| &child[a * 2 * side + b]).fold(child[2 * i * 2 * side + 2 * j], union)
            })
            .collect();
        levels.push(parent);
    }
    levels.reverse();
    levels.concat()
}

/// S at the centers of the leaves, row-major: one basis table for the
/// 8 × 8 points ([`TensorGrid`]) for each net of the patch's degrees.
fn leaf_centers(patch: &RationalBezierSurface) -> Vec<Vec3> {
    let ts: [f64; LEAVES] = std::array::from_fn(|i| (i as f64 + 0.5) / LEAVES as f64);
    let x = patch.numerators();
    let (m, n) = (x[0].degree_u(), x[0].degree_v());
    let grid = TensorGrid::new(m, n, &ts, &ts);
    let mut vals = [[0.0; LEAVES * LEAVES]; 4];
    let nets = [&x[0], &x[1], &x[2], patch.weight()];
    for (c, net) in nets.iter().enumerate() {
        if net.degree_u() == 0 && net.degree_v() == 0 {
            vals[c] = [net.coeffs()[0]; LEAVES * LEAVES];
        } else if (net.degree_u(), net.degree_v()) == (m, n) {
            grid.eval(net.coeffs(), &mut vals[c]);
        } else {
            net.eval_grid(&ts, &ts, &mut vals[c]);
        }
    }
    (0..LEAVES * LEAVES).map(|k| [vals[0][k] / vals[3][k], vals[1][k] / vals[3][k], vals[2][k] / vals[3][k]]).collect()
}

/// Calls `f(k, pieces)` for k = 0 to 7 with the pieces of every net of
/// `nets` on \[k/8, (k+1)/8\] in u (`along_u`) or v, by one chain of
/// splits: the piece at 1/(8 - k) of what is left, then the rest.
fn split_chain(nets: &[Bernstein2], along_u: bool, mut f: impl FnMut(usize, &[Bernstein2])) {
    let mut rest = nets.to_vec();
    let (mut piece, mut right) = (rest.clone(), rest.clone());
    for k in 0..LEAVES - 1 {
        let t = 1.0 / (LEAVES - k) as f64;
        for ((net, p), r) in rest.iter().zip(&mut piece).zip(&mut right) {
            if along_u {
                net.split_u_into(t, p, r);
            } else {
                net.split_v_into(t, p, r);
            }
        }
        f(k, &piece);
        std::mem::swap(&mut rest, &mut right);
    }
    f(LEAVES - 1, &rest);
}

/// Bounds of the roundoff of the leaves' nets: each de Casteljau level of
/// the split chains (L = 2·8·(m + n) levels at most, each coefficient
/// passing through every split of its chains) errs by at most 2ε times the
/// largest coefficient, so a homogeneous coefficient by e_X = 2Lε·max|X|
/// and a weight by e_W = 2Lε·max W.
struct SplitError {
    e_x: f64,
    e_w: f64,
}

impl SplitError {
    fn of(patch: &RationalBezierSurface) -> Self {
        let levels = (2 * LEAVES * (patch.degree_u() + patch.degree_v()).max(1)) as f64;
        let e_x = 2.0 * levels * f64::EPSILON * patch.numerators().iter().map(|x| x.max_abs()).fold(0.0, f64::max);
        let e_w = 2.0 * levels * f64::EPSILON * patch.weight().max_abs();
        Self { e_x, e_w }
    }

    /// The control box of a leaf (its homogeneous nets `x` and weights
    /// `w`, one weight for a polynomial patch) grown by the error of its
    /// control points: X_ij / W_ij errs by at most (e_X + |P|·e_W) /
    /// (W_ij - e_W) plus the ulps of the division, bounded with the least
    /// weight. An infinite box when a weight is not above its error.
    fn grown_box(&self, x: [&[f64]; 3], w: &[f64]) -> (Vec3, Vec3) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for k in 0..x[0].len() {
            let inv = 1.0 / if w.len() == 1 { w[0] } else { w[k] };
            for c in 0..3 {
                let p = x[c][k] * inv;
                lo[c] = lo[c].min(p);
                hi[c] = hi[c].max(p);
            }
        }
        let w_min = w.iter().copied().fold(f64::INFINITY, f64::min) - self.e_w;
        let p_max = (0..3).map(|k| lo[k].abs().max(hi[k].abs())).fold(0.0, f64::max);
        // The quotient as a product with the reciprocal: two roundings.
        let e = if w_min > 0.0 { (self.e_x + p_max * self.e_w) / w_min + 3.0 * f64::EPSILON * p_max } else { f64::INFINITY };
        (std::array::from_fn(|k| lo[k] - e), std::array::from_fn(|k| hi[k] + e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wavy rational bicubic with weights from 0.5 to 2.
    fn patch() -> RationalBezierSurface {
        let pts: Vec<Vec<Vec3>> = (0..4)
            .map(|i| (0..4).map(|j| [i as f64 / 3.0, j as f64 / 3.0, 0.3 * ((i * 5 + j * 3) % 7) as f64 / 7.0 - 0.15]).collect())
            .collect();
        let w: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| 0.5 + ((i * 3 + j * 7) % 5) as f64 * 0.375).collect()).collect();
        RationalBezierSurface::new(&pts, Some(&w))
    }

    /// Every cell's box holds the patch's points on the cell (dense
    /// sampling), at every level; the leaves' centers are the patch's.
    #[test]
    fn boxes_hold_their_cells() {
        let p = patch();
        let cells = PatchCells::new(&p);
        for depth in 0..=CELL_DEPTH {
            let side = 1usize << depth;
            let h = 1.0 / side as f64;
            for i in 0..side {
                for j in 0..side {
                    let (lo, hi) = *cells.cell_box(depth, i as f64 * h, j as f64 * h).expect("a box to the depth");
                    for a in 0..=8 {
                        for b in 0..=8 {
                            let x = p.eval((i as f64 + a as f64 / 8.0) * h, (j as f64 + b as f64 / 8.0) * h);
                            for c in 0..3 {
                                assert!(x[c] >= lo[c] - 1e-12 && x[c] <= hi[c] + 1e-12, "depth {depth} cell ({i}, {j}) coordinate {c}");
                            }
                        }
                    }
                }
            }
        }
        assert!(cells.cell_box(CELL_DEPTH + 1, 0.0, 0.0).is_none());
        let q = p.eval(0.5 + 1.0 / 16.0, 1.0 / 16.0);
        let (d, (u, v)) = cells.nearest_center(&q);
        assert!(d < 1e-15 && (u - 0.5625).abs() < 1e-15 && (v - 0.0625).abs() < 1e-15, "{d} at ({u}, {v})");
    }

    /// A point below the patch's lowest control point is beyond every cell
    /// by more than its gap; the cell it sits above is not beyond a radius
    /// past the patch's height range.
    #[test]
    fn beyond_is_a_proof() {
        let p = patch();
        let cells = PatchCells::new(&p);
        let q = [0.5, 0.5, -1.0];
        assert!(cells.cell_beyond(0, 0.0, 0.0, &q, 0.8));
        assert!(!cells.cell_beyond(2, 0.5, 0.5, &q, 1.2));
        assert!(!cells.cell_beyond(CELL_DEPTH + 1, 0.5, 0.5, &q, 0.0));
        // The patch lies within 0.15 of z = 0 (its control points' heights):
        // below it by 1, no leaf is within 0.8, and a point on it is within
        // every radius of its leaf.
        assert!(!cells.any_leaf_within(&q, 0.8));
        assert!(cells.any_leaf_within(&q, 1.2));
        assert!(cells.any_leaf_within(&p.eval(0.3, 0.7), 0.0));
    }
}
