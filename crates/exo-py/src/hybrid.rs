//! Paper 000: `exoctl.HybridSitToStand` (the hybrid FES + motor plant), `MpcAllocator` (the
//! allocation QP / gradient method) and `simulate_sit_to_stand` (one trial).

use exo_core::allocation::{
    AllocationInput, AllocationSolver, AllocationStatus, Allocator, AllocatorConfig, Formulation,
};
use exo_core::control::{EbSign, HybridGains, NnIlc, NnIlcParams};
use exo_core::model::hybrid::posture;
use exo_core::model::{JointDynamics, Plant, SitToStandExo};
use exo_core::sim::sit_to_stand::{rest, run_ilc_trial, run_trial, TrialSpec};
use nalgebra::{SVector, Vector2};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::convert::{
    core_err, fixed, matrix, positive, scalar, svector_to_numpy, to_numpy1, to_numpy2, value_err,
    vector,
};

const PLANT_NAMES: &str = "masses, inertias, lengths, coms, gravity, t_activation, t_fatigue, \
                           t_recovery, mu_min, peak_torque, optimal_angle, angle_width, \
                           max_speed, direction, passive_damping, motor_limit, \
                           disturbance_amplitude, disturbance_frequency";

/// Four per-muscle values (a scalar is broadcast), order: knee extensor, knee flexor, hip
/// extensor, hip flexor.
fn per_muscle(name: &str, v: &Bound<'_, PyAny>) -> PyResult<[f64; 4]> {
    let s = fixed::<4>(name, v, true)?;
    Ok([s[0], s[1], s[2], s[3]])
}

fn apply_plant_overrides(
    plant: &mut SitToStandExo,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let Some(overrides) = overrides else {
        return Ok(());
    };
    for (key, value) in overrides.iter() {
        let name: String = key.extract()?;
        let links = &mut plant.dynamics.links;
        match name.as_str() {
            "masses" | "inertias" | "lengths" | "coms" => {
                let v = fixed::<2>(&name, &value, false)?;
                for i in 0..2 {
                    let slot = match name.as_str() {
                        "masses" => &mut links[i].mass,
                        "inertias" => &mut links[i].inertia,
                        "lengths" => &mut links[i].length,
                        _ => &mut links[i].com,
                    };
                    *slot = v[i];
                }
            }
            "gravity" => plant.dynamics.gravity = scalar("gravity", &value)?,
            "passive_damping" => {
                let v = fixed::<2>(&name, &value, true)?;
                for i in 0..2 {
                    plant.passive[i].damping = v[i];
                }
            }
            "motor_limit" => plant.motor_limit = fixed::<2>(&name, &value, true)?,
            "disturbance_amplitude" => {
                plant.disturbance_amplitude = fixed::<2>(&name, &value, true)?
            }
            "disturbance_frequency" => {
                plant.disturbance_frequency = fixed::<2>(&name, &value, true)?
            }
            "t_activation" | "t_fatigue" | "t_recovery" | "mu_min" | "peak_torque"
            | "optimal_angle" | "angle_width" | "max_speed" | "direction" => {
                let v = per_muscle(&name, &value)?;
                for (m, value) in v.iter().enumerate() {
                    let muscle = &mut plant.muscles[m / 2][m % 2];
                    let slot = match name.as_str() {
                        "t_activation" => &mut muscle.t_activation,
                        "t_fatigue" => &mut muscle.t_fatigue,
                        "t_recovery" => &mut muscle.t_recovery,
                        "mu_min" => &mut muscle.mu_min,
                        "peak_torque" => &mut muscle.peak_torque,
                        "optimal_angle" => &mut muscle.optimal_angle,
                        "angle_width" => &mut muscle.angle_width,
                        "direction" => &mut muscle.direction,
                        _ => &mut muscle.max_speed,
                    };
                    *slot = *value;
                }
            }
            _ => {
                return Err(value_err(
                    &name,
                    format!("unknown HybridSitToStand parameter; known: {PLANT_NAMES}"),
                ))
            }
        }
    }
    plant
        .dynamics
        .validate("HybridSitToStand")
        .map_err(core_err)?;
    plant.validate().map_err(core_err)
}

/// Paper 000's hybrid exoskeleton in its 2-DOF sit-to-stand instance (eq. (1)-(4)).
///
/// Joints ``[knee, hip]`` (rad; knee -pi/2 and hip pi/2 sitting, both 0 standing). State
/// ``[theta (2), theta' (2), a (4), mu (4)]``, muscles in the order knee extensor, knee flexor,
/// hip extensor, hip flexor. Input ``[u_F (4) in [0, 1], u_M (2) in N m]``. Keyword overrides:
/// masses, inertias, lengths, coms (pairs: thigh, trunk), gravity, motor_limit,
/// passive_damping (scalar or pair), and per muscle (scalar or four values) t_activation,
/// t_fatigue, t_recovery, mu_min, peak_torque, optimal_angle, angle_width, max_speed.
#[pyclass(
    name = "HybridSitToStand",
    module = "exoctl._core",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyHybridSitToStand {
    pub inner: SitToStandExo,
}

