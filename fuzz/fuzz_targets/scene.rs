//! `Scene` construction and link–obstacle distances with extreme magnitudes: every obstacle
//! kind built from arbitrary floats (NaN, ±∞, denormals, 1e300, values just inside and just
//! outside the ±1e6 m working range, a scale factor up to 1e6 on ordinary shapes), moved by
//! arbitrary poses, and measured against arbitrary link capsules.
//!
//! Contract, after every call:
//! - a constructor returns an obstacle or a `SceneError`, never panics; an obstacle it
//!   returns has every coordinate within the working range;
//! - `set_pose` either moves the obstacle or refuses and leaves it unchanged;
//! - for a valid link, `contact` gives a finite distance, a unit normal and witnesses with
//!   `link_point − obstacle_point = distance · normal`; the distance is no more than the
//!   distance between a link end and a point known to be in the obstacle (its vertices, an
//!   end of its axis, a centre), and no less than the bounding-sphere bound: a huge
//!   obstacle can neither vanish nor be nearer than it is;
//! - tolerances: relative 1e-9 of the numbers' size for the closed forms (plus 1e-6 of the
//!   shorter length for nearly parallel segments, measured at the middle of their overlap),
//!   relative 1e-6 for GJK (boxes, hulls);
//! - `DistanceData::compute` lists exactly the pairs under the cutoff and the true minimum;
//!   a link out of range is `InvalidLink`, never a distance.
#![no_main]

use aloa_core::distance::{DistanceData, LinkShape, Obstacle, ObstacleShape, MAX_COORDINATE};
use aloa_core::{Scene, SceneError};
use aloa_fuzz::F;
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};

/// A float near the edges of the working range as often as anywhere else.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Coord {
    /// An arbitrary float (special values common).
    Any(F),
    /// `±MAX_COORDINATE · (1 + k·ε)` for a small `k`: just inside, on, or just outside.
    Edge(i8),
    /// `v · 10^e`: magnitudes from 1e-8 to 1e12.
    Scaled(i16, i8),
}

impl Coord {
    fn get(self) -> f64 {
        match self {
            Coord::Any(f) => f.get(),
            Coord::Edge(k) => {
                let s = if k < 0 { -1.0 } else { 1.0 };
                let steps = f64::from(k.unsigned_abs()) - 64.0;
                s * MAX_COORDINATE * (1.0 + steps * f64::EPSILON)
            }
            Coord::Scaled(v, e) => f64::from(v) / 1000.0 * 10f64.powi(i32::from(e % 13) - 5),
        }
    }
}

#[derive(Arbitrary, Debug)]
struct P([Coord; 3]);

impl P {
    fn get(&self) -> Point3<f64> {
        Point3::new(self.0[0].get(), self.0[1].get(), self.0[2].get())
    }
}

#[derive(Arbitrary, Debug)]
enum Shape {
    Point(P),
    Segment(P, P),
    Window(Vec<P>),
    Sphere(Coord),
    Box(P),
    Capsule(P, P, Coord),
    Hull(Vec<P>),
}

#[derive(Arbitrary, Debug)]
struct Pose {
    t: P,
    q: [F; 4],
}

