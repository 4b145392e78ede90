//! Paper 000's bindings: `exoctl.HybridSitToStand` (the hybrid FES + motor plant),
//! `simulate_sit_to_stand` (one trial, a typed `SitToStandRun`), `NnIlc` (the learning
//! controller) and `sit_to_stand_defaults()`. The trial's rules and defaults live in the core's
//! `papers::p000::TrialSpec`; this file converts, delegates and maps errors.

use exo_core::control::HybridGains;
use exo_core::model::{JointDynamics, MuscleParams, Plant, SitToStandExo};
use exo_core::papers::p000::{
    posture, rest, run_ilc_trial, run_trial, EbSign, NnIlc, NnIlcParams, TrialRun, TrialSpec,
};
use nalgebra::{SVector, Vector2};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::allocation::{name_of, named, AllocationLog};
use crate::convert::{
    array_methods, count_arg, fixed, int_arg, matrix, scalar, svector_to_numpy, to_numpy1,
    to_numpy2, value_err, Arg, OptArg,
};
use crate::errors::BindResult;
use crate::results::{RunOutcome, RunStatus};

/// A plant parameter: its keyword, whether a scalar is broadcast, and its slots.
type Slots = fn(&mut SitToStandExo) -> Vec<&mut f64>;
fn muscles(p: &mut SitToStandExo, f: fn(&mut MuscleParams) -> &mut f64) -> Vec<&mut f64> {
    p.muscles.iter_mut().flatten().map(f).collect()
}
const PLANT: [(&str, bool, Slots); 18] = [
    ("masses", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.mass).collect()
    }),
    ("inertias", false, |p| {
        p.dynamics
            .links
            .iter_mut()
            .map(|l| &mut l.inertia)
            .collect()
    }),
    ("lengths", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.length).collect()
    }),
    ("coms", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.com).collect()
    }),
    ("gravity", false, |p| vec![&mut p.dynamics.gravity]),
    ("motor_limit", true, |p| p.motor_limit.iter_mut().collect()),
    ("passive_damping", true, |p| {
        p.passive.iter_mut().map(|j| &mut j.damping).collect()
    }),
    ("t_activation", true, |p| {
        muscles(p, |m| &mut m.t_activation)
    }),
    ("t_fatigue", true, |p| muscles(p, |m| &mut m.t_fatigue)),
    ("t_recovery", true, |p| muscles(p, |m| &mut m.t_recovery)),
    ("mu_min", true, |p| muscles(p, |m| &mut m.mu_min)),
    ("peak_torque", true, |p| muscles(p, |m| &mut m.peak_torque)),
    ("optimal_angle", true, |p| {
        muscles(p, |m| &mut m.optimal_angle)
    }),
    ("angle_width", true, |p| muscles(p, |m| &mut m.angle_width)),
    ("max_speed", true, |p| muscles(p, |m| &mut m.max_speed)),
    ("direction", true, |p| muscles(p, |m| &mut m.direction)),
    ("disturbance_amplitude", true, |p| {
        p.disturbance_amplitude.iter_mut().collect()
    }),
    ("disturbance_frequency", true, |p| {
        p.disturbance_frequency.iter_mut().collect()
    }),
];

/// `n` finite values of `name` (1, 2 or 4; a scalar broadcast when `broadcast`).
fn values(name: &str, v: Arg, n: usize, broadcast: bool) -> PyResult<Vec<f64>> {
    Ok(match n {
        1 => vec![scalar(name, v)?],
        2 => fixed::<2>(name, v, broadcast)?.as_slice().to_vec(),
        _ => fixed::<4>(name, v, broadcast)?.as_slice().to_vec(),
    })
}

