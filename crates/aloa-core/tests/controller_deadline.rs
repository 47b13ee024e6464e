//! A step's budget: when the solver runs out of its work cap (`max_iter`) or of the step's
//! time (`deadline_us`), `step` says so (`MaxIterations`, `MaxTime`) and commands the
//! best candidate that keeps every bound (eq. 13; `cbf`: the viable bounds) and obstacle
//! row (eq. 4/5; `cbf`: the barrier rows) of the step's QP, or else brakes (`cbf`: the
//! corner of the bounds, never a braking that ignores the obstacles); a generous budget
//! changes nothing, under every scheme, and the deadline path allocates nothing.

mod common;

use aloa_core::{
    scenario, Controller, ControllerSettings, Fallback, Path, QpProblem, Robot, Scheme, StepStatus,
};
use common::alloc_counter::{allocations_during, Counting};
use nalgebra::Vector3;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

type State = (Vec<f64>, Vec<f64>, [Vector3<f64>; 3]);

/// fig3's settings under `scheme`, at the runs' dt = 10 ms.
fn fig3_settings(scheme: Scheme) -> ControllerSettings {
    ControllerSettings {
        scheme,
        dt: 0.01,
        ..scenario("fig3").unwrap().settings()
    }
}

/// A state of the fig3 run under `scheme` at dt = 10 ms, under way (so that braking is not
/// zero), whose QP has a binding obstacle row (so that a cold guess that ignores the row
/// fails), and the reference there.
fn binding_row_state(scheme: Scheme) -> State {
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    let path = sc.path.curve();
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), fig3_settings(scheme)).unwrap();
    let (mut q, mut dq) = (robot.home().as_slice().to_vec(), vec![0.0; 8]);
    let start = ctrl.kinematics_at(&q).tip_position();
    for k in 0..1000 {
        let p = path.evaluate(k as f64 * 0.01, &start);
        ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
        let qp = ctrl.last_qp();
        let binding = (0..qp.n_ineq).any(|j| {
            let ax: f64 = (0..8).map(|c| qp.A[(j, c)] * ctrl.ddq()[c]).sum();
            (ax - qp.b[j]).abs() < 1e-9
        });
        if binding && k > 100 {
            return (q, dq, [p.r, p.dr, p.ddr]);
        }
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), 0.01);
    }
    panic!("no step of fig3 under {scheme:?} has a binding row");
}

/// Largest violation of the bounds and rows of `qp` (not its equalities) by `x`.
fn safety_violation(qp: &QpProblem, x: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for j in 0..qp.n_ineq {
        let ax: f64 = (0..qp.n()).map(|c| qp.A[(j, c)] * x[c]).sum();
        worst = worst.max(ax - qp.b[j]);
    }
    for (i, xi) in x.iter().enumerate() {
        worst = worst.max(qp.lower[i] - xi).max(xi - qp.upper[i]);
    }
    worst
}

fn braking(robot: &Robot, dq: &[f64]) -> Vec<f64> {
    let l = robot.limits();
    dq.iter()
        .enumerate()
        .map(|(i, v)| (-25.0 * v).clamp(l.ddq_min[i], l.ddq_max[i]))
        .collect()
}

/// Largest violation of the bounds of `qp` by `x`.
fn bound_violation(qp: &QpProblem, x: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (i, xi) in x.iter().enumerate() {
        worst = worst.max(qp.lower[i] - xi).max(xi - qp.upper[i]);
    }
    worst
}

/// One cold step from `state` with `settings`: status, command, and the step's QP (under
/// `cbf` its first level's: tracking exact, barrier rows, viable bounds).
fn cold_step(settings: ControllerSettings, state: &State) -> (StepStatus, Vec<f64>, QpProblem) {
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
    let (q, dq, [r, dr, ddr]) = state;
    let out = ctrl.step(q, dq, r, dr, ddr).unwrap();
    (out.status, ctrl.ddq().to_vec(), ctrl.last_qp().clone())
}

#[test]
fn out_of_work_the_step_commands_a_candidate_that_keeps_bounds_and_rows() {
    for scheme in [Scheme::Aloa, Scheme::Cbf] {
        let state = binding_row_state(scheme);
        let brake = braking(&Robot::pa10(), &state.1);
        let (mut candidates, mut within_rows) = (0, 0);
        // The paper's iteration alone, cut short after a few steps: the QP is not solved.
        for max_iter in 1..40 {
            let mut settings = fig3_settings(scheme);
            settings.qp.pc.polish = false;
            settings.qp.pc.max_iter = max_iter;
            let (status, ddq, qp) = cold_step(settings, &state);
            let what = format!("{scheme:?}, max_iter {max_iter}");
            assert!(ddq.iter().all(|v| v.is_finite()), "{what}");
            if scheme == Scheme::Cbf {
                // cbf's later levels may still solve within the cap; it never brakes
                // ignoring the bounds.
                assert!(bound_violation(&qp, &ddq) <= 1e-12, "{what}");
                if status != StepStatus::MaxIterations {
                    continue;
                }
            } else {
                assert_eq!(status, StepStatus::MaxIterations, "{what}");
            }
            candidates += 1;
            if ddq != brake && safety_violation(&qp, &ddq) <= 1e-9 {
                within_rows += 1;
            } else if scheme == Scheme::Aloa {
                assert_eq!(ddq, brake, "{what}: neither braking nor within the rows");
            }
        }
        assert!(candidates > 0, "{scheme:?}: the cap never ran out");
        assert!(
            within_rows > 0,
            "{scheme:?}: no step out of work commanded a candidate within the rows"
        );
    }
}

