//! The FES / motor allocation: `exoctl.MpcAllocator` (one joint's horizon QP or gradient
//! method), its typed results (`AllocationStep`, `AllocationStatus`, `QpData`, and the
//! `AllocationLog` of a trial) and `allocation_defaults()`. Keyword settings go into the
//! core's `AllocationSettings`, which holds every default and builds the checked config.
//! The user docs are `_core.pyi`'s.

use exo_core::allocation::qp::{dense, CscMatrix, QpData as QpView};
use exo_core::allocation::{
    Allocation, AllocationInput, AllocationRecord, AllocationSettings, AllocationStatus as Core,
    Allocator, FormulationKind, SolverKind,
};
use exo_core::model::SitToStandExo;
use std::borrow::Cow;

use numpy::ndarray::{Ix1, Ix2};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    broadcast, core_err, count_arg, exact, f64_array, getters, keywords, keywords_dict, matrix,
    named, named_enum, result_class, scalar, set_keywords, to_numpy2, vector, Arg, Keyword, OptArg,
};
use crate::errors::BindResult;

/// A count of iterations or horizon steps in `[1, u32::MAX]`.
fn iterations(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    Ok(count_arg(name, v, 1, i128::from(u32::MAX))? as u32)
}

/// The allocation settings by keyword (Python's `AllocationSettings` and `**settings`), on
/// top of the core's `AllocationSettings::default()`, their one home.
pub const SETTINGS: [Keyword<AllocationSettings>; 16] = keywords![
    "horizon": horizon = |n, v| iterations(n, v).map(|h| h as usize);
    "solver": solver in SolverKind::NAMES, "solver";
    "formulation": formulation in FormulationKind::NAMES, "formulation";
    "step": step = scalar;
    "w": weights.w = scalar;
    "u_offset": weights.u_offset = scalar;
    "stimulation_penalty": weights.stimulation = scalar;
    "rate_penalty": weights.stimulation_rate = scalar;
    "slack": weights.slack = scalar;
    "slack_linear": weights.slack_linear = scalar;
    "qp_tolerance": qp_tolerance = scalar;
    "torque_scale": torque_scale = |n, v| scalar(n, v).map(Some);
    "stimulation_bounds": stimulation_bounds = |n, v| exact::<2>(n, v).map(|b| (b[0], b[1]));
    "qp_max_iterations": qp_max_iterations = iterations;
    "max_iterations": max_iterations = |n, v| iterations(n, v).map(Some);
    "tolerance": tolerance = |n, v| scalar(n, v).map(Some);
];

/// Keyword settings on top of the core's defaults (`None` values keep the default).
pub fn settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<AllocationSettings> {
    let mut s = AllocationSettings::default();
    set_keywords(&mut s, kwargs, &SETTINGS, "allocation setting", true)?;
    Ok(s)
}

/// The core's default allocation settings, by keyword (`None` where the default depends on
/// the joint or the solver): the defaults of Python's `AllocationSettings`.
#[pyfunction]
pub fn allocation_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    keywords_dict(py, &AllocationSettings::default(), &SETTINGS)
}

named_enum!(
    /// How an allocation ended; equal to its name (`AllocationStatus.SOLVED == "solved"`).
    AllocationStatus = "AllocationStatus" from Core {
        /// The solver converged.
        Solved "SOLVED" "solved",
        /// The solver stopped at a reduced accuracy.
        AlmostSolved "ALMOST_SOLVED" "almost_solved",
        /// The solve failed: the previous plan, shifted and clipped, was returned.
        Fallback "FALLBACK" "fallback",
    }
);

result_class!(
    /// One allocation: the stimulation to apply now, what the plan predicts for the next
    /// step, its cost, how the solve ended and its iterations.
    AllocationStep = "AllocationStep", fn new(py, a: &Allocation) {
        stimulation: Py<PyArray1<f64>> = PyArray1::from_slice(py, &a.stimulation).unbind(),
        fes_torque: f64 = a.fes_torque,
        motor_torque: f64 = a.motor_torque,
        share: f64 = a.share,
        cost: f64 = a.cost,
        status: AllocationStatus = a.status.into(),
        iterations: u32 = a.iterations,
        inner_iterations: u32 = a.inner_iterations,
    }
);

