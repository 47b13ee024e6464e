//! Random infeasible QPs — equalities out of reach of the box, rows cutting the feasible
//! set away, both by small margins as on the fig8 path — for which Clarabel, the
//! independent reference, says `Infeasible`: the eq.-19 solver must say so too, cold and
//! in few iterations (its exact engine finds the Farkas combination; its certificate test
//! confirms it). Where Clarabel finds a solution, it must find it too. A certificate kept
//! for the next tick (`QpProblem::infeasible_by`, rows matched by key) proves only what
//! Clarabel finds infeasible, and no multipliers prove a feasible problem infeasible.

mod common;

use aloa_core::{ClarabelOracle, PcSettings, PcSolver, QpProblem, QpStatus};
use common::Rng;

const N: usize = 8;
const M: usize = 3;
const CAP: usize = 6;

/// A QP near the edge of feasibility: `J x = J x0` with `x0` drawn around the box
/// `[-1, 1]ⁿ` (sometimes outside), rows `a·x ≤ a·x0 - margin` with margins of either sign.
/// `Q` is `I` or `M Mᵀ + 0.1 I`.
fn edge_case(rng: &mut Rng) -> QpProblem {
    let mut qp = QpProblem::new(N, M, CAP);
    if rng.chance(0.5) {
        for i in 0..N {
            for j in 0..N {
                qp.Q[(i, j)] = if i == j { 0.1 } else { 0.0 };
            }
        }
        for _ in 0..N {
            let v: Vec<f64> = (0..N).map(|_| rng.normal() / (N as f64).sqrt()).collect();
            for i in 0..N {
                for j in 0..N {
                    qp.Q[(i, j)] += v[i] * v[j];
                }
            }
        }
        for i in 0..N {
            qp.p[i] = rng.normal();
        }
    }
    let spread = rng.uniform(0.9, 1.3);
    let x0: Vec<f64> = (0..N).map(|_| rng.uniform(-spread, spread)).collect();
    for i in 0..M {
        for j in 0..N {
            qp.J[(i, j)] = rng.normal();
        }
        qp.d[i] = (0..N).map(|j| qp.J[(i, j)] * x0[j]).sum();
    }
    for _ in 0..rng.int(0, CAP) {
        let a = rng.unit_vector(N);
        let ax0: f64 = a.iter().zip(&x0).map(|(u, v)| u * v).sum();
        let margin = rng.uniform(-0.05, 0.3);
        qp.push_inequality(&a, ax0 - margin, qp.n_ineq as u64)
            .unwrap();
    }
    for i in 0..N {
        qp.lower[i] = -1.0;
        qp.upper[i] = 1.0;
    }
    qp.check().unwrap();
    qp
}

#[test]
fn pc_certifies_infeasibility_wherever_clarabel_finds_it() {
    let mut rng = Rng::new(0x1BFE_A51B);
    let settings = PcSettings {
        max_iter: 20_000,
        ..PcSettings::default()
    };
    let mut pc = PcSolver::new(N, M, CAP, settings).unwrap();
    let mut oracle = ClarabelOracle::new(N, M, CAP);
    let (mut infeasible, mut feasible) = (0, 0);
    let mut worst_iterations = 0;
    let mut slow = vec![];
    for case in 0..600 {
        let qp = edge_case(&mut rng);
        let reference = oracle.solve(&qp).status;
        pc.reset();
        let info = pc.solve(&qp);
        match reference {
            QpStatus::Infeasible => {
                infeasible += 1;
                assert_eq!(info.status, QpStatus::Infeasible, "case {case}: {info:?}");
                worst_iterations = worst_iterations.max(info.iterations);
                if info.iterations > 200 {
                    slow.push((case, info.iterations));
                }
            }
            QpStatus::Solved => {
                feasible += 1;
                assert_eq!(info.status, QpStatus::Solved, "case {case}: {info:?}");
            }
            _ => {}
        }
        assert!(pc.x().iter().all(|v| v.is_finite()), "case {case}");
    }
    eprintln!("{infeasible} infeasible, {feasible} feasible; worst {worst_iterations} iterations; slow {slow:?}");
    assert!(
        infeasible >= 80 && feasible >= 80,
        "{infeasible} / {feasible}"
    );
    assert!(slow.is_empty(), "more than 200 iterations: {slow:?}");
}

