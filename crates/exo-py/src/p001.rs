//! Paper 001's wing of the bindings: `simulate` / `simulate_batch` (a run of the SEA leg under
//! one of the five laws, on the sampled, continuous-time or two-rate engine, the GIL released)
//! with its typed result [`PySeaLegRun`], and `closed_loop_jacobian`. Keyword arguments go into
//! the core's `papers::p001::RunSpec` (its defaults and rules); this file only converts.

use exo_core::feedback::ContinuousController;
use exo_core::papers::p001::conditions::{self, Condition};
use exo_core::papers::p001::{EncoderSettings, Integration, Law, RunSpec};
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use exo_core::sim::{
    continuous_closed_loop_jacobian, sampled_closed_loop_jacobian, RunChecks, RunSummary,
};
use nalgebra::{SVector, Vector2};
use numpy::{PyArray1, PyArray2, PyArrayMethods};

use crate::results::RunOutcome;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::controllers::law_of;
use crate::convert::{core_err, fixed, kwarg, scalar, to_numpy1, to_numpy2, value_err, vector};
use crate::reference::PyGaitReference;
use crate::sea_leg::PySeaLeg;

fn plant_of(obj: &Bound<'_, PyAny>) -> PyResult<SeaLeg> {
    obj.extract::<PySeaLeg>()
        .map(|p| p.inner)
        .map_err(|_| PyTypeError::new_err("plant: expected an exoctl.SeaLeg"))
}

fn reference_of(obj: &Bound<'_, PyAny>) -> PyResult<PyGaitReference> {
    obj.extract::<PyGaitReference>()
        .map_err(|_| PyTypeError::new_err("reference: expected an exoctl.GaitReference"))
}

fn limit_of(obj: Option<&Bound<'_, PyAny>>, plant: &SeaLeg) -> PyResult<Vector2<f64>> {
    let limit = match obj {
        Some(v) => fixed::<2>("u_limit", v, true)?,
        None => Vector2::repeat(plant.params().tau_rated),
    };
    if limit.iter().any(|v| *v <= 0.0) {
        return Err(value_err("u_limit", "must be strictly positive"));
    }
    Ok(limit)
}

/// The initial state: `x0` if given; otherwise the links on the reference at `t0`, the springs
/// deflected to hold them against gravity, and, for a cascaded law, the motors on its virtual
/// reference.
fn x0_of(
    obj: Option<&Bound<'_, PyAny>>,
    plant: &SeaLeg,
    law: &Law,
    reference: &PyGaitReference,
    t0: f64,
) -> PyResult<SVector<f64, 8>> {
    match obj {
        Some(v) => fixed::<8>("x0", v, false),
        None => {
            let r0 = reference.inner.sample(t0);
            Ok(law.consistent_start(t0, &plant.state_on(&r0.q, &r0.qd), &r0))
        }
    }
}

/// Refuses a key of settings dict `name` that is not in `known`.
fn known_keys(name: &str, d: &Bound<'_, PyDict>, known: &[&str]) -> PyResult<()> {
    for key in d.keys() {
        let k: String = key.extract()?;
        if !known.contains(&k.as_str()) {
            let known = known.join(", ");
            return Err(value_err(
                name,
                format!("unknown key {k:?}; known: {known}"),
            ));
        }
    }
    Ok(())
}

/// The encoders of a `sensor` dict (keys: counts_per_rev (required), angle_noise_std (0),
/// seed (42)).
fn sensor_of(obj: Option<&Bound<'_, PyDict>>) -> PyResult<Option<EncoderSettings>> {
    let Some(d) = obj else {
        return Ok(None);
    };
    known_keys("sensor", d, &["counts_per_rev", "angle_noise_std", "seed"])?;
    let real = |k: &str| {
        kwarg(d, k)?
            .map(|v| scalar(&format!("sensor.{k}"), &v))
            .transpose()
    };
    let seed = kwarg(d, "seed")?.map(|v| {
        v.extract::<u64>()
            .map_err(|_| value_err("sensor.seed", "expected a non-negative integer"))
    });
    Ok(Some(EncoderSettings {
        counts_per_rev: real("counts_per_rev")?
            .ok_or_else(|| value_err("sensor", "needs counts_per_rev"))?,
        angle_noise_std: real("angle_noise_std")?.unwrap_or(0.0),
        seed: seed.transpose()?.unwrap_or(42),
    }))
}

