//! Convex polytope against convex polytope (a box or hull link against a box or hull
//! obstacle): parry's GJK while they are apart, a separating-axis search for the
//! penetration depth once they overlap.
//!
//! The penetration of two polytopes is exact over a finite set of axes: the face normals of
//! both and the cross products of their edge directions. Those cross products number
//! `edges₁ × edges₂`; beyond [`MAX_EDGE_PAIRS`] only the face normals are tried, which gives
//! an upper bound on the depth along a direction that does separate the two (a conservative
//! answer, for overlaps of hulls only: two boxes have 9 pairs).
//!
//! Cost, measured on this project's loaded 2-core machine (criterion, `distance` group): a
//! 64-vertex hull link against a box takes about 5 µs apart (GJK) and 55 µs while they
//! overlap (the axis search over face normals); a box link about 2 µs either way.

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;

use crate::distance::convert::{point_from_glam, vector_to_glam};
use crate::distance::hull_vertices::HullVertices;
use crate::distance::link_polytope::LinkPolytope;
use crate::distance::polytope_features::AxesSource;
use crate::distance::proximity::{Proximity, DEGENERATE_DISTANCE};

/// Most edge–edge axes tried in a penetration query.
pub const MAX_EDGE_PAIRS: usize = 256;

/// One polytope placed in the world: its parry shape, its pose, an interior point and its
/// candidate separating axes in world coordinates.
#[derive(Clone, Copy)]
pub(crate) struct PlacedPolytope<'a, G: SupportMap + ?Sized> {
    pub shape: &'a G,
    pub pose: &'a Pose,
    pub center: Point3<f64>,
    /// Its candidate separating axes (read only once the two overlap).
    pub axes: AxesSource<'a>,
}

fn support<G: SupportMap + ?Sized>(p: &PlacedPolytope<'_, G>, dir: &Vector3<f64>) -> Point3<f64> {
    point_from_glam(p.shape.support_point(p.pose, vector_to_glam(dir)))
}

/// The range of `n · x` over a polytope, in one pass (a penetration query asks it of both
/// shapes for every candidate axis).
pub(crate) trait Extent {
    /// `(min, max)` of `n · x` over the shape placed at `pose`, `n` in world coordinates.
    fn extent(&self, pose: &Pose, n: &Vector3<f64>) -> (f64, f64);
}

fn extent_of_points(
    points: &[parry3d_f64::math::Vector],
    pose: &Pose,
    n: &Vector3<f64>,
) -> (f64, f64) {
    let local = pose.rotation.inverse() * vector_to_glam(n);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let d = local.dot(*p);
        lo = lo.min(d);
        hi = hi.max(d);
    }
    let shift = vector_to_glam(n).dot(pose.translation);
    (lo + shift, hi + shift)
}

impl Extent for parry3d_f64::shape::Cuboid {
    fn extent(&self, pose: &Pose, n: &Vector3<f64>) -> (f64, f64) {
        let local = pose.rotation.inverse() * vector_to_glam(n);
        let half = local.abs().dot(self.half_extents);
        let c = vector_to_glam(n).dot(pose.translation);
        (c - half, c + half)
    }
}

impl Extent for parry3d_f64::shape::ConvexPolyhedron {
    fn extent(&self, pose: &Pose, n: &Vector3<f64>) -> (f64, f64) {
        extent_of_points(self.points(), pose, n)
    }
}

impl Extent for HullVertices {
    fn extent(&self, pose: &Pose, n: &Vector3<f64>) -> (f64, f64) {
        extent_of_points(&self.0, pose, n)
    }
}

/// Link polytope `link` against obstacle polytope `obstacle`.
///
/// # Returns
/// Separate: GJK's closest points (`C` on the link, `O` on the obstacle), `normal` from `O`
/// to `C`. Overlapping: minus the penetration depth, `normal` the direction along which
/// moving the link separates them fastest, `C` the link's deepest point along `-normal`
/// and `O = C + depth · normal` on the obstacle's supporting plane.
///
/// # Performance
/// GJK on two hulls of `v₁`, `v₂` vertices: a few iterations of `O(v₁ + v₂)`. No allocation.
pub(crate) fn contact_polytope_polytope<G1, G2>(
    link: &PlacedPolytope<'_, G1>,
    obstacle: &PlacedPolytope<'_, G2>,
) -> Proximity
where
    G1: SupportMap + Extent + ?Sized,
    G2: SupportMap + Extent + ?Sized,
{
    contact_polytope_polytope_within(link, obstacle, f64::MAX)
        .expect("no distance is beyond f64::MAX")
}

