//! A small bounding-volume hierarchy over axis-aligned boxes, private to
//! the ray module (patches' control-net boxes, triangles' boxes).
//!
//! Built top down: a node's items are split at the median of their box
//! centers along the longest axis of the centers' box, down to
//! [`LEAF_SIZE`] items. Traversal is depth first, nearer child first, and
//! skips every node whose entry distance exceeds the caller's current
//! limit (the best hit so far, for a first-hit query).
//!
//! (The point queries of the surface module may grow a BVH of their own;
//! this one stays private to rays.)

use super::ray_box;
use crate::math::Vec3;

/// Most items in a leaf. Two patches per leaf keeps a box test (a few ns)
/// well below a patch test (hundreds of ns) without deepening the tree.
pub(crate) const LEAF_SIZE: usize = 2;

#[derive(Clone, Debug)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: items\[start..start + count\]; inner: children `start` and `start + 1` (count 0).
    start: usize,
    count: usize,
}

/// The hierarchy: nodes and the item order their leaves index.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    items: Vec<usize>,
}

fn union(boxes: &[(Vec3, Vec3)], items: &[usize]) -> (Vec3, Vec3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in items {
        for c in 0..3 {
            lo[c] = lo[c].min(boxes[i].0[c]);
            hi[c] = hi[c].max(boxes[i].1[c]);
        }
    }
    (lo, hi)
}

impl Bvh {
    /// The hierarchy of `boxes` (item i has box i).
    pub(crate) fn new(boxes: &[(Vec3, Vec3)]) -> Self {
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * boxes.len()), items: (0..boxes.len()).collect() };
        if boxes.is_empty() {
            return bvh;
        }
        let (lo, hi) = union(boxes, &bvh.items);
        bvh.nodes.push(Node { lo, hi, start: 0, count: boxes.len() });
        let mut stack = vec![0usize];
        while let Some(ni) = stack.pop() {
            let (start, count) = (bvh.nodes[ni].start, bvh.nodes[ni].count);
            if count <= LEAF_SIZE {
                continue;
            }
            let items = &mut bvh.items[start..start + count];
            let center = |i: usize, c: usize| 0.5 * (boxes[i].0[c] + boxes[i].1[c]);
            let mut clo = [f64::INFINITY; 3];
            let mut chi = [f64::NEG_INFINITY; 3];
            for &i in items.iter() {
                for c in 0..3 {
                    clo[c] = clo[c].min(center(i, c));
                    chi[c] = chi[c].max(center(i, c));
                }
            }
            let axis = (0..3).max_by(|&a, &b| (chi[a] - clo[a]).total_cmp(&(chi[b] - clo[b]))).unwrap_or(0);
            let half = count / 2;
            items.select_nth_unstable_by(half, |&a, &b| center(a, axis).total_cmp(&center(b, axis)));
            let first = bvh.nodes.len();
            for (s, c) in [(start, half), (start + half, count - half)] {
                let (lo, hi) = union(boxes, &bvh.items[s..s + c]);
                bvh.nodes.push(Node { lo, hi, start: s, count: c });
            }
            bvh.nodes[ni].start = first;
            bvh.nodes[ni].count = 0;
            stack.push(first);
            stack.push(first + 1);
        }
        bvh
    }

    /// Calls `visit(item, limit)` for every item whose leaf box the ray
    /// enters before `limit` (boxes padded by `pad`); `visit` returns the new
    /// limit (the best hit so far plus a margin, or +inf to see all).
    pub(crate) fn traverse<E>(
        &self,
        origin: &Vec3,
        inv: &Vec3,
        pad: f64,
        mut limit: f64,
        mut visit: impl FnMut(usize, f64) -> Result<f64, E>,
    ) -> Result<(), E> {
        if self.nodes.is_empty() {
            return Ok(());
        }
        let mut stack: smallvec::SmallVec<[(usize, f64); 32]> = smallvec::SmallVec::new();
        if let Some((t0, _)) = ray_box(origin, inv, &self.nodes[0].lo, &self.nodes[0].hi, pad) {
            stack.push((0, t0));
        }
        while let Some((ni, t_entry)) = stack.pop() {
            if t_entry > limit {
                continue;
            }
            let node = &self.nodes[ni];
            if node.count > 0 {
                for &item in &self.items[node.start..node.start + node.count] {
                    limit = visit(item, limit)?;
                }
                continue;
            }
            let (a, b) = (node.start, node.start + 1);
            let ta = ray_box(origin, inv, &self.nodes[a].lo, &self.nodes[a].hi, pad);
            let tb = ray_box(origin, inv, &self.nodes[b].lo, &self.nodes[b].hi, pad);
            match (ta, tb) {
                (Some((x, _)), Some((y, _))) => {
                    // The nearer child is popped first.
                    if x <= y {
                        stack.push((b, y));
                        stack.push((a, x));
                    } else {
                        stack.push((a, x));
                        stack.push((b, y));
                    }
                }
                (Some((x, _)), None) => stack.push((a, x)),
                (None, Some((y, _))) => stack.push((b, y)),
                (None, None) => {}
            }
        }
        Ok(())
    }
}