/// `inner_loop`: `"continuous"` (true) or `"sampled"`.
fn inner_loop_of(mode: &str) -> PyResult<bool> {
    match mode {
        "sampled" => Ok(false),
        "continuous" => Ok(true),
        other => Err(value_err(
            "inner_loop",
            format!("unknown mode {other:?}; expected 'sampled' or 'continuous'"),
        )),
    }
}

/// The integrator named (`None`: the core's default for the law and the run mode).
fn method_of(
    integrator: Option<&str>,
    jacobian_every: i64,
    law: &Law,
    continuous: bool,
    two_rate: bool,
) -> PyResult<Integration> {
    if jacobian_every < 1 {
        return Err(value_err("jacobian_every", "must be at least 1"));
    }
    let Some(integrator) = integrator else {
        return Ok(Integration::default_for(
            law.kind(),
            continuous,
            two_rate,
            jacobian_every as usize,
        ));
    };
    match integrator {
        "rk4" => Ok(Integration::Rk4),
        "ros2" => Ok(Integration::Ros2 {
            refresh_every: jacobian_every as usize,
        }),
        _ => Err(value_err(
            "integrator",
            format!("unknown integrator {integrator:?}; expected 'rk4' or 'ros2'"),
        )),
    }
}

type Run = exo_core::Result<(RunSummary, TrajectoryLog)>;

/// `simulate`'s arguments, as `simulate` receives them or `simulate_batch` reads them from
/// one run's dict (missing keys take `simulate`'s defaults).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct RunArgs<'py> {
    plant: Bound<'py, PyAny>,
    controller: Bound<'py, PyAny>,
    reference: Bound<'py, PyAny>,
    duration: f64,
    #[pyo3(default = 1e-3)]
    dt: f64,
    #[pyo3(default)]
    control_period: Option<f64>,
    #[pyo3(default)]
    x0: Option<Bound<'py, PyAny>>,
    #[pyo3(default)]
    u_limit: Option<Bound<'py, PyAny>>,
    #[pyo3(default = 1)]
    log_every: i64,
    #[pyo3(default)]
    t0: f64,
    #[pyo3(default)]
    integrator: Option<String>,
    #[pyo3(default)]
    continuous: bool,
    #[pyo3(default = 1)]
    jacobian_every: i64,
    #[pyo3(default)]
    sensor: Option<Bound<'py, PyDict>>,
    #[pyo3(default = "sampled".to_string())]
    inner_loop: String,
    #[pyo3(default)]
    checks: Option<Bound<'py, PyDict>>,
}

/// `simulate`'s keywords, in its order (a batch run's dict may hold only these).
const RUN_KEYS: &str = "plant controller reference duration dt control_period x0 u_limit \
                        log_every t0 integrator continuous jacobian_every sensor inner_loop checks";

/// Converts `simulate`'s arguments into the core run spec (which holds the defaults and the
/// run-mode rules; `RunSpec::prepare` checks them and reserves the log, on the GIL).
fn parse(args: RunArgs<'_>) -> PyResult<exo_core::papers::p001::PreparedRun> {
    let checks = checks_of(args.checks.as_ref())?;
    let plant = plant_of(&args.plant)?;
    let law = law_of(&args.controller)?;
    let reference = reference_of(&args.reference)?;
    let sensor = sensor_of(args.sensor.as_ref())?;
    let two_rate = inner_loop_of(&args.inner_loop)?;
    let integration = method_of(
        args.integrator.as_deref(),
        args.jacobian_every,
        &law,
        args.continuous,
        two_rate,
    )?;
    let spec = RunSpec {
        control_period: args.control_period,
        t0: args.t0,
        log_every: usize::try_from(args.log_every).unwrap_or(0),
        x0: args.x0.map(|v| fixed::<8>("x0", &v, false)).transpose()?,
        u_limit: args
            .u_limit
            .map(|v| fixed::<2>("u_limit", &v, true))
            .transpose()?,
        integration,
        continuous: args.continuous,
        two_rate,
        sensor,
        checks,
        ..RunSpec::new(plant, law, reference.inner, args.duration, args.dt)
    };
    spec.prepare().map_err(core_err)
}