#[test]
fn past_the_deadline_the_step_says_so_and_keeps_bounds_and_rows() {
    for scheme in [Scheme::Aloa, Scheme::Cbf] {
        let state = binding_row_state(scheme);
        let mut settings = fig3_settings(scheme);
        // A budget that has run out before the solver starts.
        settings.deadline_us = Some(1e-3);
        let (status, ddq, qp) = cold_step(settings, &state);
        assert_eq!(status, StepStatus::MaxTime, "{scheme:?}");
        assert!(ddq.iter().all(|v| v.is_finite()));
        let braked = ddq == braking(&Robot::pa10(), &state.1);
        match scheme {
            Scheme::Cbf => assert!(bound_violation(&qp, &ddq) <= 1e-12, "{ddq:?}"),
            _ => assert!(
                braked || safety_violation(&qp, &ddq) <= 1e-9,
                "neither braking nor within the bounds and rows: {ddq:?}"
            ),
        }
    }
}

#[test]
fn man_has_no_solver_to_cut_short() {
    // MAN's pseudo-inverse is closed form: a budget that ran out before the step does not
    // change its command.
    let state = binding_row_state(Scheme::Aloa);
    let man = |deadline_us| {
        let settings = ControllerSettings {
            deadline_us,
            ..fig3_settings(Scheme::Man)
        };
        cold_step(settings, &state)
    };
    let (status, ddq, _) = man(Some(1e-3));
    assert_eq!(status, StepStatus::Solved);
    assert_eq!(ddq, man(None).1);
}

#[test]
fn with_the_brake_fallback_an_exhausted_budget_brakes() {
    let state = binding_row_state(Scheme::Aloa);
    let mut settings = fig3_settings(Scheme::Aloa);
    settings.qp.pc.polish = false;
    settings.qp.pc.max_iter = 10;
    settings.on_failure = Fallback::Brake;
    let (status, ddq, _) = cold_step(settings, &state);
    assert_eq!(status, StepStatus::MaxIterations);
    assert_eq!(ddq, braking(&Robot::pa10(), &state.1));
}

#[test]
fn a_generous_deadline_changes_no_step_of_a_run() {
    let robot = Robot::pa10();
    let runs = [
        ("fig3", Scheme::Aloa),
        ("fig8", Scheme::Man),
        ("fig3", Scheme::Cbf),
        ("fig7", Scheme::Cbf),
    ];
    for (name, scheme) in runs {
        let sc = scenario(name).unwrap();
        let path = sc.path.curve();
        let run = |deadline_us| {
            let settings = ControllerSettings {
                deadline_us,
                scheme,
                dt: 0.01,
                ..sc.settings()
            };
            let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
            let (mut q, mut dq) = (robot.home().as_slice().to_vec(), vec![0.0; 8]);
            let start = ctrl.kinematics_at(&q).tip_position();
            let mut trace = Vec::new();
            for k in 0..1001 {
                let p = path.evaluate(k as f64 * 0.01, &start);
                let out = ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
                trace.push((
                    out.status,
                    ctrl.ddq().iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                ));
                aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), 0.01);
            }
            trace
        };
        assert_eq!(run(None), run(Some(1e9)), "{name} under {scheme:?}");
    }
}

#[test]
fn a_bad_deadline_is_a_set_up_error() {
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let settings = ControllerSettings {
            deadline_us: Some(bad),
            ..sc.settings()
        };
        assert!(settings.validate().is_err(), "{bad}");
        assert!(Controller::new(&robot, &sc.obstacle.scene(), settings).is_err());
    }
}

#[test]
fn the_deadline_path_allocates_nothing() {
    let robot = Robot::pa10();
    let sc = scenario("fig3").unwrap();
    for (scheme, deadline_us) in [Scheme::Aloa, Scheme::Cbf]
        .into_iter()
        .flat_map(|s| [(s, 1e-3), (s, 2.0), (s, 1e6)])
    {
        let state = binding_row_state(scheme);
        let settings = ControllerSettings {
            deadline_us: Some(deadline_us),
            ..fig3_settings(scheme)
        };
        let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
        let (q, dq, [r, dr, ddr]) = &state;
        let tip = ctrl.kinematics_at(q).tip_position().coords;
        let z = Vector3::zeros();
        let mut statuses = Vec::with_capacity(64);
        let n = allocations_during(|| {
            for _ in 0..20 {
                ctrl.reset();
                statuses.push(ctrl.step(q, dq, r, dr, ddr).unwrap().status);
                // An infeasible demand: the relaxed QP under the same deadline.
                statuses.push(
                    ctrl.step(q, dq, &tip, &z, &Vector3::new(5.0, 0.0, 0.0))
                        .unwrap()
                        .status,
                );
            }
        });
        assert_eq!(
            n, 0,
            "{scheme:?}, deadline {deadline_us} µs: {n} allocations ({statuses:?})"
        );
        if deadline_us < 1.0 {
            assert!(
                statuses.iter().all(|s| *s == StepStatus::MaxTime),
                "{statuses:?}"
            );
        }
    }
}
