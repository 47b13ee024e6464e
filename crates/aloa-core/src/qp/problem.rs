//! [`QpProblem`]: the dense QP of eq. 14–17,
//!
//! ```text
//! minimize ½ xᵀQx + pᵀx   s.t.   J x = d,   A x ≤ b,   lower ≤ x ≤ upper,
//! ```
//!
//! allocated once for a fixed number of unknowns `n`, equalities `m_eq` and a capacity of
//! inequality rows, of which a varying number `n_ineq` is active at each control tick.

use nalgebra::{DMatrix, DVector};

use super::size::filled;
use super::QpError;

/// What [`QpProblem::check_shape`] found out about the data besides its validity.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Shape {
    /// `Q` is diagonal: the active-set solve uses the range-space method.
    pub diagonal_q: bool,
}

/// The QP of eq. 14–17 in dense form. Sized once by [`QpProblem::new`]; refilled in place.
///
/// Only the first [`n_ineq`](Self::n_ineq) rows of `A`, `b` and `row_keys` are part of the
/// problem; the rest is spare capacity. `lower`/`upper` may hold `-∞`/`+∞` (no bound);
/// every other entry must be finite.
///
/// Crossed bounds (`lower[i] > upper[i]`) are not a set-up error: eq. 13 produces them at
/// run time when a joint is already past its limits, so they are a property of this tick's
/// problem, and the solvers report it as [`QpStatus::Infeasible`](super::QpStatus).
// The field names are the paper's symbols (eq. 14–17).
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq)]
pub struct QpProblem {
    /// Hessian `Q` (n×n, symmetric positive semidefinite; eq. 14 uses `I`).
    pub Q: DMatrix<f64>,
    /// Linear cost `p` (n; eq. 14 uses `0`).
    pub p: DVector<f64>,
    /// Equality matrix `J` (m_eq×n): the tip Jacobian of eq. 6/15.
    pub J: DMatrix<f64>,
    /// Equality right-hand side `d` (m_eq), eq. 6.
    pub d: DVector<f64>,
    /// Inequality rows `A` (capacity×n), eq. 4/5/16; rows `0..n_ineq` are active.
    pub A: DMatrix<f64>,
    /// Inequality right-hand sides `b` (capacity), eq. 5/16.
    pub b: DVector<f64>,
    /// Lower bounds `eta_minus` (n), eq. 13/17.
    pub lower: DVector<f64>,
    /// Upper bounds `eta_plus` (n), eq. 13/17.
    pub upper: DVector<f64>,
    /// Number of active inequality rows.
    pub n_ineq: usize,
    /// Identity of each inequality row (e.g. a link×obstacle pair id). The eq.-19 solver
    /// uses it to carry a row's dual from one solve to the next when rows appear and
    /// disappear; keys should be unique among the active rows.
    pub row_keys: Vec<u64>,
}

impl QpProblem {
    /// A problem with `n` unknowns, `m_eq` equalities and room for `max_ineq` inequality
    /// rows. Starts as `Q = I`, `p = 0`, `J = 0`, `d = 0`, no inequalities, no bounds.
    pub fn new(n: usize, m_eq: usize, max_ineq: usize) -> Self {
        Self {
            Q: DMatrix::identity(n, n),
            p: DVector::zeros(n),
            J: DMatrix::zeros(m_eq, n),
            d: DVector::zeros(m_eq),
            A: DMatrix::zeros(max_ineq, n),
            b: DVector::zeros(max_ineq),
            lower: DVector::from_element(n, f64::NEG_INFINITY),
            upper: DVector::from_element(n, f64::INFINITY),
            n_ineq: 0,
            row_keys: vec![0; max_ineq],
        }
    }

