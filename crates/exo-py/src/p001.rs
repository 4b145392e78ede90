//! Paper 001's wing of the bindings: `simulate` / `simulate_batch` (a run of the SEA leg under
//! one of the five laws, the GIL released) with its typed result [`PySeaLegRun`],
//! `closed_loop_jacobian` and `TestCondition`. Keyword arguments go into the core's
//! `papers::p001::{RunSpec, Condition}` (their defaults and rules); this file only converts.
//! Users' docs: `_core.pyi`.

use exo_core::papers::p001::conditions::{self, Condition};
use exo_core::papers::p001::{
    closed_loop_jacobian as jacobian, inner_loop_from_name, inner_loop_name, split_states,
    EncoderSettings, JacobianAt, PreparedRun, RunSpec,
};
use exo_core::prelude::*;
use exo_core::sim::{RunChecks, RunSummary};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::controllers::law_of;
use crate::convert::{
    at_least_one, broadcast, core_err, exact, flag, getters, keywords, keywords_dict,
    keywords_into, optional, real, result_class, scalar, seed_arg, set_keywords, text, to_numpy1,
    to_numpy2, value_err, vector, Arg, Keyword, OptArg,
};
use crate::reference::{leg_reference, PyGaitReference};
use crate::results::RunOutcome;
use crate::sea_leg::PySeaLeg;

/// `inner_loop` by name (the core's modes).
fn inner_loop(name: &str, v: Arg<'_, '_>) -> PyResult<bool> {
    inner_loop_from_name(&text(name, v)?).map_err(core_err)
}

/// `simulate`'s keywords after `dt`, on the core's `RunSpec` (its defaults; `None` keeps one).
const RUN: [Keyword<RunSpec>; 11] = keywords![
    "control_period": control_period = |n, v| real(n, v).map(Some);
    "x0": x0 = |n, v| exact::<8>(n, v).map(Some), write_only;
    "u_limit": u_limit = |n, v| broadcast::<2>(n, v).map(Some), write_only;
    "log_every": log_every = at_least_one;
    "t0": t0 = real;
    "integrator": integrator = |n, v| text(n, v).map(Some), write_only;
    "continuous": continuous = flag;
    "jacobian_every": jacobian_every = at_least_one;
    "sensor": sensor = |n, v| keywords_into(n, v, EncoderSettings::default(), &SENSOR, true).map(Some), write_only;
    "inner_loop": two_rate = inner_loop;
    "checks": checks = |n, v| keywords_into(n, v, RunChecks::default(), &CHECKS, true), write_only;
];

/// The encoders' settings (`sensor`), on the core's `EncoderSettings::default()` (whose
/// `counts_per_rev`, 0, the core refuses: the keyword is required).
const SENSOR: [Keyword<EncoderSettings>; 3] = keywords![
    [counts_per_rev, angle_noise_std] = scalar;
    [seed] = seed_arg;
];

/// The run checks (`checks`), on the core's `RunChecks::default()` (`inf` disables one).
const CHECKS: [Keyword<RunChecks>; 4] = keywords![
    [saturation_share, tracking_bound, max_angle, max_velocity] = real;
];

/// The checked run of `simulate`'s arguments (the core's `RunSpec::prepare`, on the GIL).
fn prepare(
    (plant, controller, reference): (PySeaLeg, Arg<'_, '_>, Arg<'_, '_>),
    duration: f64,
    dt: f64,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PreparedRun> {
    let law = law_of(controller)?;
    let reference = leg_reference(reference)?;
    let mut spec = RunSpec::new(plant.inner, law, reference, duration, dt);
    set_keywords(&mut spec, kwargs, &RUN, "simulate argument", true)?;
    spec.prepare().map_err(core_err)
}

/// One closed-loop run; returns a :class:`SeaLegRun` (docs: `_core.pyi`).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, duration, dt, **kwargs))]
pub fn simulate<'py>(
    py: Python<'py>,
    plant: PySeaLeg,
    controller: Arg<'_, 'py>,
    reference: Arg<'_, 'py>,
    duration: f64,
    dt: f64,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<PySeaLegRun> {
    let run = prepare((plant, controller, reference), duration, dt, kwargs)?;
    let meta = (run.integration().name(), run.spec().logged_states());
    let short = run.is_explicit() && run.steps() <= crate::guard::INLINE_STEPS;
    let (summary, log) =
        crate::guard::interruptible_unless_short(py, short, move || run.execute())?
            .map_err(core_err)?;
    PySeaLegRun::new(py, (summary, log, meta))
}

/// One run of a batch: a dict of `simulate`'s arguments (`dt` defaults to 1e-3).
fn batch_run(d: &Bound<'_, PyDict>) -> PyResult<PreparedRun> {
    let rest = d.copy()?;
    let take = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        let v = rest.get_item(k)?.ok_or_else(|| value_err(k, "missing"))?;
        rest.del_item(k)?;
        Ok(v)
    };
    let (plant, controller) = (take("plant")?.extract()?, take("controller")?);
    let (reference, duration) = (take("reference")?, take("duration")?);
    let dt = take("dt").map_or(Ok(1e-3), |v| real("dt", &v))?;
    let args = (plant, &controller, &reference);
    prepare(args, real("duration", &duration)?, dt, Some(&rest))
}

