//! Obstacle geometry has a working range of ±1e6 m (`MAX_COORDINATE`): within it distances
//! are exact to a micrometre even for obstacles that size (a segment, capsule, window,
//! sphere, box or hull a thousand kilometres across, crossing or touching a link), checked
//! against closed forms; beyond it (1e7, 1e100, 1e153, 1e200 m, either sign, in any
//! coordinate, radius, half extent or pose) every constructor and `set_pose` refuse, and a
//! link out of range is an error of `compute`, never NaN or a wrong distance.

use aloa_core::distance::{DistanceData, LinkShape, Obstacle, MAX_COORDINATE};
use aloa_core::{Scene, SceneError};
use nalgebra::{Isometry3, Point3, Vector3};

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// The PA10's forearm at q0 (SPEC §3), a segment in the plane y = 0.
const FOREARM: [Point3<f64>; 2] = [
    Point3::new(-0.318198, 0.0, 0.318198),
    Point3::new(0.035355, 0.0, 0.671751),
];

fn forearm() -> LinkShape {
    LinkShape::segment(FOREARM[0], FOREARM[1])
}

/// Every obstacle kind with one size or coordinate set to `s` (the rest ordinary), each
/// placed so that, at `s <= MAX_COORDINATE`, its distance to the forearm is `expected`.
fn at_scale(s: f64) -> Vec<(&'static str, Result<Obstacle, SceneError>, f64)> {
    let mid = nalgebra::center(&FOREARM[0], &FOREARM[1]);
    let y = Vector3::y();
    let (x, z) = (Vector3::x(), Vector3::z());
    vec![
        // Long obstacles crossing over the link's middle, 5 cm in front: 0.05 m.
        (
            "segment",
            Obstacle::segment(mid + y * 0.05 - x * s, mid + y * 0.05 + x * s),
            0.05,
        ),
        (
            "capsule",
            Obstacle::capsule(mid + y * 0.05 - z * s, mid + y * 0.05 + z * s, 0.01),
            0.04,
        ),
        (
            "window",
            Obstacle::window(vec![
                mid + y * 0.1 - x * s,
                mid + y * 0.1 + x * s,
                mid + y * 0.1 + (x + z) * s,
            ]),
            0.1,
        ),
        // A ball of radius s whose surface is 5 cm from the link's middle: 0.05 m.
        ("sphere", Obstacle::sphere(mid + y * (0.05 + s), s), 0.05),
        // A slab s thick, its face 2 cm behind the link: 0.02 m.
        (
            "box",
            Obstacle::cuboid(
                Isometry3::translation(0.0, -0.02 - s, 0.0),
                Vector3::new(s, s, s),
            ),
            0.02,
        ),
        (
            "hull",
            Obstacle::convex_hull(vec![
                p(-s, -0.03, -s),
                p(s, -0.03, -s),
                p(0.0, -0.03, s),
                p(0.0, -0.03 - s, 0.0),
            ]),
            0.03,
        ),
    ]
}

#[test]
fn obstacles_as_large_as_the_working_range_give_exact_distances() {
    let link = forearm();
    for s in [1.0, 1e3, 0.99e6] {
        for (name, obstacle, expected) in at_scale(s) {
            let obstacle = obstacle.unwrap_or_else(|e| panic!("{name} at {s:e}: {e}"));
            let d = obstacle.contact(&link);
            assert!(d.distance.is_finite() && (d.normal.norm() - 1.0).abs() < 1e-9);
            assert!(
                (d.distance - expected).abs() < 1e-6,
                "{name} at {s:e}: {} vs {expected}",
                d.distance
            );
        }
    }
    assert_eq!(MAX_COORDINATE, 1e6);
}

