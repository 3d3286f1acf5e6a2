//! What the point search needs of a patch that no point changes, formed
//! once per patch ([`crate::surface::Surface::point_cells`]): the control
//! boxes of the cells of a quadtree of depth [`CELL_DEPTH`] over the patch,
//! the surface's points at the centers of its leaves, and the net speeds.
//!
//! A leaf's box is the control box of the sub-patch restricted to it (with
//! weights > 0 the sub-patch lies in the convex hull of its control points,
//! so in the box), grown by a bound of the restriction's roundoff; a parent's is the union of its children's, which holds
//! the parent's part of the patch and is no larger than its own control box
//! (the children's control points lie in the parent's hull). A cell whose
//! box is farther from Q than r holds no point within r of Q: the point
//! search drops such cells before forming their distance nets.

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
    /// The cells of `patch` (64 restrictions of its net).
    pub fn new(patch: &RationalBezierSurface) -> Self {
        let h = 1.0 / LEAVES as f64;
        let mut leaves = Vec::with_capacity(LEAVES * LEAVES);
        let mut centers = Vec::with_capacity(LEAVES * LEAVES);
        for i in 0..LEAVES {
            let (u0, u1) = (i as f64 * h, (i + 1) as f64 * h);
            for j in 0..LEAVES {
                let (v0, v1) = (j as f64 * h, (j + 1) as f64 * h);
                leaves.push(grown_control_box(patch, &patch.restrict(u0, u1, v0, v1)));
                centers.push(patch.eval(0.5 * (u0 + u1), 0.5 * (v0 + v1)));
            }
        }
        // Levels from the leaves up, each parent the union of its children.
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
        Self { boxes: levels.concat(), centers, speeds: net_speeds(patch) }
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

    /// True when the cell at `depth` with lower corner (u0, v0) (see
    /// [`PatchCells::cell_box`]) is proven farther than `r` from `q`: its
    /// (grown) box's distance exceeds r by more than a few ulps of q and
    /// the box. False below [`CELL_DEPTH`] (no box there).
    pub fn cell_beyond(&self, depth: usize, u0: f64, v0: f64, q: &Vec3, r: f64) -> bool {
        self.cell_box(depth, u0, v0).is_some_and(|(lo, hi)| {
            let scale = (0..3).map(|k| q[k].abs().max(lo[k].abs()).max(hi[k].abs())).fold(0.0, f64::max);
            math::box_distance(lo, hi, q) > r + 8.0 * f64::EPSILON * scale
        })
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

/// The control box of `sub` (a restriction of `patch`) grown by a bound of
/// the restriction's roundoff: each de Casteljau level of the two
/// restrictions per direction (L = 2(m + n) + 2 levels in all) errs by at
/// most 2ε times the largest coefficient, so a homogeneous coefficient by
/// e_X = 2Lε·max|X| and a weight by e_W = 2Lε·max W; a control point
/// X_ij / W_ij then by (e_X + |P|·e_W) / (W_ij - e_W) plus an ulp of the
/// division, bounded with the least restricted weight.
fn grown_control_box(patch: &RationalBezierSurface, sub: &RationalBezierSurface) -> (Vec3, Vec3) {
    let (lo, hi) = sub.control_box();
    let levels = (2 * (patch.degree_u() + patch.degree_v()) + 2) as f64;
    let e_x = 2.0 * levels * f64::EPSILON * patch.numerators().iter().map(|x| x.max_abs()).fold(0.0, f64::max);
    let e_w = 2.0 * levels * f64::EPSILON * patch.weight().max_abs();
    let w_min = sub.weight().coeffs().iter().copied().fold(f64::INFINITY, f64::min) - e_w;
    let p_max = (0..3).map(|k| lo[k].abs().max(hi[k].abs())).fold(0.0, f64::max);
    let e = if w_min > 0.0 { (e_x + p_max * e_w) / w_min + 2.0 * f64::EPSILON * p_max } else { f64::INFINITY };
    (std::array::from_fn(|k| lo[k] - e), std::array::from_fn(|k| hi[k] + e))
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
    }
}
