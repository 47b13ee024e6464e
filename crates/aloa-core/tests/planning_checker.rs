//! The state validity checker's verdict against brute force: its smallest obstacle and
//! self distances are the minima of every link–obstacle query and every self pair's query
//! made one by one, the violation it names is the one those numbers imply, and the joint
//! bounds with their margin decide the limit verdict.

// Joint-indexed loops read as the formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use aloa_core::distance::distance_link_link;
use aloa_core::kinematics::KinematicsData;
use aloa_core::planning::{CheckerSettings, StateChecker, Violation};
use common::planning::{arms, placed_at, random_q, random_scene};
use common::Rng;

#[test]
fn verdicts_match_pairwise_brute_force() {
    let mut rng = Rng::new(42);
    let mut seen = std::collections::HashSet::new();
    for (name, robot) in arms() {
        let scene = random_scene(&mut rng, 8, 0.7);
        let settings = CheckerSettings {
            clearance: 0.02,
            self_clearance: 0.004,
            ..CheckerSettings::default()
        };
        let mut checker = StateChecker::new(&robot, &scene, settings).unwrap();
        let mut kin = KinematicsData::new(&robot);
        for _ in 0..60 {
            let q = random_q(&robot, &mut rng);
            let v = checker.check(&q).unwrap();
            let links = placed_at(&robot, &mut kin, &q);
            let mut min = f64::INFINITY;
            for l in &links {
                for o in scene.obstacles() {
                    min = min.min(o.distance(l));
                }
            }
            let mut min_self = f64::INFINITY;
            for &(a, b) in robot.self_collision().pairs() {
                min_self = min_self.min(distance_link_link(&links[a], &links[b]));
            }
            assert!(
                (v.min_distance - min).abs() < 1e-9,
                "{name}: {} vs {min}",
                v.min_distance
            );
            assert!((v.min_self_distance - min_self).abs() < 1e-9 || min_self.is_infinite());
            let expected = if min < 0.02 {
                "obstacle"
            } else if min_self < 0.004 {
                "self_collision"
            } else {
                "none"
            };
            assert_eq!(v.violation.as_str(), expected, "{name}");
            assert_eq!(v.is_valid(), expected == "none");
            // The decision without the numbers: the same answer, unless a pair sits
            // within GJK's tolerance of its margin.
            let at_margin = (min - 0.02).abs() < 1e-7 || (min_self - 0.004).abs() < 1e-7;
            if !at_margin {
                assert_eq!(checker.is_valid(&q), expected == "none", "{name}");
            }
            seen.insert(expected);
        }
    }
    assert!(
        seen.contains("obstacle") && seen.contains("none"),
        "{seen:?}"
    );
}

#[test]
fn joint_margins_decide_the_limit_verdict() {
    let robot = aloa_core::Robot::panda();
    let settings = CheckerSettings {
        joint_margin: 0.1,
        ..CheckerSettings::default()
    };
    let mut checker = StateChecker::new(&robot, &aloa_core::Scene::new(vec![]), settings).unwrap();
    let lim = robot.limits();
    let mut q = robot.home().as_slice().to_vec();
    assert!(checker.check(&q).unwrap().is_valid());
    q[3] = lim.q_max[3] - 0.05; // within the limit, not within the margin
    let v = checker.check(&q).unwrap();
    match v.violation {
        Violation::JointLimit {
            variable, upper, ..
        } => {
            assert_eq!(variable, 3);
            assert!((upper - (lim.q_max[3] - 0.1)).abs() < 1e-15);
        }
        other => panic!("expected a joint limit, got {other:?}"),
    }
    assert!((v.limit_slack + 0.05).abs() < 1e-12);
    q[3] = f64::NAN;
    assert_eq!(checker.check(&q).unwrap().violation, Violation::NotFinite);
    assert!(checker.check(&q[..2]).is_err());
    // A margin wider than a joint's range is refused.
    let wide = CheckerSettings {
        joint_margin: 10.0,
        ..CheckerSettings::default()
    };
    assert!(StateChecker::new(&robot, &aloa_core::Scene::new(vec![]), wide).is_err());
    let negative = CheckerSettings {
        clearance: -1.0,
        ..CheckerSettings::default()
    };
    assert!(StateChecker::new(&robot, &aloa_core::Scene::new(vec![]), negative).is_err());
}

#[test]
fn a_cloned_distance_workspace_lists_the_same_pairs() {
    // A derived Clone sized the pair buffer to its length at the time (none), and a copy
    // then listed no pair: a checker cloned into a motion validator saw no obstacle.
    let mut rng = Rng::new(8);
    let (_, robot) = arms().into_iter().next().unwrap();
    let scene = random_scene(&mut rng, 8, 0.7);
    let mut kin = KinematicsData::new(&robot);
    let mut original = aloa_core::DistanceData::new(robot.link_geometry().len(), &scene);
    let mut copy = original.clone();
    for _ in 0..20 {
        let q = random_q(&robot, &mut rng);
        let links = placed_at(&robot, &mut kin, &q);
        original.compute(&scene, &links, 0.3).unwrap();
        copy.compute(&scene, &links, 0.3).unwrap();
        assert_eq!(original.pairs(), copy.pairs());
        copy = original.clone();
    }
}