impl Pose {
    fn get(&self) -> Isometry3<f64> {
        let q = Quaternion::new(
            self.q[0].get(),
            self.q[1].get(),
            self.q[2].get(),
            self.q[3].get(),
        );
        // A zero or non-finite quaternion normalises to NaN: the obstacle must refuse it.
        Isometry3::from_parts(
            Translation3::from(self.t.get().coords),
            UnitQuaternion::new_unchecked(q / q.norm()),
        )
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    obstacles: Vec<(Shape, Option<Pose>)>,
    moves: Vec<(u8, Pose)>,
    links: Vec<(P, P, Coord)>,
    cutoff: Coord,
}

fn shape(s: &Shape) -> ObstacleShape {
    let pts = |v: &[P]| v.iter().take(64).map(P::get).collect::<Vec<_>>();
    match s {
        Shape::Point(p) => ObstacleShape::Point(p.get()),
        Shape::Segment(a, b) => ObstacleShape::Segment {
            a: a.get(),
            b: b.get(),
        },
        Shape::Window(v) => ObstacleShape::Window { vertices: pts(v) },
        Shape::Sphere(r) => ObstacleShape::Sphere { radius: r.get() },
        Shape::Box(h) => ObstacleShape::Box {
            half_extents: h.get().coords,
        },
        Shape::Capsule(a, b, r) => ObstacleShape::Capsule {
            a: a.get(),
            b: b.get(),
            radius: r.get(),
        },
        Shape::Hull(v) => ObstacleShape::ConvexHull { points: pts(v) },
    }
}

fn in_range(p: &Point3<f64>) -> bool {
    p.coords.iter().all(|x| x.abs() <= MAX_COORDINATE)
}

/// Points that lie in the obstacle (world frame), with the radius around them that also
/// belongs to it.
fn known_points(o: &Obstacle) -> Vec<(Point3<f64>, f64)> {
    let pose = o.pose();
    match o.shape() {
        ObstacleShape::Point(p) => vec![(pose * p, 0.0)],
        ObstacleShape::Segment { a, b } => vec![(pose * a, 0.0), (pose * b, 0.0)],
        ObstacleShape::Window { vertices } => vertices.iter().map(|v| (pose * v, 0.0)).collect(),
        ObstacleShape::Sphere { radius } => vec![(pose * Point3::origin(), *radius)],
        ObstacleShape::Box { half_extents: h } => (0..8)
            .map(|k| {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                (pose * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z), 0.0)
            })
            .collect(),
        ObstacleShape::Capsule { a, b, radius } => vec![(pose * a, *radius), (pose * b, *radius)],
        ObstacleShape::ConvexHull { points } => points.iter().map(|p| (pose * p, 0.0)).collect(),
        ObstacleShape::PointCloud { points, radius } => {
            points.iter().map(|p| (pose * p, *radius)).collect()
        }
    }
}