/// Runs many independent simulations in parallel (rayon); see `_core.pyi`.
#[pyfunction]
#[pyo3(signature = (runs, threads = None))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    runs: Vec<Bound<'py, PyDict>>,
    threads: OptArg<'_, 'py>,
) -> PyResult<Vec<PySeaLegRun>> {
    let threads = crate::guard::threads_arg("threads", threads)?;
    let specs = runs
        .iter()
        .enumerate()
        .map(|(i, d)| batch_run(d).map_err(|e| value_err(&format!("runs[{i}]"), e)))
        .collect::<PyResult<Vec<_>>>()?;
    let meta: Vec<_> = specs
        .iter()
        .map(|s| (s.integration().name(), s.spec().logged_states()))
        .collect();
    let outcomes = crate::guard::interruptible_in_pool(py, threads, move || {
        use rayon::prelude::*;
        let runs = specs.into_par_iter().map(PreparedRun::execute);
        runs.collect::<Vec<_>>()
    })?;
    let runs = outcomes.into_iter().zip(meta).enumerate();
    runs.map(|(i, (run, meta))| {
        let (summary, log) = run.map_err(|e| match e {
            exo_core::ExoError::Interrupted => core_err(e),
            e => value_err(&format!("runs[{i}]"), e),
        })?;
        PySeaLegRun::new(py, (summary, log, meta))
    })
    .collect()
}

/// A run's log and the integrator's name and the law's state count (`PySeaLegRun::new`).
type Logged = (RunSummary, TrajectoryLog, (&'static str, usize));

/// Row-major `v` as a `(rows, cols)` array.
fn array2(py: Python<'_>, v: Vec<f64>, rows: usize, cols: usize) -> PyResult<Py<PyArray2<f64>>> {
    Ok(to_numpy1(py, v).reshape([rows, cols])?.unbind())
}

result_class!(
    /// One run of the SEA leg, as logged by the engine (docs: `_core.pyi`).
    PySeaLegRun = "SeaLegRun", fn new(py, run: Logged) with {
        let (summary, TrajectoryLog { t, x, u, .. }, (integrator, nc)) = run;
        let rows = t.len();
        let (plant_x, law_x) = split_states(x, nc);
    } {
        outcome: RunOutcome = RunOutcome::from(&summary),
        x: Py<PyArray2<f64>> = array2(py, plant_x, rows, 8)?,
        steps: usize = summary.steps,
        xc: Py<PyArray2<f64>> = array2(py, law_x, rows, nc)?,
        u: Py<PyArray2<f64>> = array2(py, u, rows, 2)?,
        t: Py<PyArray1<f64>> = to_numpy1(py, t).unbind(),
        saturated_samples: usize = summary.saturated_samples,
        control_samples: usize = summary.control_samples,
        integrator: &'static str = integrator,
    }
);

#[pymethods]
impl PySeaLegRun {
    fn __repr__(&self) -> String {
        let (steps, status, integrator) = (self.steps, &self.outcome.status, self.integrator);
        format!("SeaLegRun({steps} steps, {status}, integrator={integrator:?})")
    }
}

/// Where `closed_loop_jacobian` is taken, on the core's `JacobianAt::new` (its defaults).
const AT: [Keyword<JacobianAt>; 6] = keywords![
    "t": t = real;
    "x": x = |n, v| optional(n, v, exact::<8>), write_only;
    "xc": xc = |n, v| optional(n, v, vector).map(Option::unwrap_or_default), write_only;
    "u_limit": u_limit = |n, v| optional(n, v, broadcast::<2>), write_only;
    "control_period": control_period = |n, v| optional(n, v, real);
    "dt": dt = real;
];

/// Jacobian of the closed loop (the core's `papers::p001::closed_loop_jacobian`; docs:
/// `_core.pyi`).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, **kwargs))]
pub fn closed_loop_jacobian<'py>(
    py: Python<'py>,
    plant: PySeaLeg,
    controller: Arg<'_, 'py>,
    reference: PyGaitReference,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut at = JacobianAt::new(plant.inner, reference.inner);
    set_keywords(&mut at, kwargs, &AT, "closed_loop_jacobian argument", false)?;
    let (rows, width) = jacobian(&law_of(controller)?, &at).map_err(core_err)?;
    to_numpy2(py, rows, width)
}

/// A test condition's settings by keyword, on the core's `Condition::new` (its defaults).
const CONDITION: [Keyword<Condition>; 7] = keywords![
    [mass_scale, link_damping] = real;
    [control_period, counts_per_rev] = |n, v| optional(n, v, real);
    "angle_noise_std": angle_noise_std = real;
    "seed": seed = seed_arg;
    "inner_loop": continuous_inner_loop = inner_loop, shown inner_loop_name;
];

/// Paper 001's test condition, `papers::p001::Condition` (docs: `_core.pyi`).
#[pyclass(name = "TestCondition", module = "exoctl._core", frozen)]
pub struct PyTestCondition {
    inner: Condition,
}

getters!(PyTestCondition |c| { name: c.name.clone() });

#[pymethods]
impl PyTestCondition {
    #[new]
    #[pyo3(signature = (name, **kwargs))]
    fn new(name: String, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = Condition::new(name);
        set_keywords(&mut inner, kwargs, &CONDITION, "condition setting", false)?;
        inner.validate().map_err(core_err)?;
        Ok(Self { inner })
    }

    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let inner = Condition::preset(name).map_err(core_err)?;
        Ok(Self { inner })
    }

    #[classattr]
    #[pyo3(name = "PRESETS")]
    fn presets() -> Vec<&'static str> {
        conditions::PRESETS.to_vec()
    }

    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = keywords_dict(py, &self.inner, &CONDITION)?;
        d.set_item("name", &self.inner.name)?;
        Ok(d)
    }

    fn plant(&self, base: PySeaLeg) -> PyResult<PySeaLeg> {
        let inner = SeaLeg::new(self.inner.plant(base.inner.params())).map_err(core_err)?;
        Ok(PySeaLeg { inner })
    }

    fn sensor<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let sensor = self.inner.sensor();
        sensor.map(|s| keywords_dict(py, &s, &SENSOR)).transpose()
    }
}
