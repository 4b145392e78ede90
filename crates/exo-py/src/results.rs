//! Typed result pieces every wing's bindings share: the run status enum and a run's outcome.
//!
//! Results cross into Python as frozen pyclasses, not dicts. [`RunStatus`] is an enum that
//! also compares equal to its name (`RunStatus.COMPLETED == "completed"`), so that code
//! written against the string statuses keeps working, and hashes like that name. The user
//! docs of these classes are in `_core.pyi`.

use exo_core::sim::{RunStatus as CoreStatus, RunSummary};
use pyo3::basic::CompareOp;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

crate::convert::named_enum!(
    /// How a run ended: the most severe check that failed, or `COMPLETED`.
    RunStatus = "RunStatus" from CoreStatus {
        Completed "COMPLETED" "completed",
        Diverged "DIVERGED" "diverged",
        LeftEnvelope "LEFT_ENVELOPE" "left_envelope",
        LostTracking "LOST_TRACKING" "lost_tracking",
        Saturated "SATURATED" "saturated",
    }
);

/// `==` / `!=` of a frozen enum pyclass whose members equal themselves and their names
/// (`NotImplemented` for anything else and for the orderings).
pub fn eq_by_name<T>(this: &T, name: &str, other: &Bound<'_, PyAny>, op: CompareOp) -> Py<PyAny>
where
    T: pyo3::PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync + PartialEq,
{
    let py = other.py();
    let same = if let Ok(s) = other.cast::<PyString>() {
        s.to_str().is_ok_and(|s| s == name)
    } else if let Ok(o) = other.cast::<T>() {
        o.get() == this
    } else {
        return py.NotImplemented();
    };
    match op {
        CompareOp::Eq => PyBool::new(py, same).to_owned().into_any().unbind(),
        CompareOp::Ne => PyBool::new(py, !same).to_owned().into_any().unbind(),
        _ => py.NotImplemented(),
    }
}

/// How a run ended, typed: its status, when it first held, and every check that failed.
#[pyclass(module = "exoctl._core", frozen, get_all)]
#[derive(Clone, Debug)]
pub struct RunOutcome {
    pub status: RunStatus,
    pub status_at: Option<f64>,
    pub diverged_at: Option<f64>,
    /// Every condition that held, with the time it first held, most severe first.
    pub events: Vec<(RunStatus, f64)>,
}

impl From<&RunSummary> for RunOutcome {
    fn from(summary: &RunSummary) -> Self {
        let events = summary.events().into_iter().flatten();
        let diverged_at = match summary.status {
            CoreStatus::Diverged { t } => Some(t),
            _ => None,
        };
        Self {
            status: summary.status.into(),
            status_at: summary.status.time(),
            diverged_at,
            events: events
                .map(|e| (RunStatus::from(e), e.time().unwrap_or(f64::NAN)))
                .collect(),
        }
    }
}

#[pymethods]
impl RunOutcome {
    fn __repr__(&self) -> String {
        match self.status_at {
            Some(t) => format!("RunOutcome({}, at t = {t} s)", self.status),
            None => format!("RunOutcome({})", self.status),
        }
    }
}

/// A frozen result's field by name (``result["key"]``, as the dict it replaced allowed);
/// `KeyError` for a name it does not have.
pub fn field_by_name<'py, T: pyo3::PyClass>(
    slf: &Bound<'py, T>,
    key: &str,
) -> PyResult<Bound<'py, PyAny>> {
    slf.as_any()
        .getattr(key)
        .map_err(|_| pyo3::exceptions::PyKeyError::new_err(key.to_owned()))
}

/// `__getitem__` by field name ([`field_by_name`]) for each of the frozen result classes.
macro_rules! fields_by_name {
    ($($ty:ty),* $(,)?) => {$(
        #[pymethods]
        impl $ty {
            fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
                $crate::results::field_by_name(slf, key)
            }
        }
    )*};
}
pub(crate) use fields_by_name;

crate::convert::pyclass_to_python!(RunStatus, RunOutcome);

/// Registers the shared result classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; RunStatus, RunOutcome;)
}
