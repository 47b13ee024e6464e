//! `DistanceData::first_pair_within`, the decision a state validity check makes, against
//! brute force: every link–obstacle pair and every self pair measured one by one with the
//! exact queries. "Every pair keeps its margin" must mean exactly that, and a pair named as
//! closer than its margin must be one, on every kind of link shape and obstacle.

mod common;

use aloa_core::distance::{distance_link_link, DistanceData, Obstacle, PairWithin, Scene};
use aloa_core::kinematics::KinematicsData;
use common::planning::{arms, placed_at, random_q, random_scene};
use common::Rng;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// GJK's tolerance at the margin: a pair this close to it may be called either way.
const TOLERANCE: f64 = 1e-7;

fn point(rng: &mut Rng, reach: f64) -> Point3<f64> {
    Point3::new(
        rng.uniform(-reach, reach),
        rng.uniform(-reach, reach),
        rng.uniform(0.0, 1.5 * reach),
    )
}

/// The planning tests' random scene (balls, boxes, thin plates) with one obstacle of every
/// other kind added: a capsule, a cylinder, a convex hull, a point cloud, a segment.
fn every_kind(rng: &mut Rng) -> Scene {
    let mut obstacles = random_scene(rng, 5, 0.7).obstacles().to_vec();
    let (a, b) = (point(rng, 0.7), point(rng, 0.7));
    obstacles.push(Obstacle::capsule(a, b, rng.uniform(0.01, 0.08)).unwrap());
    let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal());
    let rot = UnitQuaternion::from_scaled_axis(axis.normalize() * rng.uniform(0.0, 3.0));
    let pose = Isometry3::from_parts(Translation3::from(point(rng, 0.7).coords), rot);
    obstacles
        .push(Obstacle::cylinder(pose, rng.uniform(0.02, 0.12), rng.uniform(0.02, 0.3)).unwrap());
    let c = point(rng, 0.7);
    let hull: Vec<Point3<f64>> = (0..12)
        .map(|_| {
            c + Vector3::new(
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
            )
        })
        .collect();
    obstacles.push(Obstacle::convex_hull(hull).unwrap());
    let c = point(rng, 0.6);
    let cloud: Vec<Point3<f64>> = (0..300)
        .map(|_| {
            c + Vector3::new(
                rng.uniform(-0.25, 0.25),
                rng.uniform(-0.25, 0.25),
                rng.uniform(-0.02, 0.02),
            )
        })
        .collect();
    obstacles.push(Obstacle::point_cloud(cloud, rng.uniform(0.0, 0.02)).unwrap());
    obstacles.push(Obstacle::segment(point(rng, 0.7), point(rng, 0.7)).unwrap());
    Scene::new(obstacles)
}

#[test]
fn the_first_pair_within_agrees_with_every_pair_measured() {
    let mut rng = Rng::new(7);
    let (mut clear, mut obstacle_named, mut self_named) = (0, 0, 0);
    for (name, robot) in arms() {
        let pairs = robot.self_collision().pairs().to_vec();
        for _ in 0..12 {
            let scene = every_kind(&mut rng);
            let data = DistanceData::new(robot.link_geometry().len(), &scene)
                .with_self_pairs(&pairs)
                .unwrap();
            let mut kin = KinematicsData::new(&robot);
            for _ in 0..40 {
                let q = random_q(&robot, &mut rng);
                let links = placed_at(&robot, &mut kin, &q);
                let (clearance, self_clearance) = (rng.uniform(0.0, 0.1), rng.uniform(0.0, 0.02));
                let found = data
                    .first_pair_within(&scene, &links, clearance, self_clearance)
                    .unwrap();
                let obstacle_min = links
                    .iter()
                    .flat_map(|l| scene.obstacles().iter().map(move |o| o.distance(l)))
                    .fold(f64::INFINITY, f64::min);
                let self_min = pairs
                    .iter()
                    .map(|&(a, b)| distance_link_link(&links[a], &links[b]))
                    .fold(f64::INFINITY, f64::min);
                match found {
                    None => {
                        assert!(
                            obstacle_min >= clearance - TOLERANCE,
                            "{name}: {obstacle_min} < {clearance} missed"
                        );
                        assert!(
                            self_min >= self_clearance - TOLERANCE,
                            "{name}: self {self_min} < {self_clearance} missed"
                        );
                        clear += 1;
                    }
                    Some(PairWithin::Obstacle { link, obstacle }) => {
                        let d = scene.obstacles()[obstacle].distance(&links[link]);
                        assert!(d < clearance + TOLERANCE, "{name}: link {link} obstacle {obstacle} at {d} named within {clearance}");
                        obstacle_named += 1;
                    }
                    Some(PairWithin::SelfPair { link, other_link }) => {
                        assert!(
                            pairs.contains(&(link, other_link))
                                || pairs.contains(&(other_link, link))
                        );
                        let d = distance_link_link(&links[link], &links[other_link]);
                        assert!(
                            d < self_clearance + TOLERANCE,
                            "{name}: self pair at {d} named within {self_clearance}"
                        );
                        // Obstacle pairs are decided first.
                        assert!(
                            obstacle_min >= clearance - TOLERANCE,
                            "{name}: a self pair named before obstacle pair at {obstacle_min}"
                        );
                        self_named += 1;
                    }
                }
            }
        }
    }
    // Every outcome was exercised.
    assert!(
        clear > 50 && obstacle_named > 50 && self_named > 0,
        "{clear} clear, {obstacle_named} obstacle, {self_named} self"
    );
}

#[test]
fn the_first_pair_within_refuses_what_compute_refuses() {
    let robot = aloa_core::Robot::pa10();
    let scene = Scene::new(vec![
        Obstacle::sphere(Point3::new(0.5, 0.0, 0.5), 0.1).unwrap()
    ]);
    let data = DistanceData::new(robot.link_geometry().len(), &scene);
    let other = Scene::new(vec![]);
    let links = placed_at(
        &robot,
        &mut KinematicsData::new(&robot),
        &vec![0.0; robot.dof()],
    );
    assert!(data.first_pair_within(&other, &links, 0.01, 0.0).is_err());
    assert!(data
        .first_pair_within(&scene, &links[1..], 0.01, 0.0)
        .is_err());
    assert!(data.first_pair_within(&scene, &links, 0.01, 0.0).is_ok());
}
