//! Under the pose task, `Controller::step_pose` allocates nothing after construction under
//! MAN, ALOA and `cbf`, along a run past the window (obstacle rows appearing) with a turning
//! orientation, and through the relaxed QP.

mod common;

use aloa_core::path::{OrientationProfile, Oriented};
use aloa_core::scheme::Task;
use aloa_core::so3::exp;
use aloa_core::{scenario, Controller, ControllerSettings, Path, Robot, Scheme};
use common::alloc_counter::{allocations_during, Counting};
use nalgebra::Vector3;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn a_pose_step_allocates_nothing_after_construction() {
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    let dt = 0.01;
    for scheme in [Scheme::Man, Scheme::Aloa, Scheme::Cbf] {
        let settings = ControllerSettings {
            scheme,
            task: Task::Pose,
            dt,
            ..sc.settings()
        };
        let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
        let mut q = robot.home().as_slice().to_vec();
        let mut dq = vec![0.0; robot.dof()];
        let kin = ctrl.kinematics_at(&q);
        let (start, start_r) = (kin.tip_position(), kin.tip_pose().rotation);
        let goal = exp(&Vector3::new(0.0, 0.0, 0.3)) * start_r;
        let path = Oriented {
            path: sc.path.curve(),
            orientation: OrientationProfile::keys(&[6.0], &[goal]).unwrap(),
        };
        let mut active_seen = 0;
        let count = allocations_during(|| {
            for k in 0..800 {
                let t = k as f64 * dt;
                let (p, o) = (path.evaluate(t, &start), path.orientation(t, &start_r));
                let out = ctrl.step_pose(&q, &dq, &p, &o).unwrap();
                active_seen = active_seen.max(out.active_pairs);
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
            }
            // A demand beyond the acceleration limits: the relaxed QP (not under MAN).
            let tip = ctrl.kinematics().tip_position();
            let mut far = path.evaluate(8.0, &tip);
            far.r = tip.coords;
            far.ddr = Vector3::new(5.0, 0.0, 0.0);
            let o = path.orientation(8.0, &start_r);
            let out = ctrl.step_pose(&q, &dq, &far, &o).unwrap();
            if scheme != Scheme::Man {
                assert_ne!(out.status, aloa_core::StepStatus::Solved, "{scheme:?}");
            }
        });
        assert_eq!(count, 0, "{scheme:?}: {count} allocations");
        if scheme != Scheme::Man {
            assert!(
                active_seen > 0,
                "{scheme:?}: the run exercised obstacle rows"
            );
        }
    }
}