/// [`contact_polytope_polytope`], or `None` as soon as GJK proves the two farther apart
/// than `max_dist`: a pair that a cutoff leaves out is not measured to convergence.
pub(crate) fn contact_polytope_polytope_within<G1, G2>(
    link: &PlacedPolytope<'_, G1>,
    obstacle: &PlacedPolytope<'_, G2>,
    max_dist: f64,
) -> Option<Proximity>
where
    G1: SupportMap + Extent + ?Sized,
    G2: SupportMap + Extent + ?Sized,
{
    match run_gjk(link, obstacle, max_dist, true) {
        GJKResult::NoIntersection(_) => None,
        GJKResult::ClosestPoints(p1, p2, _) => {
            // Witnesses in the link's frame.
            let c = point_from_glam(*link.pose * p1);
            let o = point_from_glam(*link.pose * p2);
            let diff = c - o;
            let d = diff.norm();
            if d > DEGENERATE_DISTANCE {
                return Some(Proximity {
                    distance: d,
                    link_point: c,
                    obstacle_point: o,
                    normal: diff / d,
                });
            }
            Some(penetration(link, obstacle))
        }
        _ => Some(penetration(link, obstacle)),
    }
}

/// `true` unless GJK proves `link` and `obstacle` farther apart than `max_dist`: the
/// decision a validity check needs, without the witnesses or a penetration depth.
///
/// GJK's support along its search direction bounds the distance from below; the search
/// stops as soon as that bound passes `max_dist` (apart), or its upper bound falls to
/// `max_dist` or the two overlap (within). At convergence within GJK's tolerance of
/// `max_dist` it answers "within": a margin is never passed by rounding.
///
/// # Performance
/// A few GJK iterations of `O(v₁ + v₂)`, usually fewer than
/// [`contact_polytope_polytope`] needs; no allocation.
pub(crate) fn within_polytope_polytope<G1, G2>(
    link: &PlacedPolytope<'_, G1>,
    obstacle: &PlacedPolytope<'_, G2>,
    max_dist: f64,
) -> bool
where
    G1: SupportMap + ?Sized,
    G2: SupportMap + ?Sized,
{
    !matches!(
        run_gjk(link, obstacle, max_dist, false),
        GJKResult::NoIntersection(_)
    )
}

/// Parry's GJK between the two, in the link's frame, started along the line between their
/// frames' origins: its witnesses (`exact_dist`) or only its verdict, stopped once the
/// distance is proved beyond `max_dist`.
fn run_gjk<G1, G2>(
    link: &PlacedPolytope<'_, G1>,
    obstacle: &PlacedPolytope<'_, G2>,
    max_dist: f64,
    exact_dist: bool,
) -> GJKResult
where
    G1: SupportMap + ?Sized,
    G2: SupportMap + ?Sized,
{
    let pos12 = link.pose.inverse() * *obstacle.pose;
    let mut simplex = VoronoiSimplex::new();
    let init = (pos12.translation)
        .try_normalize()
        .unwrap_or(parry3d_f64::math::Vector::X);
    simplex.reset(CsoPoint::from_shapes(
        &pos12,
        link.shape,
        obstacle.shape,
        init,
    ));
    gjk::closest_points(
        &pos12,
        link.shape,
        obstacle.shape,
        max_dist,
        exact_dist,
        &mut simplex,
    )
}

/// `$body` with `$placed` bound to the link polytope `$link` as a [`PlacedPolytope`] of
/// its own parry shape (one arm per kind of shape, so the query is monomorphised for each).
macro_rules! with_placed_link {
    ($link:expr, |$placed:ident| $body:expr) => {{
        let link: &$crate::distance::link_polytope::LinkPolytope = $link;
        let (pose, center, axes) = (
            link.parry_pose(),
            link.pose() * link.model_center(),
            $crate::distance::polytope_features::AxesSource::Link(link),
        );
        use $crate::distance::link_polytope::PolytopeKind;
        use $crate::distance::query::contact_polytope_polytope::PlacedPolytope;
        match link.kind() {
            PolytopeKind::Cuboid(shape) => {
                let $placed = &PlacedPolytope {
                    shape,
                    pose,
                    center,
                    axes,
                };
                $body
            }
            PolytopeKind::Polyhedron(shape) => {
                let $placed = &PlacedPolytope {
                    shape,
                    pose,
                    center,
                    axes,
                };
                $body
            }
            PolytopeKind::Flat(shape) => {
                let $placed = &PlacedPolytope {
                    shape,
                    pose,
                    center,
                    axes,
                };
                $body
            }
        }
    }};
}
pub(crate) use with_placed_link;