fn known<T>(table: &[(&str, T)]) -> String {
    table.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

fn apply_plant_overrides(
    plant: &mut SitToStandExo,
    overrides: Option<&Bound<'_, PyDict>>,
) -> BindResult<()> {
    let Some(overrides) = overrides else {
        return Ok(());
    };
    for (key, value) in overrides.iter() {
        let name: String = key.extract()?;
        let Some((_, broadcast, slots)) = PLANT.iter().find(|(n, _, _)| *n == name) else {
            let names: Vec<(&str, ())> = PLANT.iter().map(|(n, _, _)| (*n, ())).collect();
            let reason = format!(
                "unknown HybridSitToStand parameter; known: {}",
                known(&names)
            );
            return Err(value_err(&name, reason).into());
        };
        let mut slots = slots(plant);
        let v = values(&name, &value, slots.len(), *broadcast)?;
        for (slot, v) in slots.iter_mut().zip(v) {
            **slot = v;
        }
    }
    plant.dynamics.validate("HybridSitToStand")?;
    Ok(plant.validate()?)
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

/// `(rows, data, was_1d)` of a `(2,)` or `(n, 2)` array.
fn as_rows(name: &str, v: Arg) -> PyResult<(usize, Vec<f64>, bool)> {
    if let Ok(single) = fixed::<2>(name, v, false) {
        return Ok((1, vec![single[0], single[1]], true));
    }
    let (rows, data) = matrix(name, v, 2)?;
    Ok((rows, data, false))
}

/// Four per-muscle values (a scalar is broadcast).
fn per_muscle(name: &str, v: Arg) -> PyResult<[f64; 4]> {
    let s = fixed::<4>(name, v, true)?;
    Ok([s[0], s[1], s[2], s[3]])
}

type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

array_methods!(PyHybridSitToStand {
    /// The inertia matrix `J(theta)`.
    fn mass_matrix(theta: 2) = |p| p.dynamics.mass_matrix(&theta);
    /// The gravity torques `G(theta)`.
    fn gravity_torque(theta: 2) = |p| p.dynamics.gravity(&theta);
    ;;
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        let mut inner = SitToStandExo::sit_to_stand();
        apply_plant_overrides(&mut inner, overrides)?;
        Ok(Self { inner })
    }

    /// A copy with further overrides.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        let mut inner = self.inner;
        apply_plant_overrides(&mut inner, overrides)?;
        Ok(Self { inner })
    }

    /// Every parameter, as a dict of the override names.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let mut p = self.inner;
        for (name, _, slots) in PLANT {
            let v: Vec<f64> = slots(&mut p).into_iter().map(|v| *v).collect();
            match v.as_slice() {
                [one] => d.set_item(name, one)?,
                _ => d.set_item(name, v)?,
            }
        }
        Ok(d)
    }

    /// Sitting posture ``[knee, hip]``: thigh horizontal, trunk upright.
    #[staticmethod]
    fn sitting(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
        svector_to_numpy(py, &posture::sitting())
    }

    /// Seat-off posture: thigh horizontal, trunk leaned 40 deg forward (where trials start).
    #[staticmethod]
    fn seat_off(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
        svector_to_numpy(py, &posture::seat_off())
    }

    /// Standing posture (all zero).
    #[staticmethod]
    fn standing(py: Python<'_>) -> Bound<'_, PyArray1<f64>> {
        svector_to_numpy(py, &posture::standing())
    }

    /// A state from joint angles and velocities, every muscle at `activation` and `fatigue`.
    #[pyo3(signature = (theta, theta_dot = None, activation = 0.0, fatigue = 1.0))]
    fn state<'py>(
        &self,
        py: Python<'py>,
        theta: Arg,
        theta_dot: OptArg,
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
        x: Arg,
        u: Arg,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = fixed::<12>("x", x, false)?;
        let u = fixed::<6>("u", u, false)?;
        // One rule for every plant's derivative (SeaLeg, SerialArm): `Plant::checked_derivative`.
        let dx = <SitToStandExo as Plant<12, 6>>::checked_derivative(&self.inner, t, &x, &u)
            .map_err(crate::errors::to_pyerr)?;
        Ok(svector_to_numpy(py, &dx))
    }

    /// Net FES torque per joint for states `x` of shape `(12,)` or `(n, 12)`.
    fn fes_torque<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(single) = fixed::<12>("x", x, false) {
            return Ok(svector_to_numpy(py, &self.inner.fes_torque(&single)).into_any());
        }
        let (rows, data) = matrix("x", x, 12)?;
        let mut out = Vec::with_capacity(2 * rows);
        for row in data.chunks_exact(12) {
            let s = SVector::<f64, 12>::from_column_slice(row);
            out.extend_from_slice(self.inner.fes_torque(&s).as_slice());
        }
        to_numpy2(py, out, 2)
    }

    /// Inverse dynamics `J theta'' + C theta' + G - tau_p`: the actuation that produces the
    /// motion `(theta, theta', theta'')` (rows of shape `(n, 2)` or single vectors).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: Arg,
        theta_dot: Arg,
        theta_ddot: Arg,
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
        let pair = |v: &[f64], r: usize| Vector2::new(v[2 * r], v[2 * r + 1]);
        for r in 0..rows {
            let tau = self
                .inner
                .inverse_dynamics(&pair(&q, r), &pair(&qd, r), &pair(&qdd, r));
            out.extend_from_slice(tau.as_slice());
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
        activation: Arg,
        fatigue: Arg,
        duration: f64,
    ) -> BindResult<ArrayPair<'py>> {
        let a = per_muscle("activation", activation)?;
        let mu = per_muscle("fatigue", fatigue)?;
        let (a, mu) = rest(&self.inner, a, mu, duration)?;
        Ok((PyArray1::from_slice(py, &a), PyArray1::from_slice(py, &mu)))
    }

    fn __repr__(&self) -> String {
        "HybridSitToStand(...)".to_string()
    }
});

