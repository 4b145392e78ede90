//! `exoctl._core.simulate`: the closed-loop engine, the GIL released while it runs.

use exo_core::prelude::*;
use exo_core::sim::{continuous_closed_loop_jacobian, RunSummary};
use nalgebra::Vector2;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controllers::PyPdGravity;
use crate::convert::{core_err, fixed, to_numpy1, to_numpy2, value_err};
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

/// The controllers the engine can run, one variant per concrete type (a pyclass cannot be
/// generic, so dispatch happens once per run, outside the loop).
enum AnyController {
    PdGravity(PdGravity),
}

fn controller_of(obj: &Bound<'_, PyAny>) -> PyResult<AnyController> {
    if let Ok(c) = obj.extract::<PyPdGravity>() {
        return Ok(AnyController::PdGravity(c.inner));
    }
    Err(PyTypeError::new_err(
        "controller: expected a controller from exoctl.controllers",
    ))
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

fn x0_of(
    obj: Option<&Bound<'_, PyAny>>,
    plant: &SeaLeg,
    reference: &PyGaitReference,
    t0: f64,
) -> PyResult<nalgebra::SVector<f64, 8>> {
    match obj {
        Some(v) => fixed::<8>("x0", v, false),
        None => {
            let r0 = reference.inner.sample(t0);
            Ok(plant.state_on(&r0.q, &r0.qd))
        }
    }
}

/// Runs one closed-loop simulation; returns a dict of numpy arrays and run facts.
///
/// Rows are every ``log_every`` integration steps: ``t`` (n,), ``x`` (n, 8), ``u`` (n, 2) the
/// applied (saturated) torque, ``r`` (n, 10) the reference rows q, qd, qdd, qddd, qdddd.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, duration, dt, control_period = None, x0 = None, u_limit = None, log_every = 1, t0 = 0.0))]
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
) -> PyResult<Bound<'py, PyDict>> {
    let plant = plant_of(plant)?;
    let mut controller = controller_of(controller)?;
    let reference = reference_of(reference)?;
    if log_every < 1 {
        return Err(value_err("log_every", "must be at least 1"));
    }
    let config = SimConfig {
        t0,
        duration,
        dt,
        control_period: control_period.unwrap_or(dt),
        log_every: log_every as usize,
    };
    let counts = config.counts().map_err(core_err)?;
    let limit = limit_of(u_limit, &plant)?;
    let x0 = x0_of(x0, &plant, &reference, t0)?;
    let reference = reference.inner;
    let run = move || -> exo_core::Result<(RunSummary, TrajectoryLog)> {
        let mut log = TrajectoryLog::new(counts.rows, 8, 2, 10);
        let summary = match &mut controller {
            AnyController::PdGravity(c) => simulate_core(
                &plant,
                c,
                &reference,
                &mut IdentitySensor,
                &mut Rk4,
                &x0,
                &limit,
                &config,
                &mut log,
            )?,
        };
        Ok((summary, log))
    };
    let (summary, log) = py.detach(run).map_err(core_err)?;
    result_dict(py, summary, log, "rk4")
}

use exo_core::sim::simulate as simulate_core;

fn result_dict<'py>(
    py: Python<'py>,
    summary: RunSummary,
    log: TrajectoryLog,
    integrator: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let TrajectoryLog { t, x, u, r, .. } = log;
    let out = PyDict::new(py);
    out.set_item("t", to_numpy1(py, t))?;
    out.set_item("x", to_numpy2(py, x, 8)?)?;
    out.set_item("u", to_numpy2(py, u, 2)?)?;
    out.set_item("r", to_numpy2(py, r, 10)?)?;
    let (status, diverged_at) = match summary.status {
        RunStatus::Completed => ("completed", None),
        RunStatus::Diverged { t } => ("diverged", Some(t)),
    };
    out.set_item("status", status)?;
    out.set_item("diverged_at", diverged_at)?;
    out.set_item("steps", summary.steps)?;
    out.set_item("saturated_samples", summary.saturated_samples)?;
    out.set_item("control_samples", summary.control_samples)?;
    out.set_item("integrator", integrator)?;
    Ok(out)
}

/// Jacobian of the continuous-time closed loop at time ``t`` about state ``x`` (default: the
/// gravity-consistent state on the reference), shape (8, 8).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, t = 0.0, x = None, u_limit = None))]
pub fn closed_loop_jacobian<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    t: f64,
    x: Option<&Bound<'py, PyAny>>,
    u_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let plant = plant_of(plant)?;
    let controller = controller_of(controller)?;
    let reference = reference_of(reference)?;
    if !t.is_finite() {
        return Err(value_err("t", "must be finite"));
    }
    let limit = limit_of(u_limit, &plant)?;
    let x = x0_of(x, &plant, &reference, t)?;
    let r = reference.inner.sample(t);
    let jac = match &controller {
        AnyController::PdGravity(c) => {
            continuous_closed_loop_jacobian(&plant, c, t, &x, &r, &limit)
        }
    };
    // nalgebra is column-major; numpy wants row-major.
    let rows: Vec<f64> = (0..8)
        .flat_map(|i| (0..8).map(move |j| (i, j)))
        .map(|(i, j)| jac[(i, j)])
        .collect();
    to_numpy2(py, rows, 8)
}
