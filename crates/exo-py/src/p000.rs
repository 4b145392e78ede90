//! Paper 000's bindings: `exoctl.HybridSitToStand` (the hybrid FES + motor plant),
//! `simulate_sit_to_stand` (one trial, a typed `SitToStandRun`), `NnIlc` (the learning
//! controller) and `sit_to_stand_defaults()`. The plant's parameters, the trial's rules and
//! defaults live in the core's `papers::p000` (`PLANT_PARAMS`, `TrialSpec`); keyword tables
//! here convert into them. The user docs are `_core.pyi`'s.

use exo_core::model::{JointDynamics, Plant, SitToStandExo};
use exo_core::papers::p000::{
    fes_torque_rows, inverse_dynamics_rows, posture, rest, run_ilc_trial, run_trial, state_at,
    EbSign, NnIlc, NnIlcParams, TrialRun, TrialSpec, PLANT_PARAMS,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::IntoPyObjectExt;

use crate::allocation::{AllocationLog, SETTINGS};
use crate::convert::{
    array_methods, broadcast, core_err, count_arg, dict_arg, exact, fixed, flag, given, int_arg,
    keywords, keywords_dict, matrix, optional, result_class, scalar, set_keywords,
    svector_to_numpy, take_keywords, to_numpy1, to_numpy2, type_err, Arg, Keyword, OptArg,
    ToPython,
};
use crate::errors::BindResult;
use crate::results::{RunOutcome, RunStatus};

/// Parameter `I` of the core's table, read out: one value, or a list of one per slot.
fn plant_get<'py, const I: usize>(
    p: &SitToStandExo,
    py: Python<'py>,
) -> PyResult<Bound<'py, PyAny>> {
    match PLANT_PARAMS[I].get(p).as_slice() {
        [one] => one.into_bound_py_any(py),
        v => v.into_bound_py_any(py),
    }
}

/// Parameter `I` written: one value per slot (1, 2 or 4; a scalar broadcast where the table
/// says so).
fn plant_set<const I: usize>(p: &mut SitToStandExo, name: &str, v: Arg) -> PyResult<()> {
    let param = &PLANT_PARAMS[I];
    let values = match param.get(p).len() {
        1 => vec![scalar(name, v)?],
        2 => fixed::<2>(name, v, param.broadcast)?.as_slice().to_vec(),
        _ => fixed::<4>(name, v, param.broadcast)?.as_slice().to_vec(),
    };
    param.set(p, &values).map_err(core_err)
}

/// The keywords of the core's plant parameters, by index.
macro_rules! plant_keywords {
    ($($i:literal)+) => {
        [$(Keyword { name: PLANT_PARAMS[$i].name, get: plant_get::<$i>, set: plant_set::<$i> }),+]
    };
}
const PLANT: [Keyword<SitToStandExo>; 18] =
    plant_keywords!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17);

fn with_overrides(
    mut plant: SitToStandExo,
    overrides: Option<&Bound<'_, PyDict>>,
) -> BindResult<PyHybridSitToStand> {
    set_keywords(
        &mut plant,
        overrides,
        &PLANT,
        "HybridSitToStand parameter",
        false,
    )?;
    plant.dynamics.validate("HybridSitToStand")?;
    plant.validate()?;
    Ok(PyHybridSitToStand { inner: plant })
}

/// Paper 000's hybrid exoskeleton in its 2-DOF sit-to-stand instance (eq. (1)-(4)).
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

/// The row-major data of a `(N,)` or `(n, N)` array, and whether it was one vector.
fn rows<const N: usize>(name: &str, v: Arg) -> PyResult<(Vec<f64>, bool)> {
    match exact::<N>(name, v) {
        Ok(single) => Ok((single.as_slice().to_vec(), true)),
        Err(_) => Ok((matrix(name, v, N)?.1, false)),
    }
}

