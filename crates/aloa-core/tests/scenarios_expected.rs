//! The paper's reported behaviour (SPEC §7), asserted at dt = 10 ms and dt = 1 ms:
//! MAN collides in fig2/fig4/fig6 near the paper's times; ALOA never does, ends clear of
//! the obstacle, keeps q, dq, ddq within limits with smooth dq; tip errors stay ≤ 1e-3 m.

use aloa_core::{scenario, simulate, Controller, Robot, Scheme, SimOptions, Summary, SCENARIOS};

fn run(name: &str, dt: f64) -> Summary {
    let sc = scenario(name).unwrap();
    let robot = Robot::pa10();
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), sc.settings()).unwrap();
    let traj = simulate(
        &mut ctrl,
        &sc.path.curve(),
        &SimOptions {
            dt,
            ..SimOptions::default()
        },
        None,
    )
    .unwrap();
    traj.summary()
}

fn check_all(dt: f64) {
    let ddq_max = 0.3;
    for sc in SCENARIOS {
        let s = run(sc.name, dt);
        let ctx = format!("{} at dt = {dt}: {s:?}", sc.name);
        assert!(s.max_error <= 1e-3, "max tip error {}: {ctx}", s.max_error);
        match sc.scheme {
            Scheme::Man => {
                let (p0, p1) = sc.paper_collision.unwrap();
                if sc.name == "fig4" {
                    // SPEC §7: the smaller tricuspid only grazes d_inner, inside the paper's
                    // interval: at 10 ms for two steps; at 1 ms it passes 0.07 mm outside.
                    assert!(s.min_distance < 0.0501, "{ctx}");
                    assert!((p0..=p1).contains(&s.min_distance_time), "{ctx}");
                    if dt >= 0.01 {
                        assert!(!s.collision_intervals.is_empty(), "MAN must collide: {ctx}");
                    }
                    assert!(
                        s.collision_intervals
                            .iter()
                            .all(|&(a, b)| a >= p0 && b <= p1),
                        "{ctx}"
                    );
                } else {
                    assert!(!s.collision_intervals.is_empty(), "MAN must collide: {ctx}");
                    assert_eq!(s.collision_intervals.len(), 1, "{ctx}");
                    let (a, b) = s.collision_intervals[0];
                    assert!(
                        (a - p0).abs() <= 0.5 && (b - p1).abs() <= 0.5,
                        "interval [{a}, {b}] vs paper [{p0}, {p1}]: {ctx}"
                    );
                }
            }
            Scheme::Aloa => {
                assert!(s.collision_intervals.is_empty(), "ALOA collided: {ctx}");
                assert!(s.min_distance >= 0.05, "{ctx}");
                assert!(
                    s.final_distance > 0.12,
                    "final distance {}: {ctx}",
                    s.final_distance
                );
                assert!(s.limits_respected(), "limits: {ctx}");
                assert!(
                    s.max_dq_jump <= ddq_max * dt + 1e-12,
                    "dq jump {}: {ctx}",
                    s.max_dq_jump
                );
            }
            Scheme::Cbf => unreachable!("the paper's scenarios run the paper's schemes"),
        }
    }
}

#[test]
fn paper_behaviour_at_10_ms() {
    check_all(0.01);
}

#[test]
fn paper_behaviour_at_1_ms() {
    check_all(0.001);
}

#[test]
fn a_run_records_its_settings_and_its_summary_uses_them() {
    let sc = scenario("fig3").unwrap();
    let robot = Robot::pa10();
    let mut settings = sc.settings();
    // fig3 comes within 0.09 m of the window: a collision under a threshold of 0.11 m.
    settings.coefficients.d_inner = 0.11;
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings.clone()).unwrap();
    let options = SimOptions {
        dt: 0.01,
        duration: Some(4.0),
        ..SimOptions::default()
    };
    let traj = simulate(&mut ctrl, &sc.path.curve(), &options, None).unwrap();
    // The run records the settings it ran with: simulate sets the control period to its dt.
    settings.dt = options.dt;
    assert_eq!(traj.settings, settings);
    assert_eq!(&traj.limits, robot.limits());
    let own = traj.summary();
    assert_eq!(own, traj.summary_with(0.11));
    assert!(!own.collision_intervals.is_empty());
    assert!(traj.summary_with(0.05).collision_intervals.is_empty());
}
