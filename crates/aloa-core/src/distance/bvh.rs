//! A bounding-volume hierarchy of axis-aligned boxes: the broad phase of the distance
//! queries, for the obstacles of a [`Scene`](super::Scene) and the points of a point cloud.
//!
//! The tree is binary, built top-down by splitting the items at the median of their centres
//! along the longest axis of the centres' box, down to leaves of at most `leaf_size` items.
//! The median split keeps the depth at `⌈log₂(n / leaf_size)⌉ + 1` whatever the input (a
//! cloud of identical points included), so traversals run on a fixed-size stack.
//!
//! Nodes are stored depth first: a node's left child follows it, its right child is named
//! by index. The tree holds no item data; it gives the *order* of the items (leaf order),
//! and its owner keeps its own arrays (obstacle boxes, cloud points) in that order so that
//! a leaf's items are contiguous in memory.
//!
//! After [`reserve`](Bvh::reserve), [`build`](Bvh::build), [`refit`](Bvh::refit) and both
//! traversals never allocate.
//!
//! Why not parry's `Bvh`: its builders allocate a new tree each time (a point cloud is
//! rebuilt every camera frame), its leaves hold one item each (ten times the nodes for a
//! cloud, where a leaf of 8 points costs less to scan than to descend), and its queries
//! test boxes against boxes, where a link is a segment: the bounds below follow the
//! segment. `benches/distance.rs` compares the two on the same clouds.

use std::ops::Range;

use nalgebra::Point3;

use super::aabb::Aabb;

/// Index of "no node" (the root's parent).
const NONE: u32 = u32::MAX;

/// Deep enough for any tree of `u32` items with the median split (depth ≤ 33).
const STACK: usize = 64;

/// One node: its box and either a range of items (a leaf) or its right child (inner).
#[derive(Debug, Clone, Copy)]
pub(crate) struct BvhNode {
    /// Contains every item below the node.
    pub aabb: Aabb,
    /// Leaf: first item position (leaf order). Inner: the right child.
    first: u32,
    /// Leaf: number of items (`> 0`). Inner: 0.
    count: u32,
}

impl BvhNode {
    #[inline]
    fn is_leaf(&self) -> bool {
        self.count > 0
    }
    #[inline]
    fn items(&self) -> Range<usize> {
        self.first as usize..(self.first + self.count) as usize
    }
}

/// The tree. See the module documentation.
#[derive(Debug, Clone, Default)]
pub(crate) struct Bvh {
    nodes: Vec<BvhNode>,
    parent: Vec<u32>,
    /// Leaf order: position → item id.
    order: Vec<u32>,
    /// Item id → position in leaf order.
    slot: Vec<u32>,
    /// Position → the leaf that holds it.
    leaf_of: Vec<u32>,
    /// The build's working array: each item's centre and id, sorted in place (so the
    /// median selections read the centres without an indirection); after a build, the
    /// centres in leaf order.
    work: Vec<(Point3<f64>, u32)>,
    leaf_size: usize,
}

/// What a best-first traversal ([`Bvh::visit_best_first`]) asks of its caller.
pub(crate) trait BestFirst {
    /// A lower bound of the key of every item in the box; NaN: none of them is reached.
    fn bound(&mut self, aabb: &Aabb) -> f64;
    /// `true` to pass over the box and everything in it; asked when the box is queued and
    /// again when it is reached.
    fn skip(&mut self, aabb: &Aabb) -> bool;
    /// The key of the item at leaf-order position `pos`; NaN: the item is not reached.
    fn key(&mut self, pos: usize) -> f64;
    /// The item at position `pos` reached, with its key; `false` ends the traversal.
    fn reach(&mut self, pos: usize, key: f64) -> bool;
}

/// One entry of a best-first traversal's queue: a node with its bound, or an item with its
/// key.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FrontierEntry {
    key: f64,
    /// The order among entries of the same key: nodes first (0), then items by id
    /// (`1 + id`; a node may hold an item of that key and a smaller id).
    tie: u32,
    /// The node's index, or the item's position.
    slot: u32,
}

impl FrontierEntry {
    fn node(index: u32, bound: f64) -> Self {
        Self {
            key: bound + 0.0,
            tie: 0,
            slot: index,
        }
    }

    fn is_item(&self) -> bool {
        self.tie > 0
    }
}

impl PartialEq for FrontierEntry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for FrontierEntry {}

impl PartialOrd for FrontierEntry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for FrontierEntry {
    /// Reversed (the standard heap pops its largest): the least key first, nodes before
    /// items, then the smaller id.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other
            .key
            .total_cmp(&self.key)
            .then(other.tie.cmp(&self.tie))
            .then(other.slot.cmp(&self.slot))
    }
}

/// The queue of a best-first traversal, kept by its caller between traversals.
pub(crate) type Frontier = std::collections::BinaryHeap<FrontierEntry>;

