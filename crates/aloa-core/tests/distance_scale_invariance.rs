//! Box and hull distances (parry's GJK inside) do not depend on the size of the scene:
//! random boxes, given as boxes and as the hulls of their corners, and random links
//! outside them, scaled together by 1e-6 to 1e5, give the distance of an independent
//! reference (the point–box distance in the box's frame, minimised along the link by
//! ternary search: it is convex there) to 1e-7 of the scale. Before the query was scaled to
//! unit size, a link and a hull micrometres across came out 6.6e-6 m apart instead of
//! 1.4e-9.

mod common;

use aloa_core::distance::{distance_segment_point, LinkShape, Obstacle};
use common::Rng;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

fn point_box(pose: &Isometry3<f64>, h: &Vector3<f64>, x: &Point3<f64>) -> f64 {
    let l = pose.inverse_transform_point(x);
    let c = Point3::new(
        l.x.clamp(-h.x, h.x),
        l.y.clamp(-h.y, h.y),
        l.z.clamp(-h.z, h.z),
    );
    (l - c).norm()
}

fn segment_box(pose: &Isometry3<f64>, h: &Vector3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let f = |t: f64| point_box(pose, h, &(a + (b - a) * t));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(m1) <= f(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

#[test]
fn box_and_hull_distances_do_not_depend_on_the_scale() {
    let mut rng = Rng::new(1414);
    let mut checked = 0;
    for case in 0..60 {
        let h = Vector3::new(
            rng.uniform(0.05, 1.0),
            rng.uniform(0.05, 1.0),
            rng.uniform(0.0, 1.0),
        );
        let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let rotation = UnitQuaternion::from_scaled_axis(axis * rng.uniform(0.0, 3.0));
        let t = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        // A link outside: from a point 1e-9 to 2 box sizes off a random face, any direction.
        let dir = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let gap = [1e-9, 1e-6, 1e-3, 0.3, 2.0][case % 5];
        // The box's support point along dir, then out along dir: outside by about `gap`.
        let corner = Vector3::new(
            h.x.copysign(dir.x),
            h.y.copysign(dir.y),
            h.z.copysign(dir.z),
        );
        let a_local = Point3::from(corner + dir * (gap + 1e-12));
        let b_local = a_local
            + dir * rng.uniform(0.0, 1.0)
            + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * (0.2 * rng.unit());
        for scale in [1e-6, 1e-3, 1.0, 1e3, 1e5] {
            let pose = Isometry3::from_parts(Translation3::from(t * scale), rotation);
            let hs = h * scale;
            let a = pose * (a_local * scale);
            let b = pose * (b_local * scale);
            let expected = segment_box(&pose, &hs, &a, &b);
            if expected <= 0.0 {
                continue; // the link enters the box: a penetration, tested elsewhere
            }
            let corners: Vec<Point3<f64>> = (0..8)
                .map(|k| {
                    let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    pose * Point3::new(s(1) * hs.x, s(2) * hs.y, s(4) * hs.z)
                })
                .collect();
            for (name, obstacle) in [
                ("box", Obstacle::cuboid(pose, hs).unwrap()),
                ("hull", Obstacle::convex_hull(corners).unwrap()),
            ] {
                let d = obstacle.contact(&LinkShape::segment(a, b)).distance;
                assert!(
                    (d - expected).abs() <= 1e-7 * scale,
                    "case {case}, {name} at scale {scale:e}: {d:e} vs {expected:e}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 400, "{checked}");
}

#[test]
fn needles_and_their_tiny_features_are_measured_exactly() {
    // The scene fuzz target's needle: a hull 1 m long and 7 µm across, whose base vertex
    // a 7 µm link ends on. GJK's simplex treats the base's triangles as degenerate and put
    // the link 3.9e-6 m away; its answer is now checked against the separating axis it
    // implies, and recomputed from the boundary triangles when the two disagree.
    let (a6, t) = (-6.683e-6, -2.057e-14);
    let needle: Vec<Point3<f64>> = [
        [5.9e-7, 1.0, a6],
        [a6, t, t],
        [t, t, t],
        [t, t, 0.9973 * a6],
        [a6, a6, a6],
        [-2.7e-16, 2.47e-7, 1e-8],
    ]
    .iter()
    .map(|p| Point3::new(p[0], p[1], p[2]))
    .collect();
    let mut rng = Rng::new(6683);
    for case in 0..20 {
        let pose = if case == 0 {
            Isometry3::identity()
        } else {
            let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            Isometry3::from_parts(
                Translation3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.0),
                UnitQuaternion::from_scaled_axis(axis * rng.uniform(0.0, 3.0)),
            )
        };
        let world: Vec<Point3<f64>> = needle.iter().map(|p| pose * p).collect();
        let hull = Obstacle::convex_hull(world.clone()).unwrap();
        // The fuzzer's link: 6.7 µm long, ending on the base vertex (a6, a6, a6).
        let (a, b) = (
            pose * Point3::new(t, a6, a6),
            pose * Point3::new(a6, a6, a6),
        );
        let d = hull.contact(&LinkShape::segment(a, b)).distance;
        assert!(
            d.abs() <= 1e-12,
            "case {case}: the link touches the hull, got {d:e}"
        );
        // Moved off by a few micrometres: between the separating-axis lower bound over many
        // directions and the distance to the nearest hull point.
        let off = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize() * 3e-6;
        let (a, b) = (a + off, b + off);
        let d = hull.contact(&LinkShape::segment(a, b)).distance;
        let upper = world
            .iter()
            .map(|p| distance_segment_point(&a, &b, p))
            .fold(f64::INFINITY, f64::min);
        let lower = (0..4000)
            .map(|_| Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize())
            .map(|n| {
                let top = world
                    .iter()
                    .map(|p| n.dot(&p.coords))
                    .fold(f64::MIN, f64::max);
                n.dot(&a.coords).min(n.dot(&b.coords)) - top
            })
            .fold(f64::MIN, f64::max);
        assert!(d <= upper + 1e-12, "case {case}: {d:e} beyond {upper:e}");
        assert!(d >= lower - 1e-12, "case {case}: {d:e} below {lower:e}");
    }
}
