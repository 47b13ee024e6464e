//! Link capsule against a convex polytope (box, convex hull): parry's GJK while the link's
//! axis is outside, and a separating-axis search for the penetration depth once it is
//! inside.
//!
//! Why not parry's EPA for penetration: it returns a zero depth with an arbitrary normal
//! when the GJK simplex is degenerate, which is exactly the symmetric case of an axis
//! through a box's centre, and it allocates. For a polytope and a segment the penetration
//! depth is exact on a finite set of axes — the faces of their Minkowski difference: the
//! polytope's outward face normals, and `e × d` for each polytope edge `e` on the
//! silhouette seen along the segment's direction `d` — so we take the minimum over those.
//! Each candidate's support value is known without a search (a face's plane offset, a
//! silhouette edge's own point), so a query costs O(faces + edges), not O(faces · vertices):
//! a hull of thousands of points stays in microseconds.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{Cuboid, Segment, SupportMap};

use super::closest_points_segment_triangle::closest_points_segment_triangle;
use super::distance_segment_point::closest_points_segment_point;
use crate::distance::convert::{
    point_from_glam, point_to_glam, pose_to_glam, vector_from_glam, vector_to_glam,
};
use crate::distance::link::Capsule;
use crate::distance::polytope_features::{box_features, box_triangles, AxesSource, SatAxes};
use crate::distance::proximity::{fallback_normal, Proximity, DEGENERATE_DISTANCE};

/// Link capsule against an oriented box.
///
/// # Arguments
/// * `link` — the link capsule, world coordinates.
/// * `pose` — the box's pose (its centre and axes) in the world.
/// * `half_extents` — half side lengths along the box's axes, `>= 0`.
///
/// # Returns
/// The signed distance with witnesses. Outside: GJK's closest points (relative accuracy
/// about 1e-7). Axis inside the box: the exact penetration depth along the best of the 6
/// face normals and the cross products of the axis with the silhouette edges, `normal` that
/// axis, `C` the link's deepest point and `O = C + depth · normal` on the box's supporting
/// plane.
///
/// # Performance
/// GJK on a segment and a box: typically 0.1–0.3 µs. No allocation.
pub fn contact_capsule_cuboid(
    link: &Capsule,
    pose: &Isometry3<f64>,
    half_extents: &Vector3<f64>,
) -> Proximity {
    let cuboid = Cuboid::new(vector_to_glam(half_extents));
    let (planes, edges) = box_features(half_extents);
    let planes = planes.map(|p| p.transformed(pose));
    let edges = edges.map(|e| e.transformed(pose));
    let triangles = box_triangles(half_extents).map(|t| t.map(|p| pose * p));
    let dirs = [Vector3::x(), Vector3::y(), Vector3::z()].map(|a| pose.rotation * a);
    let sat = SatAxes {
        planes: &planes,
        edges: &edges,
        triangles: &triangles,
        edge_dirs: &dirs,
    };
    contact_capsule_polytope(
        link,
        &cuboid,
        &pose_to_glam(pose),
        (&Point3::from(pose.translation.vector), half_extents.norm()),
        AxesSource::Placed(sat),
    )
}

/// A support map scaled by `factor` about its frame's origin.
struct Scaled<'a, G: ?Sized> {
    shape: &'a G,
    factor: f64,
}

impl<G: SupportMap + ?Sized> SupportMap for Scaled<'_, G> {
    #[inline]
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.shape.local_support_point(dir) * self.factor
    }
}