/// The run checks from a `checks` dict (keys: saturation_share, tracking_bound, max_angle,
/// max_velocity; missing keys keep their defaults).
fn checks_of(obj: Option<&Bound<'_, PyDict>>) -> PyResult<RunChecks> {
    let mut checks = RunChecks::default();
    if let Some(d) = obj {
        let keys = [
            "saturation_share",
            "tracking_bound",
            "max_angle",
            "max_velocity",
        ];
        known_keys("checks", d, &keys)?;
        let slots = [
            &mut checks.saturation_share,
            &mut checks.tracking_bound,
            &mut checks.max_angle,
            &mut checks.max_velocity,
        ];
        for (key, slot) in keys.into_iter().zip(slots) {
            if let Some(v) = kwarg(d, key)? {
                *slot = v.extract().map_err(|_| {
                    PyTypeError::new_err(format!("checks.{key}: expected a real number"))
                })?;
            }
        }
    }
    checks.validate().map_err(core_err)?;
    Ok(checks)
}

/// Runs one closed-loop simulation; returns a :class:`SeaLegRun`.
///
/// Rows are every ``log_every`` integration steps: ``t`` (n,), ``x`` (n, 8), ``xc`` (n, NC) the
/// law's internal states (continuous and two-rate runs; empty for sampled runs), ``u`` (n, 2)
/// the applied (saturated) torque. The reference is not logged (sample it at ``t``).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, duration, dt, control_period = None, x0 = None, u_limit = None, log_every = 1, t0 = 0.0, integrator = None, continuous = false, jacobian_every = 1, sensor = None, inner_loop = "sampled", checks = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    duration: f64,
    dt: f64,
    control_period: Option<f64>,
    x0: Option<&Bound<'py, PyAny>>,
    u_limit: Option<&Bound<'py, PyAny>>,
    log_every: i64,
    t0: f64,
    integrator: Option<&str>,
    continuous: bool,
    jacobian_every: i64,
    sensor: Option<&Bound<'py, PyDict>>,
    inner_loop: &str,
    checks: Option<&Bound<'py, PyDict>>,
) -> PyResult<PySeaLegRun> {
    let spec = parse(RunArgs {
        plant: plant.clone(),
        controller: controller.clone(),
        reference: reference.clone(),
        duration,
        dt,
        control_period,
        x0: x0.cloned(),
        u_limit: u_limit.cloned(),
        log_every,
        t0,
        integrator: integrator.map(str::to_string),
        continuous,
        jacobian_every,
        sensor: sensor.cloned(),
        inner_loop: inner_loop.to_string(),
        checks: checks.cloned(),
    })?;
    let (name, states) = (spec.spec().integration.name(), spec.spec().logged_states());
    let (summary, log) =
        crate::guard::interruptible(py, move || spec.execute())?.map_err(core_err)?;
    run_result(py, summary, log, name, states)
}

/// Runs many independent simulations in parallel (rayon), each described by a dict of
/// `simulate`'s keyword arguments. Results come back in the order of `runs`, each identical to
/// the same run made alone, whatever `threads` is (each run is sequential and deterministic).
#[pyfunction]
#[pyo3(signature = (runs, threads = None))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    runs: Vec<Bound<'py, PyDict>>,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<PySeaLegRun>> {
    let threads = crate::guard::threads_arg("threads", threads)?;
    let mut specs = Vec::with_capacity(runs.len());
    for (i, d) in runs.iter().enumerate() {
        let here = format!("runs[{i}]");
        for key in d.keys() {
            let k: String = key.extract()?;
            if !RUN_KEYS.split_whitespace().any(|known| known == k) {
                return Err(value_err(&here, format!("unknown argument {k:?}")));
            }
        }
        // The fields are read in `simulate`'s argument order: the first bad one is reported.
        let spec = d
            .extract::<RunArgs<'_>>()
            .and_then(parse)
            .map_err(|e| value_err(&here, e.to_string()))?;
        specs.push(spec);
    }
    let meta: Vec<(&'static str, usize)> = specs
        .iter()
        .map(|s| (s.spec().integration.name(), s.spec().logged_states()))
        .collect();
    let outcomes = crate::guard::interruptible_in_pool(py, threads, move || {
        use rayon::prelude::*;
        specs
            .into_par_iter()
            .map(exo_core::papers::p001::PreparedRun::execute)
            .collect::<Vec<Run>>()
    })?;
    outcomes
        .into_iter()
        .zip(meta)
        .enumerate()
        .map(|(i, (run, (name, states)))| {
            let (summary, log) = run.map_err(|e| match e {
                exo_core::ExoError::Interrupted => core_err(e),
                e => value_err(&format!("runs[{i}]"), e.to_string()),
            })?;
            run_result(py, summary, log, name, states)
        })
        .collect()
}

