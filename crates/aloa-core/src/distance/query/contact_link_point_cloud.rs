//! One link against a point cloud: the searches of the cloud's tree that the distance
//! workspace runs (its nearest point, optionally away from points already taken; under the
//! barrier rule, the point the link can reach soonest among those no picked point's
//! tangent plane covers), a given point measured again, and the [`Proximity`] of one
//! point — a ball of the cloud's radius, measured exactly as a sphere obstacle is.

use nalgebra::{Point3, Vector3};

use super::contact_capsule_ball::contact_capsule_ball;
use super::contact_polytope_capsule::contact_polytope_ball;
use super::distance_segment_point::distance_segment_point;
use crate::distance::aabb::Aabb;
use crate::distance::bvh::{BestFirst, Frontier};
use crate::distance::cloud_points::{CloudHit, CloudPoints};
use crate::distance::cloud_urgency::{Covers, Urgency};
use crate::distance::link::{Capsule, LinkShape};
use crate::distance::link_motion::LinkMotion;
use crate::distance::obstacle::Obstacle;
use crate::distance::proximity::Proximity;

impl Obstacle {
    /// The cloud's point nearest to `link` (world coordinates) among those at least
    /// `suppress` from every point of `taken` (cloud frame), at distance `≤ threshold`.
    ///
    /// A capsule link is brought into the cloud's frame (exact bounds); a polytope link is
    /// bounded by its bounding sphere and each point measured by the polytope–ball contact.
    pub(crate) fn cloud_nearest(
        &self,
        cloud: &CloudPoints,
        link: &LinkShape,
        threshold: f64,
        taken: &[Point3<f64>],
        suppress: f64,
    ) -> Option<CloudHit> {
        match link {
            LinkShape::Capsule(c) => {
                cloud.nearest(&self.to_cloud_frame(c), threshold, taken, suppress)
            }
            LinkShape::Polytope(p) => {
                let (center, radius) = p.bounding_sphere();
                let center = self.pose.inverse_transform_point(&center);
                let reach = radius + cloud.radius();
                cloud.nearest_by(
                    threshold,
                    taken,
                    suppress,
                    |b| b.distance_to_point(&center) - reach,
                    |q| contact_polytope_ball(p, &(self.pose * q), cloud.radius()).distance,
                )
            }
        }
    }

    /// A capsule in world coordinates, in the cloud's frame.
    fn to_cloud_frame(&self, c: &Capsule) -> Capsule {
        Capsule::new(
            self.pose.inverse_transform_point(&c.a),
            self.pose.inverse_transform_point(&c.b),
            c.radius,
        )
    }

    /// Cloud point `index` as a hit for `link` (world coordinates), if it exists.
    pub(crate) fn cloud_point(
        &self,
        cloud: &CloudPoints,
        link: &LinkShape,
        index: usize,
    ) -> Option<CloudHit> {
        match link {
            LinkShape::Capsule(c) => {
                let local = self.to_cloud_frame(c);
                let inflate = local.radius + cloud.radius();
                cloud.point(index, |q| {
                    distance_segment_point(&local.a, &local.b, q) - inflate
                })
            }
            LinkShape::Polytope(p) => cloud.point(index, |q| {
                contact_polytope_ball(p, &(self.pose * q), cloud.radius()).distance
            }),
        }
    }

    /// The [`Proximity`] of `link` (world coordinates) and one cloud point, in the world.
    pub(crate) fn cloud_contact(&self, link: &LinkShape, hit: &CloudHit) -> Proximity {
        let radius = self.cloud().map_or(0.0, CloudPoints::radius);
        let center = self.pose * hit.point;
        match link {
            LinkShape::Capsule(c) => contact_capsule_ball(c, &center, radius),
            LinkShape::Polytope(p) => contact_polytope_ball(p, &center, radius),
        }
    }
}
impl Obstacle {
    /// The cloud point of least braking-aware distance `d − T·v` to `link` (`d` the signed
    /// distance to the point's ball, `v` the speed at which `link`, moving as `motion`,
    /// approaches it, `T` the motion's braking time: [`Urgency`]), among the points that
    /// `covers` does not cover; the hit's `distance` is that metric (not the distance).
    ///
    /// # Performance
    /// Branch and bound on the cloud's tree, with a lower bound of the metric over a box
    /// (its distance, and the largest approach speed towards it); covered boxes skipped
    /// whole. No allocation.
    pub(crate) fn cloud_most_urgent(
        &self,
        cloud: &CloudPoints,
        link: &LinkShape,
        motion: &LinkMotion,
        covers: Covers<'_>,
    ) -> Option<CloudHit> {
        let urgency = Urgency::new(self, cloud, link, motion);
        cloud.best_by(
            f64::INFINITY,
            |b| covers.aabb(b),
            |p| covers.point(p),
            |b| urgency.bound(b),
            |p| urgency.metric(p),
        )
    }