/// Two values per row, shaped as the input was: `(2,)` for one vector, else `(n, 2)`.
fn pairs(py: Python<'_>, out: Vec<f64>, single: bool) -> PyResult<Bound<'_, PyAny>> {
    match single {
        true => Ok(to_numpy1(py, out).into_any()),
        false => to_numpy2(py, out, 2),
    }
}

/// Four per-muscle values (a scalar is broadcast).
fn per_muscle(name: &str, v: Arg) -> PyResult<[f64; 4]> {
    Ok(broadcast::<4>(name, v)?.into())
}

type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

array_methods!(PyHybridSitToStand {
    /// The inertia matrix `J(theta)`.
    fn mass_matrix(theta: 2) = |p| p.dynamics.mass_matrix(&theta);
    /// The gravity torques `G(theta)`.
    fn gravity_torque(theta: 2) = |p| p.dynamics.gravity(&theta);
    /// The state derivative at `(x, u)` (`Plant::checked_derivative`, every plant's rule).
    fn derivative(x: 12, u: 6; t = 0.0) = |p| {
        <SitToStandExo as Plant<12, 6>>::checked_derivative(p, t, &x, &u).map_err(core_err)?
    };
    ;;
    #[new]
    #[pyo3(signature = (**overrides))]
    fn new(overrides: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        with_overrides(SitToStandExo::sit_to_stand(), overrides)
    }

    /// A copy with further overrides.
    #[pyo3(signature = (**overrides))]
    fn replace(&self, overrides: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        with_overrides(self.inner, overrides)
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
    ) -> BindResult<Bound<'py, PyArray1<f64>>> {
        let q = exact::<2>("theta", theta)?;
        let qd = given("theta_dot", theta_dot, exact::<2>)?.unwrap_or_default();
        Ok(svector_to_numpy(py, &state_at(&self.inner, &q, &qd, activation, fatigue)?))
    }

    /// Net FES torque per joint for states `x` of shape `(12,)` or `(n, 12)`.
    fn fes_torque<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        let (x, single) = rows::<12>("x", x)?;
        pairs(py, fes_torque_rows(&self.inner, &x), single)
    }

    /// Inverse dynamics `J theta'' + C theta' + G - tau_p` of rows `(n, 2)` or single vectors.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        theta: Arg,
        theta_dot: Arg,
        theta_ddot: Arg,
    ) -> BindResult<Bound<'py, PyAny>> {
        let (q, single) = rows::<2>("theta", theta)?;
        let (qd, _) = rows::<2>("theta_dot", theta_dot)?;
        let (qdd, _) = rows::<2>("theta_ddot", theta_ddot)?;
        let tau = inverse_dynamics_rows(&self.inner, &q, &qd, &qdd)?;
        Ok(pairs(py, tau, single)?)
    }

    /// Muscle states `(activation, fatigue)` after resting `duration` s without stimulation.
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

result_class!(
    /// One sit-to-stand trial: the log ``t``, ``x`` (n, 12), ``u`` (n, 6), desired motion
    /// ``r`` (n, 6), how it ended, its counts and the allocations made.
    SitToStandRun = "SitToStandRun", fn new(py, run: TrialRun) {
        outcome: RunOutcome = RunOutcome::from(&run.checked_summary()),
        t: Py<PyAny> = to_numpy1(py, run.log.t).into_any().unbind(),
        x: Py<PyAny> = to_numpy2(py, run.log.x, 12)?.unbind(),
        u: Py<PyAny> = to_numpy2(py, run.log.u, 6)?.unbind(),
        r: Py<PyAny> = to_numpy2(py, run.log.r, 6)?.unbind(),
        saturated_samples: usize = run.summary.saturated_samples,
        control_samples: usize = run.summary.control_samples,
        counters: Vec<(u64, u64)> = run.counters.to_vec(),
        rejected: u64 = run.rejected,
        allocations: Py<AllocationLog> = Py::new(py, AllocationLog::new(py, &run.allocations)?)?,
    }
);

#[pymethods]
impl SitToStandRun {
    /// The most severe condition that held (the outcome's status).
    #[getter]
    fn status(&self) -> RunStatus {
        self.outcome.status
    }

    fn __repr__(&self) -> String {
        format!("SitToStandRun({})", self.status())
    }
}

/// A trial's motion, sampling and allocation by keyword, on top of `TrialSpec::new` (their
/// one home; `TrialSpec::validate` holds the rules). Applied in this order: `dt` sets the
/// control period too, unless `control_period` follows.
const TRIAL: [Keyword<TrialSpec>; 6] = keywords![
    "hip": hip = |n, v| exact::<6>(n, v).map(Into::into);
    "timing": timing = |n, v| exact::<4>(n, v).map(Into::into);
    "settle": settle = scalar;
    use Keyword {
        name: "dt",
        get: |t, py| t.dt.to_python(py),
        set: |t, n, v| {
            t.set_dt(scalar(n, v)?);
            Ok(())
        },
    };
    "control_period": control_period = scalar;
    use Keyword {
        name: "allocation",
        get: |t, py| {
            let d = t.allocation.as_ref().map(|s| keywords_dict(py, s, &SETTINGS));
            d.transpose()?.to_python(py)
        },
        set: |t, n, v| {
            t.allocation = Some(crate::allocation::settings(Some(dict_arg(n, v)?))?);
            Ok(())
        },
    };
];

/// A run's start: the muscle state and the log decimation.
const START: [Keyword<TrialSpec>; 3] = keywords![
    [activation, fatigue] = per_muscle;
    "log_every": log_every = |n, v| count_arg(n, v, 1, usize::MAX as i128);
];

