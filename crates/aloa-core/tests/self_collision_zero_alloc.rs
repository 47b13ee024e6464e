//! `Controller::step` allocates nothing with self-collision pairs either: their distances
//! (capsule, box and hull pairs), the cap and the two-body rows, under `cbf` and `aloa`.

mod common;

use aloa_core::distance::Scene;
use aloa_core::{Controller, ControllerSettings, LinkGeometry, Scheme};
use common::alloc_counter::{allocations_during, Counting};
use nalgebra::Vector3;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn steps_with_self_pairs_allocate_nothing() {
    let robot = common::robots::shapes_arm();
    let links = LinkGeometry::from_collision(&robot).unwrap();
    let robot = robot.with_link_geometry(links).unwrap();
    assert!(!robot.self_collision().is_empty());
    let scene = Scene::new(vec![]);
    for scheme in [Scheme::Cbf, Scheme::Aloa] {
        let settings = ControllerSettings {
            scheme,
            dt: 0.01,
            ..ControllerSettings::default()
        };
        let mut ctrl = Controller::new(&robot, &scene, settings).unwrap();
        let n = robot.dof();
        let mut q = robot.home().as_slice().to_vec();
        let mut dq = vec![0.0; n];
        let start = ctrl.kinematics_at(&q).tip_position().coords;
        let z = Vector3::zeros();
        let mut rows_seen = 0;
        let mut nearest = f64::INFINITY;
        let count = allocations_during(|| {
            // The tip pulled down next to the base: the arm folds onto itself.
            let target = Vector3::new(0.03, 0.0, 0.12);
            for k in 0..300 {
                let s = (k as f64 / 200.0).min(1.0);
                let r = start + (target - start) * s;
                let out = ctrl.step(&q, &dq, &r, &z, &z).unwrap();
                rows_seen = rows_seen.max(out.active_pairs);
                nearest = nearest.min(out.min_self_distance);
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), 0.01);
            }
        });
        assert_eq!(count, 0, "{scheme:?}: {count} allocations");
        // No obstacle: every row was a self-collision row.
        assert!(rows_seen > 0, "{scheme:?}: no self row ever entered");
        assert!(nearest.is_finite());
    }
}