/// One sit-to-stand trial: the log, how it ended, and the allocations made.
#[pyclass(module = "exoctl._core", name = "SitToStandRun", frozen, get_all)]
pub struct SitToStandRun {
    /// (n,) logged times (s).
    t: Py<PyAny>,
    /// (n, 12) states `[theta, theta', a (4), mu (4)]`.
    x: Py<PyAny>,
    /// (n, 6) commands `[u_F (4), u_M (2)]`.
    u: Py<PyAny>,
    /// (n, 6) desired motion `[theta_d, theta_d', theta_d'']`.
    r: Py<PyAny>,
    /// How the run ended.
    outcome: RunOutcome,
    /// The most severe condition that held.
    status: RunStatus,
    /// Control samples at a limit, and all control samples.
    saturated_samples: usize,
    /// See `saturated_samples`.
    control_samples: usize,
    /// Per joint `(allocations, fallbacks)`.
    counters: Vec<(u64, u64)>,
    /// Allocations rejected for invalid input.
    rejected: u64,
    /// Every allocation made (empty under the NN-ILC).
    allocations: Py<AllocationLog>,
}

impl SitToStandRun {
    fn new(py: Python<'_>, run: TrialRun) -> PyResult<Self> {
        let outcome = RunOutcome::from(&run.checked_summary());
        let TrialRun {
            log,
            summary,
            allocations,
            counters,
            rejected,
        } = run;
        Ok(Self {
            t: to_numpy1(py, log.t).into_any().unbind(),
            x: to_numpy2(py, log.x, 12)?.unbind(),
            u: to_numpy2(py, log.u, 6)?.unbind(),
            r: to_numpy2(py, log.r, 6)?.unbind(),
            status: outcome.status,
            outcome,
            saturated_samples: summary.saturated_samples,
            control_samples: summary.control_samples,
            counters: counters.to_vec(),
            rejected,
            allocations: Py::new(py, AllocationLog::new(py, &allocations))?,
        })
    }
}

#[pymethods]
impl SitToStandRun {
    fn __repr__(&self) -> String {
        format!("SitToStandRun({})", self.status)
    }
}

/// A trial spec's motion and sampling from Python arguments (`None` keeps the default);
/// every rule is `TrialSpec::validate`'s.
#[allow(clippy::too_many_arguments)]
fn spec_of(
    nominal: SitToStandExo,
    hip: OptArg,
    timing: OptArg,
    settle: OptArg,
    dt: OptArg,
    control_period: OptArg,
    allocation: Option<&Bound<'_, PyDict>>,
) -> BindResult<TrialSpec> {
    let mut spec = TrialSpec::new(nominal);
    if let Some(h) = hip {
        spec.hip = fixed::<6>("hip", h, false)?.into();
    }
    if let Some(t) = timing {
        spec.timing = fixed::<4>("timing", t, false)?.into();
    }
    spec.settle = number("settle", settle)?.unwrap_or(spec.settle);
    spec.dt = number("dt", dt)?.unwrap_or(spec.dt);
    spec.control_period = number("control_period", control_period)?.unwrap_or(spec.dt);
    let muscles = nominal.muscles[0];
    spec.allocation = Some(crate::allocation::config(
        muscles,
        nominal.motor_limit[0],
        allocation,
    )?);
    Ok(spec)
}

/// An optional number argument, named in its error.
fn number(name: &str, v: OptArg) -> PyResult<Option<f64>> {
    v.map(|v| scalar(name, v)).transpose()
}

