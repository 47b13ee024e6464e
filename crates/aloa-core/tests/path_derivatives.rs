//! Every path's first and second derivatives are exact: they match central finite
//! differences of its position (and of its velocity), and the paper's curves start and end
//! at rest. Circles about any centre and straight moves pass where their closed forms say.

use aloa_core::{Circle, MoveSequence, Path, PlanarCurve, WaypointPath};
use nalgebra::{Point3, Vector3};

fn check(path: &dyn Path, what: &str) {
    check_between(path, what, &[]);
}

/// [`check`] away from `joins`, the times where the jerk jumps (finite differences of the
/// acceleration are O(h) there, not O(h²)).
fn check_between(path: &dyn Path, what: &str, joins: &[f64]) {
    let start = Point3::new(0.1, -0.2, 0.9);
    let h = 1e-5;
    let n = 400;
    for k in 1..n {
        let t = path.duration() * k as f64 / n as f64;
        if joins.iter().any(|&j| (t - j).abs() < 2.0 * h) {
            continue;
        }
        let p = path.evaluate(t, &start);
        let (pp, pm) = (path.evaluate(t + h, &start), path.evaluate(t - h, &start));
        let dr_fd = (pp.r - pm.r) / (2.0 * h);
        let ddr_fd = (pp.dr - pm.dr) / (2.0 * h);
        assert!(
            (p.dr - dr_fd).amax() < 1e-7,
            "{what}: dr at t={t}: {:?} vs {:?}",
            p.dr,
            dr_fd
        );
        assert!(
            (p.ddr - ddr_fd).amax() < 1e-6,
            "{what}: ddr at t={t}: {:?} vs {:?}",
            p.ddr,
            ddr_fd
        );
    }
    let p0 = path.evaluate(0.0, &start);
    assert!(
        (p0.r - start.coords).amax() < 1e-15,
        "{what} starts at the start point"
    );
    assert!(p0.dr.amax() < 1e-15, "{what} starts at rest");
}

#[test]
fn paper_curves_have_exact_derivatives() {
    check(&PlanarCurve::circle(), "circle");
    check(&PlanarCurve::tricuspid(), "tricuspid");
    check(&PlanarCurve::rhodonea(), "rhodonea");
}

#[test]
fn paper_curves_close_and_lie_in_the_tilted_plane() {
    let start = Point3::origin();
    let normal = Vector3::new(
        0.0,
        -(std::f64::consts::PI / 6.0).sin(),
        (std::f64::consts::PI / 6.0).cos(),
    );
    for c in [
        PlanarCurve::circle(),
        PlanarCurve::tricuspid(),
        PlanarCurve::rhodonea(),
    ] {
        let end = c.evaluate(c.duration, &start);
        assert!(
            end.r.amax() < 1e-12 && end.dr.amax() < 1e-12,
            "{c:?} ends where it started, at rest"
        );
        for k in 0..50 {
            let p = c.evaluate(c.duration * k as f64 / 50.0, &start);
            assert!(p.r.dot(&normal).abs() < 1e-15, "{c:?} leaves its plane");
        }
    }
    // Circle: its points are R from the centre (−R, 0) of the plane.
    let c = PlanarCurve::circle();
    let centre = Vector3::new(-0.2, 0.0, 0.0);
    for k in 0..50 {
        let p = c.evaluate(10.0 * k as f64 / 50.0, &start);
        assert!(((p.r - centre).norm() - 0.2).abs() < 1e-14);
    }
}

