//! # Link–obstacle distances
//!
//! The geometric half of the obstacle inequality (eq. 4/5): for every link and obstacle,
//! the signed distance, the critical point `C` on the link, the closest obstacle point `O`
//! and the unit normal from `O` towards `C`.
//!
//! The input is world-space geometry only — one [`LinkShape`] per link (the paper's links
//! are segments: capsules of radius 0), placed at the body poses by
//! [`update_placements`](crate::placement::update_placements) — so this module depends on
//! neither the robot nor the kinematics.
//!
//! ## Entry points
//!
//! | item | what it does |
//! |---|---|
//! | [`Scene`], [`Obstacle`], [`ObstacleShape`] | the obstacles; [`Scene::paper_window`], [`Scene::paper_point`]; [`Scene::set_pose`] moves one without allocating |
//! | [`ObstacleMotion`], [`Scene::set_velocity`], [`Scene::set_acceleration`] | how an obstacle moves now (for barriers that anticipate it) |
//! | [`ObstacleTrajectory`] | an obstacle moving along a line or a circle over a simulation |
//! | [`DistanceData::compute`] | all pairs of a control step; [`DistanceData::pairs`], [`DistanceData::min_distance`], [`DistanceData::min_pair`] |
//! | [`LinkShape`], [`Capsule`], [`LinkPolytope`] | the shape of a link (world coordinates once placed): a capsule, or a box / convex hull |
//! | [`Obstacle::contact`], [`Obstacle::distance`] | one link against one obstacle: the [`Proximity`], or its distance alone |
//! | [`contact_features`] | the features (vertex, edge, face) carrying a pair's closest points, and how they slide |
//! | [`contact_capsule_point`], [`contact_capsule_ball`], [`contact_capsule_segment`], [`contact_capsule_capsule`], [`contact_capsule_polyline`] | closed-form capsule queries |
//! | [`contact_capsule_cuboid`] | capsule against a box (GJK; separating axes when penetrating) |
//! | [`Obstacle::contact`] on a [`LinkPolytope`] | box / hull link against any obstacle (GJK; separating axes when penetrating) |
//! | [`contact_link_link`], [`distance_link_link`] | one link shape against another (a self-collision pair), by the same queries |
//! | [`DistanceData::with_self_pairs`] | the robot's own link pairs listed with the obstacle pairs, under the same cap |
//! | [`closest_points_segment_point`], [`closest_points_segment_segment`], [`distance_segment_point`], [`distance_segment_segment`], [`closest_point_triangle_point`], [`closest_points_segment_triangle`] | the underlying closed forms |
//!
//! Names follow parry: `distance_*` returns the distance alone, `contact_*` the signed
//! distance with both witnesses and the normal ([`Proximity`]), `closest_points_*` the
//! witnesses of unsigned cores.
//!
//! ## Conventions
//!
//! * Distances are signed: surface to surface, negative when penetrating. For a link with a
//!   radius, `C` lies on its surface: `C = axis point - radius · normal`.
//! * `C - O = distance · normal` always; `normal` is the way out, so a constraint row built
//!   on `normal` keeps its sign through contact.
//! * Geometry lives within `±`[`MAX_COORDINATE`] (1e6 m): there f64 keeps distances exact
//!   to well below a micrometre. Larger obstacles are refused, not answered wrongly.
//! * Degenerate configurations (zero-length links, an obstacle point on the axis, crossing
//!   or parallel segments) give finite, deterministic results, documented on
//!   [`closest_points_segment_segment`] and [`Proximity`]; never NaN.
//!
//! ## nalgebra outside, parry (glam) inside
//!
//! The public API uses nalgebra (`Point3<f64>`, `Vector3<f64>`, `Isometry3<f64>`), like the
//! rest of the crate. parry 0.31 computes with glam (`DVec3`, `DPose3`); obstacles keep
//! parry's shapes (`Ball`, `Segment`, `Capsule`, `Cuboid`, `ConvexPolyhedron`) and their
//! pose in glam form, and values are converted where a parry query is called (GJK for boxes
//! and hulls). The closed forms are our own, in nalgebra: they need signed distances,
//! a defined normal in every degenerate case and a continuous rule for parallel segments.

mod aabb;
mod bvh;
mod capsule_convex;
mod capsule_primitive;
mod convert;
mod data;
mod error;
mod feature;
mod link;
mod link_link;
mod link_polytope;
#[cfg(feature = "serde")]
mod link_polytope_serde;
mod motion;
mod obstacle;
mod point_cloud;
mod polytope_polytope;
mod proximity;
mod scene;
mod segment_point;
mod segment_segment;
mod segment_triangle;
pub mod selection;
mod trajectory;

pub use aabb::Aabb;
pub use capsule_convex::contact_capsule_cuboid;
pub use capsule_primitive::{
    contact_capsule_ball, contact_capsule_capsule, contact_capsule_point, contact_capsule_polyline,
    contact_capsule_segment,
};
pub use data::{DistanceData, Pair};
pub use error::SceneError;
pub(crate) use feature::plane_basis;
pub use feature::{contact_features, contact_features_link_link, ContactFeatures};
pub use link::{Capsule, LinkShape};
pub use link_link::{contact_link_link, distance_link_link};
pub use link_polytope::{ConvexModel, LinkPolytope, MAX_HULL_VERTICES};
pub use motion::ObstacleMotion;
pub use obstacle::{Obstacle, ObstacleShape, MAX_COORDINATE};
pub use proximity::Proximity;
pub use scene::{Scene, PAPER_POINT, PAPER_WINDOW_VERTICES};
pub use segment_point::{closest_points_segment_point, distance_segment_point};
pub use segment_segment::{
    closest_points_segment_segment, distance_segment_segment, SegmentSegmentClosest,
};
pub use segment_triangle::{closest_point_triangle_point, closest_points_segment_triangle};
pub use selection::PairSelection;
pub use trajectory::ObstacleTrajectory;
