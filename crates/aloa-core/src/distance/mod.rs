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
//! | [`Scene`], [`Obstacle`], [`ObstacleShape`] | the obstacles (point, segment, window, sphere, box, capsule, cylinder, convex hull, point cloud); [`Scene::paper_window`], [`Scene::paper_point`]; [`Scene::set_pose`] moves one without allocating |
//! | [`ObstacleMotion`], [`Scene::set_velocity`], [`Scene::set_acceleration`] | how an obstacle moves now (for barriers that anticipate it) |
//! | [`ObstacleTrajectory`] | an obstacle moving along a line or a circle over a simulation |
//! | [`DistanceData::compute`] | all pairs of a control step; [`DistanceData::pairs`], [`DistanceData::min_distance`], [`DistanceData::min_pair`] |
//! | [`selection`], [`PairSelection`] | which pairs a step lists, a point cloud's among them, and what that guarantees |
//! | [`LinkShape`], [`Capsule`], [`LinkPolytope`] | the shape of a link (world coordinates once placed): a capsule, or a box / convex hull |
//! | [`Obstacle::contact`], [`Obstacle::distance`] | one link against one obstacle: the [`Proximity`], or its distance alone |
//! | [`query`] | every query, one file per pair of shapes (`contact_capsule_cylinder`, `distance_segment_point`, ...), listed there |
//! | [`contact_features`] | the features (vertex, edge, face, a cylinder's side, cap or rim) carrying a pair's closest points, and how they slide |
//! | [`Cylinder`] | a placed cylinder's point projection and support function |
//! | [`contact_link_link`], [`distance_link_link`] | one link shape against another (a self-collision pair), by the same queries |
//! | [`DistanceData::with_self_pairs`] | the robot's own link pairs listed with the obstacle pairs, under the same cap |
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
//! pose in glam form, and values are converted where a parry query is called (GJK for boxes,
//! hulls, and polytope links against cylinders). The closed forms are our own, in nalgebra: they need signed distances,
//! a defined normal in every degenerate case and a continuous rule for parallel segments.

mod aabb;
mod bvh;
mod candidates;
mod cloud_points;
mod cloud_urgency;
mod convert;
mod cylinder;
mod data;
mod error;
mod feature;
mod hull_vertices;
mod link;
mod link_motion;
mod link_polytope;
#[cfg(feature = "serde")]
mod link_polytope_serde;
mod lower_bounds;
mod margin_test;
mod motion;
mod obstacle;
mod obstacle_geometry;
mod pair;
mod placed_axes;
mod polytope_features;
mod proximity;
pub mod query;
mod scene;
pub mod selection;
mod trajectory;
mod validation;

pub use aabb::Aabb;
pub use cylinder::{Cylinder, CylinderFeature, CylinderProjection};
pub use data::DistanceData;
pub use error::SceneError;
pub(crate) use feature::plane_basis;
pub use feature::{contact_features, contact_features_link_link, ContactFeatures};
pub use link::{Capsule, LinkShape};
pub use link_motion::LinkMotion;
pub use link_polytope::{ConvexModel, LinkPolytope, MAX_HULL_VERTICES};
pub use margin_test::PairWithin;
pub use motion::ObstacleMotion;
pub use obstacle::{Obstacle, ObstacleShape};
pub use pair::Pair;
pub use proximity::Proximity;
pub use query::{
    closest_point_triangle_point, closest_points_segment_point, closest_points_segment_segment,
    closest_points_segment_triangle, contact_capsule_ball, contact_capsule_capsule,
    contact_capsule_cuboid, contact_capsule_cylinder, contact_capsule_point,
    contact_capsule_polyline, contact_capsule_segment, contact_link_link, distance_link_link,
    distance_segment_point, distance_segment_segment, SegmentSegmentClosest,
};
pub use scene::{Scene, PAPER_POINT, PAPER_WINDOW_VERTICES};
pub use selection::PairSelection;
pub use trajectory::ObstacleTrajectory;
pub use validation::MAX_COORDINATE;