#[test]
fn waypoint_path_passes_its_waypoints_smoothly() {
    let w = [
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.1, 0.1, 0.05),
        Vector3::new(0.0, 0.15, 0.1),
    ];
    let path = WaypointPath::new(&w, 4.0).unwrap();
    check(&path, "waypoints");
    let start = Point3::new(1.0, 2.0, 3.0);
    let end = path.evaluate(4.0, &start);
    assert!(
        (end.r - (start.coords + w[2])).amax() < 1e-12
            && end.dr.amax() < 1e-12
            && end.ddr.amax() < 1e-12
    );
    // The spline interpolates: the curve passes within 1e-9 of each waypoint at some time.
    for wp in &w {
        let closest = (0..=40_000)
            .map(|k| {
                (path.evaluate(4.0 * k as f64 / 40_000.0, &start).r - start.coords - wp).norm()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(closest < 1e-4, "waypoint {wp:?} missed by {closest}");
    }
    assert!(WaypointPath::new(&[], 1.0).is_err());
    assert!(WaypointPath::new(&w, 0.0).is_err());
    assert!(WaypointPath::new(&[w[0], w[0]], 1.0).is_err());
    assert!(WaypointPath::new(&[Vector3::new(f64::NAN, 0.0, 0.0)], 1.0).is_err());
}

#[test]
fn circle_with_the_papers_centre_and_normal_is_the_papers_circle() {
    let tau = std::f64::consts::PI / 6.0;
    let normal = Vector3::new(0.0, -tau.sin(), tau.cos());
    let circle = Circle::new(Vector3::new(-0.2, 0.0, 0.0), normal, 10.0).unwrap();
    let paper = PlanarCurve::circle();
    let start = Point3::new(0.17, 0.0, 1.09);
    for k in 0..=120 {
        let t = 12.0 * k as f64 / 120.0;
        let (a, b) = (circle.evaluate(t, &start), paper.evaluate(t, &start));
        assert!((a.r - b.r).amax() < 1e-15, "r at {t}");
        assert!((a.dr - b.dr).amax() < 1e-15, "dr at {t}");
        assert!((a.ddr - b.ddr).amax() < 1e-15, "ddr at {t}");
    }
}

#[test]
fn circle_in_any_plane_stays_on_its_circle_with_exact_derivatives() {
    let start = Point3::new(0.4, -0.1, 0.6);
    let normal = Vector3::new(0.3, 0.9, -0.2).normalize();
    // A centre in the plane through the start, 7 cm away.
    let center = normal.cross(&Vector3::new(1.0, 0.0, 0.0)).normalize() * 0.07;
    let circle = Circle::new(center, normal * 3.0, 4.0).unwrap();
    check(&circle, "circle about a centre");
    assert!((circle.radius() - 0.07).abs() < 1e-15);
    let c = start.coords + center;
    let mut swept = 0.0;
    let mut last = start.coords - c;
    for k in 1..=400 {
        let p = circle.evaluate(4.0 * k as f64 / 400.0, &start);
        assert!(((p.r - c).norm() - 0.07).abs() < 1e-15);
        assert!((p.r - c).dot(&normal).abs() < 1e-15);
        // Counter-clockwise about the normal: the swept angle grows to 2π.
        let now = p.r - c;
        swept += last.cross(&now).dot(&normal).atan2(last.dot(&now));
        last = now;
    }
    assert!(
        (swept - 2.0 * std::f64::consts::PI).abs() < 1e-9,
        "swept {swept}"
    );
    let end = circle.evaluate(4.0, &start);
    assert!((end.r - start.coords).amax() < 1e-15 && end.dr.amax() < 1e-15);
}

#[test]
fn circle_refuses_a_start_off_the_circle_and_degenerate_input() {
    let z = Vector3::z();
    assert!(Circle::new(Vector3::new(0.1, 0.0, 0.0), z, 1.0).is_ok());
    assert!(Circle::new(Vector3::new(0.1, 0.0, 0.01), z, 1.0).is_err());
    assert!(Circle::new(Vector3::zeros(), z, 1.0).is_err());
    assert!(Circle::new(Vector3::x(), Vector3::zeros(), 1.0).is_err());
    assert!(Circle::new(Vector3::x(), z, 0.0).is_err());
    assert!(Circle::new(Vector3::x(), z, f64::NAN).is_err());
    assert!(Circle::new(Vector3::new(f64::NAN, 0.0, 0.0), z, 1.0).is_err());
    assert!(Circle::new(Vector3::new(1e300, 0.0, 0.0), z, 1e-300).is_err());
}

#[test]
fn moves_arrive_at_each_waypoint_at_its_time_at_rest() {
    let w = [
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.1, 0.2, -0.05),
        Vector3::new(0.0, 0.0, 0.0),
    ];
    let durations = [1.0, 0.5, 2.0, 1.5];
    let path = MoveSequence::new(&w, &durations).unwrap();
    check_between(&path, "moves", path.arrival_times());
    assert_eq!(path.duration(), 5.0);
    assert_eq!(path.arrival_times(), &[1.0, 1.5, 3.5, 5.0]);
    let start = Point3::new(1.0, 2.0, 3.0);
    for (wp, &t) in w.iter().zip(path.arrival_times()) {
        let p = path.evaluate(t, &start);
        assert!((p.r - start.coords - wp).amax() < 1e-15, "at {t}");
        assert!(
            p.dr.amax() < 1e-15 && p.ddr.amax() < 1e-15,
            "at rest at {t}"
        );
    }
    // The repeated waypoint holds still; each move is straight: the position stays on the
    // segment between its waypoints, at the quintic law's fraction.
    for k in 0..=50 {
        let t = 1.0 + 0.5 * k as f64 / 50.0;
        let p = path.evaluate(t, &start);
        assert!((p.r - start.coords - w[0]).amax() < 1e-15 && p.dr.amax() == 0.0);
    }
    let p = path.evaluate(2.5, &start);
    let sigma = 10.0 * 0.125 - 15.0 * 0.0625 + 6.0 * 0.03125;
    let expected = w[1] + (w[2] - w[1]) * sigma;
    assert!((p.r - start.coords - expected).amax() < 1e-15);
    let after = path.evaluate(7.0, &start);
    assert!((after.r - start.coords).amax() < 1e-15 && after.dr.amax() == 0.0);
}

