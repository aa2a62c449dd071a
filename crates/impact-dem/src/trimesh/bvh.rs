//! Bounding-volume hierarchy over triangles (axis-aligned boxes, median split) for
//! sphere-overlap queries.

use nalgebra::Vector3;

const LEAF_SIZE: usize = 4;

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
struct Node {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    /// Leaf: first index into `order`; inner: index of the left child (right = left + 1).
    first: u32,
    /// Leaf: number of triangles (> 0); inner: 0.
    count: u32,
}

/// A static AABB tree in the mesh frame.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl Bvh {
    /// Build over triangle boxes `(lo, hi)`.
    pub(crate) fn build(boxes: &[(Vector3<f64>, Vector3<f64>)]) -> Bvh {
        let mut bvh = Bvh { nodes: Vec::new(), order: (0..boxes.len() as u32).collect() };
        if boxes.is_empty() {
            return bvh;
        }
        bvh.nodes.push(Node { lo: Vector3::zeros(), hi: Vector3::zeros(), first: 0, count: 0 });
        let mut work = vec![(0usize, 0usize, boxes.len())];
        while let Some((node, start, end)) = work.pop() {
            let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
            for &t in &bvh.order[start..end] {
                lo = lo.inf(&boxes[t as usize].0);
                hi = hi.sup(&boxes[t as usize].1);
            }
            bvh.nodes[node].lo = lo;
            bvh.nodes[node].hi = hi;
            if end - start <= LEAF_SIZE {
                bvh.nodes[node].first = start as u32;
                bvh.nodes[node].count = (end - start) as u32;
                continue;
            }
            let axis = (hi - lo).imax();
            let centre = |t: u32| boxes[t as usize].0[axis] + boxes[t as usize].1[axis];
            // Total order with index tie-break keeps the tree independent of sort internals.
            bvh.order[start..end].sort_unstable_by(|&a, &b| centre(a).total_cmp(&centre(b)).then(a.cmp(&b)));
            let mid = start + (end - start) / 2;
            let left = bvh.nodes.len();
            for _ in 0..2 {
                bvh.nodes.push(Node { lo, hi, first: 0, count: 0 });
            }
            bvh.nodes[node].first = left as u32;
            work.push((left + 1, mid, end));
            work.push((left, start, mid));
        }
        bvh
    }

    /// Recomputes every node's box for moved triangles (`tri_box(t)` = (lo, hi) of triangle
    /// t), keeping the tree: children sit after their parent in `nodes`, so one backward pass
    /// sees children first. Queries stay exact; only their pruning may get looser as the
    /// triangles drift from the median split they were built with.
    pub(crate) fn refit(&mut self, tri_box: impl Fn(u32) -> (Vector3<f64>, Vector3<f64>)) {
        for k in (0..self.nodes.len()).rev() {
            let (first, count) = (self.nodes[k].first as usize, self.nodes[k].count as usize);
            let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
            if count > 0 {
                for &t in &self.order[first..first + count] {
                    let (a, b) = tri_box(t);
                    lo = lo.inf(&a);
                    hi = hi.sup(&b);
                }
            } else {
                for c in [first, first + 1] {
                    lo = lo.inf(&self.nodes[c].lo);
                    hi = hi.sup(&self.nodes[c].hi);
                }
            }
            self.nodes[k].lo = lo;
            self.nodes[k].hi = hi;
        }
    }

    /// Append to `out` every triangle whose box overlaps the box [lo, hi] (in tree order,
    /// deterministic). `stack` is scratch.
    pub(crate) fn query(&self, lo: &Vector3<f64>, hi: &Vector3<f64>, stack: &mut Vec<u32>, out: &mut Vec<u32>) {
        if self.nodes.is_empty() {
            return;
        }
        stack.clear();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let overlaps = (0..3).all(|k| node.lo[k] <= hi[k] && node.hi[k] >= lo[k]);
            if !overlaps {
                continue;
            }
            if node.count > 0 {
                let s = node.first as usize;
                out.extend_from_slice(&self.order[s..s + node.count as usize]);
            } else {
                stack.push(node.first + 1);
                stack.push(node.first);
            }
        }
    }

    /// Smallest `dist2(t)` over all triangles by branch and bound (boxes farther than the
    /// best so far are skipped); returns (best squared distance, triangle). `stack` is scratch.
    pub(crate) fn nearest(
        &self,
        p: &Vector3<f64>,
        stack: &mut Vec<u32>,
        mut dist2: impl FnMut(u32) -> f64,
    ) -> Option<(f64, u32)> {
        let box_d2 = |n: &Node| {
            let d = (n.lo - p).sup(&(p - n.hi)).sup(&Vector3::zeros());
            d.norm_squared()
        };
        let mut best: Option<(f64, u32)> = None;
        stack.clear();
        if !self.nodes.is_empty() {
            stack.push(0);
        }
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if best.is_some_and(|(b, _)| box_d2(node) > b) {
                continue;
            }
            if node.count > 0 {
                let s = node.first as usize;
                for &t in &self.order[s..s + node.count as usize] {
                    let d = dist2(t);
                    // Ties go to the lower triangle index: independent of traversal order.
                    if best.is_none_or(|(b, bt)| d < b || (d == b && t < bt)) {
                        best = Some((d, t));
                    }
                }
            } else {
                let (l, r) = (node.first, node.first + 1);
                // Visit the nearer child first (pushed last).
                if box_d2(&self.nodes[l as usize]) <= box_d2(&self.nodes[r as usize]) {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
        best
    }
}
