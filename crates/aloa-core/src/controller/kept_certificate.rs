//! The `cbf` scheme's first level while it stays infeasible: last tick's Farkas
//! certificate, kept and re-checked on this tick's QP before solving it.
//!
//! Where the tracking task conflicts with the barrier rows and bounds, the first level
//! (tracking exact) is infeasible for many ticks in a row, and each of its solves only finds
//! that again (the dual active-set method adds constraint after constraint until it meets
//! the contradiction: about half of a `tracking_relaxed` step's time). The multipliers
//! that proved it last tick — `nu` carried over by row key, 0 for a row that is new — are a
//! proof for this tick's QP too whenever [`QpProblem::infeasible_by`] says so, with a
//! margin far above rounding; the controller then goes straight to the second level.
//!
//! The command does not change: the second level's solver is independent of the first's,
//! and a first-level solver that ends `Infeasible` keeps no warm start, so skipping a solve
//! that would have ended so leaves it in the same state. If the later levels need the
//! first level's solve after all (the second is not solved), the controller runs it then.

use crate::qp::{QpProblem, QpSolver, QpStatus};

/// How far (relative to its terms) a kept certificate must clear zero: far above the
/// solver's own test (`infeasibility_tol`, 1e-9), so the solve it spares could not have
/// found the QP feasible within its tolerance.
const MARGIN: f64 = 1e-6;

/// Last tick's first-level certificate: `mu`, and `nu` by row key. Sized once.
#[derive(Clone, Debug)]
pub(crate) struct KeptCertificate {
    valid: bool,
    mu: Vec<f64>,
    nu: Vec<f64>,
    keys: Vec<u64>,
    rows: usize,
    /// `nu` mapped onto the rows of the QP being checked.
    mapped: Vec<f64>,
}

impl KeptCertificate {
    /// Room for `m_eq` equalities and `max_rows` rows.
    pub fn new(m_eq: usize, max_rows: usize) -> Self {
        Self {
            valid: false,
            mu: vec![0.0; m_eq],
            nu: vec![0.0; max_rows],
            keys: vec![0; max_rows],
            rows: 0,
            mapped: vec![0.0; max_rows],
        }
    }

    /// Forgets the certificate.
    pub fn clear(&mut self) {
        self.valid = false;
    }

    /// After a first-level solve of `qp` ending `status`: keeps the solver's Farkas
    /// certificate if it has one, else forgets the last.
    pub fn keep(&mut self, solver: &QpSolver, qp: &QpProblem, status: QpStatus) {
        self.valid = false;
        if status != QpStatus::Infeasible {
            return;
        }
        let Some((mu, nu)) = solver.certificate_duals() else {
            return;
        };
        let rows = qp.n_ineq;
        if mu.len() != self.mu.len() || nu.len() != rows || rows > self.nu.len() {
            return;
        }
        self.mu.copy_from_slice(mu);
        self.nu[..rows].copy_from_slice(nu);
        self.keys[..rows].copy_from_slice(&qp.row_keys[..rows]);
        self.rows = rows;
        self.valid = true;
    }

    /// `true` if the kept certificate proves `qp` infeasible (module documentation); it is
    /// then kept for `qp`'s rows. `false` forgets nothing.
    pub fn proves(&mut self, qp: &QpProblem) -> bool {
        let rows = qp.n_ineq;
        if !self.valid || qp.m_eq() != self.mu.len() || rows > self.mapped.len() {
            return false;
        }
        for (j, slot) in self.mapped[..rows].iter_mut().enumerate() {
            let key = qp.row_keys[j];
            *slot = self.keys[..self.rows]
                .iter()
                .position(|&k| k == key)
                .map_or(0.0, |i| self.nu[i]);
        }
        if !qp.infeasible_by(&self.mu, &self.mapped[..rows], MARGIN) {
            return false;
        }
        self.nu[..rows].copy_from_slice(&self.mapped[..rows]);
        self.keys[..rows].copy_from_slice(&qp.row_keys[..rows]);
        self.rows = rows;
        true
    }
}
