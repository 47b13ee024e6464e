//! Moving obstacles: the trajectories' velocity and acceleration against finite differences
//! of their poses, and `cbf` keeping `d_safe` from a sphere that rushes at the arm — because
//! it anticipates the sphere's `v_O`, `a_O`: told nothing of the motion (the pose alone moved
//! every step, as the paper's scheme sees it), the same barrier lets it come closer.

use aloa_core::distance::{ObstacleMotion, ObstacleTrajectory};
use aloa_core::{
    simulate, Controller, ControllerSettings, Obstacle, PlanarCurve, Robot, Scene, Scheme,
    SimOptions,
};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

fn cbf(dt: f64) -> ControllerSettings {
    ControllerSettings {
        scheme: Scheme::Cbf,
        dt,
        ..ControllerSettings::default()
    }
}

#[test]
fn trajectory_rates_match_finite_differences_of_the_pose() {
    let start = Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 0.8),
        UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
    );
    let trajectories = [
        ObstacleTrajectory::Line {
            velocity: Vector3::new(0.1, -0.3, 0.05),
        },
        ObstacleTrajectory::Circle {
            center: Point3::new(0.1, 0.0, 0.7),
            axis: Unit::new_normalize(Vector3::new(0.2, 0.3, 1.0)),
            angular_speed: 1.7,
        },
    ];
    let h = 1e-4;
    for traj in trajectories {
        for t in [0.0, 0.37, 2.5] {
            let p = |s: f64| traj.at(&start, s).0.translation.vector;
            let (pose, m) = traj.at(&start, t);
            let v = (p(t + h) - p(t - h)) / (2.0 * h);
            let a = (p(t + h) - 2.0 * p(t) + p(t - h)) / (h * h);
            assert!((v - m.linear_velocity).norm() < 1e-7, "{traj:?} t {t}");
            assert!((a - m.linear_acceleration).norm() < 1e-4, "{traj:?} t {t}");
            // Translation only: the orientation is the start's.
            assert_eq!(pose.rotation, start.rotation);
            assert_eq!(m.angular_velocity, Vector3::zeros());
        }
    }
    // The circle keeps its radius about the axis.
    let c = ObstacleTrajectory::Circle {
        center: Point3::origin(),
        axis: Vector3::z_axis(),
        angular_speed: 2.0,
    };
    let r0 = Isometry3::translation(0.5, 0.0, 0.3);
    for t in [0.1, 1.0, 3.0] {
        let p = c.at(&r0, t).0.translation.vector;
        assert!((p.xy().norm() - 0.5).abs() < 1e-12 && (p.z - 0.3).abs() < 1e-12);
    }
}

/// The PA10 holds its tip still while a sphere comes at its tool at `speed`; returns the
/// smallest distance. With `tell`, the controller is told the sphere's motion each step.
fn sphere_rushing_at_the_arm(speed: f64, tell: bool, dt: f64) -> f64 {
    let robot = Robot::pa10();
    let radius = 0.04;
    let q: Vec<f64> = robot.home().as_slice().to_vec();
    let mut probe = Controller::new(&robot, &Scene::default(), cbf(dt)).unwrap();
    let tip = probe.kinematics_at(&q).tip_position();
    let start = tip + Vector3::new(0.0, 0.35 + radius, 0.0);
    let scene = Scene::new(vec![Obstacle::sphere(start, radius).unwrap()]);
    let mut ctrl = Controller::new(&robot, &scene, cbf(dt)).unwrap();
    let traj = ObstacleTrajectory::Line {
        velocity: Vector3::new(0.0, -speed, 0.0),
    };
    let pose0 = *scene.obstacles()[0].pose();
    let (mut q, mut dq) = (q, vec![0.0; robot.dof()]);
    let z = Vector3::zeros();
    let mut min_d = f64::INFINITY;
    for k in 0..(2.5 / dt).round() as usize {
        let (pose, motion) = traj.at(&pose0, k as f64 * dt);
        ctrl.scene_mut().set_pose(0, pose).unwrap();
        let motion = if tell {
            motion
        } else {
            ObstacleMotion::default()
        };
        ctrl.scene_mut().set_motion(0, motion).unwrap();
        let out = ctrl.step(&q, &dq, &tip.coords, &z, &z).unwrap();
        min_d = min_d.min(out.min_distance);
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
    }
    min_d
}

#[test]
fn cbf_keeps_d_safe_from_a_sphere_rushing_at_the_arm_because_it_sees_its_velocity() {
    let d = ControllerSettings::default();
    let d_safe = d.coefficients.d_inner + d.cbf.barrier_margin;
    for dt in [0.01, 0.001] {
        let told = sphere_rushing_at_the_arm(0.15, true, dt);
        let blind = sphere_rushing_at_the_arm(0.15, false, dt);
        assert!(
            told >= d_safe - 5e-4,
            "dt {dt}: told of the motion, came to {told}"
        );
        assert!(blind < told - 5e-3, "dt {dt}: blind {blind} vs told {told}");
    }
}

#[test]
fn simulate_moves_obstacles_and_records_their_poses() {
    let robot = Robot::pa10();
    let dt = 0.01;
    let mut probe = Controller::new(&robot, &Scene::default(), cbf(dt)).unwrap();
    let tip = probe.kinematics_at(robot.home().as_slice()).tip_position();
    // A sphere circling the start of the tip's path, crossing the circle the tip follows.
    let centre = tip + Vector3::new(-0.2, 0.0, 0.0);
    let scene = Scene::new(vec![
        Obstacle::sphere(centre + Vector3::new(0.0, 0.2, 0.1), 0.04).unwrap(),
        Obstacle::sphere(Point3::new(2.0, 2.0, 2.0), 0.01).unwrap(),
    ]);
    let orbit = ObstacleTrajectory::Circle {
        center: centre,
        axis: Vector3::x_axis(),
        angular_speed: 0.6,
    };
    let options = SimOptions {
        dt,
        obstacle_trajectories: vec![(0, orbit)],
        ..SimOptions::default()
    };
    let mut ctrl = Controller::new(&robot, &scene, cbf(dt)).unwrap();
    let tr = simulate(&mut ctrl, &PlanarCurve::circle(), &options, None).unwrap();
    let s = tr.summary();
    assert!(s.min_distance >= 0.05, "came to {}", s.min_distance);
    assert!(s.limits_respected());
    assert_eq!(tr.obstacle_poses.len(), tr.len() * 2);
    let pose0 = *scene.obstacles()[0].pose();
    for k in [0, 250, tr.len() - 1] {
        let p = tr.obstacle_poses[2 * k];
        let expect = orbit.at(&pose0, tr.t[k]).0.translation.vector;
        assert!((Vector3::new(p[0], p[1], p[2]) - expect).norm() < 1e-12);
        // The static one stays.
        assert_eq!(&tr.obstacle_poses[2 * k + 1][..3], &[2.0, 2.0, 2.0]);
    }
    // Unknown obstacle index: refused before the run.
    let bad = SimOptions {
        obstacle_trajectories: vec![(5, orbit)],
        ..options
    };
    assert!(simulate(&mut ctrl, &PlanarCurve::circle(), &bad, None).is_err());
}
