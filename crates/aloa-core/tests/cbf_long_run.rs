//! One simulated hour of the paper's circle past the window, repeated without restarting
//! laps, under `cbf` at 10 ms (360 000 steps): the null-space damping and posture keep the
//! joints from drifting, so the arm stays within every limit and clear of the window, and
//! each lap ends where the first did. (The paper's scheme drifts into a position limit within
//! a few laps: `cargo run --release --example long_run`.)

use aloa_core::{
    integrate, scenario, Controller, ControllerSettings, Path, Robot, Scheme, StepStatus,
};

#[test]
fn an_hour_of_repeated_circles_stays_within_limits_and_clear() {
    let dt = 0.01;
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    let settings = ControllerSettings {
        scheme: Scheme::Cbf,
        dt,
        ..ControllerSettings::default()
    };
    let d_inner = settings.coefficients.d_inner;
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
    let path = sc.path.curve();
    let steps_per_lap = (path.duration() / dt).round() as usize;
    let laps = (3600.0 / path.duration()).round() as usize;
    let lim = robot.limits().clone();
    let n = robot.dof();
    let mut q: Vec<f64> = robot.home().as_slice().to_vec();
    let mut dq = vec![0.0; n];
    let start = ctrl.kinematics_at(&q).tip_position();
    let (mut max_err, mut min_d, mut worst_excess) = (0.0f64, f64::INFINITY, 0.0f64);
    let mut lap_starts: Vec<Vec<f64>> = Vec::new();
    let mut counts = [0usize; StepStatus::ALL.len()];
    for _ in 0..laps {
        lap_starts.push(q.clone());
        for k in 0..steps_per_lap {
            let r = path.evaluate(k as f64 * dt, &start);
            let out = ctrl.step(&q, &dq, &r.r, &r.dr, &r.ddr).unwrap();
            max_err = max_err.max(out.tracking_error);
            min_d = min_d.min(out.min_distance);
            counts[StepStatus::ALL
                .iter()
                .position(|&s| s == out.status)
                .unwrap()] += 1;
            integrate(&mut q, &mut dq, ctrl.ddq(), dt);
            for i in 0..n {
                let excess = (q[i] - lim.q_max[i])
                    .max(lim.q_min[i] - q[i])
                    .max(dq[i] - lim.dq_max[i])
                    .max(lim.dq_min[i] - dq[i]);
                worst_excess = worst_excess.max(excess);
            }
        }
    }
    assert_eq!(laps, 360);
    assert!(
        worst_excess <= 1e-9,
        "a limit was crossed by {worst_excess}"
    );
    assert!(min_d >= d_inner, "came to {min_d} of the window");
    assert!(max_err < 1e-3, "tip error {max_err}");
    assert_eq!(counts[0], laps * steps_per_lap, "statuses {counts:?}");
    // No drift: every lap starts where the second did (the first starts at rest).
    let drift = lap_starts[2..]
        .iter()
        .map(|s| {
            s.iter()
                .zip(&lap_starts[1])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(drift < 1e-3, "the laps drift by {drift} rad");
}
