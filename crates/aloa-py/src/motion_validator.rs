//! `aloa.MotionValidator` and its `aloa.SegmentCertificate`: wrap the core's certifying
//! motion validator ([`aloa_core::planning`]), through which the planner checks each
//! motion.

use crate::convert::array2;
use crate::errors::{from_core, guard};
use crate::state_checker::{read_q, PyStateChecker};
use crate::state_verdict::{Names, PyStateVerdict};
use aloa_core::planning::{CertifySettings, MotionValidator, SegmentCertificate};
use numpy::PyArray2;
use pyo3::prelude::*;

/// A segment's certificate: certified, a collision found (where and why), or undecided.
#[pyclass(name = "SegmentCertificate", module = "aloa", frozen)]
pub struct PySegmentCertificate {
    inner: SegmentCertificate,
    names: Names,
}

#[pymethods]
impl PySegmentCertificate {
    /// `"certified"`, `"collision"` or `"undecided"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.as_str()
    }
    /// `True` if certified.
    #[getter]
    fn certified(&self) -> bool {
        self.inner.is_certified()
    }
    /// Certified: a proved lower bound on every link–obstacle distance along the segment
    /// (m); nan otherwise.
    #[getter]
    fn distance_bound(&self) -> f64 {
        self.inner.distance_bound
    }
    /// Certified: the same for the self-collision pairs (inf without them).
    #[getter]
    fn self_distance_bound(&self) -> f64 {
        self.inner.self_distance_bound
    }
    /// Collision: the fraction of the way of the state found; undecided: where the piece
    /// left undecided starts; nan when certified.
    #[getter]
    fn at(&self) -> f64 {
        self.inner.at
    }
    /// Collision: the verdict of the state found; otherwise the verdict at the start.
    #[getter]
    fn verdict(&self) -> PyStateVerdict {
        PyStateVerdict::new(self.inner.verdict, &self.names)
    }
    /// States checked (both ends included).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }
    /// Certified pieces.
    #[getter]
    fn pieces(&self) -> usize {
        self.inner.pieces
    }
    /// The shortest certified piece, as a fraction of the segment.
    #[getter]
    fn shortest_piece(&self) -> f64 {
        self.inner.shortest_piece
    }
    fn __bool__(&self) -> bool {
        self.inner.is_certified()
    }
    fn __repr__(&self) -> String {
        format!(
            "SegmentCertificate(status={:?}, distance_bound={:.6}, at={:.6}, evaluations={})",
            self.inner.status.as_str(),
            self.inner.distance_bound,
            self.inner.at,
            self.inner.evaluations
        )
    }
}

/// The certifying motion validator: proves a straight joint segment clear from swept-radius
/// distance bounds, bisecting within a budget.
#[pyclass(name = "MotionValidator", module = "aloa")]
pub struct PyMotionValidator {
    inner: MotionValidator,
    names: Names,
}

#[pymethods]
impl PyMotionValidator {
    #[new]
    #[pyo3(signature = (checker, *, max_bisections=1000))]
    fn new(checker: PyRef<'_, PyStateChecker>, max_bisections: usize) -> PyResult<Self> {
        let settings = CertifySettings { max_bisections };
        guard(|| {
            Ok(Self {
                inner: MotionValidator::new(checker.inner.clone(), settings).map_err(from_core)?,
                names: checker.names.clone(),
            })
        })
    }

    /// The certificate of the segment `q0 → q1`. ``explain=False`` does not measure the
    /// verdict of a state found invalid (its distances are NaN; its first violation is
    /// named): the cheaper call for a search that only keeps the certified segments.
    #[pyo3(signature = (q0, q1, *, explain=true))]
    fn certify(
        &mut self,
        q0: &Bound<'_, PyAny>,
        q1: &Bound<'_, PyAny>,
        explain: bool,
    ) -> PyResult<PySegmentCertificate> {
        let n = self.inner.checker().robot().dof();
        let (a, b) = (read_q(q0, "q0", n)?, read_q(q1, "q1", n)?);
        guard(|| {
            let c = self
                .inner
                .certify_with(&a, &b, explain)
                .map_err(from_core)?;
            Ok(PySegmentCertificate {
                inner: c,
                names: self.names.clone(),
            })
        })
    }

    /// `True` if the segment is certified: the planner's per-motion call.
    fn check_motion(&mut self, q0: &Bound<'_, PyAny>, q1: &Bound<'_, PyAny>) -> PyResult<bool> {
        let n = self.inner.checker().robot().dof();
        let (a, b) = (read_q(q0, "q0", n)?, read_q(q1, "q1", n)?);
        guard(|| Ok(self.inner.check_motion(&a, &b)))
    }

    /// The verdict on one state, by this validator's checker, or the one it kept if the
    /// state is the end of a segment it certified lately.
    fn check(&mut self, q: &Bound<'_, PyAny>) -> PyResult<PyStateVerdict> {
        let q = read_q(q, "q", self.inner.checker().robot().dof())?;
        guard(|| {
            let v = self.inner.check(&q).map_err(from_core)?;
            Ok(PyStateVerdict::new(v, &self.names))
        })
    }

    /// `True` if `q` is a valid state (see :meth:`check`): the planner's per-state call,
    /// decided at the first margin passed unless `q` is a kept segment end.
    fn is_valid(&mut self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        let q = read_q(q, "q", self.inner.checker().robot().dof())?;
        guard(|| Ok(self.inner.is_valid(&q)))
    }

    /// `r_jk`, `(links, chain joints)`: the bound on link `k`'s points' speed per unit
    /// speed of joint `j` (m/rad; 1 for a prismatic joint), whatever the configuration.
    #[getter]
    fn swept_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r = self.inner.swept_radii();
        let joints = self.inner.checker().robot().n_bodies();
        array2(py, r.n_links(), joints, |k, j| r.radius(k, j))
    }

    /// The most bisections per segment.
    #[getter]
    fn max_bisections(&self) -> usize {
        self.inner.settings().max_bisections
    }
}