#[pymethods]
impl PyHybridSitToStand {
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = SitToStandExo::sit_to_stand();
        apply_plant_overrides(&mut inner, overrides)?;
        Ok(Self { inner })
    }

    /// A copy with further overrides.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut inner = self.inner;
        apply_plant_overrides(&mut inner, overrides)?;
        Ok(Self { inner })
    }

    /// Every parameter, as a dict of the override names.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let p = &self.inner;
        let l = &p.dynamics.links;
        d.set_item("masses", [l[0].mass, l[1].mass])?;
        d.set_item("inertias", [l[0].inertia, l[1].inertia])?;
        d.set_item("lengths", [l[0].length, l[1].length])?;
        d.set_item("coms", [l[0].com, l[1].com])?;
        d.set_item("gravity", p.dynamics.gravity)?;
        d.set_item("motor_limit", [p.motor_limit[0], p.motor_limit[1]])?;
        d.set_item(
            "passive_damping",
            [p.passive[0].damping, p.passive[1].damping],
        )?;
        let muscle = |f: fn(&exo_core::model::MuscleParams) -> f64| -> [f64; 4] {
            core::array::from_fn(|m| f(p.muscle(m)))
        };
        d.set_item("t_activation", muscle(|m| m.t_activation))?;
        d.set_item("t_fatigue", muscle(|m| m.t_fatigue))?;
        d.set_item("t_recovery", muscle(|m| m.t_recovery))?;
        d.set_item("mu_min", muscle(|m| m.mu_min))?;
        d.set_item("peak_torque", muscle(|m| m.peak_torque))?;
        d.set_item("optimal_angle", muscle(|m| m.optimal_angle))?;
        d.set_item("angle_width", muscle(|m| m.angle_width))?;
        d.set_item("max_speed", muscle(|m| m.max_speed))?;
        d.set_item("direction", muscle(|m| m.direction))?;
        d.set_item(
            "disturbance_amplitude",
            [p.disturbance_amplitude[0], p.disturbance_amplitude[1]],
        )?;
        d.set_item(
            "disturbance_frequency",
            [p.disturbance_frequency[0], p.disturbance_frequency[1]],
        )?;
        Ok(d)
    }

    /// Sitting posture ``[knee, hip]``: thigh horizontal, trunk upright.
    #[staticmethod]
    fn sitting<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &posture::sitting())
    }

    /// Seat-off posture: thigh horizontal, trunk leaned 40 deg forward (where trials start).
    #[staticmethod]
    fn seat_off<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &posture::seat_off())
    }

    /// Standing posture (all zero).
    #[staticmethod]
    fn standing<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &posture::standing())
    }

    /// A state from joint angles and velocities, every muscle at `activation` and `fatigue`.
    #[pyo3(signature = (theta, theta_dot = None, activation = 0.0, fatigue = 1.0))]
    fn state<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        theta_dot: Option<&Bound<'py, PyAny>>,
        activation: f64,
        fatigue: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = fixed::<2>("theta", theta, false)?;
        let qd = match theta_dot {
            Some(v) => fixed::<2>("theta_dot", v, false)?,
            None => Vector2::zeros(),
        };
        for (name, v) in [("activation", activation), ("fatigue", fatigue)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(value_err(name, "must lie in [0, 1]"));
            }
        }
        let x: SVector<f64, 12> = self.inner.state(&q, &qd, activation, fatigue);
        Ok(svector_to_numpy(py, &x))
    }

    /// The state derivative at `(x, u)`.
    #[pyo3(signature = (x, u, t = 0.0))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = fixed::<12>("x", x, false)?;
        let u = fixed::<6>("u", u, false)?;
        // One rule for every plant's derivative: `t` must be finite (SeaLeg, SerialArm).
        if !t.is_finite() {
            return Err(value_err("t", "must be finite"));
        }
        let dx = <SitToStandExo as Plant<12, 6>>::derivative(&self.inner, t, &x, &u);
        Ok(svector_to_numpy(py, &dx))
    }

    /// Net FES torque per joint for states `x` of shape `(12,)` or `(n, 12)`.
    fn fes_torque<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(single) = fixed::<12>("x", x, false) {
            return Ok(svector_to_numpy(py, &self.inner.fes_torque(&single)).into_any());
        }
        let (rows, data) = matrix("x", x, 12)?;
        let mut out = Vec::with_capacity(2 * rows);
        for r in 0..rows {
            let s = SVector::<f64, 12>::from_column_slice(&data[12 * r..12 * (r + 1)]);
            out.extend_from_slice(self.inner.fes_torque(&s).as_slice());
        }
        to_numpy2(py, out, 2)
    }

    /// The inertia matrix `J(theta)`.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = fixed::<2>("theta", theta, false)?;
        let m = self.inner.dynamics.mass_matrix(&q);
        Ok(PyArray2::from_vec2(
            py,
            &[vec![m[(0, 0)], m[(0, 1)]], vec![m[(1, 0)], m[(1, 1)]]],
        )?)
    }

    /// The gravity torques `G(theta)`.
    fn gravity_torque<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = fixed::<2>("theta", theta, false)?;
        Ok(svector_to_numpy(py, &self.inner.dynamics.gravity(&q)))
    }

    /// Inverse dynamics `J theta'' + C theta' + G - tau_p`: the actuation that produces the
    /// motion `(theta, theta', theta'')` (rows of shape `(n, 2)` or single vectors).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        theta_dot: &Bound<'py, PyAny>,
        theta_ddot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (rows, q, single) = as_rows("theta", theta)?;
        let (r2, qd, _) = as_rows("theta_dot", theta_dot)?;
        let (r3, qdd, _) = as_rows("theta_ddot", theta_ddot)?;
        if r2 != rows || r3 != rows {
            return Err(value_err(
                "theta_dot",
                "theta, theta_dot and theta_ddot must have the same shape",
            ));
        }
        let mut out = Vec::with_capacity(2 * rows);
        for r in 0..rows {
            let s = exo_core::reference::ManifoldSample {
                q: Vector2::new(q[2 * r], q[2 * r + 1]),
                qd: Vector2::new(qd[2 * r], qd[2 * r + 1]),
                qdd: Vector2::new(qdd[2 * r], qdd[2 * r + 1]),
            };
            out.extend_from_slice(
                exo_core::control::hybrid::feedforward(&self.inner, &s).as_slice(),
            );
        }
        if single {
            return Ok(to_numpy1(py, out).into_any());
        }
        to_numpy2(py, out, 2)
    }

    /// Muscle states `(activation, fatigue)` (four each) after resting `duration` s without
    /// stimulation: the seated rest between trials.
    fn rest<'py>(
        &self,
        py: Python<'py>,
        activation: &Bound<'py, PyAny>,
        fatigue: &Bound<'py, PyAny>,
        duration: f64,
    ) -> PyResult<ArrayPair<'py>> {
        let a = per_muscle_strict("activation", activation)?;
        let mu = per_muscle_strict("fatigue", fatigue)?;
        let (a, mu) = rest(&self.inner, a, mu, duration).map_err(core_err)?;
        Ok((PyArray1::from_slice(py, &a), PyArray1::from_slice(py, &mu)))
    }

    fn __repr__(&self) -> String {
        "HybridSitToStand(...)".to_string()
    }
}

