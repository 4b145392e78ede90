//! The FES / motor allocation: `exoctl.MpcAllocator` (one joint's horizon QP or gradient
//! method), its typed results (`AllocationStep`, `AllocationStatus`, `QpData`, and the
//! `AllocationLog` of a trial) and `allocation_defaults()`. Keyword settings go into the
//! core's `AllocationSettings`, which holds every default and builds the checked config.

use exo_core::allocation::{
    Allocation, AllocationInput, AllocationRecord, AllocationSettings, AllocationStatus as Core,
    Allocator, AllocatorConfig, FormulationKind, SolverKind,
};
use exo_core::model::{MuscleParams, SitToStandExo};
use numpy::PyArray1;
use pyo3::basic::CompareOp;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::convert::{
    count_arg, fixed, keyword, keywords_dict, matrix, scalar, set_keywords, to_numpy2, value_err,
    vector, Arg, Keyword, OptArg,
};
use crate::errors::BindResult;

/// A name from a `(name, value)` table, `InvalidArgumentError` naming `arg` otherwise.
pub fn named<T: Copy>(arg: &str, what: &str, value: &str, table: &[(&str, T)]) -> PyResult<T> {
    if let Some((_, v)) = table.iter().find(|(n, _)| *n == value) {
        return Ok(*v);
    }
    let known: Vec<String> = table.iter().map(|(n, _)| format!("'{n}'")).collect();
    Err(value_err(
        arg,
        format!("unknown {what} {value:?}; known: {}", known.join(", ")),
    ))
}

/// The name of `value` in a `(name, value)` table.
pub fn name_of<T: PartialEq>(value: &T, table: &[(&'static str, T)]) -> &'static str {
    table
        .iter()
        .find(|(_, v)| v == value)
        .map_or("", |(n, _)| n)
}

/// A [`Keyword`] for the field `t.$f` named by a `(name, value)` table (`what` the error
/// calls it: "unknown solver ...").
macro_rules! named_keyword {
    ($name:literal: $f:ident in $table:expr, $what:literal) => {
        $crate::convert::Keyword {
            name: $name,
            get: |t, py| {
                let name = $crate::allocation::name_of(&t.$f, &$table);
                pyo3::IntoPyObjectExt::into_bound_py_any(name, py)
            },
            set: |t, n, v| {
                let s: String = v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!("{n}: expected a string"))
                })?;
                t.$f = $crate::allocation::named(n, $what, &s, &$table)?;
                Ok(())
            },
        }
    };
}
pub(crate) use named_keyword;

/// A count of iterations or horizon steps in `[1, u32::MAX]`.
fn iterations(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    Ok(count_arg(name, v, 1, i128::from(u32::MAX))? as u32)
}

/// The allocation settings by keyword (Python's `AllocationSettings` and `**settings`), on
/// top of the core's `AllocationSettings::default()`, their one home.
const SETTINGS: [Keyword<AllocationSettings>; 16] = [
    keyword!("horizon": horizon = |n, v| iterations(n, v).map(|h| h as usize)),
    named_keyword!("solver": solver in SolverKind::NAMES, "solver"),
    named_keyword!("formulation": formulation in FormulationKind::NAMES, "formulation"),
    keyword!("step": step = scalar),
    keyword!("w": weights.w = scalar),
    keyword!("u_offset": weights.u_offset = scalar),
    keyword!("stimulation_penalty": weights.stimulation = scalar),
    keyword!("rate_penalty": weights.stimulation_rate = scalar),
    keyword!("slack": weights.slack = scalar),
    keyword!("slack_linear": weights.slack_linear = scalar),
    keyword!("qp_tolerance": qp_tolerance = scalar),
    keyword!("torque_scale": torque_scale = |n, v| scalar(n, v).map(Some)),
    keyword!("stimulation_bounds": stimulation_bounds = |n, v| {
        fixed::<2>(n, v, false).map(|b| (b[0], b[1]))
    }),
    keyword!("qp_max_iterations": qp_max_iterations = iterations),
    keyword!("max_iterations": max_iterations = |n, v| iterations(n, v).map(Some)),
    keyword!("tolerance": tolerance = |n, v| scalar(n, v).map(Some)),
];