/// `$body` with `$placed` bound to the box or hull obstacle `$obstacle` (its geometry
/// `$poly`) as a [`PlacedPolytope`] of its own parry shape.
macro_rules! with_placed_obstacle {
    ($obstacle:expr, $poly:expr, |$placed:ident| $body:expr) => {{
        use $crate::distance::obstacle_geometry::PolytopeShape;
        use $crate::distance::polytope_features::AxesSource;
        use $crate::distance::query::contact_polytope_polytope::PlacedPolytope;
        let (pose, center, axes) = (
            &$obstacle.parry_pose,
            $obstacle.bound_world,
            AxesSource::Placed($poly.axes()),
        );
        match &$poly.shape {
            PolytopeShape::Cuboid(shape) => {
                let $placed = &PlacedPolytope {
                    shape,
                    pose,
                    center,
                    axes,
                };
                $body
            }
            PolytopeShape::Hull(shape) => {
                let $placed = &PlacedPolytope {
                    shape,
                    pose,
                    center,
                    axes,
                };
                $body
            }
        }
    }};
}
pub(crate) use with_placed_obstacle;

/// A bare polytope link (its radius not added) against a placed polytope `other` (an
/// obstacle's box or hull, or a second link's polytope): [`contact_polytope_polytope`] with
/// the link's own parry shape.
pub(crate) fn contact_link_polytope_placed<G2>(
    link: &LinkPolytope,
    other: &PlacedPolytope<'_, G2>,
) -> Proximity
where
    G2: SupportMap + Extent + ?Sized,
{
    with_placed_link!(link, |placed| contact_polytope_polytope(placed, other))
}

/// [`contact_link_polytope_placed`], `None` once proved farther apart than `max_dist`
/// ([`contact_polytope_polytope_within`]).
pub(crate) fn contact_link_polytope_placed_within<G2>(
    link: &LinkPolytope,
    other: &PlacedPolytope<'_, G2>,
    max_dist: f64,
) -> Option<Proximity>
where
    G2: SupportMap + Extent + ?Sized,
{
    with_placed_link!(link, |placed| contact_polytope_polytope_within(
        placed, other, max_dist
    ))
}

/// A bare polytope link against a placed polytope `other`: [`within_polytope_polytope`]
/// with the link's own parry shape.
pub(crate) fn within_link_polytope_placed<G2>(
    link: &LinkPolytope,
    other: &PlacedPolytope<'_, G2>,
    max_dist: f64,
) -> bool
where
    G2: SupportMap + ?Sized,
{
    with_placed_link!(link, |placed| within_polytope_polytope(
        placed, other, max_dist
    ))
}

/// The smallest translation of the link along one candidate axis that separates it from
/// the obstacle.
fn penetration<G1, G2>(
    link: &PlacedPolytope<'_, G1>,
    obstacle: &PlacedPolytope<'_, G2>,
) -> Proximity
where
    G1: SupportMap + Extent + ?Sized,
    G2: SupportMap + Extent + ?Sized,
{
    let (link_axes, obstacle_axes) = (link.axes.get(), obstacle.axes.get());
    let mut best = (f64::INFINITY, Vector3::zeros());
    let mut consider = |n: Vector3<f64>| {
        let (link_lo, link_hi) = link.shape.extent(link.pose, &n);
        let (obs_lo, obs_hi) = obstacle.shape.extent(obstacle.pose, &n);
        // Lift the link along ±n until its lowest point clears the obstacle's highest.
        for (depth, n) in [(obs_hi - link_lo, n), (link_hi - obs_lo, -n)] {
            if depth < best.0 {
                best = (depth, n);
            }
        }
    };
    // Face normals: the supporting planes' (unit) normals.
    for plane in link_axes.planes.iter().chain(obstacle_axes.planes) {
        consider(plane.normal);
    }
    if link_axes.edge_dirs.len() * obstacle_axes.edge_dirs.len() <= MAX_EDGE_PAIRS {
        for e1 in link_axes.edge_dirs {
            for e2 in obstacle_axes.edge_dirs {
                let c = e1.cross(e2);
                let cc = c.norm_squared();
                if cc > 1e-12 * e1.norm_squared() * e2.norm_squared() && cc > 0.0 {
                    consider(c / cc.sqrt());
                }
            }
        }
    }
    let (depth, n) = if best.0.is_finite() {
        (best.0.max(0.0), best.1)
    } else {
        // No usable axis (flat shapes without faces): from the obstacle's centre out.
        let d = link.center - obstacle.center;
        let n = d.try_normalize(1e-300).unwrap_or_else(Vector3::z);
        (0.0, n)
    };
    let c = support(link, &-n);
    Proximity {
        distance: -depth,
        link_point: c,
        obstacle_point: c + n * depth,
        normal: n,
    }
}

/// The proximity `p` of a query that had the roles swapped (the link as the "obstacle"),
/// seen from the link.
#[inline]
pub(crate) fn swapped(p: Proximity) -> Proximity {
    Proximity {
        distance: p.distance,
        link_point: p.obstacle_point,
        obstacle_point: p.link_point,
        normal: -p.normal,
    }
}