type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn per_muscle_strict(name: &str, v: &Bound<'_, PyAny>) -> PyResult<[f64; 4]> {
    let s = per_muscle(name, v)?;
    if s.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return Err(value_err(name, "must lie in [0, 1]"));
    }
    Ok(s)
}

/// `(rows, data, was_1d)` of a `(2,)` or `(n, 2)` array.
fn as_rows(name: &str, v: &Bound<'_, PyAny>) -> PyResult<(usize, Vec<f64>, bool)> {
    if let Ok(single) = fixed::<2>(name, v, false) {
        return Ok((1, vec![single[0], single[1]], true));
    }
    let (rows, data) = matrix(name, v, 2)?;
    Ok((rows, data, false))
}

const ALLOCATION_NAMES: &str = "horizon, step, solver, formulation, w, u_offset, \
                                stimulation_penalty, rate_penalty, slack, slack_linear, \
                                torque_scale, stimulation_bounds, qp_tolerance, \
                                qp_max_iterations, max_iterations, tolerance";

/// An allocator configuration for `joint` of `plant` from keyword settings.
pub fn allocator_config(
    plant: &SitToStandExo,
    joint: usize,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<AllocatorConfig> {
    let mut c = AllocatorConfig::new(plant.muscles[joint], plant.motor_limit[joint]);
    let Some(d) = settings else {
        return Ok(c);
    };
    let mut solver = "clarabel".to_string();
    let mut formulation = "sqp".to_string();
    let (mut max_iterations, mut tolerance) = (None, None);
    for (key, value) in d.iter() {
        let name: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        match name.as_str() {
            "horizon" => {
                let h: i64 = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("horizon: expected an integer"))?;
                if h <= 0 {
                    return Err(value_err("horizon", "must be a positive integer"));
                }
                c.horizon = h as usize;
            }
            "step" => c.step = positive("step", scalar("step", &value)?)?,
            "solver" => {
                solver = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("solver: expected a string"))?
            }
            "formulation" => {
                formulation = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("formulation: expected a string"))?
            }
            "w" => c.weights.w = scalar("w", &value)?,
            "u_offset" => c.weights.u_offset = scalar("u_offset", &value)?,
            "stimulation_penalty" => c.weights.stimulation = scalar("stimulation_penalty", &value)?,
            "rate_penalty" => c.weights.stimulation_rate = scalar("rate_penalty", &value)?,
            "slack" => c.weights.slack = scalar("slack", &value)?,
            "slack_linear" => c.weights.slack_linear = scalar("slack_linear", &value)?,
            "torque_scale" => {
                c.torque_scale = positive("torque_scale", scalar("torque_scale", &value)?)?
            }
            "stimulation_bounds" => {
                let v = fixed::<2>("stimulation_bounds", &value, false)?;
                c.stimulation_bounds = (v[0], v[1]);
            }
            "qp_max_iterations" => {
                let n: i64 = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("qp_max_iterations: expected an integer"))?;
                if n <= 0 || n > i64::from(u32::MAX) {
                    return Err(value_err("qp_max_iterations", "must be a positive integer"));
                }
                c.qp_max_iterations = n as u32;
            }
            "qp_tolerance" => {
                c.qp_tolerance = positive("qp_tolerance", scalar("qp_tolerance", &value)?)?
            }
            "max_iterations" => {
                let n: i64 = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("max_iterations: expected an integer"))?;
                if n <= 0 {
                    return Err(value_err("max_iterations", "must be a positive integer"));
                }
                max_iterations = Some(n as u32);
            }
            "tolerance" => tolerance = Some(positive("tolerance", scalar("tolerance", &value)?)?),
            _ => {
                return Err(value_err(
                    &name,
                    format!("unknown allocation setting; known: {ALLOCATION_NAMES}"),
                ))
            }
        }
    }
    c.solver = match (solver.as_str(), formulation.as_str()) {
        ("clarabel", "sqp") => AllocationSolver::Clarabel(Formulation::Sqp {
            max_iterations: max_iterations.unwrap_or(5),
            tolerance: tolerance.unwrap_or(1e-4),
        }),
        ("clarabel", "frozen") => AllocationSolver::Clarabel(Formulation::FrozenFatigue),
        ("clarabel", other) => {
            return Err(value_err(
                "formulation",
                format!("unknown formulation {other:?}; known: 'sqp', 'frozen'"),
            ))
        }
        ("gradient", _) => AllocationSolver::Gradient {
            max_iterations: max_iterations.unwrap_or(200),
            tolerance: tolerance.unwrap_or(1e-10),
        },
        (other, _) => {
            return Err(value_err(
                "solver",
                format!("unknown solver {other:?}; known: 'clarabel', 'gradient'"),
            ))
        }
    };
    c.validate().map_err(core_err)?;
    Ok(c)
}

