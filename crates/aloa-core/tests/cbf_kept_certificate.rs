//! The `cbf` controller defers its first level's solve while last tick's Farkas certificate
//! still proves it infeasible (`controller/kept_certificate.rs`). That must never hide a
//! feasible first level: on a campaign scene with long runs of `tracking_relaxed` steps,
//! every such step's first-level QP is infeasible for Clarabel, the independent reference,
//! and every `solved` step's command is Clarabel's optimum of the same QP.

#[path = "common/cbf_cases.rs"]
mod cbf_cases;

use aloa_core::{ClarabelOracle, Controller, QpStatus, Robot, Scheme, StepStatus};
use cbf_cases::{cases, run_states, settings};

#[test]
fn a_deferred_first_level_is_infeasible_for_clarabel() {
    let robot = Robot::pa10();
    let case = cases()
        .into_iter()
        .find(|c| c.name == "campaign_3_spheres")
        .unwrap();
    let states = run_states(Scheme::Cbf, &case.scene, case.path.as_ref(), case.dt);
    let mut ctrl = Controller::new(&robot, &case.scene, settings(Scheme::Cbf, case.dt)).unwrap();
    let (mut relaxed, mut solved, mut streak, mut longest) = (0, 0, 0, 0);
    let mut oracle = None;
    for (k, (q, dq, p)) in states.iter().enumerate() {
        let out = ctrl.step(q, dq, &p.r, &p.dr, &p.ddr).unwrap();
        let qp = ctrl.last_qp();
        let oracle =
            oracle.get_or_insert_with(|| ClarabelOracle::new(qp.n(), qp.m_eq(), qp.max_ineq()));
        match out.status {
            StepStatus::TrackingRelaxed => {
                relaxed += 1;
                streak += 1;
                longest = longest.max(streak);
                let reference = oracle.solve(qp).status;
                assert_eq!(reference, QpStatus::Infeasible, "step {k}: {out:?}");
            }
            StepStatus::Solved => {
                streak = 0;
                solved += 1;
                assert_eq!(oracle.solve(qp).status, QpStatus::Solved, "step {k}");
                let gap = ctrl
                    .ddq()
                    .iter()
                    .zip(oracle.x())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(gap < 1e-6, "step {k}: |ddq - Clarabel| = {gap:e}");
            }
            other => panic!("step {k}: {other:?}"),
        }
    }
    // The scene exercises the deferral: long runs of relaxed steps.
    assert!(
        relaxed >= 50 && longest >= 10 && solved >= 500,
        "{relaxed} {longest} {solved}"
    );
}
