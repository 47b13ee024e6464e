//! A link axis inside a convex hull of many points: the penetration depth equals the
//! distance from the origin to the boundary of the Minkowski difference `hull ⊖ axis`,
//! computed independently as the convex hull of `{v − a, v − b}` (parry's quickhull on the
//! doubled point set, then the least support over its triangles' normals). Hulls of 3 to
//! 2000 points, round, elongated and flat, at random poses; the search over face planes and
//! silhouette edges must match it to 1e-9 m relative to the hull's size.

mod common;

use aloa_core::distance::{LinkShape, Obstacle};
use common::Rng;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::transformation::convex_hull;

/// Depth of the origin inside the convex hull of `points`: the least support value
/// `max_x n·x` over the normals `n` of its triangles (parry's quickhull, unmerged), the
/// support searched over every point, so that a sliver triangle's noisy normal can only
/// make a value larger, never smaller. `None` if the origin is outside.
fn depth_inside(points: &[Point3<f64>]) -> Option<f64> {
    let glam: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let (vertices, triangles) = convex_hull(&glam);
    let v = |i: u32| {
        let p = vertices[i as usize];
        Vector3::new(p.x, p.y, p.z)
    };
    let mut best = f64::INFINITY;
    for [i, j, k] in triangles {
        let Some(n) = (v(j) - v(i)).cross(&(v(k) - v(i))).try_normalize(0.0) else {
            continue;
        };
        let support = points
            .iter()
            .map(|p| n.dot(&p.coords))
            .fold(f64::NEG_INFINITY, f64::max);
        best = best.min(support);
    }
    (best.is_finite() && best > 0.0).then_some(best)
}

fn random_points(rng: &mut Rng, k: usize, scale: Vector3<f64>) -> Vec<Point3<f64>> {
    (0..k)
        .map(|_| {
            let u = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            let r = if rng.chance(0.5) {
                1.0
            } else {
                rng.unit().cbrt()
            };
            Point3::from(u.component_mul(&scale) * r)
        })
        .collect()
}

fn random_pose(rng: &mut Rng) -> Isometry3<f64> {
    let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal());
    Isometry3::from_parts(
        Translation3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ),
        UnitQuaternion::from_scaled_axis(axis.normalize() * rng.uniform(0.0, 3.0)),
    )
}

/// A segment inside the hull (both ends a fraction of the way to a hull point).
fn inner_segment(rng: &mut Rng, pts: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>) {
    let mut pick = || {
        let c = pts[rng.int(0, pts.len() - 1)].coords * rng.uniform(0.0, 0.6);
        let d = pts[rng.int(0, pts.len() - 1)].coords * rng.uniform(0.0, 0.3);
        Point3::from(c + d)
    };
    (pick(), pick())
}

#[test]
fn penetration_into_large_hulls_matches_the_minkowski_difference() {
    let mut rng = Rng::new(14);
    let mut checked = 0;
    for case in 0..100 {
        let k = [4, 12, 60, 400, 1500][case % 5];
        let scale = match case % 3 {
            0 => Vector3::new(0.3, 0.3, 0.3),
            1 => Vector3::new(0.6, 0.2, 0.1),
            // Nearly flat: the hull is still a polyhedron, a thin one.
            _ => Vector3::new(0.4, 0.3, 0.02),
        };
        let local = random_points(&mut rng, k, scale);
        let pose = random_pose(&mut rng);
        let world: Vec<Point3<f64>> = local.iter().map(|p| pose * p).collect();
        let obstacle = Obstacle::convex_hull(world.clone()).unwrap();
        let (a, b) = inner_segment(&mut rng, &local);
        let (a, b) = (pose * a, pose * b);
        let diff: Vec<Point3<f64>> = world
            .iter()
            .flat_map(|v| [Point3::from(v - a), Point3::from(v - b)])
            .collect();
        let Some(expected) = depth_inside(&diff) else {
            continue;
        };
        if expected <= 1e-6 {
            continue; // on the boundary: no penetration to compare
        }
        let p = obstacle.contact(&LinkShape::segment(a, b));
        let tol = 1e-9 * scale.max();
        assert!(
            (p.distance + expected).abs() <= tol,
            "case {case} ({k} points): depth {} vs reference {expected}",
            -p.distance
        );
        assert!((p.normal.norm() - 1.0).abs() < 1e-12);
        assert!(((p.link_point - p.obstacle_point) - p.normal * p.distance).norm() <= tol);
        checked += 1;
    }
    assert!(checked >= 80, "only {checked} cases penetrated");
}

