//! Planning stage: what the planner's checkers cost, next to the controller's own distance
//! pass on the same arm and scene (kinematics → placements → distances at `d_outer`); a
//! certificate of a joint segment; an IK solve; a trajectory sample.
//!
//! The arm is example-robot-data's Panda with its collision meshes as hulls when
//! `ALOA_ERD_SHARE` names its `share/` folder (`<site-packages>/cmeel.prefix/share`), else
//! the embedded Panda with 5 cm capsules; the scene a table top and a shelf.
//!
//! ```sh
//! ALOA_ERD_SHARE=<site-packages>/cmeel.prefix/share cargo bench --bench planning
//! ```

use std::hint::black_box;

use aloa_core::planning::{
    CertifySettings, CheckerSettings, IkGoal, IkSettings, IkSolver, JointTrajectory,
    MotionValidator, StateChecker,
};
use aloa_core::rng::SplitMix64;
use aloa_core::robot::MeshShape;
use aloa_core::{
    forward_kinematics, placed, update_placements, DistanceData, KinematicsData, LimitsUpdate,
    LinkGeometry, Obstacle, Robot, Scene, UrdfOptions,
};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn panda() -> (Robot, &'static str) {
    let limits = LimitsUpdate {
        ddq_max: Some(vec![10.0; 7]),
        ..LimitsUpdate::default()
    };
    if let Ok(share) = std::env::var("ALOA_ERD_SHARE") {
        let urdf = format!("{share}/example-robot-data/robots/panda_description/urdf/panda.urdf");
        let options = UrdfOptions {
            meshes: MeshShape::Hull,
            package_dirs: vec![share.clone().into()],
            ..UrdfOptions::default()
        };
        let robot = Robot::from_urdf_file_with(&urdf, &options).expect("the Panda's URDF");
        let links = LinkGeometry::from_collision(&robot).expect("its collision geometry");
        let robot = robot
            .with_link_geometry(links)
            .and_then(|r| r.with_limits(&limits))
            .and_then(|r| r.with_home(&READY))
            .expect("the Panda with its hulls");
        return (robot, "panda hulls");
    }
    let robot = Robot::panda();
    let radii = vec![0.05; robot.link_geometry().len()];
    let links = robot.link_geometry().clone().with_radii(&radii).unwrap();
    let robot = robot
        .with_link_geometry(links)
        .and_then(|r| r.with_limits(&limits))
        .and_then(|r| r.with_home(&READY))
        .unwrap();
    (robot, "panda capsules")
}

fn clutter() -> Scene {
    let cuboid = |c: [f64; 3], h: [f64; 3], yaw: f64| {
        Obstacle::cuboid(
            Isometry3::from_parts(
                Translation3::new(c[0], c[1], c[2]),
                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
            ),
            Vector3::new(h[0], h[1], h[2]),
        )
        .unwrap()
    };
    Scene::new(vec![
        cuboid([0.5, 0.0, 0.12], [0.35, 0.6, 0.02], 0.0),
        cuboid([0.45, 0.3, 0.5], [0.2, 0.015, 0.25], 0.0),
        cuboid([0.0, -0.55, 0.6], [0.3, 0.02, 0.3], 0.2),
    ])
}

/// Valid states drawn by the crate's splitmix64 near the ready pose.
fn states(checker: &mut StateChecker, count: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(7);
    let mut out = Vec::new();
    while out.len() < count {
        let q: Vec<f64> = READY.iter().map(|x| x + 1.2 * (rng.unit() - 0.5)).collect();
        if checker.is_valid(&q) {
            out.push(q);
        }
    }
    out
}

/// States drawn uniformly within the joint limits by the crate's splitmix64, valid or not.
fn drawn_states(robot: &Robot, count: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(11);
    let l = robot.limits();
    (0..count)
        .map(|_| {
            (0..robot.dof())
                .map(|j| l.q_min[j] + rng.unit() * (l.q_max[j] - l.q_min[j]))
                .collect()
        })
        .collect()
}

