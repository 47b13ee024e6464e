//! The keyword settings of `Controller`, `simulate`, `Scenario.simulate`, `solve_qp` and
//! `QpSolver`, read through the core's one settings table ([`aloa_core::SETTINGS`]): this
//! module only converts Python values to the table's kinds and back. `aloa.SETTINGS`
//! exposes the table (name, type, default, doc), from which the stub's `Settings` follows.

use crate::convert::is_bool;
use crate::errors::{from_core, from_qp, internal, value_error};
use aloa_core::qp::{QpSettings, QpSolverKind};
use aloa_core::{setting, ControllerSettings, Setting, SettingKind, SettingValue, SETTINGS};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The table entry called `name` (a name this module spells itself).
fn entry(name: &str) -> PyResult<&'static Setting> {
    setting(name).ok_or_else(|| internal(format!("no setting called {name:?}")))
}

/// Writes the Python value `v` into `s` through `entry`: the value must be of the entry's
/// kind (`ValueError` naming it otherwise); ranges are checked later by `validate`.
fn apply(s: &mut ControllerSettings, entry: &Setting, v: &Bound<'_, PyAny>) -> PyResult<()> {
    let bad = |what: String| {
        let repr = v.repr().map(|r| r.to_string()).unwrap_or_default();
        value_error(entry.name, format!("expected {what}, got {repr}"))
    };
    let text: String;
    // A bool would pass as 1 or 0.0: it is never the number meant.
    if is_bool(v) && !matches!(entry.kind, SettingKind::Flag) {
        return Err(bad(match entry.kind {
            SettingKind::Count => "an integer >= 1".into(),
            SettingKind::Choice(names) => format!("one of {names:?}"),
            _ => "a number".into(),
        }));
    }
    let value = match entry.kind {
        SettingKind::Float => SettingValue::Float(v.extract().map_err(|_| bad("a number".into()))?),
        SettingKind::Count => {
            SettingValue::Count(v.extract().map_err(|_| bad("an integer >= 1".into()))?)
        }
        SettingKind::Flag => {
            SettingValue::Flag(v.extract().map_err(|_| bad("True or False".into()))?)
        }
        SettingKind::Choice(names) => {
            text = v.extract().map_err(|_| bad(format!("one of {names:?}")))?;
            SettingValue::Choice(&text)
        }
    };
    entry.set(s, value).map_err(from_core)
}

/// The names taken as keywords, for messages.
fn keyword_names() -> String {
    let names: Vec<&str> = SETTINGS
        .iter()
        .filter(|s| s.keyword)
        .map(|s| s.name)
        .collect();
    names.join(", ")
}

/// `base` with `scheme`, `solver` and the keyword settings applied, validated.
///
/// Unknown keywords raise `TypeError` (as for any Python function); bad values `ValueError`.
pub fn settings_from(
    mut s: ControllerSettings,
    scheme: Option<&Bound<'_, PyAny>>,
    solver: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<ControllerSettings> {
    for (name, v) in [("scheme", scheme), ("solver", solver)] {
        if let Some(v) = v {
            apply(&mut s, entry(name)?, v)?;
        }
    }
    if let Some(kw) = kwargs {
        for (key, v) in kw.iter() {
            let key: String = key.extract()?;
            let e = setting(&key).filter(|e| e.keyword).ok_or_else(|| {
                PyTypeError::new_err(format!(
                    "unexpected keyword argument {key:?}; the settings are: {}",
                    keyword_names()
                ))
            })?;
            apply(&mut s, e, &v)?;
        }
    }
    s.validate().map_err(from_core)?;
    Ok(s)
}

/// The solver kind and settings of `solve_qp` / `QpSolver` from their keywords, read by the
/// same table entries as the controller's (`solver`, `tol`, `max_iter`, `polish`,
/// `deadline_us`: a step's budget there, a solve's here), from the solvers' own defaults
/// (not the controller's iteration cap). `None` means the default.
pub fn qp_options(
    solver: Option<&Bound<'_, PyAny>>,
    tol: Option<&Bound<'_, PyAny>>,
    max_iter: Option<&Bound<'_, PyAny>>,
    polish: Option<&Bound<'_, PyAny>>,
    deadline_us: Option<&Bound<'_, PyAny>>,
) -> PyResult<(QpSolverKind, QpSettings)> {
    let mut s = ControllerSettings {
        qp: QpSettings::default(),
        ..ControllerSettings::default()
    };
    let given = [
        ("solver", solver),
        ("tol", tol),
        ("max_iter", max_iter),
        ("polish", polish),
        ("deadline_us", deadline_us),
    ];
    for (name, v) in given {
        if let Some(v) = v.filter(|v| !v.is_none()) {
            apply(&mut s, entry(name)?, v)?;
        }
    }
    s.qp.set_deadline_us(s.deadline_us);
    s.qp.validate().map_err(from_qp)?;
    Ok((s.solver, s.qp))
}

/// A table value as a Python object.
fn to_python<'py>(py: Python<'py>, v: SettingValue<'_>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        SettingValue::Float(x) => x.into_pyobject(py)?.into_any(),
        SettingValue::Count(n) => n.into_pyobject(py)?.into_any(),
        SettingValue::Flag(b) => b.into_pyobject(py)?.to_owned().into_any(),
        SettingValue::Choice(c) => c.into_pyobject(py)?.into_any(),
    })
}

/// The settings as a dict with the table's names (the scheme and solver included).
pub fn settings_dict<'py>(py: Python<'py>, s: &ControllerSettings) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for e in SETTINGS.iter() {
        d.set_item(e.name, to_python(py, e.get(s))?)?;
    }
    Ok(d)
}

/// `aloa.SETTINGS`: one dict per table entry, in table order: `name`, `type` (`"float"`,
/// `"int"`, `"bool"` or `"choice"`), `choices` (the names of a choice, else empty),
/// `default`, `doc`, `keyword` (taken as a keyword; `scheme` and `solver` are parameters
/// of their own).
pub fn table<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for e in SETTINGS.iter() {
        let d = PyDict::new(py);
        let (kind, choices): (&str, &[&str]) = match e.kind {
            SettingKind::Float => ("float", &[]),
            SettingKind::Count => ("int", &[]),
            SettingKind::Flag => ("bool", &[]),
            SettingKind::Choice(names) => ("choice", names),
        };
        d.set_item("name", e.name)?;
        d.set_item("type", kind)?;
        d.set_item("choices", choices.to_vec())?;
        d.set_item("default", to_python(py, e.default_value())?)?;
        d.set_item("doc", e.doc)?;
        d.set_item("keyword", e.keyword)?;
        list.append(d)?;
    }
    Ok(list)
}

/// `aloa.SETTING_NAMES`: the keyword settings' names, in table order.
pub fn keyword_list() -> Vec<&'static str> {
    SETTINGS
        .iter()
        .filter(|s| s.keyword)
        .map(|s| s.name)
        .collect()
}
