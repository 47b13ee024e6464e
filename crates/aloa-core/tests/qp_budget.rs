//! A solve's work budget: `max_iter` caps exactly what `iterations` counts; a solve that
//! runs out of it (`MaxIterations`) or out of time (`MaxTime`) returns its best candidate
//! (the lowest residual seen, not the last iterate) and the best one that keeps every row;
//! a generous budget changes nothing.

mod common;

use aloa_core::{
    ClarabelSettings, PcSettings, PcSolver, QpSettings, QpSolver, QpSolverKind, QpStatus,
};
use common::qp_collection::{load_collection, HardQp};
use common::{natural_residual, primal_violation};

/// Members that eq. 19 alone does not solve in a few hundred steps, the ones where the
/// budget matters.
fn hard_members() -> Vec<HardQp> {
    load_collection()
        .into_iter()
        .filter(|h| h.expect == "solved")
        .filter(|h| {
            let settings = PcSettings {
                max_iter: 300,
                ..PcSettings::pure()
            };
            let mut pc = PcSolver::for_problem(&h.problem, settings).unwrap();
            pc.solve(&h.problem).status == QpStatus::MaxIterations
        })
        .take(40)
        .collect()
}

#[test]
fn iterations_never_exceed_max_iter() {
    for h in load_collection().iter().step_by(7) {
        for max_iter in [1, 2, 3, 5, 8, 13, 21, 34] {
            for polish in [true, false] {
                let settings = PcSettings {
                    max_iter,
                    polish,
                    ..PcSettings::default()
                };
                let mut pc = PcSolver::for_problem(&h.problem, settings).unwrap();
                let info = pc.solve(&h.problem);
                assert!(
                    info.iterations <= max_iter,
                    "{}: {info:?} with max_iter {max_iter}",
                    h.name
                );
                assert_eq!(info.iterations, pc.last_stats().total());
                if info.status == QpStatus::MaxIterations {
                    assert_eq!(info.iterations, max_iter, "{}: {info:?}", h.name);
                }
            }
        }
    }
}

#[test]
fn an_unsolved_solve_returns_the_lowest_residual_it_saw() {
    let members = hard_members();
    assert!(members.len() >= 20, "only {} hard members", members.len());
    for h in &members {
        let p = &h.problem;
        let mut last = f64::INFINITY;
        for max_iter in (1..=120).step_by(7) {
            let settings = PcSettings {
                max_iter,
                ..PcSettings::pure()
            };
            let mut pc = PcSolver::for_problem(p, settings).unwrap();
            let info = pc.solve(p);
            assert_eq!(info.status, QpStatus::MaxIterations, "{}", h.name);
            // The residual reported is the returned point's (computed independently).
            let res = natural_residual(p, pc.x(), pc.mu(), pc.nu());
            assert!(
                (res - info.residual).abs() <= 1e-9 * res.max(1.0),
                "{}: reported {} vs {res}",
                h.name,
                info.residual
            );
            // More work never returns a worse point: it is the best so far, not the last.
            assert!(
                info.residual <= last,
                "{}: residual {} after {max_iter} steps, {last} before",
                h.name,
                info.residual
            );
            last = info.residual;
            // Every candidate is projected onto the bounds.
            for i in 0..p.n() {
                assert!(pc.x()[i] >= p.lower[i] && pc.x()[i] <= p.upper[i]);
            }
        }
    }
}

#[test]
fn the_best_candidate_within_the_rows_keeps_every_row_and_bound() {
    let mut found = 0;
    for h in hard_members() {
        let p = &h.problem;
        let settings = PcSettings {
            max_iter: 50,
            ..PcSettings::pure()
        };
        let mut pc = PcSolver::for_problem(p, settings).unwrap();
        let info = pc.solve(p);
        if let Some((x, residual)) = pc.x_within_rows() {
            found += 1;
            assert!(residual >= info.residual, "{}", h.name);
            // Only the equalities may be off: the rows and bounds hold (to tol).
            let mut rows_only = p.clone();
            rows_only.J.fill(0.0);
            rows_only.d.fill(0.0);
            let viol = primal_violation(&rows_only, x);
            assert!(viol <= 1e-8, "{}: rows violated by {viol:e}", h.name);
        }
    }
    assert!(
        found >= 5,
        "only {found} solves had a candidate within the rows"
    );
}