fn joint_index(joint: &str) -> PyResult<usize> {
    match joint {
        "knee" => Ok(0),
        "hip" => Ok(1),
        other => Err(value_err(
            "joint",
            format!("unknown joint {other:?}; known: 'knee', 'hip'"),
        )),
    }
}

fn status_name(s: AllocationStatus) -> &'static str {
    match s {
        AllocationStatus::Solved => "solved",
        AllocationStatus::AlmostSolved => "almost_solved",
        AllocationStatus::Fallback => "fallback",
    }
}

/// Paper 000's MPC allocation of one joint's torque between FES and motor (eq. (27), (49),
/// Table 1). See `exoctl.allocation.MpcAllocator` for the documented Python front.
#[pyclass(name = "MpcAllocator", module = "exoctl._core", unsendable)]
pub struct PyMpcAllocator {
    inner: Allocator,
}

struct Inputs {
    demand: Vec<f64>,
    gains: [Vec<f64>; 2],
    activation: [f64; 2],
    fatigue: [f64; 2],
    previous: [f64; 2],
}

impl Inputs {
    fn parse(
        horizon: usize,
        demand: &Bound<'_, PyAny>,
        gains: &Bound<'_, PyAny>,
        activation: &Bound<'_, PyAny>,
        fatigue: &Bound<'_, PyAny>,
        previous: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let demand = vector("demand", demand)?;
        if demand.len() != horizon {
            return Err(value_err(
                "demand",
                format!("expected shape ({horizon},), got ({},)", demand.len()),
            ));
        }
        let (rows, g) = matrix("gains", gains, horizon)?;
        if rows != 2 {
            return Err(value_err(
                "gains",
                format!("expected shape (2, {horizon}), got ({rows}, {horizon})"),
            ));
        }
        let pair = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<[f64; 2]> {
            let s = fixed::<2>(name, v, true)?;
            Ok([s[0], s[1]])
        };
        Ok(Self {
            demand,
            gains: [g[..horizon].to_vec(), g[horizon..].to_vec()],
            activation: pair("activation", activation)?,
            fatigue: pair("fatigue", fatigue)?,
            previous: pair("previous", previous)?,
        })
    }
    fn input(&self) -> AllocationInput<'_> {
        AllocationInput {
            demand: &self.demand,
            gains: [&self.gains[0], &self.gains[1]],
            activation: self.activation,
            fatigue: self.fatigue,
            previous: self.previous,
        }
    }
}