/// One run of the SEA leg, as logged by the engine: times ``t`` (n,), plant states ``x``
/// (n, 8), the law's internal states ``xc`` (n, NC; continuous and two-rate runs, else
/// (n, 0)), the applied torque ``u`` (n, 2), how the run ended (``outcome``) and its counts.
#[pyclass(name = "SeaLegRun", module = "exoctl._core", frozen, get_all)]
pub struct PySeaLegRun {
    t: Py<PyArray1<f64>>,
    x: Py<PyArray2<f64>>,
    xc: Py<PyArray2<f64>>,
    u: Py<PyArray2<f64>>,
    outcome: RunOutcome,
    steps: usize,
    saturated_samples: usize,
    control_samples: usize,
    integrator: &'static str,
}

#[pymethods]
impl PySeaLegRun {
    fn __repr__(&self) -> String {
        format!(
            "SeaLegRun({} steps, {}, integrator={:?})",
            self.steps, self.outcome.status, self.integrator
        )
    }
}

fn run_result(
    py: Python<'_>,
    summary: RunSummary,
    log: TrajectoryLog,
    integrator: &'static str,
    nc: usize,
) -> PyResult<PySeaLegRun> {
    let TrajectoryLog { t, x, u, .. } = log;
    let width = 8 + nc;
    let (plant_x, law_x): (Vec<f64>, Vec<f64>) = if nc == 0 {
        (x, Vec::new())
    } else {
        let mut px = Vec::with_capacity(t.len() * 8);
        let mut lx = Vec::with_capacity(t.len() * nc);
        for row in x.chunks_exact(width) {
            px.extend_from_slice(&row[..8]);
            lx.extend_from_slice(&row[8..]);
        }
        (px, lx)
    };
    let rows = t.len();
    let array2 = |v: Bound<'_, PyAny>| -> PyResult<Py<PyArray2<f64>>> {
        Ok(v.cast_into::<PyArray2<f64>>()?.unbind())
    };
    Ok(PySeaLegRun {
        t: to_numpy1(py, t).unbind(),
        x: array2(to_numpy2(py, plant_x, 8)?)?,
        xc: to_numpy1(py, law_x).reshape([rows, nc])?.unbind(),
        u: array2(to_numpy2(py, u, 2)?)?,
        outcome: RunOutcome::from(&summary),
        steps: summary.steps,
        saturated_samples: summary.saturated_samples,
        control_samples: summary.control_samples,
        integrator,
    })
}

/// Where a closed-loop Jacobian is taken: the plant, the reference, the time, the plant state,
/// the law's internal states (empty: their start values), the limit, and `(period, dt)` for
/// the sampled loop's one-period map.
#[derive(Clone, Copy)]
struct At<'a> {
    plant: &'a SeaLeg,
    reference: &'a exo_core::reference::FourierReference<2>,
    t: f64,
    x: &'a SVector<f64, 8>,
    xc: &'a [f64],
    limit: &'a Vector2<f64>,
    sampling: Option<(f64, f64)>,
}