fn planning(c: &mut Criterion) {
    let (robot, arm) = panda();
    let scene = clutter();
    let mut checker = StateChecker::new(&robot, &scene, CheckerSettings::default()).unwrap();
    let qs = states(&mut checker, 64);
    let mut group = c.benchmark_group(format!("planning/{arm}"));

    // The controller's pass: kinematics, placements, distances at d_outer (0.12 m).
    let mut kin = KinematicsData::new(&robot);
    let mut shapes = placed(robot.link_geometry(), &kin).unwrap();
    let mut distances = DistanceData::new(robot.link_geometry().len(), &scene)
        .with_self_pairs(robot.self_collision().pairs())
        .unwrap();
    let zero = DVector::zeros(robot.dof());
    let mut i = 0;
    group.bench_function("controller_distance_pass", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            let q = DVector::from_column_slice(&qs[i]);
            forward_kinematics(&robot, &mut kin, q.as_view(), zero.as_view());
            update_placements(robot.link_geometry(), &kin, &mut shapes).unwrap();
            distances.compute(&scene, &shapes, 0.12).unwrap();
            black_box(distances.min_distance())
        })
    });
    group.bench_function("state_check", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(checker.check(black_box(&qs[i])).unwrap())
        })
    });
    // What a sampling planner asks: states drawn anywhere in the joint limits (most in
    // collision with the table, the boards or the arm itself), valid or not.
    let drawn = drawn_states(&robot, 256);
    let valid = drawn.iter().filter(|q| checker.is_valid(q)).count();
    println!("{arm}: {valid} of {} drawn states are valid", drawn.len());
    group.bench_function("state_is_valid_drawn", |b| {
        b.iter(|| {
            i = (i + 1) % drawn.len();
            black_box(checker.is_valid(black_box(&drawn[i])))
        })
    });
    // The planner's motion check: from a valid state towards a drawn one, 0.5 rad long
    // (the default planner range), certified or not; a fresh validator each time would
    // measure allocation, so the ends kept from the last segments are what a tree reuses.
    let motions: Vec<(Vec<f64>, Vec<f64>)> = qs
        .iter()
        .zip(drawn.iter().cycle())
        .map(|(a, b)| {
            let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
            let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
            let end = a
                .iter()
                .zip(&d)
                .map(|(x, dx)| x + 0.5 * dx / norm)
                .collect();
            (a.clone(), end)
        })
        .collect();
    let mut planner_validator =
        MotionValidator::new(checker.clone(), CertifySettings::default()).unwrap();
    group.bench_function("check_motion_towards_drawn", |b| {
        b.iter(|| {
            i = (i + 1) % motions.len();
            let (a, q1) = &motions[i];
            black_box(planner_validator.check_motion(a, q1))
        })
    });
    let mut validator = MotionValidator::new(checker.clone(), CertifySettings::default()).unwrap();
    // Segments of 0.2 rad per joint at most, between valid states.
    let segments: Vec<(Vec<f64>, Vec<f64>)> = qs
        .windows(2)
        .map(|w| {
            let q1: Vec<f64> = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| a + (b - a).clamp(-0.2, 0.2))
                .collect();
            (w[0].clone(), q1)
        })
        .collect();
    let evaluations: usize = segments
        .iter()
        .map(|(a, b)| validator.certify(a, b).unwrap().evaluations)
        .sum();
    println!(
        "{arm}: {} segments of at most 0.2 rad per joint take {:.1} state evaluations each on average",
        segments.len(),
        evaluations as f64 / segments.len() as f64
    );
    group.bench_function("certify_segment", |b| {
        b.iter(|| {
            i = (i + 1) % segments.len();
            let (a, q1) = &segments[i];
            black_box(validator.certify(a, q1).unwrap())
        })
    });
    let mut ik = IkSolver::new(checker.clone(), IkSettings::default()).unwrap();
    let goals: Vec<IkGoal> = qs
        .iter()
        .take(8)
        .map(|q| {
            checker.check(q).unwrap();
            IkGoal::Pose {
                pose: *checker.kinematics().tip_pose(),
                position_tolerance: 1e-3,
                angle_tolerance: 1e-2,
            }
        })
        .collect();
    group.sample_size(20);
    group.bench_function("ik_pose_goal", |b| {
        b.iter(|| {
            i = (i + 1) % goals.len();
            black_box(ik.solve(&goals[i], &READY, &mut || false).ok())
        })
    });
    group.sample_size(100);
    let traj = JointTrajectory::through(&qs[..8], robot.limits(), None).unwrap();
    let (mut q, mut dq, mut ddq) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
    let mut t = 0.0;
    group.bench_function("trajectory_sample", |b| {
        b.iter(|| {
            t = (t + 0.013) % traj.duration();
            traj.sample(t, &mut q, &mut dq, &mut ddq).unwrap();
            black_box(q[0])
        })
    });
    group.finish();
}

criterion_group!(benches, planning);
criterion_main!(benches);
