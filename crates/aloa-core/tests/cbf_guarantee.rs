//! The `cbf` scheme's guarantee under hostile starts: a link rushing head-on at an obstacle
//! keeps `d_safe` (where the paper's scheme penetrates), a pair rushing in from 0.3 m is in
//! the QP long before `d_outer`, the margin `h ≥ 0` is forward invariant on random fast
//! starts, joints never cross a limit and come back from beyond one, and a robot without
//! acceleration limits is refused by name.

mod common;

use aloa_core::kinematics::tip_jacobian;
use aloa_core::{
    AloaError, Controller, ControllerSettings, Obstacle, Robot, Scene, Scheme, StepStatus,
};
use common::Rng;
use nalgebra::{DVector, Matrix3xX, Point3, Vector3};

fn settings(scheme: Scheme, dt: f64) -> ControllerSettings {
    ControllerSettings {
        scheme,
        dt,
        ..ControllerSettings::default()
    }
}

/// `J⁺ v`: joint velocities that move the tip at `v` with the least joint speed.
fn tip_velocity_start(robot: &Robot, q: &[f64], v: &Vector3<f64>) -> Vec<f64> {
    let mut probe =
        Controller::new(robot, &Scene::default(), ControllerSettings::default()).unwrap();
    probe.kinematics_at(q);
    let mut j = Matrix3xX::zeros(robot.dof());
    tip_jacobian(robot, probe.kinematics(), &mut j);
    let jjt = &j * j.transpose();
    let dq: DVector<f64> = j.transpose() * jjt.try_inverse().unwrap() * v;
    dq.as_slice().to_vec()
}

struct Run {
    start_distance: f64,
    min_distance: f64,
    /// Distance when the first barrier row entered the QP.
    first_row_at: Option<f64>,
    statuses: Vec<StepStatus>,
}

/// The tip starts at `speed` towards a sphere whose surface is `gap` ahead, and the reference
/// keeps driving it straight through the sphere.
fn head_on(robot: &Robot, scheme: Scheme, dir: Vector3<f64>, gap: f64, speed: f64, dt: f64) -> Run {
    let q: Vec<f64> = robot.home().as_slice().to_vec();
    let mut probe =
        Controller::new(robot, &Scene::default(), ControllerSettings::default()).unwrap();
    let tip0 = probe.kinematics_at(&q).tip_position();
    let v = dir.normalize() * speed;
    let radius = 0.03;
    let centre = tip0 + v.normalize() * (gap + radius);
    let scene = Scene::new(vec![
        Obstacle::sphere(Point3::from(centre.coords), radius).unwrap()
    ]);
    let mut ctrl = Controller::new(robot, &scene, settings(scheme, dt)).unwrap();
    let mut dq = tip_velocity_start(robot, &q, &v);
    let mut q = q;
    let mut run = Run {
        start_distance: f64::NAN,
        min_distance: f64::INFINITY,
        first_row_at: None,
        statuses: Vec::new(),
    };
    for k in 0..(3.0 / dt).round() as usize {
        let t = k as f64 * dt;
        let r = tip0.coords + v * t;
        let out = ctrl.step(&q, &dq, &r, &v, &Vector3::zeros()).unwrap();
        run.min_distance = run.min_distance.min(out.min_distance);
        if k == 0 {
            run.start_distance = out.min_distance;
        }
        if out.active_pairs > 0 && run.first_row_at.is_none() {
            run.first_row_at = Some(out.min_distance);
        }
        run.statuses.push(out.status);
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
    }
    run
}

