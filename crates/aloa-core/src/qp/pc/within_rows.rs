//! A point within the rows for a solve that ran out of budget: when no candidate of the
//! solve kept every row `A x ≤ b` (eq.-19 iterates approach the rows from outside, and the
//! dual active-set method's are infeasible until its last step), the best candidate's `x`
//! is projected onto `{A x ≤ b, lower ≤ x ≤ upper}`, the equalities left out, by the dual
//! active-set method (exact and finite; a handful of steps for a few rows). The point is
//! accepted only if every row holds (to the stopping tolerance) and it is in the box. A
//! controller falls back on it: bounds and obstacle rows kept, the equalities (tracking)
//! as close as the projection leaves them.

use super::{PcSolver, Point};
use crate::qp::dual::{DualBudget, DualOutcome, Objective};
use crate::qp::kkt::{self, Dims};
use crate::qp::QpProblem;

impl PcSolver {
    /// Projects the best candidate into the rows and the box (module docs) and offers it
    /// as the best candidate within the rows. Runs only when there is none yet; it is the
    /// one unit of work a solve does past its budget.
    pub(super) fn repair_within_rows(&mut self, problem: &QpProblem, dims: Dims) {
        let Dims { n, k, cap, .. } = dims;
        if self.best.rows_e2.is_finite() || !self.best.e2.is_finite() {
            return;
        }
        let budget = DualBudget {
            max_steps: 8 * (k + 2 * n) as u32 + 16,
            deadline: None,
            negligible: self.settings.tol,
        };
        let objective = Objective::Projection {
            point: &self.best.y[..n],
        };
        let viol_tol = 1e-3 * self.settings.tol;
        let outcome = self.dual.solve(problem, dims, viol_tol, budget, objective);
        self.stats.repair_steps = self.dual.steps;
        if outcome != DualOutcome::Optimal {
            return;
        }
        let len = dims.len();
        self.yp[..len].copy_from_slice(&self.best.y[..len]);
        self.yp[..n].copy_from_slice(self.dual.x());
        // An active bound comes out to rounding; onto the box exactly.
        kkt::project(problem, dims, &mut self.yp);
        let x = &self.yp[..n];
        let (a, b) = (problem.A.as_slice(), problem.b.as_slice());
        let (lower, upper) = (problem.lower.as_slice(), problem.upper.as_slice());
        let tol = self.settings.tol;
        let rows_hold = (0..k).all(|j| {
            let (mut ax, mut size) = (0.0, b[j].abs());
            for c in 0..n {
                let t = a[c * cap + j] * x[c];
                ax += t;
                size += t.abs();
            }
            ax - b[j] <= tol * size.max(1.0)
        });
        let in_box = (0..n).all(|c| x[c] >= lower[c] && x[c] <= upper[c]);
        if !(rows_hold && in_box) {
            return;
        }
        let ep2 = kkt::natural_residual(problem, dims, &self.yp, &mut self.rp, &mut self.ep);
        if ep2.is_finite() {
            self.offer_within_rows(dims, Point::Projected, ep2);
        }
    }
}