impl Bvh {
    /// An empty tree for leaves of at most `leaf_size` items (at least 1).
    pub fn new(leaf_size: usize) -> Self {
        Self {
            leaf_size: leaf_size.max(1),
            ..Self::default()
        }
    }

    /// Reserves room for `items` items, so that building a tree of up to that many
    /// allocates nothing.
    pub fn reserve(&mut self, items: usize) {
        // Leaves hold at least one item, so a binary tree has fewer than 2·items nodes.
        let nodes = 2 * items.max(1);
        let more = |have: usize, want: usize| want.saturating_sub(have);
        self.nodes.reserve(more(self.nodes.len(), nodes));
        self.parent.reserve(more(self.parent.len(), nodes));
        self.order.reserve(more(self.order.len(), items));
        self.slot.reserve(more(self.slot.len(), items));
        self.leaf_of.reserve(more(self.leaf_of.len(), items));
        self.work.reserve(more(self.work.len(), items));
    }

    /// Leaf order: the item id at each position. The owner keeps its item data in this
    /// order.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The items' centres in leaf order (as given to the last [`build`](Self::build)).
    pub fn centers(&self) -> impl Iterator<Item = &Point3<f64>> + '_ {
        self.work.iter().map(|(c, _)| c)
    }

    /// The position of item `id` in leaf order, if there is such an item.
    pub fn slot_checked(&self, id: usize) -> Option<usize> {
        self.slot.get(id).map(|&p| p as usize)
    }

    /// The position of item `id` in leaf order.
    pub fn slot(&self, id: usize) -> usize {
        self.slot[id] as usize
    }

    /// The box of everything (empty for no item).
    pub fn root_aabb(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.aabb)
    }

    /// Builds the tree over items `0..n`.
    ///
    /// # Arguments
    /// * `n` — number of items.
    /// * `center` — an item's centre (where it is sorted); must be finite.
    /// * `aabb` — an item's box.
    ///
    /// # Performance
    /// `O(n log n)` (a median selection per level); no allocation for `n` up to the
    /// [`reserve`](Self::reserve)d size.
    pub fn build(
        &mut self,
        n: usize,
        center: impl Fn(u32) -> Point3<f64>,
        aabb: impl Fn(u32) -> Aabb,
    ) {
        self.reserve(n);
        self.nodes.clear();
        self.parent.clear();
        self.work.clear();
        self.work.extend((0..n as u32).map(|i| (center(i), i)));
        self.leaf_of.clear();
        self.leaf_of.resize(n, 0);
        if n > 0 {
            self.split(0, n, NONE, &aabb);
        }
        self.order.clear();
        self.order.extend(self.work.iter().map(|&(_, id)| id));
        self.slot.clear();
        self.slot.resize(n, 0);
        for (pos, &id) in self.order.iter().enumerate() {
            self.slot[id as usize] = pos as u32;
        }
    }

    /// Builds the subtree of positions `lo..hi`; returns its node index.
    fn split(&mut self, lo: usize, hi: usize, parent: u32, aabb: &impl Fn(u32) -> Aabb) -> u32 {
        let index = self.nodes.len() as u32;
        self.nodes.push(BvhNode {
            aabb: Aabb::EMPTY,
            first: lo as u32,
            count: (hi - lo) as u32,
        });
        self.parent.push(parent);
        if hi - lo <= self.leaf_size {
            for p in &mut self.leaf_of[lo..hi] {
                *p = index;
            }
            self.nodes[index as usize].aabb = self.work[lo..hi]
                .iter()
                .fold(Aabb::EMPTY, |b, &(_, id)| b.merged(&aabb(id)));
            return index;
        }
        let centers = self.work[lo..hi]
            .iter()
            .fold(Aabb::EMPTY, |b, (c, _)| b.merged(&Aabb::point(c)));
        let extent = centers.max - centers.min;
        let axis = extent.imax();
        let mid = lo + (hi - lo) / 2;
        self.work[lo..hi].select_nth_unstable_by(mid - lo, |(ci, i), (cj, j)| {
            ci[axis].total_cmp(&cj[axis]).then(i.cmp(j))
        });
        let left = self.split(lo, mid, index, aabb);
        let right = self.split(mid, hi, index, aabb);
        // Boxes bottom-up: each item is folded once, in its leaf.
        let bounds = self.nodes[left as usize]
            .aabb
            .merged(&self.nodes[right as usize].aabb);
        let node = &mut self.nodes[index as usize];
        node.aabb = bounds;
        node.first = right;
        node.count = 0;
        index
    }

    /// Item `id`'s box changed: recomputes its leaf's box from `aabb` (indexed by position
    /// in leaf order) and the boxes of the leaf's ancestors. The tree's shape is kept, so a
    /// far move loosens it (queries stay exact, only slower); rebuild then.
    ///
    /// # Performance
    /// `O(leaf_size + depth)`; no allocation.
    pub fn refit(&mut self, id: usize, aabb: impl Fn(usize) -> Aabb) {
        let Some(&pos) = self.slot.get(id) else {
            return;
        };
        let mut node = self.leaf_of[pos as usize];
        let leaf = &mut self.nodes[node as usize];
        leaf.aabb = leaf.items().fold(Aabb::EMPTY, |b, p| b.merged(&aabb(p)));
        loop {
            node = self.parent[node as usize];
            if node == NONE {
                break;
            }
            let left = self.nodes[node as usize + 1].aabb;
            let right = self.nodes[self.nodes[node as usize].first as usize].aabb;
            self.nodes[node as usize].aabb = left.merged(&right);
        }
    }

    /// Every leaf that may hold an item closer than `cutoff`: calls `leaf` with the leaf's
    /// positions (leaf order) for each leaf whose box has `bound(box) < cutoff`, skipping
    /// every subtree whose box bound reaches `cutoff`.
    ///
    /// `bound` must be a lower bound on the distance to anything inside the box.
    ///
    /// # Performance
    /// No allocation (a fixed stack).
    pub fn visit_within(
        &self,
        mut bound: impl FnMut(&Aabb) -> f64,
        cutoff: f64,
        mut leaf: impl FnMut(Range<usize>),
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        if bound(&root.aabb).partial_cmp(&cutoff) != Some(std::cmp::Ordering::Less) {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.is_leaf() {
                leaf(node.items());
                continue;
            }
            let left = stack[top] + 1;
            for child in [node.first, left] {
                if bound(&self.nodes[child as usize].aabb) < cutoff {
                    stack[top] = child;
                    top += 1;
                }
            }
        }
    }

    /// Branch and bound towards the nearest item: visits leaves nearest-bound first and
    /// skips every subtree whose box bound exceeds the current threshold.
    ///
    /// # Arguments
    /// * `bound` — a lower bound on the distance to anything inside a box.
    /// * `threshold` — the starting threshold (the best distance known, or a cutoff).
    /// * `leaf` — scans a leaf's positions and returns the new threshold (its best so far).
    ///
    /// Subtrees are skipped only when their bound is *strictly* above the threshold, so
    /// items at exactly the best distance are still seen (for a deterministic choice among
    /// ties).
    ///
    /// # Performance
    /// No allocation (a fixed stack).
    pub fn visit_nearest(
        &self,
        mut bound: impl FnMut(&Aabb) -> f64,
        mut threshold: f64,
        mut leaf: impl FnMut(Range<usize>) -> f64,
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        let root_bound = bound(&root.aabb);
        if root_bound > threshold || root_bound.is_nan() {
            return;
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        stack[0] = (0, root_bound);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, lower) = stack[top];
            if lower > threshold {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.is_leaf() {
                threshold = leaf(node.items());
                continue;
            }
            let (left, right) = (index + 1, node.first);
            let bl = bound(&self.nodes[left as usize].aabb);
            let br = bound(&self.nodes[right as usize].aabb);
            // Push the farther child first so the nearer one is visited next.
            let (near, far) = if bl <= br {
                ((left, bl), (right, br))
            } else {
                ((right, br), (left, bl))
            };
            for (child, b) in [far, near] {
                if b <= threshold {
                    stack[top] = (child, b);
                    top += 1;
                }
            }
        }
    }

    /// Entries a best-first traversal ([`visit_best_first`](Self::visit_best_first)) may
    /// hold at once, for every tree of up to the reserved number of items: each node and
    /// each item enters at most once.
    pub fn frontier_room(&self) -> usize {
        self.nodes.capacity() + self.order.capacity()
    }

    /// Best-first traversal: reaches the items in ascending order of their key (ties to
    /// the smaller item id), expanding a node only when nothing left can come before it, so
    /// that a caller taking the first few items in order, and pruning with what it took
    /// (`skip`), descends the tree once rather than once per item.
    ///
    /// `frontier` is the traversal's queue; reserve [`frontier_room`](Self::frontier_room)
    /// in it once and no traversal allocates.
    pub fn visit_best_first(&self, frontier: &mut Frontier, visitor: &mut impl BestFirst) {
        frontier.clear();
        let Some(root) = self.nodes.first() else {
            return;
        };
        let root_bound = visitor.bound(&root.aabb);
        if root_bound.is_nan() {
            return;
        }
        frontier.push(FrontierEntry::node(0, root_bound));
        while let Some(entry) = frontier.pop() {
            if entry.is_item() {
                if !visitor.reach(entry.slot as usize, entry.key) {
                    return;
                }
                continue;
            }
            let node = &self.nodes[entry.slot as usize];
            // Asked when reached, not when queued: what the visitor took since then may
            // rule the box out.
            if visitor.skip(&node.aabb) {
                continue;
            }
            if node.is_leaf() {
                for pos in node.items() {
                    let key = visitor.key(pos);
                    if !key.is_nan() {
                        frontier.push(FrontierEntry {
                            // -0.0 and 0.0 tie, as `<` has them.
                            key: key + 0.0,
                            tie: self.order[pos].saturating_add(1),
                            slot: pos as u32,
                        });
                    }
                }
                continue;
            }
            for child in [entry.slot + 1, node.first] {
                let aabb = &self.nodes[child as usize].aabb;
                let bound = visitor.bound(aabb);
                if !bound.is_nan() && !visitor.skip(aabb) {
                    frontier.push(FrontierEntry::node(child, bound));
                }
            }
        }
    }

    /// Checks the invariants (tests): every item in exactly one leaf, every box containing
    /// its children, positions and ids inverse to each other.
    #[cfg(test)]
    fn check(&self, aabb: impl Fn(usize) -> Aabb) {
        let n = self.order.len();
        let mut seen = vec![false; n];
        for (i, node) in self.nodes.iter().enumerate() {
            if node.is_leaf() {
                for p in node.items() {
                    assert!(!seen[p]);
                    seen[p] = true;
                    assert_eq!(self.leaf_of[p] as usize, i);
                    let b = aabb(p);
                    assert!(node.aabb.merged(&b) == node.aabb, "leaf box misses an item");
                }
            } else {
                for child in [i + 1, node.first as usize] {
                    assert_eq!(self.parent[child] as usize, i);
                    let c = self.nodes[child].aabb;
                    assert!(
                        node.aabb.merged(&c) == node.aabb,
                        "inner box misses a child"
                    );
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        for (p, &id) in self.order.iter().enumerate() {
            assert_eq!(self.slot[id as usize] as usize, p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn build_refit_and_queries_agree_with_brute_force() {
        let mut s = 7u64;
        for &n in &[1usize, 2, 3, 9, 100, 1000] {
            let mut pts: Vec<Point3<f64>> = (0..n)
                .map(|_| Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)))
                .collect();
            let mut bvh = Bvh::new(4);
            bvh.build(n, |i| pts[i as usize], |i| Aabb::point(&pts[i as usize]));
            let by_pos = |pts: &Vec<Point3<f64>>, bvh: &Bvh, p: usize| {
                Aabb::point(&pts[bvh.order()[p] as usize])
            };
            bvh.check(|p| by_pos(&pts, &bvh, p));
            // Move a few items, refit, check again.
            for k in 0..n.min(5) {
                pts[k] = Point3::new(lcg(&mut s) * 2.0, lcg(&mut s), lcg(&mut s));
                let snapshot = pts.clone();
                let order = bvh.order().to_vec();
                bvh.refit(k, |p| Aabb::point(&snapshot[order[p] as usize]));
            }
            bvh.check(|p| by_pos(&pts, &bvh, p));
            let q = Point3::new(0.3, 0.6, 0.2);
            let bound = |b: &Aabb| b.distance_to_point(&q);
            // Within: exactly the points closer than the cutoff.
            let mut found = Vec::new();
            bvh.visit_within(bound, 0.3, |r| {
                for p in r {
                    let id = bvh.order()[p] as usize;
                    if (pts[id] - q).norm() < 0.3 {
                        found.push(id);
                    }
                }
            });
            found.sort_unstable();
            let want: Vec<usize> = (0..n).filter(|&i| (pts[i] - q).norm() < 0.3).collect();
            assert_eq!(found, want);
            // Nearest.
            let mut best = (f64::INFINITY, usize::MAX);
            bvh.visit_nearest(bound, f64::INFINITY, |r| {
                for p in r {
                    let id = bvh.order()[p] as usize;
                    let d = (pts[id] - q).norm();
                    if (d, id) < best {
                        best = (d, id);
                    }
                }
                best.0
            });
            let brute = (0..n)
                .map(|i| ((pts[i] - q).norm(), i))
                .min_by(|a, b| a.partial_cmp(b).unwrap())
                .unwrap();
            assert_eq!(best, brute);
        }
    }

    #[test]
    fn identical_points_still_give_a_balanced_tree() {
        let n = 10_000;
        let p = Point3::new(0.1, 0.2, 0.3);
        let mut bvh = Bvh::new(8);
        bvh.build(n, |_| p, |_| Aabb::point(&p));
        bvh.check(|_| Aabb::point(&p));
        // Depth: follow left children from the root.
        let mut depth = 1;
        let mut i = 0;
        while !bvh.nodes[i].is_leaf() {
            i += 1;
            depth += 1;
        }
        assert!(depth <= 12, "depth {depth}");
    }
}