#[pymethods]
impl PyMpcAllocator {
    #[new]
    #[pyo3(signature = (plant = None, joint = "knee", **settings))]
    fn new(
        plant: Option<PyRef<'_, PyHybridSitToStand>>,
        joint: &str,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let plant = plant
            .map(|p| p.inner)
            .unwrap_or_else(SitToStandExo::sit_to_stand);
        let config = allocator_config(&plant, joint_index(joint)?, settings)?;
        Ok(Self {
            inner: Allocator::new(config).map_err(core_err)?,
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

    /// One allocation; returns a dict (see `exoctl.allocation.MpcAllocator.step`).
    #[pyo3(signature = (demand, gains, activation, fatigue, previous = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        demand: &Bound<'py, PyAny>,
        gains: &Bound<'py, PyAny>,
        activation: &Bound<'py, PyAny>,
        fatigue: &Bound<'py, PyAny>,
        previous: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let zero = 0.0_f64.into_pyobject(py)?.into_any();
        let inputs = Inputs::parse(
            self.inner.config().horizon,
            demand,
            gains,
            activation,
            fatigue,
            previous.unwrap_or(&zero),
        )?;
        let a = self.inner.step(&inputs.input()).map_err(core_err)?;
        let d = PyDict::new(py);
        d.set_item("stimulation", PyArray1::from_slice(py, &a.stimulation))?;
        d.set_item("fes_torque", a.fes_torque)?;
        d.set_item("motor_torque", a.motor_torque)?;
        d.set_item("share", a.share)?;
        d.set_item("cost", a.cost)?;
        d.set_item("status", status_name(a.status))?;
        d.set_item("iterations", a.iterations)?;
        d.set_item("inner_iterations", a.inner_iterations)?;
        Ok(d)
    }

    /// The exact cost `J` of a plan `u` of shape `(2, horizon)`.
    #[pyo3(signature = (u, demand, gains, activation, fatigue, previous = None))]
    #[allow(clippy::too_many_arguments)]
    fn cost<'py>(
        &mut self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
        demand: &Bound<'py, PyAny>,
        gains: &Bound<'py, PyAny>,
        activation: &Bound<'py, PyAny>,
        fatigue: &Bound<'py, PyAny>,
        previous: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<f64> {
        let h = self.inner.config().horizon;
        let zero = 0.0_f64.into_pyobject(py)?.into_any();
        let inputs = Inputs::parse(
            h,
            demand,
            gains,
            activation,
            fatigue,
            previous.unwrap_or(&zero),
        )?;
        let (rows, plan) = matrix("u", u, h)?;
        if rows != 2 {
            return Err(value_err("u", format!("expected shape (2, {h})")));
        }
        self.inner.cost(&plan, &inputs.input()).map_err(core_err)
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

    /// The last QP (Clarabel only): dense `P` (full, symmetric), `q`, dense `A`, `b`, the
    /// number of equality rows and the solution `x`; `None` for the gradient method.
    fn qp_data<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(data) = self.inner.qp_data() else {
            return Ok(None);
        };
        let dense = |m: &clarabel_csc::Csc<'_>, symmetric: bool| -> PyResult<Vec<f64>> {
            let len = m.rows.saturating_mul(m.cols);
            let mut out = exo_core::limits::try_vec(
                "horizon",
                len,
                0.0,
                "the dense copy grows with the square of the horizon: use a shorter horizon, \
                 or raise exoctl.set_limits(max_bytes=...)",
            )
            .map_err(core_err)?;
            for c in 0..m.cols {
                for idx in m.colptr[c]..m.colptr[c + 1] {
                    let r = m.rowval[idx];
                    out[r * m.cols + c] = m.nzval[idx];
                    if symmetric && r != c {
                        out[c * m.cols + r] = m.nzval[idx];
                    }
                }
            }
            Ok(out)
        };
        let p = clarabel_csc::Csc::of(data.p);
        let a = clarabel_csc::Csc::of(data.a);
        let d = PyDict::new(py);
        d.set_item("P", to_numpy2(py, dense(&p, true)?, p.cols)?)?;
        d.set_item("q", PyArray1::from_slice(py, data.q))?;
        d.set_item("A", to_numpy2(py, dense(&a, false)?, a.cols)?)?;
        d.set_item("b", PyArray1::from_slice(py, data.b))?;
        d.set_item("equalities", data.equalities)?;
        d.set_item("x", PyArray1::from_slice(py, data.x))?;
        Ok(Some(d))
    }
}

/// Read-only view of a Clarabel CSC matrix (the crate's fields, named for the dense copy).
mod clarabel_csc {
    pub struct Csc<'a> {
        pub rows: usize,
        pub cols: usize,
        pub colptr: &'a [usize],
        pub rowval: &'a [usize],
        pub nzval: &'a [f64],
    }
    impl<'a> Csc<'a> {
        pub fn of(m: &'a exo_core::allocation::qp::CscMatrix) -> Self {
            Self {
                rows: m.m,
                cols: m.n,
                colptr: &m.colptr,
                rowval: &m.rowval,
                nzval: &m.nzval,
            }
        }
    }
}