#[test]
fn a_link_rushing_head_on_at_0_3_m_s_keeps_d_safe() {
    let robot = Robot::pa10();
    let d = ControllerSettings::default();
    let d_safe = d.coefficients.d_inner + d.cbf.barrier_margin;
    let directions = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(1.0, 0.0, 0.5),
    ];
    for dt in [0.01, 0.001] {
        for dir in directions {
            let cbf = head_on(&robot, Scheme::Cbf, dir, 0.3, 0.3, dt);
            let aloa = head_on(&robot, Scheme::Aloa, dir, 0.3, 0.3, dt);
            // The sphere is 0.3 m from the arm at the start, ahead of the tip.
            assert!(
                (cbf.start_distance - 0.3).abs() < 1e-9,
                "{dir:?}: {}",
                cbf.start_distance
            );
            // The paper's scheme only stops accelerating towards the sphere once inside
            // d_outer, and the path drives the tip on: it goes through.
            assert!(
                aloa.min_distance < 0.0,
                "{dir:?} dt {dt}: aloa {}",
                aloa.min_distance
            );
            // Within the model's error (0.3 mm on the campaign) of d_safe, never below d_inner.
            assert!(
                cbf.min_distance >= d_safe - 5e-4,
                "{dir:?} dt {dt}: cbf came to {} (d_safe {d_safe})",
                cbf.min_distance
            );
            // The barrier entered the QP well before d_outer (0.12 m).
            let first = cbf.first_row_at.expect("a barrier row entered");
            assert!(first > 0.15, "{dir:?} dt {dt}: first row at d = {first}");
            // Tracking gave way, not safety: no step relaxed the barrier rows.
            assert!(
                !cbf.statuses.contains(&StepStatus::BarrierRelaxed),
                "{dir:?} dt {dt}"
            );
        }
    }
}

#[test]
fn the_braking_aware_margin_is_forward_invariant_on_random_fast_starts() {
    // Random starts moving the tip at up to 0.5 m/s towards a sphere 0.1–0.4 m ahead. Where
    // the start's margin h is non-negative and no step had to relax the barrier rows (the
    // guarantee's conditions), the distance never goes below d_safe.
    let mut rng = Rng::new(21);
    let d = ControllerSettings::default();
    let d_safe = d.coefficients.d_inner + d.cbf.barrier_margin;
    let (mut qualified, mut worst) = (0, f64::INFINITY);
    for robot in [Robot::pa10(), Robot::panda()] {
        for _ in 0..12 {
            let dt = if rng.chance(0.5) { 0.01 } else { 0.002 };
            let dir = Vector3::new(rng.normal(), rng.normal(), rng.normal() - 0.5);
            let (gap, speed) = (rng.uniform(0.1, 0.4), rng.uniform(0.05, 0.5));
            let q: Vec<f64> = robot.home().as_slice().to_vec();
            let mut probe =
                Controller::new(&robot, &Scene::default(), ControllerSettings::default()).unwrap();
            let tip0 = probe.kinematics_at(&q).tip_position();
            let v = dir.normalize() * speed;
            let radius = rng.uniform(0.02, 0.08);
            let centre = tip0 + v.normalize() * (gap + radius);
            let sphere = Obstacle::sphere(Point3::from(centre.coords), radius).unwrap();
            let mut ctrl =
                Controller::new(&robot, &Scene::new(vec![sphere]), settings(Scheme::Cbf, dt))
                    .unwrap();
            let mut dq = tip_velocity_start(&robot, &q, &v);
            let mut q = q;
            let (mut start_margin, mut relaxed, mut min_d) = (f64::NAN, false, f64::INFINITY);
            for k in 0..(2.0 / dt).round() as usize {
                let r = tip0.coords + v * (k as f64 * dt);
                let out = ctrl.step(&q, &dq, &r, &v, &Vector3::zeros()).unwrap();
                if k == 0 {
                    start_margin = out.barrier_margin;
                }
                relaxed |= matches!(
                    out.status,
                    StepStatus::BarrierRelaxed | StepStatus::MaxIterations
                );
                min_d = min_d.min(out.min_distance);
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
            }
            if start_margin >= 0.0 && !relaxed {
                qualified += 1;
                worst = worst.min(min_d);
                assert!(
                    min_d >= d_safe - 5e-4,
                    "{}: h0 {start_margin}, came to {min_d}",
                    robot.name()
                );
            }
        }
    }
    assert!(
        qualified >= 12,
        "only {qualified} runs met the conditions (worst {worst})"
    );
}

