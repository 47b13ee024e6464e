//! Link capsule against a convex shape with a support map (box, convex hull), by parry's
//! GJK for the separated case and EPA for penetration.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{Cuboid, Segment, SupportMap};

use super::convert::{
    point_from_glam, point_to_glam, pose_to_glam, vector_from_glam, vector_to_glam,
};
use super::link::LinkCapsule;
use super::proximity::{fallback_normal, Proximity, DEGENERATE_DISTANCE};

/// Reusable buffers for the GJK/EPA queries.
///
/// GJK itself works on the stack; EPA (run only when a link's axis enters a box or hull)
/// keeps growable buffers, which this scratch holds so that repeated queries reuse them.
/// A first penetration, or one needing a larger polytope than any before, may allocate;
/// [`DistanceData::new`](super::DistanceData::new) runs one penetration per convex obstacle
/// up front to warm them.
#[derive(Default)]
pub struct ConvexScratch {
    simplex: VoronoiSimplex,
    epa: EPA,
}

impl ConvexScratch {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for ConvexScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvexScratch").finish_non_exhaustive()
    }
}

/// Link capsule against an oriented box.
///
/// # Arguments
/// * `link` — the link capsule, world coordinates.
/// * `pose` — the box's pose (its centre and axes) in the world.
/// * `half_extents` — half side lengths along the box's axes, `>= 0`.
/// * `scratch` — reusable GJK/EPA buffers.
///
/// # Returns
/// As [`distance_capsule_convex`]-style queries: the signed distance with witnesses.
///
/// # Performance
/// GJK on a segment and a box: typically 0.1–0.3 µs; EPA when the axis enters the box.
pub fn distance_capsule_cuboid(
    link: &LinkCapsule,
    pose: &Isometry3<f64>,
    half_extents: &Vector3<f64>,
    scratch: &mut ConvexScratch,
) -> Proximity {
    let cuboid = Cuboid::new(vector_to_glam(half_extents));
    distance_capsule_support_map(
        link,
        &cuboid,
        &pose_to_glam(pose),
        &Point3::from(pose.translation.vector),
        scratch,
    )
}

/// Link capsule against any parry support-mapped shape placed at `pose` (glam types: this
/// is the boundary with parry, kept crate-private).
///
/// The link's axis is a parry [`Segment`] in world coordinates, so GJK reports its witnesses
/// in the world directly. `center` is a point inside the shape, used only to orient the
/// normal in the degenerate fallbacks.
pub(crate) fn distance_capsule_support_map<G: SupportMap + ?Sized>(
    link: &LinkCapsule,
    shape: &G,
    pose: &Pose,
    center: &Point3<f64>,
    scratch: &mut ConvexScratch,
) -> Proximity {
    let seg = Segment::new(point_to_glam(&link.a), point_to_glam(&link.b));
    let link_dir = link.b - link.a;
    let mid = nalgebra::center(&link.a, &link.b);
    let hint = mid - center;

    let init_dir = (pose.translation - seg.a)
        .try_normalize()
        .unwrap_or(Vector::X);
    scratch
        .simplex
        .reset(CsoPoint::from_shapes(pose, &seg, shape, init_dir));
    match gjk::closest_points(pose, &seg, shape, f64::MAX, true, &mut scratch.simplex) {
        GJKResult::ClosestPoints(p1, p2, dir) => {
            let (c, o) = (point_from_glam(p1), point_from_glam(p2));
            let diff = c - o;
            let d0 = diff.norm();
            // `dir` points from the link to the shape; the way out is its opposite.
            let normal = if d0 > DEGENERATE_DISTANCE {
                diff / d0
            } else {
                let n = -vector_from_glam(dir);
                if n.norm_squared() > 0.5 {
                    n.normalize()
                } else {
                    fallback_normal(&link_dir, &Vector3::zeros(), &hint)
                }
            };
            with_radius(c, o, d0, normal, link.radius)
        }
        GJKResult::Intersection => {
            match scratch
                .epa
                .closest_points(pose, &seg, shape, &scratch.simplex)
            {
                Some((p1, p2, n1)) => {
                    let (c, o) = (point_from_glam(p1), point_from_glam(p2));
                    let n1 = vector_from_glam(n1);
                    // EPA's n1 is the link's outward normal, towards the shape; the
                    // penetration depth is -(p2 - p1)·n1 >= 0.
                    let depth = (c - o).dot(&n1).max(0.0);
                    let normal = -n1;
                    with_radius(c, o, -depth, normal, link.radius)
                }
                // EPA gives up only in near-touching degenerate configurations: report a
                // touching contact at the axis point nearest the shape's centre.
                None => touching_fallback(link, center, &hint),
            }
        }
        // Unreachable with max_dist = f64::MAX and exact_dist = true; kept finite anyway.
        GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => {
            touching_fallback(link, center, &hint)
        }
    }
}

#[inline]
fn with_radius(
    axis_point: Point3<f64>,
    obstacle_point: Point3<f64>,
    axis_distance: f64,
    normal: Vector3<f64>,
    radius: f64,
) -> Proximity {
    Proximity {
        distance: axis_distance - radius,
        link_point: axis_point - normal * radius,
        obstacle_point,
        normal,
    }
}

fn touching_fallback(link: &LinkCapsule, center: &Point3<f64>, hint: &Vector3<f64>) -> Proximity {
    let (_, c) = super::segment_point::closest_points_segment_point(&link.a, &link.b, center);
    let normal = fallback_normal(&(link.b - link.a), &Vector3::zeros(), hint);
    with_radius(c, c, 0.0, normal, link.radius)
}

/// Runs one penetrating query against `shape` so that EPA's buffers reach a working size
/// before the control loop starts.
pub(crate) fn warm_up<G: SupportMap + ?Sized>(
    shape: &G,
    pose: &Pose,
    center: &Point3<f64>,
    scratch: &mut ConvexScratch,
) {
    let through = LinkCapsule::segment(
        center - Vector3::new(1e-3, 2e-3, 3e-3),
        center + Vector3::new(1e-3, 2e-3, 3e-3),
    );
    let _ = distance_capsule_support_map(&through, shape, pose, center, scratch);
}
