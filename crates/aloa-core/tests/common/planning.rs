//! Robots and scenes for the planning tests: arms with capsule, box and hull links, and
//! random obstacle scenes around them.

use aloa_core::kinematics::{forward_kinematics, KinematicsData};
use aloa_core::{placed, LinkGeometry, LinkShape, Obstacle, Robot, Scene};
use nalgebra::DVector;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::Rng;

/// The arms the planning tests run on: the PA10 with capsule links (radius 4 cm), the
/// Panda's segments as capsules, the test chain with prismatic joints, and
/// `assets/shapes.urdf` with its boxes, capsules and hulls (self-collision on).
pub fn arms() -> Vec<(&'static str, Robot)> {
    let pa10 = Robot::pa10();
    let radii = vec![0.04; pa10.link_geometry().len()];
    let pa10 = pa10
        .clone()
        .with_link_geometry(pa10.link_geometry().clone().with_radii(&radii).unwrap())
        .unwrap();
    let panda = Robot::panda();
    let radii = vec![0.05; panda.link_geometry().len()];
    let panda = panda
        .clone()
        .with_link_geometry(panda.link_geometry().clone().with_radii(&radii).unwrap())
        .unwrap();
    let mixed_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/mixed.urdf");
    let mixed = Robot::from_urdf_file(mixed_path, None, None).unwrap();
    let shapes = super::robots::shapes_arm();
    let shapes = shapes
        .clone()
        .with_link_geometry(LinkGeometry::from_collision(&shapes).unwrap())
        .unwrap();
    vec![
        ("pa10", pa10),
        ("panda", panda),
        ("mixed", mixed),
        ("shapes", shapes),
    ]
}

/// A configuration drawn within the limits (continuous joints within ±π).
pub fn random_q(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    let l = robot.limits();
    (0..robot.dof())
        .map(|i| {
            let lo = l.q_min[i].max(-std::f64::consts::PI);
            let hi = l.q_max[i].min(std::f64::consts::PI);
            rng.uniform(lo, hi)
        })
        .collect()
}

/// A random scene of `n` spheres and boxes (some thin plates) within `reach` of the base.
pub fn random_scene(rng: &mut Rng, n: usize, reach: f64) -> Scene {
    let mut obstacles = Vec::new();
    for _ in 0..n {
        let c = Point3::new(
            rng.uniform(-reach, reach),
            rng.uniform(-reach, reach),
            rng.uniform(0.0, 1.5 * reach),
        );
        let o = match rng.int(0, 2) {
            0 => Obstacle::sphere(c, rng.uniform(0.02, 0.15)).unwrap(),
            1 => {
                let h = Vector3::new(
                    rng.uniform(0.02, 0.2),
                    rng.uniform(0.02, 0.2),
                    rng.uniform(0.02, 0.2),
                );
                Obstacle::cuboid(pose(rng, c), h).unwrap()
            }
            _ => {
                // A thin plate: what sampled motion checks step over.
                let h = Vector3::new(rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.4), 0.001);
                Obstacle::cuboid(pose(rng, c), h).unwrap()
            }
        };
        obstacles.push(o);
    }
    Scene::new(obstacles)
}

fn pose(rng: &mut Rng, c: Point3<f64>) -> Isometry3<f64> {
    let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal());
    let rot = UnitQuaternion::from_scaled_axis(axis.normalize() * rng.uniform(0.0, 3.0));
    Isometry3::from_parts(Translation3::from(c.coords), rot)
}

/// Every point whose hull (grown by the shape's radius) is a placed link shape: its
/// capsule ends or its polytope's vertices.
pub fn shape_points(shape: &aloa_core::LinkShape) -> Vec<Point3<f64>> {
    match shape {
        aloa_core::LinkShape::Capsule(c) => vec![c.a, c.b],
        aloa_core::LinkShape::Polytope(p) => p.vertices(),
        _ => Vec::new(),
    }
}

/// The robot's link shapes at configuration `q` (at rest), through `kin`.
pub fn placed_at(robot: &Robot, kin: &mut KinematicsData, q: &[f64]) -> Vec<LinkShape> {
    forward_kinematics(
        robot,
        kin,
        DVector::from_column_slice(q).as_view(),
        DVector::zeros(robot.dof()).as_view(),
    );
    placed(robot.link_geometry(), kin).unwrap()
}
