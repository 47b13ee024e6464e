//! After construction, `Controller::step` under `cbf` allocates nothing: along the paper's
//! runs, a campaign run with speed rows, against a moving obstacle, and through every level
//! (tracking relaxed, barrier relaxed), a joint brought back from beyond its limit, and NaN
//! input.

mod common;

use aloa_core::{
    scenario, Campaign, Controller, ControllerSettings, Obstacle, Path, PlanarCurve, Robot, Scene,
    Scheme, StepStatus,
};
use common::alloc_counter::{allocations_during, Counting};
use nalgebra::{Point3, Vector3};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn cbf(dt: f64) -> ControllerSettings {
    ControllerSettings {
        scheme: Scheme::Cbf,
        dt,
        ..ControllerSettings::default()
    }
}

#[test]
fn a_cbf_step_allocates_nothing_after_construction() {
    let robot = Robot::pa10();
    let dt = 0.01;
    for name in ["fig3", "fig5", "fig7"] {
        let sc = scenario(name).unwrap();
        let path = sc.path.curve();
        let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), cbf(dt)).unwrap();
        let mut q = robot.home().as_slice().to_vec();
        let mut dq = vec![0.0; 8];
        let start = ctrl.kinematics_at(&q).tip_position();
        let mut rows_seen = 0;
        let count = allocations_during(|| {
            for k in 0..1000 {
                let p = path.evaluate(k as f64 * dt, &start);
                let out = ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
                rows_seen = rows_seen.max(out.active_pairs);
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
            }
        });
        assert_eq!(count, 0, "{name}: {count} allocations in 1000 steps");
        assert!(rows_seen > 0, "{name}: the run exercised barrier rows");
    }
}

#[test]
fn a_cbf_step_with_a_speed_row_allocates_nothing() {
    // Campaign seed 3, scene 231 (PA10 circle, 10 ms): a link slides round two spheres and
    // the speed row (scheme::speed_row) is in the QP on many steps.
    let robot = Robot::pa10();
    let dt = 0.01;
    let spec = common::campaigns::pa10_paper_paths(vec![Scheme::Cbf], dt, 3, 232);
    let campaign = Campaign::new(spec).unwrap();
    let scene = campaign.scene(231);
    let path = PlanarCurve::circle();
    let mut ctrl = Controller::new(&robot, &scene, cbf(dt)).unwrap();
    let mut q = robot.home().as_slice().to_vec();
    let mut dq = vec![0.0; 8];
    let start = ctrl.kinematics_at(&q).tip_position();
    let mut with_speed_row = 0;
    let count = allocations_during(|| {
        for k in 0..1001 {
            let p = path.evaluate(k as f64 * dt, &start);
            ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
            let qp = ctrl.last_qp();
            let keys = &qp.row_keys[..qp.n_ineq];
            with_speed_row +=
                usize::from(keys.contains(&aloa_core::scheme::speed_row::SPEED_ROW_KEY));
            aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
        }
    });
    assert_eq!(count, 0, "{count} allocations in 1001 steps");
    assert!(
        with_speed_row > 20,
        "{with_speed_row} steps with a speed row"
    );
}

#[test]
fn every_level_and_fallback_allocates_nothing() {
    let robot = Robot::pa10();
    let dt = 0.01;
    let q0 = robot.home().as_slice().to_vec();
    let probe = {
        let mut c = Controller::new(&robot, &Scene::default(), cbf(dt)).unwrap();
        c.kinematics_at(&q0).tip_position()
    };
    // Two spheres pinching the tool tip, one of them moving: the rows can conflict.
    let scene = Scene::new(vec![
        Obstacle::sphere(probe + Vector3::new(0.09, 0.0, 0.0), 0.03).unwrap(),
        Obstacle::sphere(
            Point3::from(probe.coords + Vector3::new(-0.09, 0.0, 0.0)),
            0.03,
        )
        .unwrap(),
    ]);
    let mut ctrl = Controller::new(&robot, &scene, cbf(dt)).unwrap();
    ctrl.scene_mut()
        .set_velocity(0, Vector3::new(-0.2, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.5))
        .unwrap();
    let mut seen = Vec::with_capacity(300);
    let mut bad = q0.clone();
    let mut q = q0.clone();
    let mut dq = vec![0.0; 8];
    let count = allocations_during(|| {
        let z = Vector3::zeros();
        for k in 0..200 {
            // A reference that runs into the first sphere, and asks too much besides.
            let r = probe.coords + Vector3::new(0.002 * k as f64, 0.0, 0.0);
            let out = ctrl
                .step(&q, &dq, &r, &Vector3::new(0.2, 0.0, 0.0), &z)
                .unwrap();
            seen.push(out.status);
            aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
        }
        // A joint beyond its limit.
        bad.copy_from_slice(&q0);
        bad[1] = 2.0;
        seen.push(ctrl.step(&bad, &dq, &probe.coords, &z, &z).unwrap().status);
        // NaN input.
        bad[0] = f64::NAN;
        seen.push(ctrl.step(&bad, &dq, &probe.coords, &z, &z).unwrap().status);
    });
    assert_eq!(count, 0, "{count} allocations");
    for status in [
        StepStatus::TrackingRelaxed,
        StepStatus::BarrierRelaxed,
        StepStatus::LimitRecovery,
        StepStatus::InvalidInput,
    ] {
        assert!(seen.contains(&status), "{status:?} not exercised: {seen:?}");
    }
}
