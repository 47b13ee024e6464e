//! Settings that no step can meet are refused when the controller is built, not failed at
//! every step: an eq.-13 margin of half a joint's range or more (its bounds then cross at
//! every state), and gains beyond what any control period down to 1 µs can follow (at
//! 1e308 their products with any error overflow). The limits themselves are accepted.

use aloa_core::scheme::{MAX_POSITION_GAIN, MAX_RATE_GAIN};
use aloa_core::{AloaError, Controller, ControllerSettings, Robot, Scene, Scheme};

fn build(robot: &Robot, edit: impl Fn(&mut ControllerSettings)) -> Result<Controller, AloaError> {
    let mut s = ControllerSettings::default();
    edit(&mut s);
    Controller::new(robot, &Scene::paper_window(), s)
}

fn refused(result: Result<Controller, AloaError>, setting: &str) {
    match result {
        Err(AloaError::InvalidSetting { name, reason }) => {
            assert_eq!(name, setting, "{reason}");
            assert!(!reason.is_empty());
        }
        Err(e) => panic!("{setting}: expected InvalidSetting, got {e}"),
        Ok(_) => panic!("{setting}: accepted"),
    }
}

#[test]
fn a_margin_that_leaves_no_room_in_a_joint_is_refused() {
    for robot in [Robot::pa10(), Robot::panda()] {
        let lim = robot.limits();
        let half = (0..robot.dof())
            .map(|i| 0.5 * (lim.q_max[i] - lim.q_min[i]))
            .fold(f64::INFINITY, f64::min);
        for margin in [half, half * 1.5, 10.0, 1e300] {
            refused(build(&robot, |s| s.coefficients.margin = margin), "margin");
        }
        let err = build(&robot, |s| s.coefficients.margin = half)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("joint"), "{err}");
        // Just under half of the smallest range is accepted, and so is any margin under
        // MAN, which has no bounds.
        assert!(build(&robot, |s| s.coefficients.margin = half * 0.999).is_ok());
        assert!(build(&robot, |s| {
            s.coefficients.margin = 10.0;
            s.scheme = Scheme::Man;
        })
        .is_ok());
    }
}

#[test]
fn gains_no_control_period_can_follow_are_refused() {
    let robot = Robot::pa10();
    type Gain = fn(&mut ControllerSettings, f64);
    let gains: [(&str, Gain, f64); 4] = [
        ("alpha", |s, v| s.coefficients.alpha = v, MAX_RATE_GAIN),
        ("kv", |s, v| s.coefficients.kv = v, MAX_RATE_GAIN),
        ("beta", |s, v| s.coefficients.beta = v, MAX_POSITION_GAIN),
        ("kp", |s, v| s.coefficients.kp = v, MAX_POSITION_GAIN),
    ];
    for (name, set, limit) in gains {
        for v in [limit * 1.000_001, limit * 10.0, 1e300, f64::MAX] {
            refused(build(&robot, |s| set(s, v)), name);
        }
        let mut ctrl = build(&robot, |s| set(s, limit)).unwrap();
        // At the limit a step still gives a finite command.
        let (q, dq) = (robot.home().as_slice().to_vec(), vec![0.3; robot.dof()]);
        let tip = ctrl.kinematics_at(&q).tip_position().coords;
        let z = nalgebra::Vector3::zeros();
        ctrl.step(
            &q,
            &dq,
            &(tip + nalgebra::Vector3::new(0.01, 0.0, 0.0)),
            &z,
            &z,
        )
        .unwrap();
        assert!(
            ctrl.ddq().iter().all(|v| v.is_finite()),
            "{name} = {limit:e}"
        );
    }
    assert_eq!((MAX_RATE_GAIN, MAX_POSITION_GAIN), (1e6, 1e12));
}

#[test]
fn control_periods_outside_one_microsecond_to_one_second_are_refused() {
    use aloa_core::{MAX_DT, MIN_DT};
    let robot = Robot::pa10();
    for scheme in [Scheme::Cbf, Scheme::Aloa, Scheme::Man] {
        for dt in [
            0.0,
            -1e-3,
            f64::NAN,
            f64::INFINITY,
            1e-300,
            0.99e-6,
            1.01,
            1e9,
        ] {
            refused(
                build(&robot, |s| {
                    s.scheme = scheme;
                    s.dt = dt;
                }),
                "dt",
            );
        }
        for dt in [MIN_DT, 1e-3, MAX_DT] {
            let mut ctrl = build(&robot, |s| {
                s.scheme = scheme;
                s.dt = dt;
            })
            .unwrap();
            assert!(ctrl.set_dt(dt * 0.5).is_ok() == (dt * 0.5 >= MIN_DT));
            assert!(ctrl.set_dt(1e300).is_err() && ctrl.set_dt(f64::NAN).is_err());
        }
    }
}

#[test]
fn commands_never_leave_the_acceleration_limits_whatever_the_solver() {
    // Interior-point solutions end a few 1e-9 past an active bound; the command sent is
    // clamped onto the limits, so it is within them exactly (no tolerance here).
    use aloa_core::QpSolverKind;
    use nalgebra::Vector3;
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for robot in [Robot::pa10(), Robot::panda()] {
        let lim = robot.limits().clone();
        let n = robot.dof();
        for scheme in [Scheme::Aloa, Scheme::Cbf] {
            for solver in [QpSolverKind::Pc, QpSolverKind::Clarabel] {
                let mut ctrl = build(&robot, |s| {
                    s.scheme = scheme;
                    s.solver = solver;
                })
                .unwrap();
                let home: Vec<f64> = robot.home().iter().copied().collect();
                let tip = ctrl.kinematics_at(&home).tip_position().coords;
                for _ in 0..40 {
                    // Fast joints and a reference that runs away: the limits bind.
                    let q: Vec<f64> = home.iter().map(|h| h + 0.3 * next()).collect();
                    let dq: Vec<f64> = (0..n).map(|i| 0.9 * lim.dq_max[i] * next()).collect();
                    let r = tip + Vector3::new(next(), next(), next()) * 0.2;
                    let ddr = Vector3::new(next(), next(), next()) * 50.0;
                    ctrl.step(&q, &dq, &r, &Vector3::zeros(), &ddr).unwrap();
                    for (i, x) in ctrl.ddq().iter().enumerate() {
                        assert!(
                            (lim.ddq_min[i]..=lim.ddq_max[i]).contains(x),
                            "{scheme:?} {solver:?} joint {i}: {x} outside [{}, {}]",
                            lim.ddq_min[i],
                            lim.ddq_max[i]
                        );
                    }
                }
            }
        }
    }
}