/// Keyword settings on top of the core's defaults (`None` values keep the default).
pub fn settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<AllocationSettings> {
    let mut s = AllocationSettings::default();
    set_keywords(&mut s, kwargs, &SETTINGS, "allocation setting", true)?;
    Ok(s)
}

/// The allocator config of one joint's muscles and motor limit from keyword settings.
pub fn config(
    muscles: [MuscleParams; 2],
    motor_limit: f64,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<AllocatorConfig> {
    Ok(settings(kwargs)?.config(muscles, motor_limit)?)
}

/// The core's default allocation settings, by keyword (`None` where the default depends on
/// the joint or the solver): the defaults of Python's `AllocationSettings`.
#[pyfunction]
pub fn allocation_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    keywords_dict(py, &AllocationSettings::default(), &SETTINGS)
}

/// How an allocation ended; equal to its name (`AllocationStatus.SOLVED == "solved"`).
#[pyclass(module = "exoctl._core", name = "AllocationStatus", frozen)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AllocationStatus {
    /// The solver converged.
    #[pyo3(name = "SOLVED")]
    Solved,
    /// The solver stopped at a reduced accuracy.
    #[pyo3(name = "ALMOST_SOLVED")]
    AlmostSolved,
    /// The solve failed: the previous plan, shifted and clipped, was returned.
    #[pyo3(name = "FALLBACK")]
    Fallback,
}

impl From<Core> for AllocationStatus {
    fn from(s: Core) -> Self {
        match s {
            Core::Solved => Self::Solved,
            Core::AlmostSolved => Self::AlmostSolved,
            Core::Fallback => Self::Fallback,
        }
    }
}

impl AllocationStatus {
    const fn name(self) -> &'static str {
        match self {
            Self::Solved => "solved",
            Self::AlmostSolved => "almost_solved",
            Self::Fallback => "fallback",
        }
    }
}

#[pymethods]
impl AllocationStatus {
    /// The status's name (`"solved"`, `"almost_solved"`, `"fallback"`).
    #[getter]
    fn value(&self) -> &'static str {
        self.name()
    }

    /// Equal to the same status, or to its name as a string.
    fn __richcmp__(&self, other: Arg, op: CompareOp) -> Py<PyAny> {
        crate::results::eq_by_name(self, self.name(), other, op)
    }

    /// Hashes like its name.
    fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
        PyString::new(py, self.name()).hash()
    }

    fn __str__(&self) -> &'static str {
        self.name()
    }
}

/// One allocation: the stimulation to apply now and what the plan predicts for the next step.
#[pyclass(module = "exoctl._core", name = "AllocationStep", frozen, get_all)]
pub struct AllocationStep {
    /// (2,) stimulation `[extensor, flexor]` in [0, 1].
    stimulation: Py<PyArray1<f64>>,
    /// Predicted net FES torque at the next step (N m).
    fes_torque: f64,
    /// Predicted motor torque at the next step (N m).
    motor_torque: f64,
    /// FES share `iota` of the demand at the next step (eq. (27)).
    share: f64,
    /// The exact cost `J` of the returned plan.
    cost: f64,
    /// How the solve ended.
    status: AllocationStatus,
    /// QPs solved (Clarabel) or gradient iterations.
    iterations: u32,
    /// Interior-point iterations summed over the QPs.
    inner_iterations: u32,
}

impl AllocationStep {
    fn new(py: Python<'_>, a: &Allocation) -> Self {
        Self {
            stimulation: PyArray1::from_slice(py, &a.stimulation).unbind(),
            fes_torque: a.fes_torque,
            motor_torque: a.motor_torque,
            share: a.share,
            cost: a.cost,
            status: a.status.into(),
            iterations: a.iterations,
            inner_iterations: a.inner_iterations,
        }
    }
}