#[test]
fn penetration_into_flat_hulls_matches_the_minkowski_difference() {
    // Coplanar points: the hull is a polygon; the axis crosses it.
    let mut rng = Rng::new(41);
    let mut checked = 0;
    for case in 0..40 {
        let k = [3, 10, 200, 2000][case % 4];
        let local: Vec<Point3<f64>> = (0..k)
            .map(|_| {
                let t = rng.uniform(0.0, std::f64::consts::TAU);
                let r = if rng.chance(0.5) {
                    0.3
                } else {
                    0.3 * rng.unit().sqrt()
                };
                Point3::new(r * t.cos(), 0.6 * r * t.sin(), 0.0)
            })
            .collect();
        let pose = random_pose(&mut rng);
        let world: Vec<Point3<f64>> = local.iter().map(|p| pose * p).collect();
        let obstacle = Obstacle::convex_hull(world.clone()).unwrap();
        // Through the polygon, tilted: ends on either side of its plane.
        let through = Point3::new(rng.uniform(-0.05, 0.05), rng.uniform(-0.03, 0.03), 0.0);
        let d = Vector3::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 1.0)
            * rng.uniform(0.05, 0.3);
        let (a, b) = (
            pose * (through - d),
            pose * (through + d * rng.uniform(0.2, 1.0)),
        );
        let diff: Vec<Point3<f64>> = world
            .iter()
            .flat_map(|v| [Point3::from(v - a), Point3::from(v - b)])
            .collect();
        let Some(expected) = depth_inside(&diff) else {
            continue;
        };
        if expected <= 1e-6 {
            continue;
        }
        let p = obstacle.contact(&LinkShape::segment(a, b));
        assert!(
            (p.distance + expected).abs() <= 1e-9,
            "case {case} ({k} points): depth {} vs reference {expected}",
            -p.distance
        );
        checked += 1;
    }
    assert!(checked >= 25, "only {checked} cases penetrated");
}

#[test]
fn thin_hulls_keep_their_thickness() {
    // A plate 1 m square and 0.1 mm thick, and the fuzzer's five points 6.7e-6 m off a
    // triangle's plane: a hull routine that calls such sets flat drops a corner. Every
    // input point must lie in the obstacle: its distance to a point-sized link there is 0.
    let mut rng = Rng::new(7);
    let mut sets: Vec<Vec<Point3<f64>>> = vec![vec![
        Point3::new(-1e-9, -1e-9, -1e-9),
        Point3::new(-6.683e-6, -6.683e-6, -6.683e-6),
        Point3::new(1.0, -6.683e-6, -1e-5),
        Point3::new(-1e-9, -1e-9, 0.044),
    ]];
    for thickness in [1e-4, 1e-6, 1e-8] {
        let pose = random_pose(&mut rng);
        let plate: Vec<Point3<f64>> = (0..200)
            .map(|_| {
                let z = if rng.chance(0.5) { thickness } else { 0.0 };
                pose * Point3::new(rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0), z)
            })
            .collect();
        sets.push(plate);
    }
    for points in sets {
        let obstacle = Obstacle::convex_hull(points.clone()).unwrap();
        for p in &points {
            let d = obstacle.contact(&LinkShape::segment(*p, *p)).distance;
            // GJK stops within ~1e-9 of the true distance at this size.
            assert!(d <= 1e-8, "a hull point is {d} m outside its hull");
        }
    }
}
