//! How much memory a QP of `n` unknowns, `m_eq` equalities and `max_ineq` rows takes, and
//! the limit on it, checked before anything is allocated.
//!
//! The eq.-19 solver keeps the dense KKT matrix of the active set and its LU factors,
//! `2 (n + m_eq + max_ineq)²` floats, and its dual active-set engine `3 n²`; the problem
//! itself holds `Q`, `J` and `A` densely. Sizes come from the caller (`QpSolver(n, m, k)`,
//! a controller's `links × obstacles` rows), so a size beyond [`MAX_WORKSPACE_BYTES`] is
//! refused with [`QpError::TooLarge`], and the buffers under it are allocated fallibly
//! ([`QpError::OutOfMemory`]): never an abort of the process.

use super::{QpError, QpSolverKind};

/// The most memory one solver's workspace (or one problem) may take: 1 GiB. The eq.-19
/// solver reaches it at `n + m_eq + max_ineq ≈ 8000`; such a dense KKT system takes
/// minutes to factor, far beyond any control tick.
pub const MAX_WORKSPACE_BYTES: u128 = 1 << 30;

const F64: u128 = std::mem::size_of::<f64>() as u128;

/// Bytes of the workspace of a `kind` solver for a QP of these dimensions (the dominant
/// buffers; the rest is linear in the sizes).
pub fn workspace_bytes(kind: QpSolverKind, n: usize, m_eq: usize, max_ineq: usize) -> u128 {
    let (n, m, k) = (n as u128, m_eq as u128, max_ineq as u128);
    let len = n + m + k;
    match kind {
        QpSolverKind::Pc => F64 * (2 * len * len + 3 * n * n + 16 * len + 4 * n),
        // The dense problem is copied into sparse form per solve; Clarabel's own
        // factorisation of it is of the same order.
        QpSolverKind::Clarabel => F64 * 4 * (n * n + (m + k) * n + len),
    }
}

/// Bytes of a [`QpProblem`](super::QpProblem) of these dimensions.
pub fn problem_bytes(n: usize, m_eq: usize, max_ineq: usize) -> u128 {
    let (n, m, k) = (n as u128, m_eq as u128, max_ineq as u128);
    F64 * (n * n + (m + k) * n + 3 * n + m + 2 * k)
}

/// `Ok` if `bytes` for `what` is within [`MAX_WORKSPACE_BYTES`].
pub(crate) fn check(
    what: &'static str,
    bytes: u128,
    n: usize,
    m_eq: usize,
    max_ineq: usize,
) -> Result<(), QpError> {
    if bytes > MAX_WORKSPACE_BYTES {
        return Err(QpError::TooLarge {
            what,
            n,
            m_eq,
            max_ineq,
            bytes,
        });
    }
    Ok(())
}

/// `len` copies of `value`, or [`QpError::OutOfMemory`].
pub(crate) fn filled<T: Clone>(len: usize, value: T) -> Result<Vec<T>, QpError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| QpError::OutOfMemory {
        bytes: len as u128 * std::mem::size_of::<T>() as u128,
    })?;
    v.resize(len, value);
    Ok(v)
}
