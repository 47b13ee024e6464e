//! Is a link closer than a margin to an obstacle, or to another link? The decision a
//! state validity check needs, and nothing more: no witnesses, no penetration depth.
//!
//! Two polytopes (a hull or box link against a box or hull obstacle, or two such links)
//! are decided by GJK stopped early ([`within_polytope_polytope`]): a planner's states are
//! mostly either far from everything or overlapping something, and neither needs GJK to
//! converge or a separating-axis search for the depth. Every other pair of shapes is
//! measured by its exact query ([`Obstacle::contact`], [`contact_link_link`]) and compared.
//!
//! Rounding errs one way only: a pair within GJK's tolerance of the margin counts as
//! within it.

use std::cmp::Ordering;

use super::contact_link_link::contact_link_link;
use super::contact_polytope_polytope::{
    with_placed_link, with_placed_obstacle, within_link_polytope_placed,
};
use crate::distance::link::LinkShape;
use crate::distance::obstacle::Obstacle;
use crate::distance::obstacle_geometry::Geometry;

impl Obstacle {
    /// `true` if `link` may be closer than `margin` to this obstacle (signed distance,
    /// the link's radius included); `false` only when it is proved at least that far.
    pub(crate) fn is_within(&self, link: &LinkShape, margin: f64) -> bool {
        match (&self.geometry, link) {
            (Geometry::Cloud(cloud), _) => self
                .cloud_nearest(cloud, link, margin, &[], 0.0)
                .is_some_and(|hit| self.cloud_contact(link, &hit).distance < margin),
            (Geometry::Polytope(poly), LinkShape::Polytope(p)) => {
                let max_dist = margin + p.total_radius();
                with_placed_obstacle!(self, poly, |placed| within_link_polytope_placed(
                    p, placed, max_dist
                ))
            }
            _ => closer(self.contact(link).distance, margin),
        }
    }
}

/// `true` if links `a` and `b` may be closer than `margin` (signed distance, both radii
/// included); `false` only when they are proved at least that far apart.
pub(crate) fn is_within_link_link(a: &LinkShape, b: &LinkShape, margin: f64) -> bool {
    match (a, b) {
        (LinkShape::Polytope(pa), LinkShape::Polytope(pb)) => {
            let max_dist = margin + pa.total_radius() + pb.total_radius();
            with_placed_link!(pb, |other| within_link_polytope_placed(pa, other, max_dist))
        }
        _ => closer(contact_link_link(a, b).distance, margin),
    }
}

/// `distance < margin`, and a NaN distance counts as closer (never passed as clear).
fn closer(distance: f64, margin: f64) -> bool {
    !matches!(
        distance.partial_cmp(&margin),
        Some(Ordering::Greater | Ordering::Equal)
    )
}