/// The size of the numbers involved: tolerances are relative to it.
fn scale(o: &Obstacle, link: &LinkShape) -> f64 {
    let (c, r) = o.bounding_sphere();
    let l = link.as_capsule().expect("capsule links");
    [
        c.coords.amax(),
        r,
        l.a.coords.amax(),
        l.b.coords.amax(),
        l.radius,
        1.0,
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The length of an obstacle's axis (segments, capsules) or longest edge (windows); 0 for
/// the others.
fn axis_length(o: &Obstacle) -> f64 {
    match o.shape() {
        ObstacleShape::Segment { a, b } | ObstacleShape::Capsule { a, b, .. } => (b - a).norm(),
        ObstacleShape::Window { vertices } => vertices
            .iter()
            .zip(vertices.iter().cycle().skip(1))
            .map(|(a, b)| (b - a).norm())
            .fold(0.0, f64::max),
        _ => 0.0,
    }
}

fn check_contact(o: &Obstacle, link: &LinkShape) {
    let p = o.contact(link);
    let s = scale(o, link);
    let l = link.as_capsule().expect("capsule links");
    // Closed forms are exact to rounding; GJK (boxes, hulls) stops at a relative tolerance.
    let gjk = matches!(
        o.shape(),
        ObstacleShape::Box { .. } | ObstacleShape::ConvexHull { .. }
    );
    let tol = if gjk {
        1e-6 * s
    } else {
        // Segments within 1e-6 rad of parallel are measured at the middle of their overlap
        // (`closest_points_segment_segment`'s rule, for a critical point that moves
        // continuously): exact up to 1e-6 of the shorter length.
        1e-9 * s + 1e-6 * axis_length(o).min((l.b - l.a).norm())
    };
    assert!(p.distance.is_finite(), "{p:?} for {o:?} and {link:?}");
    assert!(
        (p.normal.norm() - 1.0).abs() < 1e-6,
        "normal {:?}",
        p.normal
    );
    let gap = (p.link_point - p.obstacle_point) - p.normal * p.distance;
    assert!(gap.norm() <= tol, "witnesses off by {gap:?}: {p:?}");
    // Upper bound: the distance between a link end and a point of the obstacle.
    for (y, ry) in known_points(o) {
        for x in [l.a, l.b] {
            let upper = (x - y).norm() - ry - l.radius;
            assert!(
                p.distance <= upper + tol,
                "distance {} exceeds {upper} (link end {x:?}, obstacle point {y:?}) for {o:?}",
                p.distance
            );
        }
    }
    // Lower bound: the bounding sphere.
    let (c, r) = o.bounding_sphere();
    let lower = link.distance_lower_bound(&c, r);
    assert!(
        p.distance >= lower - tol,
        "distance {} below the bound {lower} for {o:?}",
        p.distance
    );
}

fuzz_target!(|input: Input| {
    let mut obstacles = Vec::new();
    for (s, pose) in input.obstacles.iter().take(6) {
        let pose = pose.as_ref().map_or(Isometry3::identity(), Pose::get);
        match Obstacle::new(shape(s), pose) {
            Ok(o) => {
                let (c, r) = o.bounding_sphere();
                assert!(
                    in_range(&Point3::from(o.pose().translation.vector)),
                    "{o:?}"
                );
                assert!(c.coords.iter().chain([&r]).all(|x| x.is_finite()), "{o:?}");
                obstacles.push(o);
            }
            Err(
                SceneError::NonFinite { .. }
                | SceneError::OutOfRange { .. }
                | SceneError::Negative { .. }
                | SceneError::TooFewVertices { .. }
                | SceneError::NotARotation { .. }
                | SceneError::EmptyHull,
            ) => {}
            Err(e) => panic!("unexpected constructor error {e:?}"),
        }
    }
    let mut scene = Scene::new(obstacles);
    for (i, pose) in input.moves.iter().take(4) {
        if scene.is_empty() {
            break;
        }
        let i = *i as usize % scene.len();
        let before = scene.get(i).unwrap().pose().to_owned();
        if scene.set_pose(i, pose.get()).is_err() {
            assert_eq!(
                scene.get(i).unwrap().pose(),
                &before,
                "a refused pose moved it"
            );
        }
    }
    let links: Vec<LinkShape> = input
        .links
        .iter()
        .take(4)
        .map(|(a, b, r)| LinkShape::capsule(a.get(), b.get(), r.get().abs()))
        .collect();
    for link in links.iter().filter(|l| l.is_valid()) {
        for o in scene.obstacles() {
            check_contact(o, link);
        }
    }
    let cutoff = input.cutoff.get();
    let mut data = DistanceData::new(links.len(), &scene);
    match data.compute(&scene, &links, cutoff) {
        Ok(()) => {
            assert!(links.iter().all(LinkShape::is_valid));
            // Pairs within GJK's tolerance of the cutoff may fall either side of it.
            let (mut min, mut min_tol) = (f64::INFINITY, 0.0);
            let listed: Vec<(usize, usize)> =
                data.pairs().iter().map(|p| (p.link, p.obstacle)).collect();
            for (li, link) in links.iter().enumerate() {
                for (oi, o) in scene.obstacles().iter().enumerate() {
                    let d = o.contact(link).distance;
                    let tol = 1e-6 * scale(o, link);
                    if d < min {
                        (min, min_tol) = (d, tol);
                    }
                    let is_listed = listed.contains(&(li, oi));
                    if (d - cutoff).abs() > tol {
                        assert_eq!(
                            is_listed,
                            d < cutoff,
                            "pair ({li}, {oi}) at {d}, cutoff {cutoff}"
                        );
                    }
                }
            }
            assert!(
                (data.min_distance() - min).abs() <= min_tol || data.min_distance() == min,
                "{} vs {min}",
                data.min_distance()
            );
        }
        Err(SceneError::InvalidLink { link }) => assert!(!links[link].is_valid()),
        Err(e) => panic!("unexpected compute error {e:?}"),
    }
});