/// The muscle state and log decimation of a run.
fn start_into(
    spec: &mut TrialSpec,
    activation: OptArg,
    fatigue: OptArg,
    log_every: OptArg,
) -> PyResult<()> {
    if let Some(a) = activation {
        spec.activation = per_muscle("activation", a)?;
    }
    if let Some(f) = fatigue {
        spec.fatigue = per_muscle("fatigue", f)?;
    }
    if let Some(n) = log_every {
        spec.log_every = count_arg("log_every", n, 1, usize::MAX as i128)?;
    }
    Ok(())
}

/// One sit-to-stand trial (rise, stand, sit) of the hybrid exoskeleton under the
/// computed-torque baseline with the MPC allocation. See `exoctl.hybrid.simulate_sit_to_stand`
/// for the documented front; `None` keeps the core's default.
#[pyfunction]
#[pyo3(signature = (plant = None, nominal = None, hip = None, timing = None, settle = None,
                    omega = None, allocation = None, motor_only = false, allocate = None,
                    activation = None, fatigue = None, dt = None, control_period = None,
                    log_every = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_sit_to_stand(
    py: Python<'_>,
    plant: Option<PyRef<'_, PyHybridSitToStand>>,
    nominal: Option<PyRef<'_, PyHybridSitToStand>>,
    hip: OptArg,
    timing: OptArg,
    settle: OptArg,
    omega: OptArg,
    allocation: Option<&Bound<'_, PyDict>>,
    motor_only: bool,
    allocate: Option<(bool, bool)>,
    activation: OptArg,
    fatigue: OptArg,
    dt: OptArg,
    control_period: OptArg,
    log_every: OptArg,
) -> BindResult<SitToStandRun> {
    let plant = plant.map_or_else(SitToStandExo::sit_to_stand, |p| p.inner);
    let nominal = nominal.map_or(plant, |p| p.inner);
    let mut spec = spec_of(nominal, hip, timing, settle, dt, control_period, allocation)?;
    spec.plant = plant;
    if let Some(omega) = number("omega", omega)? {
        exo_core::error::ensure_positive("omega", omega)?;
        spec.gains = HybridGains::critically_damped(omega);
    }
    if motor_only {
        spec.allocation = None;
    }
    if let Some(a) = allocate {
        spec.allocate = [a.0, a.1];
    }
    start_into(&mut spec, activation, fatigue, log_every)?;
    let run = crate::guard::interruptible(py, move || run_trial(&spec))??;
    Ok(SitToStandRun::new(py, run)?)
}

/// The NN-ILC's float parameters: keyword name and field.
type Param = fn(&mut NnIlcParams) -> &mut f64;
const NN_ILC: [(&str, Param); 13] = [
    ("lambda1", |p| &mut p.lambda.0),
    ("lambda2", |p| &mut p.lambda.1),
    ("alpha3", |p| &mut p.alpha3),
    ("switching", |p| &mut p.switching),
    ("boundary_layer", |p| &mut p.boundary_layer),
    ("beta2", |p| &mut p.beta2),
    ("gamma", |p| &mut p.gamma),
    ("b_q", |p| &mut p.b_q),
    ("xi", |p| &mut p.xi),
    ("kappa1", |p| &mut p.kappa.0),
    ("kappa2", |p| &mut p.kappa.1),
    ("beta", |p| &mut p.beta),
    ("omega_width", |p| &mut p.omega_width),
];
const NN_ILC_OTHERS: &str = "hidden, omega_nodes, seed, learning, eb_sign, fixed_share";

