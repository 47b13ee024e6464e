//! One link shape against another: the distance of a self-collision pair.
//!
//! The same queries as a link against an obstacle, with the second link in the obstacle's
//! place: capsule–capsule by the segment–segment closed form, capsule–polytope by the
//! capsule–polytope GJK (roles swapped when the polytope is the first link), and
//! polytope–polytope by the polytope GJK with its separating-axis penetration. No query of
//! its own: each case calls the one the link–obstacle pairs use.
//!
//! The result is a [`Proximity`] in the usual conventions, seen from the first link:
//! `link_point` on the first link's surface, `obstacle_point` on the second's, `normal`
//! from the second towards the first (the way out when they overlap), and
//! `link_point − obstacle_point = distance · normal`.

use super::contact_capsule_capsule::contact_capsule_capsule;
use super::contact_capsule_polytope::contact_capsule_polytope;
use super::contact_polytope_capsule::{grown, polytope_around};
use super::contact_polytope_polytope::{
    contact_link_polytope_placed, contact_link_polytope_placed_within, with_placed_link,
};
use crate::distance::link::{Capsule, LinkShape};
use crate::distance::link_polytope::{LinkPolytope, PolytopeKind};
use crate::distance::polytope_features::AxesSource;
use crate::distance::proximity::Proximity;

/// Signed distance between two link shapes, with witnesses (module documentation).
///
/// # Arguments
/// * `link` — the first link's shape, world coordinates (the pair's `link`).
/// * `other` — the second link's shape, world coordinates (the pair's `other_link`).
///
/// # Returns
/// The [`Proximity`] seen from `link`: `C` on `link`, `O` on `other`, the normal from `O`
/// towards `C`. Swapping the arguments swaps the witnesses and negates the normal (up to
/// the tie-breaking of degenerate configurations).
///
/// # Performance
/// Two capsules: one closed form, 10–20 ns. A capsule and a box or hull: one GJK, a few
/// hundred ns. Two polytopes: one GJK apart (a few µs for 64-vertex hulls), the
/// separating-axis search over face normals and edge pairs when they overlap. No
/// allocation.
pub fn contact_link_link(link: &LinkShape, other: &LinkShape) -> Proximity {
    match (link, other) {
        (LinkShape::Capsule(a), LinkShape::Capsule(b)) => {
            contact_capsule_capsule(a, &b.a, &b.b, b.radius)
        }
        (LinkShape::Capsule(a), LinkShape::Polytope(b)) => {
            grow_other(capsule_polytope(a, b), b.total_radius())
        }
        (LinkShape::Polytope(a), LinkShape::Capsule(b)) => {
            grown(polytope_around(a, b), a.total_radius())
        }
        (LinkShape::Polytope(a), LinkShape::Polytope(b)) => grow_other(
            grown(polytope_polytope(a, b), a.total_radius()),
            b.total_radius(),
        ),
    }
}

/// [`contact_link_link`], or `None` when two polytope links are proved at least
/// `max_distance` apart before GJK converges; every other pair is measured.
pub(crate) fn contact_link_link_within(
    link: &LinkShape,
    other: &LinkShape,
    max_distance: f64,
) -> Option<Proximity> {
    match (link, other) {
        (LinkShape::Polytope(a), LinkShape::Polytope(b)) => {
            let (ra, rb) = (a.total_radius(), b.total_radius());
            with_placed_link!(b, |placed| contact_link_polytope_placed_within(
                a,
                placed,
                max_distance + ra + rb
            ))
            .map(|bare| grow_other(grown(bare, ra), rb))
        }
        _ => Some(contact_link_link(link, other)),
    }
}

/// The signed distance of [`contact_link_link`] alone.
#[inline]
pub fn distance_link_link(link: &LinkShape, other: &LinkShape) -> f64 {
    contact_link_link(link, other).distance
}

/// A capsule against a bare polytope (its radius not added).
fn capsule_polytope(a: &Capsule, b: &LinkPolytope) -> Proximity {
    let center = b.pose() * b.model_center();
    let bound = (&center, b.bounding_sphere().1);
    let (pose, axes) = (b.parry_pose(), AxesSource::Link(b));
    match b.kind() {
        PolytopeKind::Cuboid(s) => contact_capsule_polytope(a, s, pose, bound, axes),
        PolytopeKind::Polyhedron(s) => contact_capsule_polytope(a, s, pose, bound, axes),
        PolytopeKind::Flat(s) => contact_capsule_polytope(a, s, pose, bound, axes),
    }
}

/// Two bare polytopes (their radii not added).
fn polytope_polytope(a: &LinkPolytope, b: &LinkPolytope) -> Proximity {
    with_placed_link!(b, |other| contact_link_polytope_placed(a, other))
}

/// The second shape grown by `r`.
#[inline]
fn grow_other(p: Proximity, r: f64) -> Proximity {
    Proximity {
        distance: p.distance - r,
        obstacle_point: p.obstacle_point + p.normal * r,
        ..p
    }
}
