//! A bounding volume hierarchy over the patches of a surface.
//!
//! A rational patch with positive weights lies in the convex hull of its
//! control points, so the axis-aligned box of its control net bounds it.
//! The tree is built once per surface (top down: split the patches at the
//! median of their box centers along the longest axis of the node's box,
//! down to [`LEAF_SIZE`] patches), and answers two kinds of search:
//!
//! - [`Bvh::best_first`]: nodes in increasing order of a lower bound (e.g.
//!   the distance from a point to the node's box), leaves visited until the
//!   next bound exceeds the cutoff the visitor returns. A query whose
//!   answer is near one patch visits O(log n) nodes and few patches.
//! - [`Bvh::search`]: every patch whose box (and every ancestor's) passes a
//!   test, e.g. "within R + tol of a sphere's center".

use std::collections::BinaryHeap;

use crate::math::{self, Vec3};

/// Most patches in a leaf.
pub const LEAF_SIZE: usize = 2;

/// An axis-aligned box \[lo, hi\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Low corner.
    pub lo: Vec3,
    /// High corner.
    pub hi: Vec3,
}

impl Aabb {
    /// The box of points.
    pub fn of_points(points: &[Vec3]) -> Self {
        let (lo, hi) = math::bounding_box(points);
        Self { lo, hi }
    }

    /// The smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        let mut b = *self;
        for c in 0..3 {
            b.lo[c] = b.lo[c].min(o.lo[c]);
            b.hi[c] = b.hi[c].max(o.hi[c]);
        }
        b
    }

    /// Distance from q to the box (0 inside).
    pub fn distance_to_point(&self, q: &Vec3) -> f64 {
        math::box_distance(&self.lo, &self.hi, q)
    }

    /// Euclidean distance between two boxes (0 when they overlap): a lower
    /// bound of the distance between anything they hold.
    pub fn gap(&self, o: &Aabb) -> f64 {
        (0..3).map(|c| (self.lo[c] - o.hi[c]).max(o.lo[c] - self.hi[c]).max(0.0).powi(2)).sum::<f64>().sqrt()
    }

    /// The center.
    pub fn center(&self) -> Vec3 {
        [0.5 * (self.lo[0] + self.hi[0]), 0.5 * (self.lo[1] + self.hi[1]), 0.5 * (self.lo[2] + self.hi[2])]
    }
}

#[derive(Clone, Debug)]
struct Node {
    bbox: Aabb,
    /// Children (inner node) or None (leaf).
    children: Option<[usize; 2]>,
    /// Leaf: the patches order[start..end].
    start: usize,
    end: usize,
}

/// The hierarchy: patch boxes and a binary tree over them.
#[derive(Clone, Debug)]
pub struct Bvh {
    boxes: Vec<Aabb>,
    nodes: Vec<Node>,
    order: Vec<usize>,
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    key: f64,
    node: usize,
}
crate::math::min_first_by!(Entry, key);

impl Bvh {
    /// The tree over these patch boxes (index = patch number).
    pub fn build(boxes: Vec<Aabb>) -> Self {
        let mut order: Vec<usize> = (0..boxes.len()).collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF_SIZE + 1);
        if !boxes.is_empty() {
            Self::build_node(&boxes, &mut order, 0, boxes.len(), &mut nodes);
        }
        Self { boxes, nodes, order }
    }

    fn build_node(boxes: &[Aabb], order: &mut [usize], start: usize, end: usize, nodes: &mut Vec<Node>) -> usize {
        let bbox = order[start..end].iter().skip(1).fold(boxes[order[start]], |b, &k| b.union(&boxes[k]));
        let id = nodes.len();
        nodes.push(Node { bbox, children: None, start, end });
        if end - start <= LEAF_SIZE {
            return id;
        }
        let ext = math::sub(&bbox.hi, &bbox.lo);
        let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
            0
        } else if ext[1] >= ext[2] {
            1
        } else {
            2
        };
        let mid = (start + end) / 2;
        order[start..end].select_nth_unstable_by(mid - start, |&a, &b| boxes[a].center()[axis].total_cmp(&boxes[b].center()[axis]));
        let l = Self::build_node(boxes, order, start, mid, nodes);
        let r = Self::build_node(boxes, order, mid, end, nodes);
        nodes[id].children = Some([l, r]);
        id
    }

    /// Number of patches.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// True when there are no patches.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The control box of patch k.
    pub fn patch_box(&self, k: usize) -> &Aabb {
        &self.boxes[k]
    }

    /// The box of everything.
    pub fn root_box(&self) -> Option<&Aabb> {
        self.nodes.first().map(|n| &n.bbox)
    }

    /// Best-first traversal: `lower(box)` bounds from below whatever the
    /// search looks for inside a box; patches are visited in increasing
    /// order of their own box's bound, and `visit(k, bound)` returns the
    /// cutoff: nodes and patches whose bound exceeds it are skipped (the
    /// search stops when the smallest bound left does).
    ///
    /// # Errors
    /// The first error `visit` returns.
    pub fn best_first<E>(&self, lower: impl Fn(&Aabb) -> f64, mut visit: impl FnMut(usize, f64) -> Result<f64, E>) -> Result<(), E> {
        if self.nodes.is_empty() {
            return Ok(());
        }
        let mut cutoff = f64::INFINITY;
        let mut heap = BinaryHeap::with_capacity(16);
        heap.push(Entry { key: lower(&self.nodes[0].bbox), node: 0 });
        // Leaf patches go on a second heap so that they too come in order.
        let mut patches: BinaryHeap<Entry> = BinaryHeap::with_capacity(8);
        loop {
            let next_node = heap.peek().map_or(f64::INFINITY, |e| e.key);
            let next_patch = patches.peek().map_or(f64::INFINITY, |e| e.key);
            if next_node.min(next_patch) > cutoff || (heap.is_empty() && patches.is_empty()) {
                return Ok(());
            }
            if next_patch <= next_node {
                let e = patches.pop().expect("peeked");
                cutoff = visit(e.node, e.key)?;
                continue;
            }
            let e = heap.pop().expect("peeked");
            let n = &self.nodes[e.node];
            match n.children {
                Some(ch) => {
                    for c in ch {
                        let key = lower(&self.nodes[c].bbox);
                        if key <= cutoff {
                            heap.push(Entry { key, node: c });
                        }
                    }
                }
                None => {
                    for &k in &self.order[n.start..n.end] {
                        let key = lower(&self.boxes[k]);
                        if key <= cutoff {
                            patches.push(Entry { key, node: k });
                        }
                    }
                }
            }
        }
    }

    /// Every patch whose box passes `hit` (and whose ancestors' boxes do),
    /// in tree order, until `visit` returns true; true when it did.
    pub fn search(&self, hit: impl Fn(&Aabb) -> bool, mut visit: impl FnMut(usize) -> bool) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack: smallvec::SmallVec<[usize; 32]> = smallvec::smallvec![0usize];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i];
            if !hit(&n.bbox) {
                continue;
            }
            match n.children {
                Some([l, r]) => {
                    stack.push(r);
                    stack.push(l);
                }
                None => {
                    for &k in &self.order[n.start..n.end] {
                        if hit(&self.boxes[k]) && visit(k) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}
