//! A point-cloud obstacle's geometry: its points (each a ball of one common radius) in the
//! obstacle's own frame, kept in the leaf order of their own [`Bvh`], and the one query the
//! distance workspace asks of them: the point nearest to a link, optionally among the
//! points farther than a radius from points already taken (the clustering of
//! [`PairSelection`](super::PairSelection)).
//!
//! The tree is built in the cloud's frame, so moving the cloud (a camera on a moving
//! mount) only moves the query: the link is brought into the cloud's frame, two point
//! transforms. New points (a new camera frame) rebuild the tree, in `O(N log N)` and without
//! allocating up to the capacity reserved.

use nalgebra::Point3;

use super::aabb::Aabb;
use super::bvh::{BestFirst, Bvh, Frontier};
use super::link::Capsule;
use super::query::distance_segment_point;

/// Points per leaf: scanning eight points costs about what descending one level does.
const LEAF_SIZE: usize = 8;

/// The nearest point found by [`CloudPoints::nearest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CloudHit {
    /// Signed distance from the link's surface to the point's ball.
    pub distance: f64,
    /// The point's index in the order the points were given.
    pub index: u32,
    /// The point, in the cloud's frame.
    pub point: Point3<f64>,
}

/// See the module documentation.
#[derive(Debug)]
pub(crate) struct CloudPoints {
    /// The points in the cloud's frame, in leaf order.
    sorted: Vec<Point3<f64>>,
    bvh: Bvh,
    radius: f64,
    /// Points the buffers have room for.
    capacity: usize,
}

impl Clone for CloudPoints {
    /// A copy with the same capacity (a derived clone would shrink the buffers to the
    /// points held, and the copy's next larger frame would allocate).
    fn clone(&self) -> Self {
        let mut sorted = Vec::with_capacity(self.capacity);
        sorted.extend_from_slice(&self.sorted);
        let mut bvh = self.bvh.clone();
        bvh.reserve(self.capacity);
        Self {
            sorted,
            bvh,
            radius: self.radius,
            capacity: self.capacity,
        }
    }
}

impl CloudPoints {
    /// A cloud of `points` (finite, checked by the caller) with room for `capacity`.
    pub fn new(points: &[Point3<f64>], radius: f64, capacity: usize) -> Self {
        let capacity = capacity.max(points.len());
        let mut cloud = Self {
            sorted: Vec::with_capacity(capacity),
            bvh: Bvh::new(LEAF_SIZE),
            radius,
            capacity,
        };
        cloud.bvh.reserve(capacity);
        cloud.set(points);
        cloud
    }

    /// Points the buffers have room for without allocating.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Replaces the points (finite, checked by the caller) and rebuilds the tree; no
    /// allocation up to the capacity (beyond it, the buffers grow once).
    pub fn set(&mut self, points: &[Point3<f64>]) {
        self.capacity = self.capacity.max(points.len());
        self.bvh.build(
            points.len(),
            |i| points[i as usize],
            |i| Aabb::point(&points[i as usize]),
        );
        self.sorted.clear();
        self.sorted.extend(self.bvh.centers());
    }

    /// The radius of every point's ball.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The box of the points (not of their balls), in the cloud's frame.
    pub fn local_aabb(&self) -> Aabb {
        self.bvh.root_aabb()
    }

    /// Point `index` (in the order given), at `distance(point)` from the link, if the cloud
    /// has that many points.
    pub fn point(&self, index: usize, distance: impl Fn(&Point3<f64>) -> f64) -> Option<CloudHit> {
        let p = self.sorted.get(self.bvh.slot_checked(index)?)?;
        Some(CloudHit {
            distance: distance(p),
            index: index as u32,
            point: *p,
        })
    }

    /// The point at leaf-order position `pos` and its index in the order given.
    pub fn at(&self, pos: usize) -> (&Point3<f64>, u32) {
        (&self.sorted[pos], self.bvh.order()[pos])
    }