#[test]
fn obstacles_beyond_the_working_range_are_refused() {
    for s in [1e6 * (1.0 + 1e-12), 1e7, 1e100, 1e153, 1e200, f64::MAX] {
        for sign in [1.0, -1.0] {
            for (name, obstacle, _) in at_scale(sign * s) {
                match obstacle {
                    Err(SceneError::OutOfRange { value, .. }) => {
                        assert!(value.abs() > MAX_COORDINATE, "{name}: {value}")
                    }
                    // A negative radius or half extent is refused for its sign first.
                    Err(SceneError::Negative { .. }) if sign < 0.0 => {}
                    other => panic!(
                        "{name} at {:e}: expected OutOfRange, got {other:?}",
                        sign * s
                    ),
                }
            }
        }
        let big = Isometry3::translation(0.0, 0.0, s);
        assert!(matches!(
            Obstacle::cuboid(big, Vector3::new(0.1, 0.1, 0.1)),
            Err(SceneError::OutOfRange { .. })
        ));
        let err = Obstacle::point(p(0.0, s, 0.0)).unwrap_err();
        assert!(err.to_string().contains("1e6"), "{err}");
    }
}

#[test]
fn set_pose_beyond_the_working_range_is_refused_and_changes_nothing() {
    let mut scene = Scene::paper_window();
    for s in [2e6, 1e100, -1e153] {
        let err = scene
            .set_pose(0, Isometry3::translation(s, 0.0, 0.0))
            .unwrap_err();
        assert_eq!(
            err,
            SceneError::PoseOutOfRange {
                obstacle: 0,
                value: s
            }
        );
        assert_eq!(scene.get(0).unwrap().pose(), &Isometry3::identity());
    }
    scene
        .set_pose(0, Isometry3::translation(1e6, 0.0, 0.0))
        .unwrap();
}

#[test]
fn links_beyond_the_working_range_are_an_error_not_a_distance() {
    let scene = Scene::paper_point();
    let mut data = DistanceData::new(1, &scene);
    for s in [2e6, 1e100, 1e200, f64::INFINITY, f64::NAN] {
        for link in [
            LinkShape::segment(p(s, 0.0, 0.0), p(0.0, 0.0, 0.0)),
            LinkShape::segment(p(0.0, 0.0, 0.0), p(0.0, -s, 0.0)),
            LinkShape::capsule(p(0.0, 0.0, 0.0), p(0.0, 0.0, 1.0), s),
        ] {
            assert_eq!(
                data.compute(&scene, std::slice::from_ref(&link), f64::INFINITY),
                Err(SceneError::InvalidLink { link: 0 }),
                "{link:?}"
            );
            assert!(data.pairs().is_empty() && data.min_distance() == f64::INFINITY);
        }
    }
}

#[test]
fn poses_whose_rotation_is_not_a_rotation_are_refused() {
    use aloa_core::distance::{Obstacle, ObstacleShape};
    use aloa_core::{Scene, SceneError};
    use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
    // A zero quaternion, and quaternions whose normalisation overflowed (to 0) or went NaN
    // (refused as non-finite), or that were never normalised.
    let bad = [
        Quaternion::new(0.0, 0.0, 0.0, 0.0),
        Quaternion::new(1e308, 1e308, 0.0, 0.0) / f64::INFINITY,
        Quaternion::new(2.0, 0.0, 0.0, 0.0),
        Quaternion::new(0.5, 0.5, 0.5, 0.0),
    ];
    let shapes = [
        ObstacleShape::Box {
            half_extents: Vector3::new(0.1, 0.2, 0.3),
        },
        ObstacleShape::ConvexHull {
            points: vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
        },
        ObstacleShape::Point(Point3::new(0.1, 0.0, 0.0)),
    ];
    for q in bad {
        let pose = Isometry3::from_parts(
            Translation3::new(0.5, 0.0, 0.0),
            UnitQuaternion::new_unchecked(q),
        );
        for shape in shapes.clone() {
            match Obstacle::new(shape, pose) {
                Err(SceneError::NotARotation { norm }) => assert!((norm - 1.0).abs() > 1e-6),
                other => panic!("{q:?}: {other:?}"),
            }
        }
        let mut scene = Scene::paper_window();
        let before = *scene.get(0).unwrap().pose();
        assert!(matches!(
            scene.set_pose(0, pose),
            Err(SceneError::NotARotation { .. })
        ));
        assert_eq!(*scene.get(0).unwrap().pose(), before);
    }
    // Normalised quaternions pass, also after many products (rounding drift).
    let step = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
    let q = (0..10_000).fold(UnitQuaternion::identity(), |q, _| q * step);
    let pose = Isometry3::from_parts(Translation3::identity(), q);
    assert!(Obstacle::new(shapes[0].clone(), pose).is_ok());
}
