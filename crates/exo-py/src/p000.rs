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
use pyo3::IntoPyObjectExt;

use crate::allocation::{named_keyword, AllocationLog};
use crate::convert::{
    array_methods, count_arg, fixed, int_arg, keyword, keywords_dict, matrix, scalar, set_keywords,
    svector_to_numpy, to_numpy1, to_numpy2, value_err, Arg, Keyword, OptArg,
};
use crate::errors::BindResult;
use crate::results::{RunOutcome, RunStatus};

/// A plant parameter's slots in the plant.
type Slots = fn(&mut SitToStandExo) -> Vec<&mut f64>;

/// A plant parameter read out: one value, or a list of one per slot.
fn plant_get<'py>(p: &SitToStandExo, py: Python<'py>, slots: Slots) -> PyResult<Bound<'py, PyAny>> {
    let mut p = *p;
    let v: Vec<f64> = slots(&mut p).into_iter().map(|v| *v).collect();
    match v.as_slice() {
        [one] => one.into_bound_py_any(py),
        _ => v.into_bound_py_any(py),
    }
}

/// A plant parameter written: one value per slot (a scalar broadcast when `broadcast`).
fn plant_set(
    p: &mut SitToStandExo,
    name: &str,
    v: Arg,
    slots: Slots,
    broadcast: bool,
) -> PyResult<()> {
    let mut slots = slots(p);
    let v = values(name, v, slots.len(), broadcast)?;
    for (slot, v) in slots.iter_mut().zip(v) {
        **slot = v;
    }
    Ok(())
}

/// A plant keyword: its name, whether a scalar is broadcast, and its slots.
macro_rules! plant_kw {
    ($name:literal, $broadcast:literal, $slots:expr) => {
        Keyword {
            name: $name,
            get: |p, py| plant_get(p, py, $slots),
            set: |p, n, v| plant_set(p, n, v, $slots, $broadcast),
        }
    };
}

fn muscles(p: &mut SitToStandExo, f: fn(&mut MuscleParams) -> &mut f64) -> Vec<&mut f64> {
    p.muscles.iter_mut().flatten().map(f).collect()
}
const PLANT: [Keyword<SitToStandExo>; 18] = [
    plant_kw!("masses", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.mass).collect()
    }),
    plant_kw!("inertias", false, |p| {
        p.dynamics
            .links
            .iter_mut()
            .map(|l| &mut l.inertia)
            .collect()
    }),
    plant_kw!("lengths", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.length).collect()
    }),
    plant_kw!("coms", false, |p| {
        p.dynamics.links.iter_mut().map(|l| &mut l.com).collect()
    }),
    plant_kw!("gravity", false, |p| vec![&mut p.dynamics.gravity]),
    plant_kw!("motor_limit", true, |p| p.motor_limit.iter_mut().collect()),
    plant_kw!("passive_damping", true, |p| {
        p.passive.iter_mut().map(|j| &mut j.damping).collect()
    }),
    plant_kw!("t_activation", true, |p| {
        muscles(p, |m| &mut m.t_activation)
    }),
    plant_kw!("t_fatigue", true, |p| muscles(p, |m| &mut m.t_fatigue)),
    plant_kw!("t_recovery", true, |p| muscles(p, |m| &mut m.t_recovery)),
    plant_kw!("mu_min", true, |p| muscles(p, |m| &mut m.mu_min)),
    plant_kw!("peak_torque", true, |p| muscles(p, |m| &mut m.peak_torque)),
    plant_kw!("optimal_angle", true, |p| {
        muscles(p, |m| &mut m.optimal_angle)
    }),
    plant_kw!("angle_width", true, |p| muscles(p, |m| &mut m.angle_width)),
    plant_kw!("max_speed", true, |p| muscles(p, |m| &mut m.max_speed)),
    plant_kw!("direction", true, |p| muscles(p, |m| &mut m.direction)),
    plant_kw!("disturbance_amplitude", true, |p| {
        p.disturbance_amplitude.iter_mut().collect()
    }),
    plant_kw!("disturbance_frequency", true, |p| {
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

fn apply_plant_overrides(
    plant: &mut SitToStandExo,
    overrides: Option<&Bound<'_, PyDict>>,
) -> BindResult<()> {
    set_keywords(
        plant,
        overrides,
        &PLANT,
        "HybridSitToStand parameter",
        false,
    )?;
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
        keywords_dict(py, &self.inner, &PLANT)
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
    // Checked with the spec (TrialSpec::validate), for each joint's muscles.
    spec.allocation = Some(crate::allocation::settings(allocation)?);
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

fn typed(name: &str, what: &str) -> PyErr {
    pyo3::exceptions::PyTypeError::new_err(format!("{name}: expected {what}"))
}

/// The NN-ILC's parameters by keyword, on top of `NnIlcParams::default()` (their one home).
const NN_ILC: [Keyword<NnIlcParams>; 19] = [
    keyword!("lambda1": lambda.0 = scalar),
    keyword!("lambda2": lambda.1 = scalar),
    keyword!("alpha3": alpha3 = scalar),
    keyword!("switching": switching = scalar),
    keyword!("boundary_layer": boundary_layer = scalar),
    keyword!("beta2": beta2 = scalar),
    keyword!("gamma": gamma = scalar),
    keyword!("b_q": b_q = scalar),
    keyword!("xi": xi = scalar),
    keyword!("kappa1": kappa.0 = scalar),
    keyword!("kappa2": kappa.1 = scalar),
    keyword!("beta": beta = scalar),
    keyword!("omega_width": omega_width = scalar),
    keyword!("hidden": hidden = |n, v| count_arg(n, v, 1, u64::MAX as i128)),
    keyword!("omega_nodes": omega_nodes = |n, v| count_arg(n, v, 1, u64::MAX as i128)),
    keyword!("seed": seed = |n, v| {
        let seed = int_arg(n, v)?;
        u64::try_from(seed).map_err(|_| typed(n, "a non-negative integer"))
    }),
    keyword!("learning": learning = |n, v: Arg| v.extract().map_err(|_| typed(n, "a bool"))),
    named_keyword!("eb_sign": eb_sign in EbSign::NAMES, "sign"),
    keyword!("fixed_share": fixed_share = |n, v: Arg| -> PyResult<_> {
        match v.is_none() {
            true => Ok(None),
            false => Ok(Some(fixed::<2>(n, v, true)?.into())),
        }
    }),
];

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
        let mut p = NnIlcParams::default();
        set_keywords(&mut p, params, &NN_ILC, "NnIlc parameter", false)?;
        let inner = spec.nn_ilc(p)?;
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
        keywords_dict(py, self.inner.params(), &NN_ILC)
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
