//! One seed's local solve: damped least squares with Levenberg–Marquardt damping,
//! `δ = (JᵀJ + μI)⁻¹ Jᵀ e`, each step clamped into the bounds, `μ` halved after a step that
//! lowers `|e|` and quadrupled after one that does not (module documentation).

use super::{IkGoal, IkSolver};
use nalgebra::Isometry3;

/// One seed's outcome.
#[derive(Clone)]
pub(super) struct Descent {
    pub(super) q: Vec<f64>,
    pub(super) pose: Isometry3<f64>,
    pub(super) errors: (f64, f64),
    pub(super) met: bool,
}

impl IkSolver {
    /// Damped least squares from `q` (module documentation).
    #[allow(non_snake_case)] // J, as in the least squares
    pub(super) fn descend(
        &mut self,
        goal: &IkGoal,
        mut q: Vec<f64>,
        lower: &[f64],
        upper: &[f64],
    ) -> Descent {
        let n = q.len();
        for ((x, lo), hi) in q.iter_mut().zip(lower).zip(upper) {
            *x = x.clamp(*lo, *hi);
        }
        let rows = match goal {
            IkGoal::Position { .. } => 3,
            IkGoal::Pose { .. } => 6,
        };
        let mut norm = self.residual(goal, &q, rows);
        let mut mu = 1e-3;
        let mut trial = vec![0.0; n];
        for _ in 0..self.settings.max_iterations {
            let (ep, ea) = goal.errors(self.kin.tip_pose());
            // Well inside the tolerances: a tenth of each, so that another kinematics
            // library agrees the goal is met.
            let done = match goal {
                IkGoal::Position { tolerance, .. } => ep <= 0.1 * tolerance,
                IkGoal::Pose {
                    position_tolerance,
                    angle_tolerance,
                    ..
                } => ep <= 0.1 * position_tolerance && ea <= 0.1 * angle_tolerance,
            };
            if done || mu > 1e8 {
                break;
            }
            self.jacobian(rows);
            let J = self.jac.rows(0, rows);
            let e = self.err.rows(0, rows);
            let mut H = J.transpose() * J;
            for i in 0..n {
                H[(i, i)] += mu;
            }
            let g = J.transpose() * e;
            let Some(chol) = H.cholesky() else {
                mu *= 4.0;
                continue;
            };
            let step = chol.solve(&g);
            for (i, t) in trial.iter_mut().enumerate() {
                *t = (q[i] + step[i]).clamp(lower[i], upper[i]);
            }
            let next = self.residual(goal, &trial, rows);
            if next < norm {
                q.copy_from_slice(&trial);
                norm = next;
                mu = (mu * 0.5).max(1e-9);
            } else {
                mu *= 4.0;
                // Back to `q`'s kinematics for the next Jacobian.
                norm = self.residual(goal, &q, rows);
            }
        }
        self.residual(goal, &q, rows);
        let pose = *self.kin.tip_pose();
        Descent {
            errors: goal.errors(&pose),
            met: goal.is_met(&pose),
            pose,
            q,
        }
    }
}