    /// Entries a best-first traversal of the cloud's tree may hold at once, for any frame up
    /// to the capacity.
    pub fn frontier_room(&self) -> usize {
        self.bvh.frontier_room()
    }

    /// A best-first traversal of the cloud's tree ([`Bvh::visit_best_first`]): the
    /// visitor's positions are those of [`at`](Self::at).
    pub fn visit_best_first(&self, frontier: &mut Frontier, visitor: &mut impl BestFirst) {
        self.bvh.visit_best_first(frontier, visitor);
    }

    /// The nearest point to a capsule `link` (given in the cloud's frame), by the signed
    /// distance from the link's surface to the point's ball: [`nearest_by`](Self::nearest_by)
    /// with the capsule's bounds.
    pub fn nearest(
        &self,
        link: &Capsule,
        threshold: f64,
        taken: &[Point3<f64>],
        suppress: f64,
    ) -> Option<CloudHit> {
        let link_box = Aabb::of_segment(&link.a, &link.b);
        let inflate = link.radius + self.radius;
        self.nearest_by(
            threshold,
            taken,
            suppress,
            |b| b.segment_lower_bound(&link.a, &link.b, &link_box) - inflate,
            |p| distance_segment_point(&link.a, &link.b, p) - inflate,
        )
    }

    /// The nearest point by `distance` (a point in the cloud's frame to its signed distance
    /// from the link, its ball included), among the points that are at least `suppress` away
    /// from every point of `taken`; only points at a distance `≤ threshold` are considered.
    /// `bound` must bound `distance` from below over a box. Ties go to the smaller index.
    ///
    /// # Performance
    /// Branch and bound on the tree: `O(log N)` leaves for a link away from the cloud, more
    /// where many points lie at nearly the same distance. Subtrees entirely within
    /// `suppress` of a taken point are skipped whole. No allocation.
    pub fn nearest_by(
        &self,
        threshold: f64,
        taken: &[Point3<f64>],
        suppress: f64,
        bound: impl Fn(&Aabb) -> f64,
        distance: impl Fn(&Point3<f64>) -> f64,
    ) -> Option<CloudHit> {
        self.best_by(
            threshold,
            |b| taken.iter().any(|t| b.farthest_distance(t) < suppress),
            |p| {
                taken
                    .iter()
                    .any(|t| (p - t).norm_squared() < suppress * suppress)
            },
            bound,
            distance,
        )
    }

    /// The point of least `metric` (`≤ threshold`) that `excluded` does not rule out;
    /// `bound` bounds `metric` from below over a box, and `excluded_box` is `true` only
    /// for boxes whose every point `excluded` rules out. Ties go to the smaller index.
    ///
    /// # Performance
    /// Branch and bound on the tree; excluded subtrees skipped whole. No allocation.
    pub fn best_by(
        &self,
        threshold: f64,
        excluded_box: impl Fn(&Aabb) -> bool,
        excluded: impl Fn(&Point3<f64>) -> bool,
        bound: impl Fn(&Aabb) -> f64,
        metric: impl Fn(&Point3<f64>) -> f64,
    ) -> Option<CloudHit> {
        let mut best = (threshold, u32::MAX, Point3::origin());
        // NaN prunes a box even against an infinite threshold (`visit_nearest` keeps only
        // boxes whose bound is `<=` it).
        let node_bound = |b: &Aabb| {
            if excluded_box(b) {
                return f64::NAN;
            }
            bound(b)
        };
        self.bvh.visit_nearest(node_bound, threshold, |range| {
            for pos in range {
                let p = &self.sorted[pos];
                let d = metric(p);
                if d > best.0 {
                    continue;
                }
                let index = self.bvh.order()[pos];
                if (d < best.0 || index < best.1) && !excluded(p) {
                    best = (d, index, *p);
                }
            }
            best.0
        });
        (best.1 != u32::MAX).then_some(CloudHit {
            distance: best.0,
            index: best.1,
            point: best.2,
        })
    }
}
