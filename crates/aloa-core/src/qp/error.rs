//! Set-up errors of the QP layer.
//!
//! These are returned while a [`QpProblem`](super::QpProblem) is being built or checked, or a
//! solver set up, never from a solve: a solve reports its outcome as a
//! [`QpStatus`](super::QpStatus).

use thiserror::Error;

/// A QP that cannot be built or is malformed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum QpError {
    /// A matrix or vector has the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    SizeMismatch {
        /// Which dimension of which input, e.g. `"J columns"`.
        what: &'static str,
        /// The size implied by the other inputs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// More inequality rows than the problem was allocated for.
    #[error("inequality capacity {capacity} exceeded")]
    CapacityExceeded {
        /// The capacity given to `QpProblem::new`.
        capacity: usize,
    },
    /// An entry is NaN or infinite where only finite values make sense.
    #[error("{what} has a non-finite entry at index {index}")]
    NonFinite {
        /// Which input, e.g. `"Q"`.
        what: &'static str,
        /// Flat index of the first offending entry (column-major for matrices).
        index: usize,
    },
    /// `Q` is not symmetric; the solvers read all of it, so both triangles must agree.
    #[error("Q is not symmetric: |Q[{row},{col}] - Q[{col},{row}]| = {gap:e}")]
    NotSymmetric {
        /// Row of the largest asymmetry.
        row: usize,
        /// Column of the largest asymmetry.
        col: usize,
        /// Size of the asymmetry.
        gap: f64,
    },
    /// A solver name that is neither `"pc"` nor `"clarabel"`.
    #[error("invalid setting `solver`: unknown solver `{name}`; expected \"pc\" or \"clarabel\"")]
    UnknownSolver {
        /// The name given.
        name: String,
    },
    /// A QP too large for any control tick: its workspace would exceed
    /// [`MAX_WORKSPACE_BYTES`](super::MAX_WORKSPACE_BYTES).
    #[error(
        "a QP of {n} unknowns, {m_eq} equalities and {max_ineq} rows needs {:.1} GiB for its {what}, \
         more than the limit of 1 GiB (a dense system that size takes minutes per solve)",
        *bytes as f64 / (1u64 << 30) as f64
    )]
    TooLarge {
        /// `"eq.-19 solver"`, `"Clarabel"` or `"problem"`.
        what: &'static str,
        /// Unknowns.
        n: usize,
        /// Equalities.
        m_eq: usize,
        /// Inequality rows.
        max_ineq: usize,
        /// The memory it would take.
        bytes: u128,
    },
    /// The allocator refused a buffer of a QP within the limit.
    #[error("cannot allocate {bytes} bytes for a QP workspace")]
    OutOfMemory {
        /// The size asked for.
        bytes: u128,
    },
    /// A solver setting is out of range.
    #[error("invalid setting {name}: {reason}")]
    InvalidSetting {
        /// Field name.
        name: &'static str,
        /// What the field must satisfy.
        reason: &'static str,
    },
}