#[test]
fn joints_never_cross_a_limit_from_fast_starts_and_come_back_from_beyond_one() {
    let mut rng = Rng::new(22);
    for robot in [Robot::pa10(), Robot::panda()] {
        let n = robot.dof();
        let lim = robot.limits().clone();
        for trial in 0..6 {
            let dt = [0.01, 0.001][trial % 2];
            let mut ctrl =
                Controller::new(&robot, &Scene::default(), settings(Scheme::Cbf, dt)).unwrap();
            let mut q: Vec<f64> = robot.home().as_slice().to_vec();
            // Fast joint velocities in random directions: up to the fastest speed from which
            // the joint can still stop before the limit ahead, braking at κ of its limit
            // (the edge of the viable set), and at most the velocity limit.
            let kappa = ControllerSettings::default().cbf.brake_fraction;
            let mut dq: Vec<f64> = (0..n)
                .map(|i| {
                    let up = rng.chance(0.5);
                    let (room, brake) = if up {
                        (lim.q_max[i] - q[i], -kappa * lim.ddq_min[i])
                    } else {
                        (q[i] - lim.q_min[i], kappa * lim.ddq_max[i])
                    };
                    let v = (2.0 * brake * room).sqrt().min(lim.dq_max[i]) * rng.uniform(0.5, 0.98);
                    if up {
                        v
                    } else {
                        -v
                    }
                })
                .collect();
            let outside = trial >= 4;
            if outside {
                // Start 0.2 rad beyond joint 1's upper limit (0.05 for narrow ranges).
                q[1] = lim.q_max[1] + 0.2f64.min(0.2 * (lim.q_max[1] - lim.q_min[1]));
                dq[1] = 0.1;
            }
            let tip = ctrl.kinematics_at(&q).tip_position().coords;
            let z = Vector3::zeros();
            let mut saw_recovery = false;
            let mut back_inside_at = None;
            for k in 0..(4.0 / dt).round() as usize {
                let out = ctrl.step(&q, &dq, &tip, &z, &z).unwrap();
                saw_recovery |= out.status == StepStatus::LimitRecovery;
                for (i, &a) in ctrl.ddq().iter().enumerate() {
                    assert!(a >= lim.ddq_min[i] - 1e-12 && a <= lim.ddq_max[i] + 1e-12);
                }
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
                let inside =
                    (0..n).all(|i| q[i] >= lim.q_min[i] - 1e-9 && q[i] <= lim.q_max[i] + 1e-9);
                if outside {
                    if inside && back_inside_at.is_none() {
                        back_inside_at = Some(k);
                    }
                    if back_inside_at.is_some() {
                        assert!(
                            inside,
                            "{} trial {trial}: left the limits again at step {k}",
                            robot.name()
                        );
                    }
                } else {
                    assert!(
                        inside,
                        "{} trial {trial}: q {q:?} at step {k}",
                        robot.name()
                    );
                }
            }
            if outside {
                assert!(saw_recovery, "{}: the status said nothing", robot.name());
                assert!(
                    back_inside_at.is_some(),
                    "{}: never came back",
                    robot.name()
                );
            }
        }
    }
}

/// A two-joint arm whose URDF gives no acceleration limits.
const NO_ACCELERATION_LIMITS: &str = r#"<robot name="bare">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="flange" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
</robot>"#;

#[test]
fn a_robot_without_acceleration_limits_is_refused_by_name() {
    let robot = Robot::from_urdf_str(NO_ACCELERATION_LIMITS, None, None).unwrap();
    let err = Controller::new(&robot, &Scene::default(), settings(Scheme::Cbf, 0.01)).unwrap_err();
    assert!(
        matches!(err, AloaError::InvalidSetting { name: "cbf", .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("shoulder, elbow") && msg.contains("with_limits"),
        "{msg}"
    );
    // The paper's scheme runs it as before.
    assert!(Controller::new(&robot, &Scene::default(), settings(Scheme::Aloa, 0.01)).is_ok());
}
