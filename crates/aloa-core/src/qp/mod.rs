//! The QP of eq. 14–17 and its solvers.
//!
//! Every control tick the controller fills one [`QpProblem`],
//!
//! ```text
//! minimize ½ xᵀQx + pᵀx   s.t.   J x = d (eq. 6/15),  A x ≤ b (eq. 5/16),
//!                               lower ≤ x ≤ upper (eq. 13/17),
//! ```
//!
//! and hands it to a solver that was allocated once:
//!
//! | entry point | what it is |
//! |---|---|
//! | [`QpProblem::new`], [`QpProblem::push_inequality`], [`QpProblem::validate`] | the preallocated problem, rows added per tick with a key |
//! | [`QpProblem::from_dense`] | a problem from user matrices (Python `solve_qp`) |
//! | [`PcSolver::new`], [`PcSolver::solve`], [`PcSolver::x`] | the paper's eq.-19 iteration with verified active-set acceleration; warm-started, allocation-free |
//! | [`PcSettings`] | its settings (`polish = false`: the paper's method alone) |
//! | [`QpStatus`], [`QpInfo`] | the outcome of a solve, as data |
//! | [`QpError`] | set-up errors (sizes, non-finite data, settings) |
//!
//! The solver reports `|e(y)|₂` of SPEC §2, the natural residual of the KKT conditions.

mod dense;
mod error;
mod kkt;
mod pc;
mod problem;
mod status;

pub use error::QpError;
pub use pc::{PcSettings, PcSolver, PcStats};
pub use problem::QpProblem;
pub use status::{QpInfo, QpStatus};
