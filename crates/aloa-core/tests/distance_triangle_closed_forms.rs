//! The triangle closed forms against brute force: the closest point of a triangle to a
//! point, and of a segment and a triangle, compared with a dense search over barycentric
//! (and segment) parameters, for random, thin and degenerate triangles.

mod common;

use aloa_core::distance::{closest_point_triangle_point, closest_points_segment_triangle};
use common::Rng;
use nalgebra::Point3;

fn point(rng: &mut Rng) -> Point3<f64> {
    Point3::new(
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
        rng.uniform(-1.0, 1.0),
    )
}

/// The least distance from `p` to the triangle, by a grid over barycentric coordinates
/// refined around its best cell.
fn brute_point(p: &Point3<f64>, t: &[Point3<f64>; 3]) -> f64 {
    let at = |u: f64, v: f64| t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
    let (mut best, mut bu, mut bv) = (f64::INFINITY, 0.0, 0.0);
    let n = 200;
    for i in 0..=n {
        for j in 0..=(n - i) {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            let d = (at(u, v) - p).norm();
            if d < best {
                (best, bu, bv) = (d, u, v);
            }
        }
    }
    let h = 1.0 / n as f64;
    for i in -100..=100 {
        for j in -100..=100 {
            let (u, v) = (bu + i as f64 * h / 50.0, bv + j as f64 * h / 50.0);
            if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                best = best.min((at(u, v) - p).norm());
            }
        }
    }
    best
}

fn triangles(rng: &mut Rng) -> Vec<[Point3<f64>; 3]> {
    let (a, b) = (point(rng), point(rng));
    let c = point(rng);
    vec![
        [a, b, c],
        // Thin: the third corner close to the first edge.
        [a, b, a + (b - a) * 0.3 + (c - a) * 1e-4],
        // Degenerate: collinear and coincident corners.
        [a, b, a + (b - a) * 0.5],
        [a, a, c],
    ]
}

#[test]
fn closest_point_of_a_triangle_matches_brute_force() {
    let mut rng = Rng::new(3);
    for _ in 0..40 {
        let p = point(&mut rng);
        for t in triangles(&mut rng) {
            let q = closest_point_triangle_point(&p, &t[0], &t[1], &t[2]);
            let d = (q - p).norm();
            let reference = brute_point(&p, &t);
            assert!(d <= reference + 1e-12, "{d} vs {reference} for {t:?}");
            assert!(d >= reference - 2e-4, "{d} vs {reference} for {t:?}");
        }
    }
}

/// `true` if the segment crosses the triangle's plane inside it.
fn crosses(s0: &Point3<f64>, s1: &Point3<f64>, t: &[Point3<f64>; 3]) -> bool {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    let (h0, h1) = (n.dot(&(s0 - t[0])), n.dot(&(s1 - t[0])));
    if n.norm() < 1e-9 || h0 * h1 > 0.0 || h0 == h1 {
        return false;
    }
    let x = s0 + (s1 - s0) * (h0 / (h0 - h1));
    // Inside iff x is on the inner side of all three edges.
    (0..3).all(|i| {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        (b - a).cross(&(x - a)).dot(&n) >= 0.0
    })
}

#[test]
fn closest_points_of_a_segment_and_a_triangle_match_brute_force() {
    let mut rng = Rng::new(4);
    let mut checked = 0;
    for _ in 0..16 {
        let (s0, s1) = (point(&mut rng), point(&mut rng));
        for t in triangles(&mut rng) {
            let (x, y) = closest_points_segment_triangle(&s0, &s1, &t[0], &t[1], &t[2]);
            let reference = (0..=40)
                .map(|k| brute_point(&(s0 + (s1 - s0) * (k as f64 / 40.0)), &t))
                .fold(f64::INFINITY, f64::min);
            if crosses(&s0, &s1, &t) {
                continue; // outside the function's contract
            }
            let d = (x - y).norm();
            assert!(d <= reference + 1e-12, "{d} vs {reference}");
            assert!(d >= reference - 0.06, "{d} vs {reference}"); // the segment grid is coarse
            checked += 1;
        }
    }
    assert!(checked > 30, "{checked}");
}