/// Every allocation of a trial, one entry per allocation (columns as numpy arrays).
#[pyclass(module = "exoctl._core", name = "AllocationLog", frozen, get_all)]
pub struct AllocationLog {
    /// Time of each allocation (s).
    t: Py<PyArray1<f64>>,
    /// Its joint (0 knee, 1 hip).
    joint: Py<PyArray1<i64>>,
    /// Stimulation of the extensor and of the flexor.
    extensor: Py<PyArray1<f64>>,
    /// See `extensor`.
    flexor: Py<PyArray1<f64>>,
    /// Predicted FES and motor torque at the next step (N m).
    fes_torque: Py<PyArray1<f64>>,
    /// See `fes_torque`.
    motor_torque: Py<PyArray1<f64>>,
    /// FES share.
    share: Py<PyArray1<f64>>,
    /// Exact cost of the plan.
    cost: Py<PyArray1<f64>>,
    /// QPs or gradient iterations, and interior-point iterations.
    iterations: Py<PyArray1<i64>>,
    /// See `iterations`.
    inner_iterations: Py<PyArray1<i64>>,
    /// Wall time of each solve (microseconds; diagnostics).
    micros: Py<PyArray1<f64>>,
    /// How each solve ended.
    status: Vec<AllocationStatus>,
}

impl AllocationLog {
    /// The log of a trial's allocation records.
    pub fn new(py: Python<'_>, records: &[AllocationRecord]) -> Self {
        let f = |g: fn(&AllocationRecord) -> f64| {
            PyArray1::from_iter(py, records.iter().map(g)).unbind()
        };
        let i = |g: fn(&AllocationRecord) -> i64| {
            PyArray1::from_iter(py, records.iter().map(g)).unbind()
        };
        Self {
            t: f(|r| r.t),
            joint: i(|r| r.joint as i64),
            extensor: f(|r| r.allocation.stimulation[0]),
            flexor: f(|r| r.allocation.stimulation[1]),
            fes_torque: f(|r| r.allocation.fes_torque),
            motor_torque: f(|r| r.allocation.motor_torque),
            share: f(|r| r.allocation.share),
            cost: f(|r| r.allocation.cost),
            iterations: i(|r| i64::from(r.allocation.iterations)),
            inner_iterations: i(|r| i64::from(r.allocation.inner_iterations)),
            micros: f(|r| r.micros),
            status: records.iter().map(|r| r.allocation.status.into()).collect(),
        }
    }
}

#[pymethods]
impl AllocationLog {
    fn __len__(&self) -> usize {
        self.status.len()
    }
}

/// The last QP in Clarabel's form `min x'Px/2 + q'x, A x + s = b, s in {0}^equalities x R+`.
#[pyclass(module = "exoctl._core", name = "QpData", frozen, get_all)]
pub struct QpData {
    /// Dense `P` (full, symmetric).
    #[pyo3(name = "P")]
    p: Py<PyAny>,
    /// The linear cost.
    q: Py<PyArray1<f64>>,
    /// Dense `A`.
    #[pyo3(name = "A")]
    a: Py<PyAny>,
    /// The constraints' right-hand side.
    b: Py<PyArray1<f64>>,
    /// The number of equality rows (the first rows of `A`).
    equalities: usize,
    /// The solution.
    x: Py<PyArray1<f64>>,
}

/// A dense row-major copy of a CSC matrix (mirrored when `symmetric`: Clarabel keeps the
/// upper triangle).
fn dense(
    py: Python<'_>,
    m: &exo_core::allocation::qp::CscMatrix,
    symmetric: bool,
) -> BindResult<Py<PyAny>> {
    let mut out = exo_core::limits::try_vec(
        "horizon",
        m.m.saturating_mul(m.n),
        0.0,
        "the dense copy grows with the square of the horizon: use a shorter horizon, \
         or raise exoctl.set_limits(max_bytes=...)",
    )?;
    for c in 0..m.n {
        for idx in m.colptr[c]..m.colptr[c + 1] {
            let r = m.rowval[idx];
            out[r * m.n + c] = m.nzval[idx];
            if symmetric && r != c {
                out[c * m.n + r] = m.nzval[idx];
            }
        }
    }
    Ok(to_numpy2(py, out, m.n)?.unbind())
}