#[test]
fn a_solved_qp_is_its_own_best_candidate_within_the_rows() {
    for h in load_collection()
        .iter()
        .filter(|h| h.expect == "solved")
        .step_by(13)
    {
        let mut pc = PcSolver::for_problem(&h.problem, PcSettings::default()).unwrap();
        assert_eq!(pc.solve(&h.problem).status, QpStatus::Solved, "{}", h.name);
        let (x, _) = pc.x_within_rows().expect("the optimum keeps the rows");
        assert_eq!(x, pc.x());
    }
}

#[test]
fn an_expired_deadline_ends_with_max_time_and_a_point_in_the_bounds() {
    for h in hard_members() {
        let p = &h.problem;
        let settings = PcSettings {
            deadline_us: Some(1e-3),
            ..PcSettings::default()
        };
        let mut pc = PcSolver::for_problem(p, settings).unwrap();
        let info = pc.solve(p);
        assert_eq!(info.status, QpStatus::MaxTime, "{}: {info:?}", h.name);
        assert!(info.residual.is_finite(), "{}: {info:?}", h.name);
        for i in 0..p.n() {
            assert!(pc.x()[i] >= p.lower[i] && pc.x()[i] <= p.upper[i]);
        }
    }
}

#[test]
fn a_generous_deadline_changes_nothing() {
    for h in load_collection().iter().step_by(5) {
        let run = |deadline_us| {
            let settings = PcSettings {
                deadline_us,
                ..PcSettings::default()
            };
            let mut pc = PcSolver::for_problem(&h.problem, settings).unwrap();
            let info = pc.solve(&h.problem);
            // Bits, so that a NaN residual (crossed bounds) compares equal to itself.
            let bits: Vec<u64> = pc.x().iter().map(|v| v.to_bits()).collect();
            (info.status, info.iterations, info.residual.to_bits(), bits)
        };
        assert_eq!(run(None), run(Some(1e9)), "{}", h.name);
    }
}

#[test]
fn clarabel_honours_the_deadline_too() {
    let h = hard_members().remove(0);
    let p = &h.problem;
    let settings = QpSettings {
        clarabel: ClarabelSettings {
            deadline_us: Some(1e-3),
            ..ClarabelSettings::default()
        },
        ..QpSettings::default()
    };
    let mut solver = QpSolver::new(
        QpSolverKind::Clarabel,
        p.n(),
        p.m_eq(),
        p.max_ineq(),
        settings,
    )
    .unwrap();
    assert_eq!(solver.solve(p).status, QpStatus::MaxTime);
}

#[test]
fn a_bad_deadline_is_a_set_up_error() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let settings = PcSettings {
            deadline_us: Some(bad),
            ..PcSettings::default()
        };
        assert!(settings.validate().is_err(), "{bad}");
        let settings = ClarabelSettings {
            deadline_us: Some(bad),
            ..ClarabelSettings::default()
        };
        assert!(settings.validate().is_err(), "{bad}");
    }
}

#[test]
fn cut_short_a_solve_still_finds_a_point_within_the_rows_where_one_exists() {
    // The relaxed QPs of the collection: their rows and bounds admit a point whenever
    // Clarabel solves them; after 3 eq.-19 steps or 3 units of the default schedule the
    // solver has one (moved into the rows if no candidate was).
    let mut tried = 0;
    for h in load_collection()
        .iter()
        .filter(|h| h.family == "relaxed" && h.expect == "solved" && h.problem.n_ineq > 0)
    {
        for polish in [false, true] {
            let settings = PcSettings {
                max_iter: 3,
                polish,
                ..PcSettings::default()
            };
            let mut pc = PcSolver::for_problem(&h.problem, settings).unwrap();
            let info = pc.solve(&h.problem);
            if info.status == QpStatus::Solved {
                continue;
            }
            tried += 1;
            let (x, _) = pc.x_within_rows().unwrap_or_else(|| {
                panic!("{} (polish {polish}): no point within the rows", h.name)
            });
            let mut rows_only = h.problem.clone();
            rows_only.J.fill(0.0);
            rows_only.d.fill(0.0);
            let viol = primal_violation(&rows_only, x);
            assert!(viol <= 1e-8, "{}: rows violated by {viol:e}", h.name);
        }
    }
    assert!(tried >= 50, "only {tried} solves were cut short");
}
