//! A polytope link (a box or hull) against an obstacle with a point or segment core (point,
//! ball, segment, capsule, window edge): the capsule–polytope query with the roles swapped,
//! then the link's own radius.

use super::contact_capsule_polytope::contact_capsule_polytope;
use super::contact_polytope_polytope::swapped;
use crate::distance::link::Capsule;
use crate::distance::link_polytope::{LinkPolytope, PolytopeKind};
use crate::distance::polytope_features::AxesSource;
use crate::distance::proximity::Proximity;
use nalgebra::Point3;

/// A bare polytope link (its radius not added) against an obstacle capsule `core`: the
/// capsule–polytope query with the roles swapped.
pub(crate) fn polytope_around(link: &LinkPolytope, core: &Capsule) -> Proximity {
    let center = link.pose() * link.model_center();
    let bound = (&center, link.bounding_sphere().1);
    let (pose, axes) = (link.parry_pose(), AxesSource::Link(link));
    let p = match link.kind() {
        PolytopeKind::Cuboid(s) => contact_capsule_polytope(core, s, pose, bound, axes),
        PolytopeKind::Polyhedron(s) => contact_capsule_polytope(core, s, pose, bound, axes),
        PolytopeKind::Flat(s) => contact_capsule_polytope(core, s, pose, bound, axes),
    };
    swapped(p)
}

/// A polytope link against a ball of `radius` around `center` (world coordinates), as
/// against a sphere obstacle: the swapped capsule–polytope query, then the link's radius.
pub(crate) fn contact_polytope_ball(
    link: &LinkPolytope,
    center: &Point3<f64>,
    radius: f64,
) -> Proximity {
    let p = polytope_around(link, &Capsule::new(*center, *center, radius));
    grown(p, link.total_radius())
}

/// The proximity of a bare link grown by `radius`: the same witnesses, the link's surface
/// `radius` nearer.
#[inline]
pub(crate) fn grown(p: Proximity, radius: f64) -> Proximity {
    Proximity {
        distance: p.distance - radius,
        link_point: p.link_point - p.normal * radius,
        ..p
    }
}
