//! `aloa.solve_qp` and `aloa.QpResult`: one dense QP of the form of eq. 14–17 by either
//! core solver ([`PcSolver`], the eq.-19 iteration, or [`ClarabelOracle`]).

use crate::controller::parse_solver;
use crate::convert::{array1, dvector, matrix, scalar, vector, Finite};
use crate::errors::{catch, from_qp, internal, value_error};
use aloa_core::qp::{ClarabelOracle, PcSettings, PcSolver, QpInfo, QpProblem, QpSolverKind};
use nalgebra::{DMatrix, DVector};
use numpy::PyArray1;
use pyo3::prelude::*;

/// The solution of one QP and how the solve ended.
#[pyclass(name = "QpResult", module = "aloa._aloa", frozen)]
pub struct PyQpResult {
    info: QpInfo,
    x: Vec<f64>,
    mu: Vec<f64>,
    nu: Vec<f64>,
    solver: QpSolverKind,
}

#[pymethods]
impl PyQpResult {
    /// The minimiser (the last iterate if not solved).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.x)
    }
    /// Duals of `J x = d` (SPEC §2's sign convention).
    #[getter]
    fn mu<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.mu)
    }
    /// Duals (≥ 0) of `A x <= b`.
    #[getter]
    fn nu<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.nu)
    }
    /// `"solved"`, `"max_iterations"`, `"infeasible"` or `"numerical_error"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.info.status.as_str()
    }
    #[getter]
    fn iterations(&self) -> u32 {
        self.info.iterations
    }
    /// `|e(y)|₂`, SPEC §2's KKT residual at the returned point (same metric for both solvers).
    #[getter]
    fn residual(&self) -> f64 {
        self.info.residual
    }
    #[getter]
    fn solver(&self) -> &'static str {
        self.solver.as_str()
    }
    fn __repr__(&self) -> String {
        format!(
            "QpResult(status={:?}, iterations={}, residual={:.3e}, solver={:?})",
            self.status(),
            self.info.iterations,
            self.info.residual,
            self.solver.as_str()
        )
    }
}

/// Solves `min ½ xᵀQx + pᵀx  s.t.  J x = d,  A x <= b,  lower <= x <= upper`.
#[pyfunction]
#[allow(non_snake_case, clippy::too_many_arguments)]
#[pyo3(signature = (Q, p, J=None, d=None, A=None, b=None, lower=None, upper=None, solver=None, tol=None, max_iter=None, polish=None))]
pub fn solve_qp(
    py: Python<'_>,
    Q: &Bound<'_, PyAny>,
    p: &Bound<'_, PyAny>,
    J: Option<&Bound<'_, PyAny>>,
    d: Option<&Bound<'_, PyAny>>,
    A: Option<&Bound<'_, PyAny>>,
    b: Option<&Bound<'_, PyAny>>,
    lower: Option<&Bound<'_, PyAny>>,
    upper: Option<&Bound<'_, PyAny>>,
    solver: Option<&Bound<'_, PyAny>>,
    tol: Option<&Bound<'_, PyAny>>,
    max_iter: Option<&Bound<'_, PyAny>>,
    polish: Option<bool>,
) -> PyResult<PyQpResult> {
    let q = matrix(Q, "Q", None, None)?;
    let n = q.nrows();
    if q.ncols() != n {
        return Err(value_error(
            "Q",
            format!("expected a square matrix, got shape ({n}, {})", q.ncols()),
        ));
    }
    let p = dvector(p, "p", n, Finite::Required)?;
    // An absent pair means "no such constraints"; half a pair is a mistake.
    let pair = |m: Option<&Bound<'_, PyAny>>,
                v: Option<&Bound<'_, PyAny>>,
                mn: &str,
                vn: &str|
     -> PyResult<(DMatrix<f64>, DVector<f64>)> {
        match (m, v) {
            (None, None) => Ok((DMatrix::zeros(0, n), DVector::zeros(0))),
            (Some(m), Some(v)) => {
                let m = matrix(m, mn, None, Some(n))?;
                let v = dvector(v, vn, m.nrows(), Finite::Required)?;
                Ok((m, v))
            }
            _ => Err(value_error(
                if m.is_none() { mn } else { vn },
                format!("{mn} and {vn} must be given together"),
            )),
        }
    };
    let (j, d) = pair(J, d, "J", "d")?;
    let (a, b) = pair(A, b, "A", "b")?;
    let bound = |v: Option<&Bound<'_, PyAny>>, name: &str, fill: f64| -> PyResult<DVector<f64>> {
        match v {
            Some(v) if !v.is_none() => Ok(DVector::from_vec(vector(
                v,
                name,
                Some(n),
                Finite::AllowInf,
            )?)),
            _ => Ok(DVector::from_element(n, fill)),
        }
    };
    let lower = bound(lower, "lower", f64::NEG_INFINITY)?;
    let upper = bound(upper, "upper", f64::INFINITY)?;
    let kind = match solver {
        Some(s) => parse_solver(s)?,
        None => QpSolverKind::Pc,
    };
    let mut settings = PcSettings::default();
    if let Some(t) = tol {
        settings.tol = scalar(t, "tol")?;
    }
    if let Some(m) = max_iter {
        settings.max_iter = m
            .extract::<u32>()
            .ok()
            .filter(|&m| m >= 1)
            .ok_or_else(|| value_error("max_iter", "expected an integer >= 1"))?;
    }
    if let Some(pol) = polish {
        settings.polish = pol;
    }
    settings.validate().map_err(from_qp)?;
    let problem = QpProblem::from_dense(&q, &p, &j, &d, &a, &b, &lower, &upper).map_err(from_qp)?;
    let explicit_tol = tol.is_some().then_some(settings.tol);
    let (m, k) = (j.nrows(), a.nrows());
    let run = move || -> Result<PyQpResult, aloa_core::qp::QpError> {
        match kind {
            QpSolverKind::Pc => {
                let mut s = PcSolver::new(n, m, k, settings)?;
                let info = s.solve(&problem);
                Ok(PyQpResult {
                    info,
                    x: s.x().to_vec(),
                    mu: s.mu().to_vec(),
                    nu: s.nu().to_vec(),
                    solver: kind,
                })
            }
            QpSolverKind::Clarabel => {
                let mut s = ClarabelOracle::new(n, m, k);
                if let Some(t) = explicit_tol {
                    s = s.with_tolerance(t);
                }
                let info = s.solve(&problem);
                Ok(PyQpResult {
                    info,
                    x: s.x().to_vec(),
                    mu: s.mu().to_vec(),
                    nu: s.nu().to_vec(),
                    solver: kind,
                })
            }
        }
    };
    py.detach(|| catch(run)).map_err(internal)?.map_err(from_qp)
}