fn jacobian_with<C, const NC: usize, const NA: usize>(law: &C, at: At<'_>) -> PyResult<Vec<f64>>
where
    C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>>,
{
    let At {
        plant,
        reference,
        t,
        x,
        xc,
        limit,
        sampling,
    } = at;
    let xc = if xc.is_empty() {
        law.start_states(t, x, &law.initial_state(), &reference.sample(t))
    } else if xc.len() == NC {
        SVector::<f64, NC>::from_column_slice(xc)
    } else {
        return Err(value_err(
            "xc",
            format!("expected {NC} internal states, got {}", xc.len()),
        ));
    };
    let z = SVector::<f64, NA>::from_fn(|i, _| if i < 8 { x[i] } else { xc[i - 8] });
    let jac = match sampling {
        None => continuous_closed_loop_jacobian::<_, _, _, 8, NC, 2, NA>(
            plant, law, reference, t, &z, limit,
        ),
        Some((period, dt)) => sampled_closed_loop_jacobian::<_, _, _, 8, NC, 2, NA>(
            plant, law, reference, t, &z, period, dt, limit,
        ),
    }
    .map_err(core_err)?;
    // nalgebra is column-major; numpy wants row-major.
    Ok((0..NA)
        .flat_map(|i| (0..NA).map(move |j| (i, j)))
        .map(|(i, j)| jac[(i, j)])
        .collect())
}

/// A cascade's Jacobian restricted to the plant and the internal states that carry dynamics
/// (its own, if any, and its realisation's; see `exo_core::control::active_states`).
fn cascade_jacobian<C>(law: &C, at: At<'_>) -> PyResult<(Vec<f64>, usize)>
where
    C: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>
        + exo_core::control::CascadeLaw,
{
    let xc = at.xc;
    let (idx, n) = exo_core::control::active_states(law.own_states(), &law.realisation());
    let keep: Vec<usize> = (0..8).chain(idx[..n].iter().map(|i| 8 + i)).collect();
    let full_xc: Vec<f64> = if xc.is_empty() || xc.len() == 10 {
        xc.to_vec()
    } else if xc.len() == keep.len() - 8 {
        let mut v = vec![0.0; 10];
        for (k, i) in idx[..n].iter().enumerate() {
            v[*i] = xc[k];
        }
        v
    } else {
        return Err(value_err(
            "xc",
            format!(
                "expected {} internal states, got {}",
                keep.len() - 8,
                xc.len()
            ),
        ));
    };
    let full = jacobian_with::<_, 10, 18>(law, At { xc: &full_xc, ..at })?;
    let mut rows = Vec::with_capacity(keep.len() * keep.len());
    for i in &keep {
        for j in &keep {
            rows.push(full[i * 18 + j]);
        }
    }
    Ok((rows, keep.len()))
}

/// Jacobian of the continuous-time closed loop (plant states, then the law's internal states)
/// at time ``t`` about state ``x`` (default: the gravity-consistent state on the reference)
/// and internal states ``xc`` (default: their initial values), shape (8 + NC, 8 + NC). With
/// ``control_period``: the Jacobian of the sampled loop's one-period map instead (plant
/// integrated with RK4 steps of ``dt``).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, t = 0.0, x = None, xc = None, u_limit = None, control_period = None, dt = 1e-5))]
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_jacobian<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    t: f64,
    x: Option<&Bound<'py, PyAny>>,
    xc: Option<&Bound<'py, PyAny>>,
    u_limit: Option<&Bound<'py, PyAny>>,
    control_period: Option<f64>,
    dt: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let sampling = match control_period {
        Some(p) => Some((
            crate::convert::positive("control_period", p)?,
            crate::convert::positive("dt", dt)?,
        )),
        None => None,
    };
    let plant = plant_of(plant)?;
    let law = law_of(controller)?;
    let reference = reference_of(reference)?;
    if !t.is_finite() {
        return Err(value_err("t", "must be finite"));
    }
    let limit = limit_of(u_limit, &plant)?;
    let x = x0_of(x, &plant, &law, &reference, t)?;
    let xc = match xc {
        Some(v) => vector("xc", v)?,
        None => Vec::new(),
    };
    let at = At {
        plant: &plant,
        reference: &reference.inner,
        t,
        x: &x,
        xc: &xc,
        limit: &limit,
        sampling,
    };
    let (rows, width) = match &law {
        Law::PdGravity(l) => (jacobian_with::<_, 0, 8>(l, at)?, 8),
        Law::Pid(l) => (jacobian_with::<_, 2, 10>(l, at)?, 10),
        Law::CtSmc(l) => cascade_jacobian(l, at)?,
        Law::CtSuperTwisting(l) => cascade_jacobian(l, at)?,
        Law::Backstepping(l) => cascade_jacobian(l, at)?,
    };
    to_numpy2(py, rows, width)
}

/// A real-number argument (not a bool); the range rules are the core's.
fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a real number, got bool"
        )));
    }
    obj.extract()
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a real number")))
}