/// Hip coefficients, timing and settle time of a trial spec from Python arguments.
fn motion_into(
    spec: &mut TrialSpec,
    hip: Option<&Bound<'_, PyAny>>,
    timing: Option<&Bound<'_, PyAny>>,
    settle: f64,
) -> PyResult<()> {
    if let Some(h) = hip {
        let v = fixed::<6>("hip", h, false)?;
        spec.hip = [v[0], v[1], v[2], v[3], v[4], v[5]];
    }
    if let Some(t) = timing {
        let v = fixed::<4>("timing", t, false)?;
        spec.timing = [v[0], v[1], v[2], v[3]];
        for (i, name) in ["start", "rise", "stand", "descend"].iter().enumerate() {
            let duration = i == 1 || i == 3;
            let ok = if duration { v[i] > 0.0 } else { v[i] >= 0.0 };
            if !ok {
                let need = if duration { "positive" } else { "non-negative" };
                return Err(value_err("timing", format!("{name} must be {need}")));
            }
        }
    }
    if !(settle.is_finite() && settle >= 0.0) {
        return Err(value_err("settle", "must not be negative"));
    }
    spec.settle = settle;
    Ok(())
}

/// The trial's state and timing dict (shared by both trial runners).
fn trial_dict<'py>(
    py: Python<'py>,
    run: exo_core::sim::sit_to_stand::TrialRun,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let log = run.log;
    let mut summary = run.summary;
    // Joint angles and velocities (the muscle states are bounded by construction). The
    // stimulation sitting at 1 is the allocation's design, not a fault: no saturation check.
    let checks = exo_core::sim::RunChecks {
        saturation_share: 1.0,
        ..exo_core::sim::RunChecks::default()
    };
    summary.check_log(&log, &[0, 1], &[2, 3], &[], &checks);
    summary.check_tracking(
        &log,
        |i| {
            (0..2)
                .map(|j| (log.r[i * 6 + j] - log.x[i * 12 + j]).abs())
                .fold(0.0, f64::max)
        },
        &checks,
    );
    crate::convert::set_status(&d, &summary)?;
    d.set_item("t", to_numpy1(py, log.t))?;
    d.set_item("x", to_numpy2(py, log.x, 12)?)?;
    d.set_item("u", to_numpy2(py, log.u, 6)?)?;
    d.set_item("r", to_numpy2(py, log.r, 6)?)?;
    d.set_item("saturated_samples", run.summary.saturated_samples)?;
    d.set_item("control_samples", run.summary.control_samples)?;
    d.set_item("counters", run.counters.to_vec())?;
    d.set_item("rejected", run.rejected)?;
    Ok(d)
}

