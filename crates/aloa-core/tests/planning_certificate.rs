//! The certifying motion validator, against brute force: on random segments in random
//! scenes (spheres, boxes, thin plates) a dense sampling never finds a state closer than
//! the clearance on a certified segment, and the certificate's distance bound is never
//! above the distances sampled; a reported collision is a state that is really invalid;
//! and a thin plate that a coarse sampling steps over is never certified.

// Joint-indexed loops read as the formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use aloa_core::planning::{
    CertificateStatus, CertifySettings, CheckerSettings, MotionValidator, StateChecker,
};
use aloa_core::{Obstacle, Robot, Scene};
use common::planning::{arms, random_q, random_scene};
use common::Rng;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

const DENSE: usize = 400;

fn lerp(q0: &[f64], q1: &[f64], t: f64) -> Vec<f64> {
    q0.iter().zip(q1).map(|(a, b)| a + t * (b - a)).collect()
}

/// A valid state of `checker`, by rejection.
fn valid_state(checker: &mut StateChecker, rng: &mut Rng) -> Option<Vec<f64>> {
    (0..200).find_map(|_| {
        let q = random_q(checker.robot(), rng);
        checker.is_valid(&q).then_some(q)
    })
}

#[test]
fn certified_segments_are_clear_under_dense_sampling() {
    let mut rng = Rng::new(2005);
    let mut counts = [0usize; 3];
    for (name, robot) in arms() {
        for scene_index in 0..6 {
            let scene = random_scene(&mut rng, 6, 0.8);
            let settings = CheckerSettings {
                clearance: 0.01,
                ..CheckerSettings::default()
            };
            let checker = StateChecker::new(&robot, &scene, settings).unwrap();
            let mut validator =
                MotionValidator::new(checker.clone(), CertifySettings::default()).unwrap();
            let mut sampler = checker;
            for _ in 0..8 {
                let Some(q0) = valid_state(&mut sampler, &mut rng) else {
                    continue;
                };
                let Some(far) = valid_state(&mut sampler, &mut rng) else {
                    continue;
                };
                // Short and long segments.
                let q1 = lerp(&q0, &far, rng.uniform(0.05, 1.0));
                let cert = validator.certify(&q0, &q1).unwrap();
                // The planner's call, which does not measure the violations it meets,
                // gives the same answer (the states it found are kept only when valid).
                let mut fresh =
                    MotionValidator::new(sampler.clone(), CertifySettings::default()).unwrap();
                assert_eq!(
                    fresh.check_motion(&q0, &q1),
                    cert.is_certified(),
                    "{name} scene {scene_index}: check_motion and certify disagree"
                );
                match cert.status {
                    CertificateStatus::Certified => {
                        counts[0] += 1;
                        let mut lowest = f64::INFINITY;
                        for i in 0..=DENSE {
                            let q = lerp(&q0, &q1, i as f64 / DENSE as f64);
                            let v = sampler.check(&q).unwrap();
                            assert!(
                                v.is_valid(),
                                "{name} scene {scene_index}: certified, but t = {} is {:?}",
                                i as f64 / DENSE as f64,
                                v.violation
                            );
                            lowest = lowest.min(v.min_distance);
                        }
                        assert!(cert.distance_bound >= 0.01 - 1e-12);
                        assert!(
                            cert.distance_bound <= lowest + 1e-9,
                            "{name}: bound {} above a sampled distance {lowest}",
                            cert.distance_bound
                        );
                    }
                    CertificateStatus::Collision => {
                        counts[1] += 1;
                        let q = lerp(&q0, &q1, cert.at);
                        let v = sampler.check(&q).unwrap();
                        assert!(!v.is_valid(), "{name}: the reported state is valid");
                        assert_eq!(v.violation.as_str(), cert.verdict.violation.as_str());
                    }
                    CertificateStatus::Undecided => counts[2] += 1,
                }
            }
        }
    }
    // Both outcomes occur, so neither half of the test is vacuous.
    assert!(
        counts[0] > 20 && counts[1] > 5,
        "certified/collision/undecided: {counts:?}"
    );
}

/// The PA10 (the paper's segments) swinging its first joint by 1 rad, its tip through a
/// plate 1 mm thick that stands across the tip's circle at 0.55 rad: between the coarse
/// samples at 0.5 and 0.6 rad.
fn plate_case() -> (Robot, Scene, Vec<f64>, Vec<f64>) {
    let robot = Robot::pa10();
    let q0 = robot.home().as_slice().to_vec();
    let mut q1 = q0.clone();
    q1[0] += 1.0;
    let mut checker =
        StateChecker::new(&robot, &Scene::new(vec![]), CheckerSettings::default()).unwrap();
    let mut tip_at = |turn: f64| {
        let mut q = q0.clone();
        q[0] += turn;
        checker.check(&q).unwrap();
        checker.kinematics().tip_position()
    };
    let at = tip_at(0.55);
    let tangent = (tip_at(0.5501) - tip_at(0.5499)).normalize();
    // The plate's thin axis (x) along the tip's way.
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), &tangent).unwrap();
    let plate = Obstacle::cuboid(
        Isometry3::from_parts(Translation3::from(at.coords), rot),
        Vector3::new(0.0005, 0.03, 0.03),
    )
    .unwrap();
    let _ = Point3::<f64>::origin();
    (robot, Scene::new(vec![plate]), q0, q1)
}