    /// As [`new`](Self::new), for sizes chosen by a caller: refused beyond
    /// [`MAX_WORKSPACE_BYTES`](super::MAX_WORKSPACE_BYTES) and allocated fallibly.
    ///
    /// # Errors
    /// [`QpError::TooLarge`], [`QpError::OutOfMemory`].
    pub fn try_new(n: usize, m_eq: usize, max_ineq: usize) -> Result<Self, QpError> {
        let bytes = super::problem_bytes(n, m_eq, max_ineq);
        super::size::check("problem", bytes, n, m_eq, max_ineq)?;
        let matrix = |rows: usize| -> Result<DMatrix<f64>, QpError> {
            Ok(DMatrix::from_vec(rows, n, filled(rows * n, 0.0)?))
        };
        let mut q = matrix(n)?;
        q.fill_with_identity();
        Ok(Self {
            Q: q,
            p: DVector::zeros(n),
            J: matrix(m_eq)?,
            d: DVector::zeros(m_eq),
            A: matrix(max_ineq)?,
            b: DVector::from_vec(filled(max_ineq, 0.0)?),
            lower: DVector::from_element(n, f64::NEG_INFINITY),
            upper: DVector::from_element(n, f64::INFINITY),
            n_ineq: 0,
            row_keys: filled(max_ineq, 0)?,
        })
    }

    /// Builds a problem from user matrices (the Python `solve_qp(Q, p, J, d, A, b, lower,
    /// upper)` path). `A` may have zero rows. Row `i` of `A` gets key `i`. The result is
    /// [`check`](Self::check)ed.
    ///
    /// # Errors
    /// Any error of [`check`](Self::check): first a [`QpError::SizeMismatch`] naming the
    /// first input whose size disagrees with `n = Q.nrows()`, `m_eq = J.nrows()` or
    /// `A.nrows()`.
    // The argument list mirrors the Python signature one to one.
    #[allow(clippy::too_many_arguments, non_snake_case)]
    pub fn from_dense(
        Q: &DMatrix<f64>,
        p: &DVector<f64>,
        J: &DMatrix<f64>,
        d: &DVector<f64>,
        A: &DMatrix<f64>,
        b: &DVector<f64>,
        lower: &DVector<f64>,
        upper: &DVector<f64>,
    ) -> Result<Self, QpError> {
        let k = A.nrows();
        let problem = Self {
            Q: Q.clone(),
            p: p.clone(),
            J: J.clone(),
            d: d.clone(),
            A: A.clone(),
            b: b.clone(),
            lower: lower.clone(),
            upper: upper.clone(),
            n_ineq: k,
            row_keys: (0..k as u64).collect(),
        };
        problem.check()?;
        Ok(problem)
    }

    /// Number of unknowns `n`.
    pub fn n(&self) -> usize {
        self.Q.nrows()
    }

    /// Number of equality rows `m_eq`.
    pub fn m_eq(&self) -> usize {
        self.J.nrows()
    }

    /// Capacity of inequality rows.
    pub fn max_ineq(&self) -> usize {
        self.A.nrows()
    }

    /// Drops all inequality rows (keeps the storage).
    pub fn clear_inequalities(&mut self) {
        self.n_ineq = 0;
    }

    /// Appends the inequality row `row · x ≤ b` with identity `key`. Copies into the
    /// preallocated storage; never allocates.
    ///
    /// # Errors
    /// [`QpError::CapacityExceeded`] when all rows are in use, [`QpError::SizeMismatch`]
    /// when `row.len() != n`. The problem is unchanged on error.
    pub fn push_inequality(&mut self, row: &[f64], b: f64, key: u64) -> Result<(), QpError> {
        let n = self.n();
        if row.len() != n {
            return Err(QpError::SizeMismatch {
                what: "inequality row length",
                expected: n,
                got: row.len(),
            });
        }
        let i = self.n_ineq;
        if i >= self.max_ineq() || i >= self.b.len() || i >= self.row_keys.len() {
            return Err(QpError::CapacityExceeded {
                capacity: self.max_ineq(),
            });
        }
        for (j, &v) in row.iter().enumerate() {
            self.A[(i, j)] = v;
        }
        self.b[i] = b;
        self.row_keys[i] = key;
        self.n_ineq = i + 1;
        Ok(())
    }

