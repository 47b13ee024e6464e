//! # The distance queries, one file per pair of shapes
//!
//! Named as parry names its own: `<op>_<shape1>_<shape2>`, the link's shape first.
//! `distance_*` returns the distance alone, `contact_*` the signed distance with both
//! witnesses and the normal ([`Proximity`](super::Proximity)), `closest_points_*` the
//! witnesses of unsigned cores.
//!
//! | file | entry points | how |
//! |---|---|---|
//! | `distance_segment_point.rs` | [`closest_points_segment_point`], [`distance_segment_point`] | closed form |
//! | `distance_segment_segment.rs` | [`closest_points_segment_segment`], [`distance_segment_segment`] | closed form (Ericson §5.1.9), a continuous rule for parallel segments |
//! | `closest_points_segment_triangle.rs` | [`closest_point_triangle_point`], [`closest_points_segment_triangle`] | closed forms, the exact fallback of GJK |
//! | `contact_capsule_ball.rs` | [`contact_capsule_ball`], [`contact_capsule_point`] | closed form |
//! | `contact_capsule_capsule.rs` | [`contact_capsule_capsule`], [`contact_capsule_segment`], [`contact_capsule_polyline`] | closed form (a window: its nearest edge) |
//! | `contact_capsule_polytope.rs` | [`contact_capsule_cuboid`], `contact_capsule_polytope` | GJK apart, separating axes inside |
//! | `contact_capsule_cylinder.rs` | [`contact_capsule_cylinder`] | a 1-D convex minimisation apart, the cylinder's separating directions inside |
//! | `contact_polytope_capsule.rs` | `polytope_around`, `contact_polytope_ball` | the capsule queries with the roles swapped |
//! | `contact_polytope_polytope.rs` | `contact_polytope_polytope` | GJK apart, face normals and edge pairs inside |
//! | `contact_polytope_cylinder.rs` | `contact_polytope_cylinder` | GJK apart (certified), the cylinder's separating directions inside |
//! | `contact_link_obstacle.rs` | [`Obstacle::contact`](super::Obstacle::contact), [`Obstacle::distance`](super::Obstacle::distance) | picks the query for a link's and an obstacle's shapes |
//! | `contact_link_point_cloud.rs` | the cloud searches of [`DistanceData`](super::DistanceData) | branch and bound, or one best-first traversal (the barrier rule's picks), over the cloud's tree; each point a ball |
//! | `contact_link_link.rs` | [`contact_link_link`], [`distance_link_link`] | a self-collision pair, by the queries above |
//!
//! The closed forms are our own (in nalgebra): they need signed distances, a defined normal
//! in every degenerate case and a continuous rule for parallel segments. GJK is parry's
//! (glam), called through the conversions of `convert.rs`.

mod closest_points_segment_triangle;
mod contact_capsule_ball;
mod contact_capsule_capsule;
mod contact_capsule_cylinder;
mod contact_capsule_polytope;
mod contact_link_link;
mod contact_link_obstacle;
mod contact_link_point_cloud;
mod contact_polytope_capsule;
mod contact_polytope_cylinder;
pub(crate) mod contact_polytope_polytope;
mod distance_segment_point;
mod distance_segment_segment;
pub(crate) mod within_margin;

pub use closest_points_segment_triangle::{
    closest_point_triangle_point, closest_points_segment_triangle,
};
pub use contact_capsule_ball::{contact_capsule_ball, contact_capsule_point};
pub use contact_capsule_capsule::{
    contact_capsule_capsule, contact_capsule_polyline, contact_capsule_segment,
};
pub use contact_capsule_cylinder::contact_capsule_cylinder;
pub use contact_capsule_polytope::contact_capsule_cuboid;
pub(crate) use contact_link_link::contact_link_link_within;
pub use contact_link_link::{contact_link_link, distance_link_link};
pub(crate) use contact_polytope_capsule::contact_polytope_ball;
pub use distance_segment_point::{closest_points_segment_point, distance_segment_point};
pub use distance_segment_segment::{
    closest_points_segment_segment, distance_segment_segment, SegmentSegmentClosest,
};