#[test]
fn a_thin_plate_that_coarse_sampling_misses_is_never_certified() {
    let (robot, scene, q0, q1) = plate_case();
    let settings = CheckerSettings {
        clearance: 0.0,
        self_clearance: 0.0,
        ..CheckerSettings::default()
    };
    let mut checker = StateChecker::new(&robot, &scene, settings).unwrap();
    // Ten samples see nothing...
    for i in 0..=10 {
        let v = checker.check(&lerp(&q0, &q1, i as f64 / 10.0)).unwrap();
        assert!(
            v.is_valid(),
            "sample {i} already hits the plate: {:?}",
            v.violation
        );
    }
    // ...but the arm goes through it.
    let hit = (0..=20_000).any(|i| !checker.is_valid(&lerp(&q0, &q1, i as f64 / 20_000.0)));
    assert!(hit, "the test plate is not in the way");
    let mut validator = MotionValidator::new(checker, CertifySettings::default()).unwrap();
    let cert = validator.certify(&q0, &q1).unwrap();
    assert_ne!(cert.status, CertificateStatus::Certified);
    // Found, not just undecided: the bisection closes in on the plate.
    assert_eq!(cert.status, CertificateStatus::Collision, "{cert:?}");
    assert!(cert.at > 0.5 && cert.at < 0.6, "found at {}", cert.at);
    // With a budget too small to get there, it is undecided, never certified.
    let checker = validator.checker().clone();
    let mut small = MotionValidator::new(checker, CertifySettings { max_bisections: 3 }).unwrap();
    assert_eq!(
        small.certify(&q0, &q1).unwrap().status,
        CertificateStatus::Undecided
    );
}

#[test]
fn bad_segments_are_errors_and_invalid_ends_are_collisions() {
    let (robot, scene, q0, _) = plate_case();
    let checker = StateChecker::new(&robot, &scene, CheckerSettings::default()).unwrap();
    let mut v = MotionValidator::new(checker, CertifySettings::default()).unwrap();
    assert!(v.certify(&q0, &q0[..3]).is_err());
    let mut nan = q0.clone();
    nan[2] = f64::NAN;
    assert!(v.certify(&q0, &nan).is_err());
    assert!(!v.check_motion(&q0, &nan));
    // The planner's state decision refuses what is not finite, and what is outside the
    // limits, as the verdict does.
    let mut infinite = q0.clone();
    infinite[2] = f64::INFINITY;
    for bad in [&nan, &infinite] {
        assert!(!v.is_valid(bad) && !v.checker_mut().is_valid(bad));
    }
    let mut out = q0.clone();
    out[1] = robot.limits().q_max[1] + 0.1;
    assert!(!v.is_valid(&out) && !v.checker_mut().check(&out).unwrap().is_valid());
    let c = v.certify(&q0, &out).unwrap();
    assert_eq!(c.status, CertificateStatus::Collision);
    assert_eq!(c.at, 1.0);
    assert_eq!(c.verdict.violation.as_str(), "joint_limit");
    // A zero-length segment at a valid state is certified.
    assert!(v.certify(&q0, &q0).unwrap().is_certified());
}

/// The validator's memory of recent states: a segment's end is not checked again as the
/// end of the next, the certificate is the same with and without it, and moving an obstacle
/// through `checker_mut` forgets it (the plate moved onto a segment certified a moment
/// before is found).
#[test]
fn recent_states_are_reused_and_forgotten_when_the_scene_moves() {
    let (robot, scene, q0, q1) = plate_case();
    let settings = CheckerSettings {
        clearance: 0.0,
        self_clearance: 0.0,
        ..CheckerSettings::default()
    };
    let checker = StateChecker::new(&robot, &scene, settings).unwrap();
    // Half the swing: short of the plate.
    let half = lerp(&q0, &q1, 0.45);
    let mut fresh = MotionValidator::new(checker.clone(), CertifySettings::default()).unwrap();
    let first = fresh.certify(&q0, &half).unwrap();
    assert_eq!(first.status, CertificateStatus::Certified, "{first:?}");
    // The same segment again: both ends remembered, the rest the same.
    let again = fresh.certify(&q0, &half).unwrap();
    assert_eq!(again.evaluations, first.evaluations - 2);
    assert_eq!(
        (again.status, again.distance_bound, again.pieces),
        (first.status, first.distance_bound, first.pieces)
    );
    // A state checked alone has the checker's verdict, a segment's end the one kept.
    let mut v = MotionValidator::new(checker.clone(), CertifySettings::default()).unwrap();
    let mut plain = checker.clone();
    let alone = lerp(&q0, &q1, 0.3);
    assert_eq!(v.check(&alone).unwrap(), plain.check(&alone).unwrap());
    assert_eq!(
        v.check(&q0).unwrap().is_valid(),
        plain.check(&q0).unwrap().is_valid()
    );
    assert_eq!(
        v.certify(&q0, &half).unwrap().evaluations,
        first.evaluations
    );
    assert!(v.is_valid(&half));
    // Backwards: the same ends, kept.
    let back = v.certify(&half, &q0).unwrap();
    assert_eq!(back.status, CertificateStatus::Certified);
    assert!(back.evaluations < first.evaluations, "{back:?}");
    // Move the plate onto the middle of that segment: the ends' rows are stale now.
    let mut mid = checker.clone();
    mid.check(&lerp(&q0, &q1, 0.2)).unwrap();
    let tip = mid.kinematics().tip_position();
    let rotation = v.checker().scene().obstacles()[0].pose().rotation;
    let pose = Isometry3::from_parts(Translation3::from(tip.coords), rotation);
    v.checker_mut().scene_mut().set_pose(0, pose).unwrap();
    let moved = v.certify(&q0, &half).unwrap();
    assert_eq!(moved.status, CertificateStatus::Collision, "{moved:?}");
    // The plate is at 0.2 of the swing, 0.44 of this segment.
    assert!(moved.at > 0.3 && moved.at < 0.6, "found at {}", moved.at);
}