    /// The first `count` points of [`cloud_most_urgent`](Self::cloud_most_urgent) picked
    /// one after the other, each covering with its tangent plane before the next is
    /// sought: appends each hit with its [`Proximity`] to `picks`, and its point and normal
    /// (cloud frame) to `planes` (as far as `planes` has room).
    ///
    /// One best-first traversal of the cloud's tree
    /// ([`Bvh::visit_best_first`](crate::distance::bvh::Bvh::visit_best_first)) reaches
    /// the points in ascending metric, so the picks are those of `count` searches from the
    /// root for the price of about one. `frontier` is its queue: if it cannot be given room
    /// for the cloud, the searches run one by one instead.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn cloud_urgent_picks(
        &self,
        cloud: &CloudPoints,
        link: &LinkShape,
        motion: &LinkMotion,
        tolerance: f64,
        count: usize,
        frontier: &mut Frontier,
        planes: &mut Vec<(Point3<f64>, Vector3<f64>)>,
        picks: &mut Vec<(CloudHit, Proximity)>,
    ) {
        if count == 0 {
            return;
        }
        let mut visit = UrgentPicks {
            obstacle: self,
            cloud,
            link,
            urgency: Urgency::new(self, cloud, link, motion),
            tolerance,
            left: count,
            planes,
            picks,
        };
        let room = cloud.frontier_room();
        if frontier
            .try_reserve(room.saturating_sub(frontier.len()))
            .is_ok()
        {
            cloud.visit_best_first(frontier, &mut visit);
            return;
        }
        while visit.left > 0 {
            let covers = visit.covers();
            let Some(hit) = self.cloud_most_urgent(cloud, link, motion, covers) else {
                break;
            };
            visit.pick(hit);
        }
    }
}

/// The state of [`Obstacle::cloud_urgent_picks`]'s traversal.
struct UrgentPicks<'a, 'b> {
    obstacle: &'a Obstacle,
    cloud: &'a CloudPoints,
    link: &'a LinkShape,
    urgency: Urgency<'a>,
    tolerance: f64,
    left: usize,
    planes: &'b mut Vec<(Point3<f64>, Vector3<f64>)>,
    picks: &'b mut Vec<(CloudHit, Proximity)>,
}

impl UrgentPicks<'_, '_> {
    fn covers(&self) -> Covers<'_> {
        Covers {
            planes: self.planes,
            tolerance: self.tolerance,
        }
    }

    fn pick(&mut self, hit: CloudHit) {
        let proximity = self.obstacle.cloud_contact(self.link, &hit);
        let normal = self
            .obstacle
            .pose()
            .rotation
            .inverse_transform_vector(&proximity.normal);
        if self.planes.len() < self.planes.capacity() {
            self.planes.push((hit.point, normal));
        }
        self.picks.push((hit, proximity));
        self.left -= 1;
    }
}

impl BestFirst for UrgentPicks<'_, '_> {
    fn bound(&mut self, aabb: &Aabb) -> f64 {
        self.urgency.bound(aabb)
    }

    fn skip(&mut self, aabb: &Aabb) -> bool {
        self.covers().aabb(aabb)
    }

    fn key(&mut self, pos: usize) -> f64 {
        // A point covered now stays covered (the covers only grow): it is never picked.
        let point = self.cloud.at(pos).0;
        if self.covers().point(point) {
            return f64::NAN;
        }
        self.urgency.metric(point)
    }

    fn reach(&mut self, pos: usize, key: f64) -> bool {
        let (point, index) = self.cloud.at(pos);
        if !self.covers().point(point) {
            self.pick(CloudHit {
                distance: key,
                index,
                point: *point,
            });
        }
        self.left > 0
    }
}
