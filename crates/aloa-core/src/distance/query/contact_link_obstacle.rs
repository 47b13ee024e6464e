//! One link against one obstacle: [`Obstacle::contact`] picks the query for the pair of
//! shapes (the closed forms, GJK with a separating-axis penetration, the cylinder's, a
//! point cloud's tree search) and returns the [`Proximity`] in the usual conventions.

use super::contact_capsule_ball::contact_capsule_ball;
use super::contact_capsule_ball::contact_capsule_point;
use super::contact_capsule_capsule::{
    contact_capsule_capsule, contact_capsule_polyline, contact_capsule_segment,
};
use super::contact_capsule_cylinder::contact_capsule_cylinder;
use super::contact_capsule_polytope::contact_capsule_polytope;
use super::contact_polytope_capsule::{grown, polytope_around};
use super::contact_polytope_cylinder::contact_polytope_cylinder;
use super::contact_polytope_polytope::{
    contact_link_polytope_placed, contact_link_polytope_placed_within, with_placed_obstacle,
};
use crate::distance::link::{Capsule, LinkShape};
use crate::distance::link_polytope::LinkPolytope;
use crate::distance::obstacle::Obstacle;
use crate::distance::obstacle_geometry::{Geometry, PolytopeShape};
use crate::distance::polytope_features::AxesSource;
use crate::distance::proximity::Proximity;

use nalgebra::Vector3;

impl Obstacle {
    /// Signed distance from `link` to this obstacle, with witnesses.
    ///
    /// # Arguments
    /// * `link` — the link's shape, world coordinates.
    ///
    /// # Returns
    /// The [`Proximity`]: closed forms for point, segment, window, sphere and capsule; GJK,
    /// and a separating-axis search when penetrating, for box and hull (see
    /// [`contact_capsule_cuboid`](super::contact_capsule_cuboid)); for a cylinder, an exact
    /// one-dimensional convex minimisation for a capsule link and GJK for a polytope link,
    /// with the penetration depth over the cylinder's separating directions
    /// ([`contact_capsule_cylinder`](super::contact_capsule_cylinder)); the nearest point of a
    /// point cloud (ties to the first given). An empty point cloud has distance `+∞` (its
    /// witnesses are then the link's first end point and its normal `+z`).
    ///
    /// # Performance
    /// Closed forms: 5–20 ns per segment pair (one per window edge). GJK: a few hundred ns.
    /// A point cloud: a branch-and-bound search of its tree, `O(log N)` leaves. Never
    /// allocates.
    #[inline]
    pub fn contact(&self, link: &LinkShape) -> Proximity {
        if let Geometry::Cloud(cloud) = &self.geometry {
            return match self.cloud_nearest(cloud, link, f64::INFINITY, &[], 0.0) {
                Some(hit) => self.cloud_contact(link, &hit),
                None => {
                    let at = link.bounding_point();
                    Proximity {
                        distance: f64::INFINITY,
                        link_point: at,
                        obstacle_point: at,
                        normal: Vector3::z(),
                    }
                }
            };
        }
        match link {
            LinkShape::Capsule(c) => self.contact_capsule(c),
            LinkShape::Polytope(p) => self.contact_polytope(p),
        }
    }

    /// A polytope link: capsule–polytope queries with the roles swapped for the obstacles
    /// with a point or segment core, polytope–polytope ones for boxes and hulls, the
    /// polytope–cylinder query for a cylinder.
    fn contact_polytope(&self, link: &LinkPolytope) -> Proximity {
        grown(self.contact_bare_polytope(link), link.total_radius())
    }

    fn contact_bare_polytope(&self, link: &LinkPolytope) -> Proximity {
        let around = |core: &Capsule| -> Proximity { polytope_around(link, core) };
        match &self.geometry {
            Geometry::Cloud(_) => unreachable!("`contact` measures a point cloud itself"),
            Geometry::Point { world, .. } => around(&Capsule::segment(*world, *world)),
            Geometry::Segment { world, .. } => around(&Capsule::segment(world[0], world[1])),
            Geometry::Window { world } => {
                let n = world.len();
                let edges = if n == 2 { 1 } else { n };
                (0..edges)
                    .map(|i| around(&Capsule::segment(world[i], world[(i + 1) % n])))
                    .min_by(|a, b| a.distance.total_cmp(&b.distance))
                    .expect("a window has at least one edge")
            }
            Geometry::Sphere { ball, center } => {
                around(&Capsule::new(*center, *center, ball.radius))
            }
            Geometry::Capsule { local, world } => {
                around(&Capsule::new(world[0], world[1], local.radius))
            }
            Geometry::Cylinder(cylinder) => {
                contact_polytope_cylinder(link, cylinder, &self.parry_pose)
            }
            Geometry::Polytope(poly) => with_placed_obstacle!(self, poly, |placed| {
                contact_link_polytope_placed(link, placed)
            }),
        }
    }

    /// [`contact`](Self::contact), or `None` when the pair is proved at least
    /// `max_distance` apart before it is measured to the end: a polytope link against a
    /// box or hull stops GJK there (most pairs that a cutoff leaves out are near enough for
    /// their boxes to pass it, and far enough for GJK's first bound to settle them); every
    /// other pair is measured.
    #[inline]
    pub(crate) fn contact_within(&self, link: &LinkShape, max_distance: f64) -> Option<Proximity> {
        match (&self.geometry, link) {
            (Geometry::Polytope(poly), LinkShape::Polytope(p)) => {
                let r = p.total_radius();
                with_placed_obstacle!(self, poly, |placed| {
                    contact_link_polytope_placed_within(p, placed, max_distance + r)
                })
                .map(|bare| grown(bare, r))
            }
            _ => Some(self.contact(link)),
        }
    }

    /// The signed distance of [`contact`](Self::contact) alone.
    #[inline]
    pub fn distance(&self, link: &LinkShape) -> f64 {
        self.contact(link).distance
    }

    fn contact_capsule(&self, link: &Capsule) -> Proximity {
        match &self.geometry {
            Geometry::Point { world, .. } => contact_capsule_point(link, world),
            Geometry::Segment { world, .. } => contact_capsule_segment(link, &world[0], &world[1]),
            Geometry::Window { world } => contact_capsule_polyline(link, world, true),
            Geometry::Sphere { ball, center } => contact_capsule_ball(link, center, ball.radius),
            Geometry::Capsule { local, world } => {
                contact_capsule_capsule(link, &world[0], &world[1], local.radius)
            }
            Geometry::Cloud(_) => unreachable!("`contact` measures a point cloud itself"),
            Geometry::Cylinder(cylinder) => contact_capsule_cylinder(link, cylinder),
            Geometry::Polytope(poly) => {
                let (pose, axes) = (&self.parry_pose, AxesSource::Placed(poly.axes()));
                let (center, radius) = (&self.bound_world, self.bound_radius);
                match &poly.shape {
                    PolytopeShape::Cuboid(s) => {
                        contact_capsule_polytope(link, s, pose, (center, radius), axes)
                    }
                    PolytopeShape::Hull(s) => {
                        contact_capsule_polytope(link, s, pose, (center, radius), axes)
                    }
                }
            }
        }
    }
}