fn joint_index(joint: &str) -> PyResult<usize> {
    named("joint", "joint", joint, &[("knee", 0), ("hip", 1)])
}

/// One allocation's inputs over the horizon, converted once (the core checks the lengths).
struct Inputs {
    demand: Vec<f64>,
    gains: Vec<f64>,
    states: [[f64; 2]; 3],
}

impl Inputs {
    fn parse(
        horizon: usize,
        demand: Arg,
        gains: Arg,
        activation: Arg,
        fatigue: Arg,
        previous: OptArg,
    ) -> PyResult<Self> {
        let pair = |name: &str, v: OptArg| -> PyResult<[f64; 2]> {
            v.map_or(Ok([0.0; 2]), |v| Ok(fixed::<2>(name, v, true)?.into()))
        };
        Ok(Self {
            demand: vector("demand", demand)?,
            gains: matrix("gains", gains, horizon)?.1,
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
/// Table 1). See `exoctl.allocation.MpcAllocator` for the documented Python front.
#[pyclass(name = "MpcAllocator", module = "exoctl._core", unsendable)]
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
        let j = joint_index(joint)?;
        let config = config(plant.muscles[j], plant.motor_limit[j], settings)?;
        Ok(Self {
            inner: Allocator::new(config)?,
        })
    }

    /// Number of steps in the horizon.
    #[getter]
    fn horizon(&self) -> usize {
        self.inner.config().horizon
    }

    /// Horizon step (s).
    #[getter]
    fn step_length(&self) -> f64 {
        self.inner.config().step
    }

    /// One allocation (see `exoctl.allocation.MpcAllocator.step`).
    #[pyo3(signature = (demand, gains, activation, fatigue, previous = None))]
    fn step(
        &mut self,
        py: Python<'_>,
        demand: Arg,
        gains: Arg,
        activation: Arg,
        fatigue: Arg,
        previous: OptArg,
    ) -> BindResult<AllocationStep> {
        let h = self.inner.config().horizon;
        let inputs = Inputs::parse(h, demand, gains, activation, fatigue, previous)?;
        Ok(AllocationStep::new(py, &self.inner.step(&inputs.input())?))
    }

    /// The exact cost `J` of a plan `u` of shape `(2, horizon)`.
    #[pyo3(signature = (u, demand, gains, activation, fatigue, previous = None))]
    fn cost(
        &mut self,
        u: Arg,
        demand: Arg,
        gains: Arg,
        activation: Arg,
        fatigue: Arg,
        previous: OptArg,
    ) -> BindResult<f64> {
        let h = self.inner.config().horizon;
        let inputs = Inputs::parse(h, demand, gains, activation, fatigue, previous)?;
        Ok(self.inner.cost(&matrix("u", u, h)?.1, &inputs.input())?)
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
    fn qp_data(&self, py: Python<'_>) -> BindResult<Option<QpData>> {
        let Some(data) = self.inner.qp_data() else {
            return Ok(None);
        };
        Ok(Some(QpData {
            p: dense(py, data.p, true)?,
            q: PyArray1::from_slice(py, data.q).unbind(),
            a: dense(py, data.a, false)?,
            b: PyArray1::from_slice(py, data.b).unbind(),
            equalities: data.equalities,
            x: PyArray1::from_slice(py, data.x).unbind(),
        }))
    }
}

/// Registers the allocation's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m;
        PyMpcAllocator, AllocationStep, AllocationStatus, AllocationLog, QpData;
        allocation_defaults)
}