/// One column of allocation records.
fn column<T: numpy::Element>(
    py: Python<'_>,
    records: &[AllocationRecord],
    g: fn(&AllocationRecord) -> T,
) -> Py<PyArray1<T>> {
    PyArray1::from_iter(py, records.iter().map(g)).unbind()
}

result_class!(
    /// Every allocation of a trial, one entry per allocation (columns as numpy arrays).
    AllocationLog = "AllocationLog", fn new(py, records: &[AllocationRecord]) {
        t: Py<PyArray1<f64>> = column(py, records, |r| r.t),
        joint: Py<PyArray1<i64>> = column(py, records, |r| r.joint as i64),
        extensor: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.stimulation[0]),
        flexor: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.stimulation[1]),
        fes_torque: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.fes_torque),
        motor_torque: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.motor_torque),
        share: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.share),
        cost: Py<PyArray1<f64>> = column(py, records, |r| r.allocation.cost),
        iterations: Py<PyArray1<i64>> = column(py, records, |r| r.allocation.iterations.into()),
        inner_iterations: Py<PyArray1<i64>> =
            column(py, records, |r| r.allocation.inner_iterations.into()),
        micros: Py<PyArray1<f64>> = column(py, records, |r| r.micros),
        status: Vec<AllocationStatus> = records.iter().map(|r| r.allocation.status.into()).collect(),
    }
);

#[pymethods]
impl AllocationLog {
    fn __len__(&self) -> usize {
        self.status.len()
    }
}

/// A CSC matrix as a dense numpy array (mirrored when `symmetric`).
fn dense_numpy(py: Python<'_>, m: &CscMatrix<f64>, symmetric: bool) -> PyResult<Py<PyAny>> {
    let data = dense(m, symmetric).map_err(core_err)?;
    Ok(to_numpy2(py, data, m.n)?.unbind())
}

result_class!(
    /// The last QP in Clarabel's form `min x'Px/2 + q'x, A x + s = b, s in {0}^equalities x
    /// R+` and its solution.
    QpData = "QpData", fn new(py, data: QpView<'_>) {
        #[pyo3(name = "P")]
        p: Py<PyAny> = dense_numpy(py, data.p, true)?,
        q: Py<PyArray1<f64>> = PyArray1::from_slice(py, data.q).unbind(),
        #[pyo3(name = "A")]
        a: Py<PyAny> = dense_numpy(py, data.a, false)?,
        b: Py<PyArray1<f64>> = PyArray1::from_slice(py, data.b).unbind(),
        equalities: usize = data.equalities,
        x: Py<PyArray1<f64>> = PyArray1::from_slice(py, data.x).unbind(),
    }
);

/// One allocation's inputs over the horizon, converted once (the core checks the lengths,
/// the finiteness and the signs). C-contiguous float64 arrays of the right dimension are read
/// in place (`convert::f64_array`, the device loop's fast path); anything else is copied.
struct Inputs<'a> {
    demand: Cow<'a, [f64]>,
    gains: Cow<'a, [f64]>,
    states: [[f64; 2]; 3],
}

impl<'a> Inputs<'a> {
    fn parse(
        horizon: usize,
        demand: Arg<'a, '_>,
        gains: Arg<'a, '_>,
        activation: Arg,
        fatigue: Arg,
        previous: OptArg,
    ) -> PyResult<Self> {
        let pair = |name: &str, v: OptArg| -> PyResult<[f64; 2]> {
            v.map_or(Ok([0.0; 2]), |v| Ok(broadcast::<2>(name, v)?.into()))
        };
        let demand = match f64_array::<Ix1>(demand) {
            Some((values, _)) => Cow::Borrowed(values),
            None => Cow::Owned(vector("demand", demand)?),
        };
        let gains = match f64_array::<Ix2>(gains).filter(|(_, shape)| shape[1] == horizon) {
            Some((values, _)) => Cow::Borrowed(values),
            None => Cow::Owned(matrix("gains", gains, horizon)?.1),
        };
        Ok(Self {
            demand,
            gains,
            states: [
                pair("activation", Some(activation))?,
                pair("fatigue", Some(fatigue))?,
                pair("previous", previous)?,
            ],
        })
    }