/// Link capsule against a support-mapped polytope placed at `pose` (glam types: this is
/// the boundary with parry, kept crate-private).
///
/// `bound` is a sphere `(centre, radius)` around the polytope; its centre, inside it,
/// breaks ties.
///
/// GJK runs on the pair moved to that centre and scaled to unit size: parry's simplex
/// drops points closer than `√(10 ε)` and triangles of less area than `10 ε` in absolute
/// terms, which for a link and a polytope micrometres across is all of them (a distance of
/// 6.6e-6 m reported for 1.4e-9). Scaled, the query is the same at every size; the
/// witnesses are mapped back.
pub(crate) fn contact_capsule_polytope<G: SupportMap + ?Sized>(
    link: &Capsule,
    shape: &G,
    pose: &Pose,
    bound: (&Point3<f64>, f64),
    axes: AxesSource<'_>,
) -> Proximity {
    let (center, radius) = bound;
    let size = radius.max((link.b - link.a).norm());
    let factor = if size > 0.0 { 1.0 / size } else { 1.0 };
    let to_unit = |p: &Point3<f64>| point_to_glam(&Point3::from((p - center) * factor));
    let seg = Segment::new(to_unit(&link.a), to_unit(&link.b));
    let unit_pose = Pose {
        translation: (pose.translation - point_to_glam(center)) * factor,
        rotation: pose.rotation,
    };
    let unit_shape = Scaled { shape, factor };
    let mut simplex = VoronoiSimplex::new();
    let init_dir = (unit_pose.translation - seg.a)
        .try_normalize()
        .unwrap_or(Vector::X);
    simplex.reset(CsoPoint::from_shapes(
        &unit_pose,
        &seg,
        &unit_shape,
        init_dir,
    ));
    let from_unit = |p: Vector| point_from_glam(p / factor) + center.coords;
    match gjk::closest_points(&unit_pose, &seg, &unit_shape, f64::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, dir) => {
            let (mut c, mut o) = (from_unit(p1), from_unit(p2));
            let mut d0 = (c - o).norm();
            if d0 > DEGENERATE_DISTANCE && !separation_certified(link, shape, pose, &c, &o, size) {
                // GJK's simplex degenerated (features far smaller than the shapes): the
                // exact distance to the boundary triangles instead.
                (c, o) = nearest_triangle_points(link, axes.get().triangles).unwrap_or((c, o));
                d0 = (c - o).norm();
            }
            let diff = c - o;
            if d0 > DEGENERATE_DISTANCE {
                with_radius(c, o, d0, diff / d0, link.radius)
            } else {
                // Touching: GJK's `dir` points from the link to the shape; out is opposite.
                let n = -vector_from_glam(dir);
                if (n.norm_squared() - 1.0).abs() < 1e-6 {
                    with_radius(c, o, d0, n.normalize(), link.radius)
                } else {
                    penetration_sat(link, shape, pose, center, axes.get())
                }
            }
        }
        // The axis touches or enters the polytope; `NoIntersection` / `Proximity` cannot
        // occur with `max_dist = f64::MAX` and `exact_dist = true`.
        GJKResult::Intersection | GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => {
            penetration_sat(link, shape, pose, center, axes.get())
        }
    }
}

/// `true` if the separating direction `C − O` proves `|C − O|` to be the distance between
/// the link's axis and the polytope: the gap it opens between them (the axis's lowest
/// point along it less the polytope's support) is `|C − O|`, to GJK's tolerance.
fn separation_certified<G: SupportMap + ?Sized>(
    link: &Capsule,
    shape: &G,
    pose: &Pose,
    c: &Point3<f64>,
    o: &Point3<f64>,
    size: f64,
) -> bool {
    let d = (c - o).norm();
    let n = (c - o) / d;
    let top = n.dot(&point_from_glam(shape.support_point(pose, vector_to_glam(&n))).coords);
    let gap = n.dot(&link.a.coords).min(n.dot(&link.b.coords)) - top;
    d - gap <= 1e-7 * d + 1e-12 * size
}

/// The closest points of the link's axis and the nearest of `triangles`, for an axis
/// outside their polytope; `None` without triangles.
fn nearest_triangle_points(
    link: &Capsule,
    triangles: &[[Point3<f64>; 3]],
) -> Option<(Point3<f64>, Point3<f64>)> {
    triangles
        .iter()
        .map(|[a, b, c]| closest_points_segment_triangle(&link.a, &link.b, a, b, c))
        .min_by(|x, y| {
            (x.0 - x.1)
                .norm_squared()
                .total_cmp(&(y.0 - y.1).norm_squared())
        })
}