/// The next tick's problem: `d` and `b` moved by up to `shift`, rows in another order.
fn next_tick(qp: &QpProblem, rng: &mut Rng, shift: f64) -> QpProblem {
    let mut next = QpProblem::new(N, M, CAP);
    next.Q.copy_from(&qp.Q);
    next.p.copy_from(&qp.p);
    next.J.copy_from(&qp.J);
    next.lower.copy_from(&qp.lower);
    next.upper.copy_from(&qp.upper);
    for i in 0..M {
        next.d[i] = qp.d[i] + rng.uniform(-shift, shift);
    }
    for k in (0..qp.n_ineq).rev() {
        let row: Vec<f64> = (0..N).map(|j| qp.A[(k, j)]).collect();
        next.push_inequality(&row, qp.b[k] + rng.uniform(-shift, shift), qp.row_keys[k])
            .unwrap();
    }
    next
}

#[test]
fn a_kept_certificate_proves_only_what_clarabel_finds_infeasible() {
    let mut rng = Rng::new(0xCE27_F00D);
    let mut pc = PcSolver::new(N, M, CAP, PcSettings::default()).unwrap();
    let mut oracle = ClarabelOracle::new(N, M, CAP);
    let (mut kept, mut proved_next, mut refused_feasible) = (0, 0, 0);
    for case in 0..600 {
        let qp = edge_case(&mut rng);
        pc.reset();
        let info = pc.solve(&qp);
        if info.status == QpStatus::Infeasible {
            let Some((mu, nu)) = pc.certificate_duals() else {
                continue; // crossed bounds: no multipliers
            };
            let (mu, nu_by_key) = (mu.to_vec(), nu.to_vec());
            // The certificate of this problem proves it.
            if qp.infeasible_by(&mu, &nu_by_key, 1e-6) {
                kept += 1;
                assert_eq!(
                    oracle.solve(&qp).status,
                    QpStatus::Infeasible,
                    "case {case}"
                );
            }
            // On the next tick's problem, with the rows matched by key.
            let next = next_tick(&qp, &mut rng, 0.02);
            let nu_next: Vec<f64> = (0..next.n_ineq)
                .map(|j| {
                    let key = next.row_keys[j];
                    (0..qp.n_ineq)
                        .find(|&i| qp.row_keys[i] == key)
                        .map_or(0.0, |i| nu_by_key[i])
                })
                .collect();
            if next.infeasible_by(&mu, &nu_next, 1e-6) {
                proved_next += 1;
                let reference = oracle.solve(&next).status;
                assert_eq!(reference, QpStatus::Infeasible, "case {case}: next tick");
            }
        } else if oracle.solve(&qp).status == QpStatus::Solved {
            // No multipliers prove a feasible problem infeasible.
            for _ in 0..20 {
                let mu: Vec<f64> = (0..M).map(|_| 10.0 * rng.normal()).collect();
                let nu: Vec<f64> = (0..qp.n_ineq).map(|_| rng.uniform(0.0, 10.0)).collect();
                assert!(!qp.infeasible_by(&mu, &nu, 0.0), "case {case}");
            }
            refused_feasible += 1;
        }
    }
    eprintln!("kept {kept}, proved next {proved_next}, feasible refused {refused_feasible}");
    // Not vacuous: most certificates hold with the margin, many on the next tick too.
    assert!(
        kept >= 60 && proved_next >= 30 && refused_feasible >= 60,
        "{kept} {proved_next} {refused_feasible}"
    );
    // Malformed multipliers say nothing.
    let qp = edge_case(&mut rng);
    assert!(!qp.infeasible_by(&[1.0], &[], 0.0));
    let negative = vec![-1.0; qp.n_ineq];
    assert!(!qp.infeasible_by(&[0.0; M], &negative, 0.0));
}