/// Paper 001's test condition, `papers::p001::Condition` (its presets, defaults and rules);
/// `exoctl.conditions.Condition` delegates to it.
#[pyclass(name = "TestCondition", module = "exoctl._core", frozen)]
pub struct PyTestCondition {
    inner: Condition,
    #[pyo3(get)]
    name: String,
    #[pyo3(get)]
    mass_scale: f64,
    #[pyo3(get)]
    link_damping: f64,
    #[pyo3(get)]
    control_period: Option<f64>,
    #[pyo3(get)]
    counts_per_rev: Option<f64>,
    #[pyo3(get)]
    angle_noise_std: f64,
    #[pyo3(get)]
    seed: u64,
    #[pyo3(get)]
    inner_loop: &'static str,
}

impl From<Condition> for PyTestCondition {
    fn from(c: Condition) -> Self {
        Self {
            name: c.name.clone(),
            mass_scale: c.mass_scale,
            link_damping: c.link_damping,
            control_period: c.control_period,
            counts_per_rev: c.counts_per_rev,
            angle_noise_std: c.angle_noise_std,
            seed: c.seed,
            inner_loop: if c.continuous_inner_loop {
                "continuous"
            } else {
                "sampled"
            },
            inner: c,
        }
    }
}

#[pymethods]
impl PyTestCondition {
    #[new]
    #[pyo3(signature = (name, mass_scale, link_damping, control_period, counts_per_rev, angle_noise_std, seed, inner_loop))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: String,
        mass_scale: &Bound<'_, PyAny>,
        link_damping: &Bound<'_, PyAny>,
        control_period: Option<&Bound<'_, PyAny>>,
        counts_per_rev: Option<&Bound<'_, PyAny>>,
        angle_noise_std: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        inner_loop: &str,
    ) -> PyResult<Self> {
        let opt = |n: &str, v: Option<&Bound<'_, PyAny>>| v.map(|v| real(n, v)).transpose();
        let seed = crate::convert::int_arg("seed", seed)?;
        let inner = Condition {
            mass_scale: real("mass_scale", mass_scale)?,
            link_damping: real("link_damping", link_damping)?,
            control_period: opt("control_period", control_period)?,
            counts_per_rev: opt("counts_per_rev", counts_per_rev)?,
            angle_noise_std: real("angle_noise_std", angle_noise_std)?,
            seed: u64::try_from(seed).map_err(|_| {
                value_err("seed", format!("must lie in [0, 2**64 - 1], got {seed}"))
            })?,
            continuous_inner_loop: inner_loop_of(inner_loop)?,
            ..Condition::new(name)
        };
        inner.validate().map_err(core_err)?;
        Ok(inner.into())
    }

    /// A preset by name (``PRESETS``).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let inner = Condition::preset(name).map_err(|_| {
            let known = conditions::PRESETS.join(", ");
            value_err(
                "condition",
                format!("unknown condition {name:?}; known: {known}"),
            )
        })?;
        Ok(inner.into())
    }

    /// The presets' names.
    #[classattr]
    #[pyo3(name = "PRESETS")]
    fn presets() -> Vec<&'static str> {
        conditions::PRESETS.to_vec()
    }

    /// The plant under this condition, built from ``base``.
    fn plant(&self, base: PySeaLeg) -> PyResult<PySeaLeg> {
        let params = self.inner.plant(base.inner.params());
        Ok(PySeaLeg {
            inner: SeaLeg::new(params).map_err(core_err)?,
        })
    }

    /// The encoder settings ``simulate`` takes, or ``None`` for perfect measurement.
    fn sensor<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.inner
            .sensor()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("counts_per_rev", s.counts_per_rev)?;
                d.set_item("angle_noise_std", s.angle_noise_std)?;
                d.set_item("seed", s.seed)?;
                Ok(d)
            })
            .transpose()
    }
}