    fn input(&self) -> AllocationInput<'_> {
        let (extensor, flexor) = self.gains.split_at(self.demand.len().min(self.gains.len()));
        AllocationInput {
            demand: &self.demand,
            gains: [extensor, flexor],
            activation: self.states[0],
            fatigue: self.states[1],
            previous: self.states[2],
        }
    }
}

/// The MPC allocation of one joint's torque between FES and motor (paper 000, eq. (27), (49),
/// Table 1). `exoctl.allocation.MpcAllocator` extends it with its settings.
#[pyclass(name = "MpcAllocator", module = "exoctl._core", unsendable, subclass)]
pub struct PyMpcAllocator {
    inner: Allocator,
}

#[pymethods]
impl PyMpcAllocator {
    #[new]
    #[pyo3(signature = (plant = None, joint = "knee", **settings))]
    fn new(
        plant: Option<PyRef<'_, crate::p000::PyHybridSitToStand>>,
        joint: &str,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let plant = plant.map_or_else(SitToStandExo::sit_to_stand, |p| p.inner);
        let j = named("joint", "joint", joint, &[("knee", 0), ("hip", 1)])?;
        let config = self::settings(settings)?.config(plant.muscles[j], plant.motor_limit[j])?;
        Ok(Self {
            inner: Allocator::new(config)?,
        })
    }

    /// The current plan, shape `(2, horizon)` (extensor, flexor).
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = self.inner.plan(0).to_vec();
        v.extend_from_slice(self.inner.plan(1));
        to_numpy2(py, v, self.inner.config().horizon)
    }

    /// `(allocations, fallbacks)` since construction or `reset()`.
    fn counters(&self) -> (u64, u64) {
        self.inner.counters()
    }

    /// Forgets the plan and the counters.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The last QP (Clarabel only); `None` for the gradient method.
    fn qp_data(&self, py: Python<'_>) -> PyResult<Option<QpData>> {
        self.inner.qp_data().map(|d| QpData::new(py, d)).transpose()
    }
}

getters!(PyMpcAllocator |a| {
    /// Number of steps in the horizon.
    horizon: a.config().horizon,
    /// Horizon step (s).
    step_length: a.config().step,
});

/// The methods whose last arguments are one allocation's [`Inputs`] (`demand, gains,
/// activation, fatigue, previous = None`, after the named ones): `$inner` is the allocator.
macro_rules! input_methods {
    ($($(#[$m:meta])* fn $name:ident($py:ident $(, $arg:ident)*) -> $ret:ty = |$inner:ident, $inputs:ident| $body:expr;)*) => {
        #[pymethods]
        impl PyMpcAllocator {
            $(
                $(#[$m])*
                #[pyo3(signature = ($($arg,)* demand, gains, activation, fatigue, previous = None))]
                #[allow(clippy::too_many_arguments)]
                fn $name(&mut self, $py: Python<'_>, $($arg: Arg,)* demand: Arg, gains: Arg,
                    activation: Arg, fatigue: Arg, previous: OptArg) -> BindResult<$ret> {
                    let h = self.inner.config().horizon;
                    let $inputs = Inputs::parse(h, demand, gains, activation, fatigue, previous)?;
                    let $inner = &mut self.inner;
                    $body
                }
            )*
        }
    };
}

input_methods! {
    /// One allocation: the stimulation to apply now and the plan's prediction.
    fn step(py) -> AllocationStep = |a, inputs| Ok(AllocationStep::new(py, &a.step(&inputs.input())?)?);
    /// The exact cost `J` of a plan `u` of shape `(2, horizon)`.
    fn cost(_py, u) -> f64 = |a, inputs| {
        Ok(a.cost(&matrix("u", u, a.config().horizon)?.1, &inputs.input())?)
    };
}

/// Registers the allocation's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m;
        PyMpcAllocator, AllocationStep, AllocationStatus, AllocationLog, QpData;
        allocation_defaults)
}