/// The baseline's own: its gains, the FES switch and the joints allocated.
const BASELINE: [Keyword<TrialSpec>; 3] = keywords![
    use Keyword {
        name: "omega",
        get: |t, py| t.omega().to_python(py),
        set: |t, n, v| t.set_omega(scalar(n, v)?).map_err(core_err),
    };
    use Keyword {
        name: "motor_only",
        get: |t, py| t.allocation.is_none().to_python(py),
        set: |t, n, v| {
            if flag(n, v)? {
                t.allocation = None;
            }
            Ok(())
        },
    };
    "allocate": allocate = |n, v: Arg| -> PyResult<[bool; 2]> {
        v.extract::<(bool, bool)>().map(Into::into).map_err(|_| type_err(n, "a pair of bools"))
    };
];

/// One sit-to-stand trial (rise, stand, sit) under the computed-torque baseline with the MPC
/// allocation; keywords as `exoctl.hybrid.simulate_sit_to_stand`'s (`None` keeps the default).
#[pyfunction]
#[pyo3(signature = (plant = None, nominal = None, **kwargs))]
pub fn simulate_sit_to_stand(
    py: Python<'_>,
    plant: Option<PyRef<'_, PyHybridSitToStand>>,
    nominal: Option<PyRef<'_, PyHybridSitToStand>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<SitToStandRun> {
    let plant = plant.map_or_else(SitToStandExo::sit_to_stand, |p| p.inner);
    let mut spec = TrialSpec::new(nominal.map_or(plant, |p| p.inner));
    spec.plant = plant;
    let tables: [&[Keyword<TrialSpec>]; 3] = [&TRIAL, &BASELINE, &START];
    take_keywords(
        &mut spec,
        kwargs,
        &tables,
        Some("simulate_sit_to_stand argument"),
    )?;
    let run = crate::guard::interruptible(py, move || run_trial(&spec))??;
    Ok(SitToStandRun::new(py, run)?)
}

/// The NN-ILC's parameters by keyword, on top of `NnIlcParams::default()` (their one home).
const NN_ILC: [Keyword<NnIlcParams>; 19] = keywords![
    "lambda1": lambda.0 = scalar;
    "lambda2": lambda.1 = scalar;
    [alpha3, switching, boundary_layer, beta2, gamma, b_q, xi] = scalar;
    "kappa1": kappa.0 = scalar;
    "kappa2": kappa.1 = scalar;
    [beta, omega_width] = scalar;
    [hidden, omega_nodes] = |n, v| count_arg(n, v, 1, u64::MAX as i128);
    "seed": seed = |n, v| {
        let seed = int_arg(n, v)?;
        u64::try_from(seed).map_err(|_| type_err(n, "a non-negative integer"))
    };
    "learning": learning = flag;
    "eb_sign": eb_sign in EbSign::NAMES, "sign";
    "fixed_share": fixed_share = |n, v| optional(n, v, |n, v| Ok(broadcast::<2>(n, v)?.into()));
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
    #[pyo3(signature = (nominal = None, **kwargs))]
    fn new(
        nominal: Option<PyRef<'_, PyHybridSitToStand>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let mut spec =
            TrialSpec::new(nominal.map_or_else(SitToStandExo::sit_to_stand, |p| p.inner));
        let params = take_keywords(&mut spec, kwargs, &[&TRIAL], None)?;
        let mut p = NnIlcParams::default();
        set_keywords(&mut p, params.as_ref(), &NN_ILC, "NnIlc parameter", false)?;
        let inner = spec.nn_ilc(p)?;
        Ok(Self { inner, spec })
    }

    /// One trial on `plant` (default the nominal model) from the muscle state; it learns:
    /// call `reset_trial()` before the next.
    #[pyo3(signature = (plant = None, **kwargs))]
    fn run_trial(
        &mut self,
        py: Python<'_>,
        plant: Option<PyRef<'_, PyHybridSitToStand>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<SitToStandRun> {
        let mut spec = self.spec;
        spec.plant = plant.map_or(spec.nominal, |p| p.inner);
        take_keywords(&mut spec, kwargs, &[&START], Some("run_trial argument"))?;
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

/// The core's trial defaults by keyword (`TrialSpec::new`'s): the defaults of
/// `exoctl.hybrid.TrialTiming` and of its functions.
#[pyfunction]
pub fn sit_to_stand_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let spec = TrialSpec::new(SitToStandExo::sit_to_stand());
    let d = keywords_dict(py, &spec, &TRIAL)?;
    for table in [&BASELINE[..], &START[..]] {
        d.update(keywords_dict(py, &spec, table)?.as_mapping())?;
    }
    Ok(d)
}

/// Registers paper 000's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m;
        PyHybridSitToStand, PyNnIlc, SitToStandRun;
        simulate_sit_to_stand, sit_to_stand_defaults)
}
