//! The paper's eight scenarios (its paths and obstacles) under `cbf`, at 10 ms and 1 ms:
//! never closer than `d_inner + barrier_margin` (up to the model's error), every limit kept,
//! the tip within 1 mm, no step that relaxed a barrier row. The scenarios themselves keep the
//! paper's schemes (`scenario("figN").settings()`).

use aloa_core::{simulate, Controller, ControllerSettings, Robot, Scheme, SimOptions, SCENARIOS};

#[test]
fn the_papers_scenarios_under_cbf_keep_their_distance_limits_and_track() {
    let robot = Robot::pa10();
    for dt in [0.01, 0.001] {
        for sc in SCENARIOS {
            assert_ne!(
                sc.settings().scheme,
                Scheme::Cbf,
                "{}: the paper's scheme",
                sc.name
            );
            let settings = ControllerSettings {
                scheme: Scheme::Cbf,
                ..sc.settings()
            };
            let d_safe = settings.coefficients.d_inner + settings.cbf.barrier_margin;
            let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
            let options = SimOptions {
                dt,
                ..SimOptions::default()
            };
            let tr = simulate(&mut ctrl, &sc.path.curve(), &options, None).unwrap();
            let s = tr.summary();
            let ctx = format!("{} at {dt}: {s:?}", sc.name);
            assert!(s.min_distance >= d_safe - 5e-4, "{ctx}");
            assert!(s.collision_intervals.is_empty(), "{ctx}");
            assert!(s.limits_respected(), "{ctx}");
            assert!(s.max_error < 1e-3, "{ctx}");
            for (status, count) in s.status_counts {
                let allowed = matches!(
                    status,
                    aloa_core::StepStatus::Solved | aloa_core::StepStatus::TrackingRelaxed
                );
                assert!(
                    allowed || count == 0,
                    "{}: {count} steps {status:?}",
                    sc.name
                );
            }
        }
    }
}