/// One sit-to-stand trial (rise, stand, sit) of the hybrid exoskeleton under the
/// computed-torque baseline with the MPC allocation. Returns a dict of arrays; see
/// `exoctl.hybrid.simulate_sit_to_stand` for the documented front.
#[pyfunction]
#[pyo3(signature = (plant = None, nominal = None, hip = None, timing = None, settle = 0.5,
                    omega = 10.0, allocation = None, motor_only = false, allocate = None,
                    activation = None, fatigue = None, dt = 1e-3, control_period = None,
                    log_every = 1))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_sit_to_stand<'py>(
    py: Python<'py>,
    plant: Option<PyRef<'py, PyHybridSitToStand>>,
    nominal: Option<PyRef<'py, PyHybridSitToStand>>,
    hip: Option<&Bound<'py, PyAny>>,
    timing: Option<&Bound<'py, PyAny>>,
    settle: f64,
    omega: f64,
    allocation: Option<&Bound<'py, PyDict>>,
    motor_only: bool,
    allocate: Option<(bool, bool)>,
    activation: Option<&Bound<'py, PyAny>>,
    fatigue: Option<&Bound<'py, PyAny>>,
    dt: f64,
    control_period: Option<f64>,
    log_every: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let plant = plant
        .map(|p| p.inner)
        .unwrap_or_else(SitToStandExo::sit_to_stand);
    let nominal = nominal.map(|p| p.inner).unwrap_or(plant);
    let mut spec = TrialSpec::new(plant);
    spec.nominal = nominal;
    if let Some(h) = hip {
        let v = fixed::<6>("hip", h, false)?;
        spec.hip = [v[0], v[1], v[2], v[3], v[4], v[5]];
    }
    if let Some(t) = timing {
        let v = fixed::<4>("timing", t, false)?;
        spec.timing = [v[0], v[1], v[2], v[3]];
        for (i, name) in ["start", "rise", "stand", "descend"].iter().enumerate() {
            let ok = if i == 1 || i == 3 {
                v[i] > 0.0
            } else {
                v[i] >= 0.0
            };
            if !ok {
                return Err(value_err(
                    "timing",
                    format!(
                        "{name} must be {}",
                        if i == 1 || i == 3 {
                            "positive"
                        } else {
                            "non-negative"
                        }
                    ),
                ));
            }
        }
    }
    spec.settle = settle;
    if !(settle.is_finite() && settle >= 0.0) {
        return Err(value_err("settle", "must not be negative"));
    }
    let omega = positive("omega", omega)?;
    spec.gains = HybridGains::critically_damped(omega);
    spec.allocation = if motor_only {
        None
    } else {
        Some(allocator_config(&nominal, 0, allocation)?)
    };
    if let Some(a) = allocate {
        spec.allocate = [a.0, a.1];
    }
    if let Some(a) = activation {
        spec.activation = per_muscle_strict("activation", a)?;
    }
    if let Some(f) = fatigue {
        spec.fatigue = per_muscle_strict("fatigue", f)?;
    }
    spec.dt = positive("dt", dt)?;
    spec.control_period = positive("control_period", control_period.unwrap_or(dt))?;
    if log_every <= 0 {
        return Err(value_err("log_every", "must be a positive integer"));
    }
    spec.log_every = log_every as usize;
    let mut run = crate::guard::interruptible(py, move || run_trial(&spec))?.map_err(core_err)?;
    let records = core::mem::take(&mut run.allocations);
    let d = trial_dict(py, run)?;
    let n = records.len();
    let mut cols: [Vec<f64>; 11] = core::array::from_fn(|_| Vec::with_capacity(n));
    let mut status_codes = Vec::with_capacity(n);
    for rec in &records {
        let a = &rec.allocation;
        let row = [
            rec.t,
            rec.joint as f64,
            a.stimulation[0],
            a.stimulation[1],
            a.fes_torque,
            a.motor_torque,
            a.share,
            a.cost,
            a.iterations as f64,
            a.inner_iterations as f64,
            rec.micros,
        ];
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
        status_codes.push(status_name(a.status));
    }
    let alloc = PyDict::new(py);
    let names = [
        "t",
        "joint",
        "extensor",
        "flexor",
        "fes_torque",
        "motor_torque",
        "share",
        "cost",
        "iterations",
        "inner_iterations",
        "micros",
    ];
    for (name, col) in names.iter().zip(cols) {
        alloc.set_item(*name, to_numpy1(py, col))?;
    }
    alloc.set_item("status", status_codes)?;
    d.set_item("allocations", alloc)?;
    Ok(d)
}

const NN_ILC_NAMES: &str = "lambda1, lambda2, alpha3, switching, boundary_layer, beta2, gamma, \
                            b_q, xi, kappa1, kappa2, beta, hidden, omega_nodes, omega_width, \
                            seed, learning, eb_sign, fixed_share";

fn nn_ilc_params(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<NnIlcParams> {
    let mut p = NnIlcParams::default();
    let Some(d) = overrides else {
        return Ok(p);
    };
    let count = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<usize> {
        crate::convert::count_arg(name, v, 1, u64::MAX as i128)
    };
    for (key, value) in d.iter() {
        let name: String = key.extract()?;
        match name.as_str() {
            "lambda1" => p.lambda.0 = scalar("lambda1", &value)?,
            "lambda2" => p.lambda.1 = scalar("lambda2", &value)?,
            "alpha3" => p.alpha3 = scalar("alpha3", &value)?,
            "switching" => p.switching = scalar("switching", &value)?,
            "boundary_layer" => p.boundary_layer = scalar("boundary_layer", &value)?,
            "beta2" => p.beta2 = scalar("beta2", &value)?,
            "gamma" => p.gamma = scalar("gamma", &value)?,
            "b_q" => p.b_q = scalar("b_q", &value)?,
            "xi" => p.xi = scalar("xi", &value)?,
            "kappa1" => p.kappa.0 = scalar("kappa1", &value)?,
            "kappa2" => p.kappa.1 = scalar("kappa2", &value)?,
            "beta" => p.beta = scalar("beta", &value)?,
            "hidden" => p.hidden = count("hidden", &value)?,
            "omega_nodes" => p.omega_nodes = count("omega_nodes", &value)?,
            "omega_width" => p.omega_width = scalar("omega_width", &value)?,
            "seed" => {
                p.seed = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("seed: expected a non-negative integer"))?
            }
            "learning" => {
                p.learning = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("learning: expected a bool"))?
            }
            "eb_sign" => {
                let v: String = value
                    .extract()
                    .map_err(|_| PyTypeError::new_err("eb_sign: expected a string"))?;
                p.eb_sign = match v.as_str() {
                    "corrected" => EbSign::Corrected,
                    "printed" => EbSign::Printed,
                    other => {
                        return Err(value_err(
                            "eb_sign",
                            format!("unknown sign {other:?}; known: 'corrected', 'printed'"),
                        ))
                    }
                }
            }
            "fixed_share" => {
                p.fixed_share = if value.is_none() {
                    None
                } else {
                    let v = fixed::<2>("fixed_share", &value, true)?;
                    Some([v[0], v[1]])
                }
            }
            _ => {
                return Err(value_err(
                    &name,
                    format!("unknown NnIlc parameter; known: {NN_ILC_NAMES}"),
                ))
            }
        }
    }
    Ok(p)
}