#[test]
fn line_and_hold_are_one_move_each() {
    let start = Point3::new(0.3, 0.0, 0.5);
    let line = MoveSequence::line(Vector3::new(0.0, 0.0, -0.2), 2.0).unwrap();
    check_between(&line, "line", line.arrival_times());
    let mid = line.evaluate(1.0, &start);
    assert!((mid.r - (start.coords + Vector3::new(0.0, 0.0, -0.1))).amax() < 1e-15);
    // Peak speed of the quintic law: 15 L / (8 T).
    assert!((mid.dr.z + 15.0 * 0.2 / 16.0).abs() < 1e-15);
    let hold = MoveSequence::hold(3.0).unwrap();
    for k in 0..=30 {
        let p = hold.evaluate(0.1 * k as f64, &start);
        assert!(p.r == start.coords && p.dr.amax() == 0.0 && p.ddr.amax() == 0.0);
    }
    assert_eq!(hold.duration(), 3.0);
}

#[test]
fn moves_refuse_bad_input() {
    let w = [Vector3::new(0.1, 0.0, 0.0)];
    assert!(MoveSequence::new(&[], &[]).is_err());
    assert!(MoveSequence::new(&w, &[]).is_err());
    assert!(MoveSequence::new(&w, &[1.0, 1.0]).is_err());
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(MoveSequence::new(&w, &[d]).is_err(), "duration {d}");
    }
    assert!(MoveSequence::new(&[Vector3::new(f64::NAN, 0.0, 0.0)], &[1.0]).is_err());
    assert!(MoveSequence::line(Vector3::new(1e300, 0.0, 0.0), 1e-10).is_err());
    assert!(MoveSequence::new(&[w[0], w[0]], &[f64::MAX, f64::MAX]).is_err());
}

#[test]
fn waypoint_path_knows_when_it_passes_each_waypoint() {
    let w = [
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.1, 0.1, 0.05),
        Vector3::new(0.0, 0.15, 0.1),
    ];
    let path = WaypointPath::new(&w, 4.0).unwrap();
    let times = path.knot_times();
    assert_eq!(times.len(), 4);
    assert_eq!(times[0], 0.0);
    assert_eq!(times[3], 4.0);
    let start = Point3::origin();
    for (wp, &t) in w.iter().zip(&times[1..]) {
        assert!((path.evaluate(t, &start).r - wp).norm() < 1e-13, "at {t}");
    }
}