/// Penetration of the link's axis into the polytope: the smallest translation of the axis
/// that separates them, over the candidate axes (exact for polytopes).
fn penetration_sat<G: SupportMap + ?Sized>(
    link: &Capsule,
    shape: &G,
    pose: &Pose,
    center: &Point3<f64>,
    axes: SatAxes<'_>,
) -> Proximity {
    let d = link.b - link.a;
    let dd = d.norm_squared();
    // Depth along n: move the axis along n until its lowest point clears `top`.
    let depth_below =
        |n: &Vector3<f64>, top: f64| top - n.dot(&link.a.coords).min(n.dot(&link.b.coords));
    let support = |n: &Vector3<f64>| {
        n.dot(&point_from_glam(shape.support_point(pose, vector_to_glam(n))).coords)
    };
    // A plane's offset and a silhouette edge's point give each candidate's support without
    // a search. They are exact for a convex polytope, but a hull that rounding left
    // slightly non-convex can make one too low, so the winner is checked against a
    // searched support; a candidate that fails is set aside with its true depth and the
    // next one is tried.
    let mut rejected = [usize::MAX; MAX_REJECTED];
    let (mut best_depth, mut best_n) = (f64::INFINITY, Vector3::zeros());
    let mut settled = false;
    for round in 0..MAX_REJECTED {
        let (depth, n, id) = cheapest_candidate(&axes, &d, dd, &rejected, &depth_below);
        if depth >= best_depth || !depth.is_finite() {
            settled = true;
            break;
        }
        let exact = depth_below(&n, support(&n));
        if exact <= depth + 1e-12 * (1.0 + exact.abs()) {
            if exact < best_depth {
                (best_depth, best_n) = (exact, n);
            }
            settled = true;
            break;
        }
        rejected[round] = id;
        if exact < best_depth {
            (best_depth, best_n) = (exact, n);
        }
    }
    if !settled {
        // Too many bad candidates: search the support of every one.
        for_each_candidate(&axes, &d, dd, |n, _, _| {
            for n in [n, -n] {
                let depth = depth_below(&n, support(&n));
                if depth < best_depth {
                    (best_depth, best_n) = (depth, n);
                }
            }
        });
    }
    if !best_depth.is_finite() {
        // No usable axis (a polytope without faces cannot be built): report touching.
        let (_, c) = closest_points_segment_point(&link.a, &link.b, center);
        let n = fallback_normal(
            &d,
            &Vector3::zeros(),
            &(nalgebra::center(&link.a, &link.b) - center),
        );
        return with_radius(c, c, 0.0, n, link.radius);
    }
    if best_depth < -DEGENERATE_DISTANCE {
        // A separating axis: GJK took the pair for touching or intersecting (its simplex
        // degenerates for features far smaller than the shapes), but they are apart.
        if let Some((c, o)) = nearest_triangle_points(link, axes.triangles) {
            let gap = (c - o).norm();
            if gap > DEGENERATE_DISTANCE {
                return with_radius(c, o, gap, (c - o) / gap, link.radius);
            }
        }
    }
    let depth = best_depth.max(0.0);
    let n = best_n;
    // The deepest point of the axis along -n; if the axis lies flat, the point nearest the
    // polytope's centre, so the witness stays over the shape.
    let (na, nb) = (n.dot(&link.a.coords), n.dot(&link.b.coords));
    let c = if (na - nb).abs() <= 1e-12 * dd.sqrt() {
        closest_points_segment_point(&link.a, &link.b, center).1
    } else if na < nb {
        link.a
    } else {
        link.b
    };
    with_radius(c, c + n * depth, -depth, n, link.radius)
}

/// Candidates set aside by [`penetration_sat`] before it searches every support.
const MAX_REJECTED: usize = 8;

/// Calls `f(n, top, id)` for each candidate axis of the segment direction `d` against the
/// polytope's `axes`: its outward face normals, and the outward `e × d` of each silhouette
/// edge, with the support `top` read off the plane or edge (`NaN` where it must be
/// searched); `id` numbers the candidates.
fn for_each_candidate(
    axes: &SatAxes<'_>,
    d: &Vector3<f64>,
    dd: f64,
    mut f: impl FnMut(Vector3<f64>, f64, usize),
) {
    for (k, plane) in axes.planes.iter().enumerate() {
        f(plane.normal, plane.offset, k);
    }
    for (k, edge) in axes.edges.iter().enumerate() {
        let id = axes.planes.len() + 2 * k;
        let c = edge.dir.cross(d);
        let cc = c.norm_squared();
        if !(cc > 1e-12 * edge.dir.norm_squared() * dd && cc > 0.0) {
            continue;
        }
        let n = c / cc.sqrt();
        if edge.exact {
            // Off the silhouette, `e × d` is no face of the Minkowski difference: its depth
            // exceeds the minimum. On it, the edge itself is the support along the outward
            // sign.
            if edge.faces[0].dot(d) * edge.faces[1].dot(d) > 0.0 {
                continue;
            }
            let n = if n.dot(&edge.outward) < 0.0 { -n } else { n };
            f(n, n.dot(&edge.point.coords), id);
        } else {
            f(n, f64::NAN, id);
            f(-n, f64::NAN, id + 1);
        }
    }
}

/// The candidate of least depth (by read-off support; searched where it must be) that is
/// not in `rejected`: `(depth, axis, id)`.
fn cheapest_candidate(
    axes: &SatAxes<'_>,
    d: &Vector3<f64>,
    dd: f64,
    rejected: &[usize; MAX_REJECTED],
    depth_below: &impl Fn(&Vector3<f64>, f64) -> f64,
) -> (f64, Vector3<f64>, usize) {
    let mut best = (f64::INFINITY, Vector3::zeros(), usize::MAX);
    for_each_candidate(axes, d, dd, |n, top, id| {
        if rejected.contains(&id) {
            return;
        }
        // A searched support is left to the check: NaN never wins here, so give it the
        // lowest possible depth instead, the plane through the axis itself.
        let depth = if top.is_nan() {
            f64::NEG_INFINITY
        } else {
            depth_below(&n, top)
        };
        if depth < best.0 {
            best = (depth, n, id);
        }
    });
    best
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