/// Paper 000's NN-based iterative learning controller (eq. (9)-(28)) on the sit-to-stand
/// exoskeleton; it keeps what it learns across trials. See `exoctl.controllers.NnIlc`.
#[pyclass(name = "NnIlc", module = "exoctl._core")]
pub struct PyNnIlc {
    inner: NnIlc,
    spec: TrialSpec,
}

#[pymethods]
impl PyNnIlc {
    #[new]
    #[pyo3(signature = (nominal = None, hip = None, timing = None, settle = 0.5, dt = 1e-3,
                        control_period = None, allocation = None, **params))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        nominal: Option<PyRef<'_, PyHybridSitToStand>>,
        hip: Option<&Bound<'_, PyAny>>,
        timing: Option<&Bound<'_, PyAny>>,
        settle: f64,
        dt: f64,
        control_period: Option<f64>,
        allocation: Option<&Bound<'_, PyDict>>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let nominal = nominal
            .map(|p| p.inner)
            .unwrap_or_else(SitToStandExo::sit_to_stand);
        let mut spec = TrialSpec::new(nominal);
        motion_into(&mut spec, hip, timing, settle)?;
        spec.dt = positive("dt", dt)?;
        spec.control_period = positive("control_period", control_period.unwrap_or(dt))?;
        spec.allocation = Some(allocator_config(&nominal, 0, allocation)?);
        let inner = spec.nn_ilc(nn_ilc_params(params)?).map_err(core_err)?;
        Ok(Self { inner, spec })
    }

    /// Runs one trial on `plant` from the muscle state (four activations, four fatigues; the
    /// controller's estimate starts there too). Learns; call `reset_trial()` before the next.
    #[pyo3(signature = (plant = None, activation = None, fatigue = None, log_every = 1))]
    fn run_trial<'py>(
        &mut self,
        py: Python<'py>,
        plant: Option<PyRef<'py, PyHybridSitToStand>>,
        activation: Option<&Bound<'py, PyAny>>,
        fatigue: Option<&Bound<'py, PyAny>>,
        log_every: i64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut spec = self.spec;
        spec.plant = plant.map(|p| p.inner).unwrap_or(spec.nominal);
        if let Some(a) = activation {
            spec.activation = per_muscle_strict("activation", a)?;
        }
        if let Some(f) = fatigue {
            spec.fatigue = per_muscle_strict("fatigue", f)?;
        }
        if log_every <= 0 {
            return Err(value_err("log_every", "must be a positive integer"));
        }
        spec.log_every = log_every as usize;
        let inner = &mut self.inner;
        let run = crate::guard::interruptible(py, move || run_ilc_trial(&spec, inner))?
            .map_err(core_err)?;
        trial_dict(py, run)
    }

    /// Ends a trial: its sigma(t) and v_f2(t) become the previous trial's; weights kept.
    fn reset_trial(&mut self) {
        self.inner.reset_trial();
    }

    /// Back to the state right after construction (weights re-seeded, memory cleared).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Completed trials (calls of `reset_trial`) since construction or `reset()`.
    #[getter]
    fn trials(&self) -> u64 {
        self.inner.trials()
    }

    /// The timing ``[start, rise, stand, descend]`` and settle time of its trials.
    #[getter]
    fn timing(&self) -> ([f64; 4], f64) {
        (self.spec.timing, self.spec.settle)
    }

    /// The hip Bezier coefficients of its motion.
    #[getter]
    fn hip(&self) -> [f64; 6] {
        self.spec.hip
    }

    /// Its parameters.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let d = PyDict::new(py);
        d.set_item("lambda1", p.lambda.0)?;
        d.set_item("lambda2", p.lambda.1)?;
        d.set_item("alpha3", p.alpha3)?;
        d.set_item("switching", p.switching)?;
        d.set_item("boundary_layer", p.boundary_layer)?;
        d.set_item("beta2", p.beta2)?;
        d.set_item("gamma", p.gamma)?;
        d.set_item("b_q", p.b_q)?;
        d.set_item("xi", p.xi)?;
        d.set_item("kappa1", p.kappa.0)?;
        d.set_item("kappa2", p.kappa.1)?;
        d.set_item("beta", p.beta)?;
        d.set_item("hidden", p.hidden)?;
        d.set_item("omega_nodes", p.omega_nodes)?;
        d.set_item("omega_width", p.omega_width)?;
        d.set_item("seed", p.seed)?;
        d.set_item("learning", p.learning)?;
        d.set_item(
            "eb_sign",
            match p.eb_sign {
                EbSign::Corrected => "corrected",
                EbSign::Printed => "printed",
            },
        )?;
        d.set_item("fixed_share", p.fixed_share)?;
        Ok(d)
    }
}