fn nn_ilc_params(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<NnIlcParams> {
    let mut p = NnIlcParams::default();
    let Some(d) = overrides else {
        return Ok(p);
    };
    let typed = |name: &str, what: &str| {
        pyo3::exceptions::PyTypeError::new_err(format!("{name}: expected {what}"))
    };
    for (key, value) in d.iter() {
        let name: String = key.extract()?;
        match name.as_str() {
            "hidden" => p.hidden = count_arg("hidden", &value, 1, u64::MAX as i128)?,
            "omega_nodes" => p.omega_nodes = count_arg("omega_nodes", &value, 1, u64::MAX as i128)?,
            "seed" => {
                let seed = int_arg("seed", &value)?;
                p.seed = u64::try_from(seed).map_err(|_| typed("seed", "a non-negative integer"))?
            }
            "learning" => p.learning = value.extract().map_err(|_| typed("learning", "a bool"))?,
            "eb_sign" => {
                let v: String = value.extract().map_err(|_| typed("eb_sign", "a string"))?;
                p.eb_sign = named("eb_sign", "sign", &v, &EbSign::NAMES)?
            }
            "fixed_share" if value.is_none() => p.fixed_share = None,
            "fixed_share" => p.fixed_share = Some(fixed::<2>(&name, &value, true)?.into()),
            _ => match NN_ILC.iter().find(|(n, _)| *n == name) {
                Some((_, field)) => *field(&mut p) = scalar(&name, &value)?,
                None => {
                    let reason = format!(
                        "unknown NnIlc parameter; known: {}, {NN_ILC_OTHERS}",
                        known(&NN_ILC)
                    );
                    return Err(value_err(&name, reason));
                }
            },
        }
    }
    Ok(p)
}

/// Paper 000's NN-based iterative learning controller (eq. (9)-(28)) on the sit-to-stand
/// exoskeleton; it keeps what it learns across trials. See `exoctl.hybrid.NnIlc`.
#[pyclass(name = "NnIlc", module = "exoctl._core")]
pub struct PyNnIlc {
    inner: NnIlc,
    spec: TrialSpec,
}

#[pymethods]
impl PyNnIlc {
    #[new]
    #[pyo3(signature = (nominal = None, hip = None, timing = None, settle = None, dt = None,
                        control_period = None, allocation = None, **params))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        nominal: Option<PyRef<'_, PyHybridSitToStand>>,
        hip: OptArg,
        timing: OptArg,
        settle: OptArg,
        dt: OptArg,
        control_period: OptArg,
        allocation: Option<&Bound<'_, PyDict>>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let nominal = nominal.map_or_else(SitToStandExo::sit_to_stand, |p| p.inner);
        let spec = spec_of(nominal, hip, timing, settle, dt, control_period, allocation)?;
        let inner = spec.nn_ilc(nn_ilc_params(params)?)?;
        Ok(Self { inner, spec })
    }

    /// Runs one trial on `plant` from the muscle state (four activations, four fatigues; the
    /// controller's estimate starts there too). Learns; call `reset_trial()` before the next.
    #[pyo3(signature = (plant = None, activation = None, fatigue = None, log_every = None))]
    fn run_trial(
        &mut self,
        py: Python<'_>,
        plant: Option<PyRef<'_, PyHybridSitToStand>>,
        activation: OptArg,
        fatigue: OptArg,
        log_every: OptArg,
    ) -> BindResult<SitToStandRun> {
        let mut spec = self.spec;
        spec.plant = plant.map_or(spec.nominal, |p| p.inner);
        start_into(&mut spec, activation, fatigue, log_every)?;
        let inner = &mut self.inner;
        let run = crate::guard::interruptible(py, move || run_ilc_trial(&spec, inner))??;
        Ok(SitToStandRun::new(py, run)?)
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
        let mut p = *self.inner.params();
        let d = PyDict::new(py);
        for (name, field) in NN_ILC {
            d.set_item(name, *field(&mut p))?;
        }
        d.set_item("hidden", p.hidden)?;
        d.set_item("omega_nodes", p.omega_nodes)?;
        d.set_item("seed", p.seed)?;
        d.set_item("learning", p.learning)?;
        d.set_item("eb_sign", name_of(&p.eb_sign, &EbSign::NAMES))?;
        d.set_item("fixed_share", p.fixed_share)?;
        Ok(d)
    }
}

/// The core's trial defaults: timing ``[start, rise, stand, descend]``, settle, omega, dt and
/// the hip coefficients (the defaults of `exoctl.hybrid.TrialTiming` and its functions).
#[pyfunction]
pub fn sit_to_stand_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let spec = TrialSpec::new(SitToStandExo::sit_to_stand());
    let d = PyDict::new(py);
    d.set_item("timing", spec.timing)?;
    d.set_item("settle", spec.settle)?;
    d.set_item("omega", TrialSpec::DEFAULT_OMEGA)?;
    d.set_item("dt", spec.dt)?;
    d.set_item("hip", spec.hip)?;
    Ok(d)
}

/// Registers paper 000's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m;
        PyHybridSitToStand, PyNnIlc, SitToStandRun;
        simulate_sit_to_stand, sit_to_stand_defaults)
}