    /// The one check of a problem's data, run by [`from_dense`](Self::from_dense) and by
    /// both solvers before they iterate: sizes, `n_ineq ≤ capacity`, finiteness of `Q, p,
    /// J, d` and of the rows in use of `A, b` (bounds may be infinite but not NaN, and
    /// neither `lower = +∞` nor `upper = -∞`), and symmetry of `Q` (to `1e-12` relative to
    /// its largest entry). Allocation-free, so the hot path can run it every tick.
    ///
    /// Crossed bounds pass: they make the problem infeasible, which the solvers report.
    ///
    /// # Errors
    /// The first [`QpError`] found, in the order listed.
    pub fn check(&self) -> Result<(), QpError> {
        self.check_shape().map(|_| ())
    }

    /// [`check`](Self::check), and what the solvers may exploit of the data's form.
    pub(crate) fn check_shape(&self) -> Result<Shape, QpError> {
        let n = self.n();
        let m_eq = self.m_eq();
        let cap = self.max_ineq();
        let checks: [(&'static str, usize, usize); 8] = [
            ("Q columns", n, self.Q.ncols()),
            ("p length", n, self.p.len()),
            ("J columns", n, self.J.ncols()),
            ("d length", m_eq, self.d.len()),
            ("A columns", n, self.A.ncols()),
            ("b length", cap, self.b.len()),
            ("row_keys length", cap, self.row_keys.len()),
            ("lower length", n, self.lower.len()),
        ];
        for (what, expected, got) in checks {
            if expected != got {
                return Err(QpError::SizeMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        if self.upper.len() != n {
            return Err(QpError::SizeMismatch {
                what: "upper length",
                expected: n,
                got: self.upper.len(),
            });
        }
        if self.n_ineq > cap {
            return Err(QpError::CapacityExceeded { capacity: cap });
        }
        let k = self.n_ineq;
        // One vectorizable pass per array (x·0 is 0 exactly when x is finite); the scans
        // that name the first bad entry run only when one of these fails.
        let finite = |v: &[f64]| v.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0;
        let a = self.A.as_slice();
        let data_ok = finite(self.Q.as_slice())
            && finite(self.p.as_slice())
            && finite(self.J.as_slice())
            && finite(self.d.as_slice())
            && (0..n).all(|j| finite(&a[j * cap..j * cap + k]))
            && finite(&self.b.as_slice()[..k])
            && self.lower.as_slice().iter().all(|x| *x < f64::INFINITY)
            && self.upper.as_slice().iter().all(|x| *x > f64::NEG_INFINITY);
        if !data_ok {
            return Err(self.first_bad_entry());
        }
        // Plain slice loops: this runs before every solve. Exact symmetry (the common
        // case) needs no scale; only an asymmetric Q is measured.
        let q = self.Q.as_slice();
        let mut exact = true;
        let mut off_diagonal = false;
        for c in 0..n {
            let column = &q[c * n..c * n + c];
            for (r, &upper) in column.iter().enumerate() {
                let lower = q[r * n + c];
                exact &= upper == lower;
                off_diagonal |= upper != 0.0 || lower != 0.0;
            }
        }
        if !exact {
            let scale = q
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(f64::MIN_POSITIVE);
            let mut worst = (0, 0, 0.0);
            for c in 0..n {
                for r in 0..c {
                    let gap = (q[c * n + r] - q[r * n + c]).abs();
                    if gap > worst.2 {
                        worst = (r, c, gap);
                    }
                }
            }
            if worst.2 > 1e-12 * scale {
                return Err(QpError::NotSymmetric {
                    row: worst.0,
                    col: worst.1,
                    gap: worst.2,
                });
            }
        }
        Ok(Shape {
            diagonal_q: !off_diagonal,
        })
    }
    /// The error naming the first non-finite entry (or NaN or misplaced infinite bound),
    /// in the order `check` lists them; called only once the fast scan found one.
    fn first_bad_entry(&self) -> QpError {
        let (n, cap, k) = (self.n(), self.max_ineq(), self.n_ineq);
        let bad = |what, index| QpError::NonFinite { what, index };
        let first = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        if let Some(i) = first(self.Q.as_slice()) {
            return bad("Q", i);
        }
        if let Some(i) = first(self.p.as_slice()) {
            return bad("p", i);
        }
        if let Some(i) = first(self.J.as_slice()) {
            return bad("J", i);
        }
        if let Some(i) = first(self.d.as_slice()) {
            return bad("d", i);
        }
        let a = self.A.as_slice();
        for j in 0..n {
            if let Some(i) = first(&a[j * cap..j * cap + k]) {
                return bad("A", i + j * cap);
            }
        }
        if let Some(i) = first(&self.b.as_slice()[..k]) {
            return bad("b", i);
        }
        if let Some(i) = self
            .lower
            .iter()
            .position(|x| x.is_nan() || *x == f64::INFINITY)
        {
            return bad("lower", i);
        }
        let i = self
            .upper
            .iter()
            .position(|x| x.is_nan() || *x == f64::NEG_INFINITY);
        bad("upper", i.unwrap_or(0))
    }

    /// The largest violation of the constraints by `x`: `max(|J x − d|∞, max (A x − b)⁺,
    /// max (lower − x)⁺, max (x − upper)⁺)` over the rows in use; 0 for a feasible `x`.
    /// Allocation-free.
    pub fn constraint_violation(&self, x: &[f64]) -> f64 {
        let dot = |row: nalgebra::DMatrixView<'_, f64>| -> f64 {
            row.iter().zip(x).map(|(a, b)| a * b).sum()
        };
        let mut worst: f64 = 0.0;
        for i in 0..self.m_eq() {
            let r = dot(self.J.rows(i, 1)) - self.d[i];
            worst = worst.max(r.abs());
        }
        for i in 0..self.n_ineq {
            worst = worst.max(dot(self.A.rows(i, 1)) - self.b[i]);
        }
        for (i, &v) in x.iter().enumerate() {
            worst = worst.max(self.lower[i] - v).max(v - self.upper[i]);
        }
        worst
    }

    /// `true` if the multipliers `mu` (one per equality) and `nu ≥ 0` (one per row in use)
    /// prove the problem infeasible with room to spare: with `c = Aᵀnu − Jᵀmu`,
    /// `h = min over the bounds of cᵀx + muᵀd − nuᵀb` exceeds `margin` times the sum of
    /// the magnitudes of its terms. For any feasible `x`, `h ≤ −muᵀ(J x − d) + nuᵀ(A x − b)
    /// ≤ 0` (Farkas' lemma, the test of the solver's own certificates), so a `true` is a
    /// proof. Any `nu ≥ 0` gives a valid test: a multiplier of 0 leaves its row out.
    ///
    /// A caller re-checks last tick's certificate on this tick's problem with it, which
    /// spares a solve that would only find the same infeasibility. `false` (also for a
    /// coefficient `c_j ≠ 0` on an unbounded side, a negative or non-finite multiplier, or
    /// slices of the wrong length) says nothing. Allocation-free; O(n·(m + k)).
    pub fn infeasible_by(&self, mu: &[f64], nu: &[f64], margin: f64) -> bool {
        let (n, m, k) = (self.n(), self.m_eq(), self.n_ineq);
        if mu.len() != m || nu.len() != k || nu.iter().any(|v| !(*v >= 0.0 && v.is_finite())) {
            return false;
        }
        let mut h = 0.0;
        let mut size = 0.0;
        for (&mu_i, &d_i) in mu.iter().zip(self.d.iter()) {
            h += mu_i * d_i;
            size += (mu_i * d_i).abs();
        }
        for (&nu_i, &b_i) in nu.iter().zip(&self.b.as_slice()[..k]) {
            h -= nu_i * b_i;
            size += (nu_i * b_i).abs();
        }
        for j in 0..n {
            let from_eq: f64 = mu.iter().enumerate().map(|(i, v)| self.J[(i, j)] * v).sum();
            let from_rows: f64 = nu.iter().enumerate().map(|(i, v)| self.A[(i, j)] * v).sum();
            let c = from_rows - from_eq;
            let bound = if c > 0.0 {
                self.lower[j]
            } else if c < 0.0 {
                self.upper[j]
            } else {
                continue;
            };
            if !bound.is_finite() {
                return false;
            }
            h += c * bound;
            size += (c * bound).abs();
        }
        h.is_finite() && size > 0.0 && h > margin * size
    }
}
