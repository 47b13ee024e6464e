//! `aloa.StateChecker`: wraps the core's state validity checker ([`aloa_core::planning`]):
//! joint bounds, obstacles and self-collision, with margins. The Python package's planner
//! (`aloa.plan`, OMPL) checks each state through it.

use crate::convert::{array1, vector, Finite};
use crate::errors::{from_core, guard};
use crate::robot::PyRobot;
use crate::scene::PyScene;
use crate::state_verdict::{Names, PyStateVerdict};
use aloa_core::planning::{CheckerSettings, StateChecker};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `q` for a hot call: a list of floats is read directly, anything else as an array.
pub fn read_q(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    if let Ok(list) = obj.cast::<PyList>() {
        if list.len() == n {
            if let Ok(v) = obj.extract::<Vec<f64>>() {
                return Ok(v);
            }
        }
    }
    vector(obj, name, Some(n), Finite::AllowNan)
}

pub fn checker_settings(
    clearance: f64,
    self_clearance: f64,
    joint_margin: f64,
    bound_cutoff: f64,
    self_collision: bool,
) -> CheckerSettings {
    CheckerSettings {
        clearance,
        self_clearance,
        joint_margin,
        bound_cutoff,
        self_collision,
    }
}

/// The state validity checker of a robot among obstacles (module `aloa.planning`'s
/// guide): joint bounds, obstacles and self-collision, with margins.
#[pyclass(name = "StateChecker", module = "aloa")]
pub struct PyStateChecker {
    pub inner: StateChecker,
    pub names: Names,
}

#[pymethods]
impl PyStateChecker {
    #[new]
    #[pyo3(signature = (robot, scene, *, clearance=0.01, self_clearance=0.005, joint_margin=0.0, bound_cutoff=0.15, self_collision=true))]
    fn new(
        robot: PyRef<'_, PyRobot>,
        scene: PyRef<'_, PyScene>,
        clearance: f64,
        self_clearance: f64,
        joint_margin: f64,
        bound_cutoff: f64,
        self_collision: bool,
    ) -> PyResult<Self> {
        let settings = checker_settings(
            clearance,
            self_clearance,
            joint_margin,
            bound_cutoff,
            self_collision,
        );
        let scene = scene.snapshot(robot.py());
        guard(|| {
            Ok(Self {
                inner: StateChecker::new(&robot.inner, &scene, settings).map_err(from_core)?,
                names: Names::of(&robot.inner),
            })
        })
    }

    /// The verdict on `q`, `(dof,)` (a non-finite `q` is a verdict, `"not_finite"`).
    fn check(&mut self, q: &Bound<'_, PyAny>) -> PyResult<PyStateVerdict> {
        let q = read_q(q, "q", self.inner.robot().dof())?;
        guard(|| {
            let v = self.inner.check(&q).map_err(from_core)?;
            Ok(PyStateVerdict::new(v, &self.names))
        })
    }

    /// `True` if `q` is valid: the planner's per-state call (a list of floats is read
    /// without numpy). Decided at the first margin passed, with no distance measured:
    /// :meth:`check` gives the same state's numbers.
    fn is_valid(&mut self, q: &Bound<'_, PyAny>) -> PyResult<bool> {
        let q = read_q(q, "q", self.inner.robot().dof())?;
        guard(|| Ok(self.inner.is_valid(&q)))
    }

    /// The lower bound of each joint: its limit plus the joint margin.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.lower())
    }
    /// The upper bound of each joint: its limit less the joint margin.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.upper())
    }
    /// The margins: `clearance`, `self_clearance`, `joint_margin`, `bound_cutoff`,
    /// `self_collision`.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.settings();
        let d = PyDict::new(py);
        d.set_item("clearance", s.clearance)?;
        d.set_item("self_clearance", s.self_clearance)?;
        d.set_item("joint_margin", s.joint_margin)?;
        d.set_item("bound_cutoff", s.bound_cutoff)?;
        d.set_item("self_collision", s.self_collision)?;
        Ok(d)
    }
    /// Number of joints of the robot it checks.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.robot().dof()
    }
}
