//! Paper 002's wing from Python: M1-M3 on the 4-joint arm and the tracking run (section
//! IV.A), the interaction loop, its device-side controller and the sEMG processing (section
//! IV.B). Every default and rule lives in `exo_core::papers::p002`; this file converts,
//! delegates and maps errors.

use exo_core::control::{ArmPdGravity, Controller, OnBound, PerformanceForm, PpcGains, PpcStatus};
use exo_core::interaction::{EmgProcessor, EmgSettings, EmgSynth, StiffnessMap, CHANNELS};
use exo_core::model::SerialArm;
use exo_core::papers::p002::{
    self, interaction, ArmPpc, DesiredTrajectory, HriConfig, HriController, HriLog, HriParams,
    PpcSpec, Strategy, TrackingLaw, TrackingRun, TrackingSpec,
};
use exo_core::reference::JointTrajectory;
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};

use crate::arm::PySerialArm;
use crate::convert::{
    array_methods, fixed, scalar, svector_to_numpy, to_numpy1, to_numpy2, value_err, Arg, OptArg,
};
use crate::errors::BindResult;
use crate::results::{RunOutcome, RunStatus};

type V4 = SVector<f64, 4>;
/// Lower and upper error bounds.
type Bounds<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Four values from a scalar or a length-4 array-like, if given.
fn v4(name: &str, obj: OptArg) -> PyResult<Option<V4>> {
    obj.map(|v| fixed::<4>(name, v, true)).transpose()
}

/// A finite float, if given (the errors name the argument).
fn real(name: &str, obj: OptArg) -> PyResult<Option<f64>> {
    obj.map(|v| scalar(name, v)).transpose()
}

fn model_of(model: Option<PySerialArm>) -> SerialArm<4> {
    model.map_or_else(p002::panda4, |m| m.inner)
}

fn finite_t(t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(value_err("t", "must be finite"))
    }
}

/// `step` of the tracking laws (M1, M2/M3): ``y = [q, qd]`` (8,), ``reference`` a `(k, 4)`
/// array-like, rows q, qd, qdd, ... (1 to 5 rows).
macro_rules! law_step {
    ($($ty:ty),*) => {$(
        #[pymethods]
        impl $ty {
            /// One sample: ``y = [q, qd]`` (8,), ``reference`` rows ``q_c, q_c'`` (2 to 5, 4).
            fn step<'py>(&mut self, py: Python<'py>, t: f64, y: Arg, reference: Arg)
                -> PyResult<Bound<'py, PyArray1<f64>>> {
                let t = finite_t(t)?;
                let y = fixed::<8>("y", y, false)?;
                let (rows, data) = crate::convert::matrix("reference", reference, 4)?;
                if rows == 0 || rows > 5 {
                    let reason = format!("expected 1 to 5 rows (q, qd, qdd, ...), got {rows}");
                    return Err(value_err("reference", reason));
                }
                let mut r = JointTrajectory::hold(V4::zeros());
                let slots = [&mut r.q, &mut r.qd, &mut r.qdd, &mut r.qddd, &mut r.qdddd];
                for (slot, row) in slots.into_iter().zip(data.chunks_exact(4)) {
                    *slot = V4::from_column_slice(row);
                }
                Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
            }
        }
    )*};
}
law_step!(PyArmPdGravity, PyPrescribedPerformance);

/// M1 of paper 002: PD with gravity compensation, `tau = -k_p e - k_d e' + G0(q)`,
/// `e = q - q_c`. ``model`` is the nominal arm supplying ``G0`` (default: ``SerialArm()``).
/// Gains: a scalar or 4 values (default: section IV.A's 135 and 62, 85 N m).
#[pyclass(name = "ArmPdGravity", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyArmPdGravity {
    pub inner: ArmPdGravity<4>,
}

#[pymethods]
impl PyArmPdGravity {
    #[new]
    #[pyo3(signature = (*, kp = None, kd = None, model = None, tau_max = None))]
    fn new(
        kp: OptArg,
        kd: OptArg,
        model: Option<PySerialArm>,
        tau_max: OptArg,
    ) -> BindResult<Self> {
        let kp = v4("kp", kp)?.unwrap_or(V4::repeat(p002::PD_KP));
        let kd = v4("kd", kd)?.unwrap_or(V4::repeat(p002::PD_KD));
        let tau_max = real("tau_max", tau_max)?.unwrap_or(p002::TAU_MAX);
        let inner = ArmPdGravity::new(kp, kd, model_of(model), tau_max)?;
        Ok(Self { inner })
    }

    /// Section IV.A: ``k_p = 135``, ``k_d = 62``, 85 N m.
    #[staticmethod]
    #[pyo3(signature = (model = None))]
    fn paper(model: Option<PySerialArm>) -> Self {
        Self {
            inner: p002::m1(model_of(model)),
        }
    }

    /// The gains: ``kp``, ``kd`` (4,) each.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kp", svector_to_numpy(py, self.inner.kp()))?;
        d.set_item("kd", svector_to_numpy(py, self.inner.kd()))?;
        Ok(d)
    }

    /// The output limit per joint, N m.
    #[getter]
    fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, self.inner.tau_max())
    }

    /// Nothing to reset (no internal state).
    fn reset(&mut self) {}

    fn __repr__(&self) -> String {
        format!(
            "ArmPdGravity(kp={:?}, kd={:?})",
            self.inner.kp().as_slice(),
            self.inner.kd().as_slice()
        )
    }
}

/// The bound events of one run of M2/M3 (``None`` times when the event did not occur).
#[pyclass(name = "PpcStatus", module = "exoctl._core", frozen, get_all)]
#[derive(Clone)]
pub struct PyPpcStatus {
    /// Samples at which an error reached its bound.
    pub bound_samples: usize,
    /// When the first such sample was, s.
    pub first_bound_time: Option<f64>,
    /// Which joint it was on.
    pub first_bound_joint: Option<usize>,
    /// When the fallback took over, s.
    pub fallback_time: Option<f64>,
    /// Samples with a non-finite internal rate.
    pub nonfinite_samples: usize,
    /// Samples computed.
    pub samples: usize,
}

impl From<PpcStatus> for PyPpcStatus {
    fn from(s: PpcStatus) -> Self {
        Self {
            bound_samples: s.bound_samples,
            first_bound_time: s.first_bound.map(|b| b.0),
            first_bound_joint: s.first_bound.map(|b| b.1),
            fallback_time: s.fallback_since,
            nonfinite_samples: s.nonfinite_samples,
            samples: s.samples,
        }
    }
}

#[pymethods]
impl PyPpcStatus {
    /// A field by name (``status["bound_samples"]``), as the former dict allowed.
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        crate::results::field_by_name(slf, key)
    }

    fn __repr__(&self) -> String {
        format!(
            "PpcStatus(bound_samples={}, first_bound_time={:?}, samples={})",
            self.bound_samples, self.first_bound_time, self.samples
        )
    }
}

/// M2 / M3 of paper 002 (prescribed performance with neural backstepping, eq. (11)-(37)).
///
/// ``form="predefined"`` is M3 (eq. (12)-(15): ``t_conv``, ``phi``, ``rho_inf``);
/// ``form="shifted"`` is M2 (eq. (11) on the shifted error ``e - psi(t) e(0)``: ``rho0``,
/// ``rho_inf``, ``phi``, ``t_shift``). Gains (a scalar or 4 values): ``k1, k2, r1, r2, h1, h2,
/// gamma``; ``p`` the leakage of (37); ``delta`` the regularisation of (36)'s Moore-Penrose
/// term; ``lambda_max`` the clamp of ``|lambda|`` (reaching it is reported in ``status``).
/// Network: ``nodes`` in (3, 7, 15) centres on the diagonal of ``[lo, hi]^16`` with width
/// ``width``; ``use_network=False`` drops it. ``model``: the nominal arm ``M0, C0, G0``.
/// ``on_bound``: what to do once an error reaches its bound (always reported in ``status``):
/// ``"continue"`` with the clamped law (the paper's), or ``"fallback"`` to PD + G0 with
/// ``fallback_kp``, ``fallback_kd`` for the rest of the run. Every omitted value is the
/// paper's (section IV.A).
#[pyclass(
    name = "PrescribedPerformance",
    module = "exoctl._core",
    from_py_object
)]
#[derive(Clone)]
pub struct PyPrescribedPerformance {
    pub inner: ArmPpc,
    /// The network size.
    #[pyo3(get)]
    nodes: usize,
    /// ``"predefined"`` (M3) or ``"shifted"`` (M2).
    #[pyo3(get)]
    form: &'static str,
    /// Whether the network term is used.
    #[pyo3(get)]
    use_network: bool,
    /// ``"continue"`` or ``"fallback"``.
    #[pyo3(get)]
    on_bound: &'static str,
}

/// Writes each given value into its slot.
macro_rules! set_given {
    ($($slot:expr => $value:expr),* $(,)?) => {{
        $(if let Some(v) = $value {
            $slot = v;
        })*
    }};
}

/// M2/M3's per-joint gains by keyword: one table for the constructor and `gains`.
type Gain = fn(&mut PpcGains<4>) -> &mut V4;
const PPC_GAINS: [(&str, Gain); 7] = [
    ("k1", |g| &mut g.k1),
    ("k2", |g| &mut g.k2),
    ("r1", |g| &mut g.r1),
    ("r2", |g| &mut g.r2),
    ("h1", |g| &mut g.h1),
    ("h2", |g| &mut g.h2),
    ("gamma", |g| &mut g.gamma),
];

/// Writes keyword `name` into `spec`. A parameter of the other form is checked and unused,
/// as the signature always allowed.
fn set_ppc(spec: &mut PpcSpec, name: &str, v: Arg) -> PyResult<()> {
    use PerformanceForm::{PredefinedTime as Pt, Shifted as Sh};
    if let Some((_, slot)) = PPC_GAINS.iter().find(|(n, _)| *n == name) {
        *slot(&mut spec.gains) = fixed::<4>(name, v, true)?;
        return Ok(());
    }
    let typed = |what: &str| PyTypeError::new_err(format!("{name}: expected {what}"));
    let (g, real) = (&mut spec.gains, || scalar(name, v));
    match (name, &mut spec.form) {
        ("p", _) => g.p = real()?,
        ("delta", _) => g.delta = real()?,
        ("lambda_max", _) => g.lambda_max = real()?,
        ("t_conv", Pt { t_conv: x, .. }) | ("rho0", Sh { rho0: x, .. }) => *x = real()?,
        ("t_shift", Sh { t_shift: x, .. }) => *x = real()?,
        ("phi", Pt { phi: x, .. } | Sh { phi: x, .. }) => *x = real()?,
        ("rho_inf", Pt { rho_inf: x, .. } | Sh { rho_inf: x, .. }) => *x = real()?,
        ("t_conv" | "rho0" | "t_shift", _) => drop(real()?),
        ("width", _) => spec.width = real()?,
        ("tau_max", _) => spec.tau_max = real()?,
        ("nodes", _) => spec.nodes = v.extract().map_err(|_| typed("an integer"))?,
        ("use_network", _) => spec.use_network = v.extract().map_err(|_| typed("a bool"))?,
        ("centre_range", _) => {
            spec.centre_range = v.extract().map_err(|_| typed("a pair (lo, hi)"))?
        }
        _ => {
            let reason = format!("{name}: not a keyword argument of PrescribedPerformance");
            return Err(PyTypeError::new_err(reason));
        }
    }
    Ok(())
}

#[pymethods]
impl PyPrescribedPerformance {
    #[new]
    #[pyo3(signature = (form = "predefined", *, model = None, on_bound = "continue", **kwargs))]
    fn new(
        form: &str,
        model: Option<PySerialArm>,
        on_bound: &str,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let mut spec = PpcSpec::of_form(form)?;
        let mut fallback = (None, None);
        let given = kwargs.into_iter().flat_map(|d| d.iter());
        for (key, v) in given.filter(|(_, v)| !v.is_none()) {
            match key.extract::<String>()?.as_str() {
                "fallback_kp" => fallback.0 = v4("fallback_kp", Some(&v))?,
                "fallback_kd" => fallback.1 = v4("fallback_kd", Some(&v))?,
                name => set_ppc(&mut spec, name, &v)?,
            }
        }
        spec.on_bound = PpcSpec::on_bound_of(on_bound, fallback.0, fallback.1)?;
        let predefined = matches!(spec.form, PerformanceForm::PredefinedTime { .. });
        Ok(Self {
            inner: spec.build(model_of(model))?,
            nodes: spec.nodes,
            form: if predefined { "predefined" } else { "shifted" },
            use_network: spec.use_network,
            on_bound: match spec.on_bound {
                OnBound::Continue => "continue",
                OnBound::Fallback { .. } => "fallback",
            },
        })
    }

    /// The gains: ``k1, k2, r1, r2, h1, h2, gamma`` (4,) each, ``p``, ``delta``,
    /// ``lambda_max``.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut g = self.inner.gains();
        let d = PyDict::new(py);
        for (n, slot) in PPC_GAINS {
            d.set_item(n, svector_to_numpy(py, slot(&mut g)))?;
        }
        d.set_item("p", g.p)?;
        d.set_item("delta", g.delta)?;
        d.set_item("lambda_max", g.lambda_max)?;
        Ok(d)
    }

    /// Bound events of the current run.
    #[getter]
    fn status(&self) -> PyPpcStatus {
        self.inner.status().into()
    }

    /// The initial error ``e(0)`` of the current run.
    #[getter]
    fn initial_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.initial_error())
    }

    /// The error bounds ``(lower, upper)`` at times ``t`` (since the start) for initial error
    /// ``e0`` of one joint: eq. (18) for M3, ``psi e0 -+ rho`` for M2.
    #[pyo3(signature = (t, e0 = 0.0))]
    fn error_bounds<'py>(&self, py: Python<'py>, t: Arg, e0: f64) -> PyResult<Bounds<'py>> {
        let t = crate::convert::vector("t", t)?;
        if !e0.is_finite() {
            return Err(value_err("e0", "must be finite"));
        }
        let form = self.inner.form();
        let (lo, hi): (Vec<f64>, Vec<f64>) = t.iter().map(|t| form.error_bounds(*t, e0)).unzip();
        Ok((to_numpy1(py, lo), to_numpy1(py, hi)))
    }

    /// Restores the state after construction.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "PrescribedPerformance(form={:?}, nodes={}, use_network={})",
            self.form, self.nodes, self.use_network
        )
    }
}

/// One tracking run: the log (``x`` rows ``[q, qd]``, ``u`` the applied torque, N m), the
/// desired trajectory ``q_ref, qd_ref`` at the logged times ``t``, how the run ended, the
/// control samples (all, and those with a torque at its limit) and, for M2/M3, the bound
/// events and ``e(0)`` (``None`` for M1).
#[pyclass(name = "ArmRun", module = "exoctl._core", frozen, get_all)]
pub struct PyArmRun {
    t: Py<PyAny>,
    x: Py<PyAny>,
    u: Py<PyAny>,
    q_ref: Py<PyAny>,
    qd_ref: Py<PyAny>,
    outcome: RunOutcome,
    saturated_samples: usize,
    control_samples: usize,
    ppc_status: Option<PyPpcStatus>,
    initial_error: Option<Py<PyAny>>,
}

impl PyArmRun {
    fn new(py: Python<'_>, run: TrackingRun) -> PyResult<Self> {
        let (summary, log) = (&run.summary, run.log);
        Ok(Self {
            t: to_numpy1(py, log.t).into_any().unbind(),
            x: to_numpy2(py, log.x, 8)?.unbind(),
            u: to_numpy2(py, log.u, 4)?.unbind(),
            q_ref: to_numpy2(py, run.q_ref, 4)?.unbind(),
            qd_ref: to_numpy2(py, run.qd_ref, 4)?.unbind(),
            outcome: RunOutcome::from(summary),
            saturated_samples: summary.saturated_samples,
            control_samples: summary.control_samples,
            ppc_status: run.ppc.map(|(s, _)| s.into()),
            initial_error: run
                .ppc
                .map(|(_, e0)| svector_to_numpy(py, &e0).into_any().unbind()),
        })
    }
}

/// Runs paper 002's tracking loop (section IV.A): the arm `plant` under `controller`
/// (ArmPdGravity or PrescribedPerformance, copied: the object passed keeps its state) on
/// eq. (44)'s trajectory (or `reference`: ``period``, ``offset``, ``cos``, ``sin``), explicit
/// RK4 at `dt`, controller sampled every step, torques clipped to `u_limit`. Omitted values
/// are section IV.A's (``exo_core::papers::p002::TrackingSpec::default``).
#[pyfunction]
#[pyo3(signature = (plant, controller, *, duration = None, dt = None, q0 = None, qd0 = None,
                    u_limit = None, reference = None, log_every = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_arm(
    py: Python<'_>,
    plant: Arg,
    controller: Arg,
    duration: OptArg,
    dt: OptArg,
    q0: OptArg,
    qd0: OptArg,
    u_limit: OptArg,
    reference: Option<&Bound<'_, PyDict>>,
    log_every: Option<usize>,
) -> BindResult<PyArmRun> {
    let plant = plant
        .extract::<PySerialArm>()
        .map_err(|_| PyTypeError::new_err("plant: expected an exoctl.SerialArm"))?
        .inner;
    let mut law = if let Ok(c) = controller.extract::<PyArmPdGravity>() {
        TrackingLaw::Pd(c.inner)
    } else if let Ok(c) = controller.extract::<PyPrescribedPerformance>() {
        TrackingLaw::Ppc(c.inner)
    } else {
        return Err(PyTypeError::new_err(
            "controller: expected exoctl.controllers.ArmPdGravity or PrescribedPerformance",
        )
        .into());
    };
    let mut spec = TrackingSpec::default();
    if let Some(d) = reference {
        spec.reference = trajectory_of(d)?;
    }
    let state = |name: &str, v: OptArg| v.map(|v| fixed::<4>(name, v, false)).transpose();
    set_given!(
        spec.duration => real("duration", duration)?, spec.dt => real("dt", dt)?,
        spec.q0 => state("q0", q0)?, spec.qd0 => state("qd0", qd0)?,
        spec.u_limit => real("u_limit", u_limit)?, spec.log_every => log_every,
    );
    spec.validate()?;
    let run =
        crate::guard::interruptible(py, move || p002::run_tracking(&plant, &mut law, &spec))??;
    Ok(PyArmRun::new(py, run)?)
}

/// Eq. (44) with the keys of `d` overridden (unknown keys are errors).
fn trajectory_of(d: &Bound<'_, PyDict>) -> PyResult<DesiredTrajectory> {
    let mut r = DesiredTrajectory::default();
    for (key, value) in d.iter() {
        let name: String = key.extract()?;
        match name.as_str() {
            "period" => r.period = scalar("reference.period", &value)?,
            "offset" => r.offset = fixed::<4>("reference.offset", &value, true)?,
            "cos" => r.cos = fixed::<4>("reference.cos", &value, true)?,
            "sin" => r.sin = fixed::<4>("reference.sin", &value, true)?,
            _ => {
                return Err(value_err(
                    "reference",
                    format!("unknown key {name:?}; known: period, offset, cos, sin"),
                ))
            }
        }
    }
    Ok(r)
}

/// One interaction run: one row per logged sample of the hand (task plane: ``x, v, x_d,
/// x_c, x_hat, force, damping``), the sEMG stiffness ``k_x``, the subject's ``k_h``, the
/// envelope ``mu_bar`` and the joints (``tau, q, qd, q_c``).
#[pyclass(name = "HriRun", module = "exoctl._core", frozen)]
pub struct PyHriRun {
    log: HriLog,
}

/// Getters copying each logged column out as numpy (1-D for one column).
macro_rules! log_columns {
    ($($name:ident: $cols:literal),* $(,)?) => {
        #[pymethods]
        impl PyHriRun {
            $(
                #[doc = concat!("The logged `", stringify!($name), "`.")]
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    let v = self.log.$name.clone();
                    if $cols == 1 {
                        Ok(to_numpy1(py, v).into_any())
                    } else {
                        to_numpy2(py, v, $cols)
                    }
                }
            )*

            /// ``COMPLETED``, or ``DIVERGED`` (the state became non-finite at
            /// ``diverged_at``).
            #[getter]
            fn status(&self) -> RunStatus {
                match self.log.diverged_at {
                    None => RunStatus::Completed,
                    Some(_) => RunStatus::Diverged,
                }
            }

            /// When the state became non-finite, s (``None`` if it did not).
            #[getter]
            fn diverged_at(&self) -> Option<f64> {
                self.log.diverged_at
            }

            /// Samples at which the inner loop's error reached its bound.
            #[getter]
            fn bound_samples(&self) -> usize {
                self.log.bound_samples
            }
        }
    };
}

log_columns!(
    t: 1, x: 2, v: 2, x_d: 2, x_c: 2, x_hat: 2, force: 2, k_x: 1, k_h: 1, mu_bar: 1,
    damping: 2, tau: 4, q: 4, qd: 4, q_c: 4,
);

/// The keyword arguments of one interaction run besides ``strategy``.
const HRI_KEYS: [&str; 5] = ["subject", "params", "duration", "dt", "nominal_scale"];

/// One run's configuration: the study's set-up for `strategy` with the overrides of
/// :func:`simulate_hri`'s keyword arguments (or a batch entry's: `batch` names them
/// `runs.<key>` in errors; unknown keys are errors).
fn hri_config_of(strategy: &str, kwargs: &Bound<PyDict>, batch: bool) -> BindResult<HriConfig> {
    // A batch entry's errors are ValueErrors naming `runs`, a call's TypeErrors naming the key.
    let err = |k: &str, reason: String| match batch {
        true => value_err(&format!("runs.{k}"), reason),
        false => PyTypeError::new_err(format!("{k}: {reason}")),
    };
    for k in kwargs.keys() {
        let k: String = k.extract()?;
        if !HRI_KEYS.contains(&k.as_str()) {
            let known = format!("known: strategy, {}", HRI_KEYS.join(", "));
            return Err(match batch {
                true => value_err("runs", format!("unknown key {k:?}; {known}")),
                false => err(&k, format!("unexpected keyword argument; {known}")),
            }
            .into());
        }
    }
    let dict = |k: &str| -> PyResult<Option<Bound<'_, PyDict>>> {
        let v = crate::convert::kwarg(kwargs, k)?;
        let v = v.map(|v| v.cast_into::<PyDict>()).transpose();
        v.map_err(|_| err(k, "expected a dict".to_owned()))
    };
    let get = |k: &str| crate::convert::kwarg(kwargs, k);
    let mut cfg = HriConfig::study(strategy.parse::<Strategy>()?, 0);
    for (key, value) in dict("subject")?.iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        let h = &mut cfg.human;
        match name.as_str() {
            "centre" => h.centre = fixed::<2>("subject.centre", &value, false)?,
            "amplitude" => h.amplitude = fixed::<2>("subject.amplitude", &value, true)?,
            "seed" => h.seed = value.extract()?,
            _ => h.set(&name, scalar(&format!("subject.{name}"), &value)?)?,
        }
    }
    for (key, value) in dict("params")?.iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        cfg.params
            .set(&name, scalar(&format!("params.{name}"), &value)?)?;
    }
    cfg.duration = real("duration", get("duration")?.as_ref())?.unwrap_or(cfg.human.period);
    set_given!(
        cfg.dt => real("dt", get("dt")?.as_ref())?,
        cfg.nominal_scale => real("nominal_scale", get("nominal_scale")?.as_ref())?,
    );
    cfg.validate()?;
    Ok(cfg)
}

/// Runs paper 002's interaction loop (section IV.B) for controller ``strategy`` ('C1', 'C2',
/// 'C3') and one simulated subject. ``subject``: overrides of the human (``centre``,
/// ``amplitude``, ``period``, ``k_h0``, ``k_gain``, ``c_lo``, ``c_hi``, ``tremor_rms``,
/// ``seed``); ``params``: overrides of the controllers' parameters; ``duration``, ``dt``,
/// ``nominal_scale``. ``duration`` defaults to one period of the figure eight; omitted values
/// are the study's.
#[pyfunction]
#[pyo3(signature = (strategy, *, log_every = 1, **kwargs))]
pub fn simulate_hri(
    py: Python<'_>,
    strategy: &str,
    log_every: usize,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<PyHriRun> {
    let empty = PyDict::new(py);
    let cfg = hri_config_of(strategy, kwargs.unwrap_or(&empty), false)?;
    let log = crate::guard::interruptible(py, move || interaction::run(&cfg, log_every))??;
    Ok(PyHriRun { log })
}

/// Runs many interaction loops in parallel (rayon); ``runs`` is a list of dicts with the
/// keyword arguments of :func:`simulate_hri` (``strategy`` required). Results in input order,
/// identical to the serial runs whatever the thread count.
#[pyfunction]
#[pyo3(signature = (runs, *, log_every = 1))]
pub fn simulate_hri_batch<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyList>,
    log_every: usize,
) -> BindResult<Vec<PyHriRun>> {
    let mut configs = Vec::with_capacity(runs.len());
    for item in runs.iter() {
        let d = item
            .cast::<PyDict>()
            .map_err(|_| value_err("runs", "expected a list of dicts"))?
            .copy()?;
        let strategy: String = crate::convert::kwarg(&d, "strategy")?
            .ok_or_else(|| value_err("runs", "every run needs a 'strategy'"))?
            .extract()?;
        d.del_item("strategy")?;
        configs.push(hri_config_of(&strategy, &d, true)?);
    }
    let logs =
        crate::guard::interruptible(py, move || interaction::run_batch(&configs, log_every))?;
    Ok(logs
        .into_iter()
        .map(|log| log.map(|log| PyHriRun { log }))
        .collect::<exo_core::Result<_>>()?)
}

/// The study's controller parameters (``exo_core::papers::p002::HriParams::paper``), by the
/// names :func:`simulate_hri`'s ``params`` takes.
#[pyfunction]
pub fn hri_default_params() -> Vec<(&'static str, f64)> {
    HriParams::paper().named()
}

/// The envelope ``mu_f`` of eq. (40)-(41) and the low-pass filter for a recorded
/// ``(n, 8)`` sEMG array sampled at ``rate`` Hz (moving average over ``window`` samples,
/// Butterworth cut-off ``cutoff`` Hz, default the study's). Not normalised.
#[pyfunction]
#[pyo3(signature = (emg, rate, window, cutoff = None))]
pub fn process_emg<'py>(
    py: Python<'py>,
    emg: Arg,
    rate: f64,
    window: usize,
    cutoff: OptArg,
) -> BindResult<Bound<'py, PyArray1<f64>>> {
    let (rows, data) = crate::convert::matrix("emg", emg, CHANNELS)?;
    let settings = EmgSettings {
        rate,
        window,
        cutoff: real("cutoff", cutoff)?.unwrap_or(HriParams::paper().emg_cutoff),
        mu_max: 1.0,
    };
    let mut proc = EmgProcessor::new(settings)?;
    let mut out = vec![0.0; rows];
    proc.process(&data, &mut out)?;
    Ok(to_numpy1(py, out))
}

/// Eq. (42)-(43): the admittance stiffness ``K_x`` for normalised envelopes ``mu_bar``
/// (``varphi``, ``k_min``, ``k_max`` default to the study's).
#[pyfunction]
#[pyo3(signature = (mu_bar, *, varphi = None, k_min = None, k_max = None))]
pub fn emg_stiffness<'py>(
    py: Python<'py>,
    mu_bar: Arg,
    varphi: OptArg,
    k_min: OptArg,
    k_max: OptArg,
) -> BindResult<Bound<'py, PyArray1<f64>>> {
    let m = crate::convert::vector("mu_bar", mu_bar)?;
    let mut s = HriParams::paper().stiffness;
    set_given!(
        s.varphi => real("varphi", varphi)?,
        s.k_min => real("k_min", k_min)?,
        s.k_max => real("k_max", k_max)?,
    );
    let map = StiffnessMap::new(s.varphi, s.k_min, s.k_max)?;
    Ok(to_numpy1(py, m.iter().map(|v| map.stiffness(*v)).collect()))
}

/// Synthetic 8-channel sEMG (rows of 8) for the co-contraction levels ``c`` (one per sample):
/// amplitude-modulated Gaussian noise, channel gains and noise from ``seed`` (``rest`` and
/// ``noise`` default to the study's).
#[pyfunction]
#[pyo3(signature = (c, *, seed = 0, rest = None, noise = None))]
pub fn synthesize_emg<'py>(
    py: Python<'py>,
    c: Arg,
    seed: u64,
    rest: OptArg,
    noise: OptArg,
) -> BindResult<Bound<'py, PyAny>> {
    let c = crate::convert::vector("c", c)?;
    let p = HriParams::paper();
    let mut synth = EmgSynth::new(
        real("rest", rest)?.unwrap_or(p.emg_rest),
        real("noise", noise)?.unwrap_or(p.emg_noise),
        seed,
    )?;
    let mut out = Vec::with_capacity(c.len() * CHANNELS);
    for v in c.iter() {
        out.extend_from_slice(synth.sample(*v).as_slice());
    }
    Ok(to_numpy2(py, out, CHANNELS)?)
}

/// The figure-eight start point (task plane) of the study's start pose.
#[pyfunction]
pub fn hri_start_point() -> (f64, f64) {
    let p = interaction::start_point();
    (p[0], p[1])
}

/// Benchmark helper: wall seconds for `steps` control samples of the robot side of
/// `strategy`, timed in Rust (``exo_core::papers::p002::interaction::time_controller``).
#[pyfunction]
#[pyo3(signature = (strategy, steps = 10_000))]
pub fn time_hri_step(py: Python<'_>, strategy: &str, steps: usize) -> BindResult<f64> {
    let strategy = strategy.parse::<Strategy>()?;
    Ok(py.detach(move || interaction::time_controller(strategy, steps))?)
}

/// The robot side of paper 002's interaction controller, for a device loop: one call per
/// control sample with the measured joint state, handle force and 8-channel sEMG sample
/// (eq. (40)-(43), (38), (3), (5) and M3's (36)).
///
/// ``strategy``: 'C1', 'C2' or 'C3'; ``params``: overrides of ``exoctl.hri.DEFAULT_PARAMS``
/// (set ``emg_mu_max`` from a calibration trial on real data; 0 calibrates on a simulated
/// subject of seed ``seed``); ``q0``: the start pose (the CLIK and the admittance start at its
/// task point); ``dt``: the control period, s; ``nominal_scale``: M3's nominal model.
#[pyclass(name = "InteractionController", module = "exoctl._core")]
pub struct PyInteractionController {
    inner: HriController,
    dt: f64,
}

array_methods!(PyInteractionController {
    /// The admittance output ``x_c`` (2,), m.
    #[getter]
    fn x_c() = |c| *c.admittance().position();
    /// The intention estimate ``x_hat_d`` (2,), m (C3; the start point otherwise).
    #[getter]
    fn x_hat() = |c| c.intention_estimate().0;
    /// The CLIK's joint command ``q_c`` (4,), rad.
    #[getter]
    fn q_c() = |c| *c.clik().position();
    /// ``K_x`` of the last sample (C3), N/m.
    #[getter]
    fn stiffness() = |c| c.stiffness();
    /// The normalised sEMG envelope of the last sample.
    #[getter]
    fn envelope() = |c| c.envelope();
    ;;
    #[new]
    #[pyo3(signature = (strategy, *, params = None, q0 = None, dt = None, nominal_scale = None,
                        seed = 0))]
    fn new(
        py: Python<'_>,
        strategy: &str,
        params: Option<&Bound<'_, PyDict>>,
        q0: OptArg,
        dt: OptArg,
        nominal_scale: OptArg,
        seed: u64,
    ) -> BindResult<Self> {
        let (kwargs, subject) = (PyDict::new(py), PyDict::new(py));
        subject.set_item("seed", seed)?;
        kwargs.set_item("subject", subject)?;
        kwargs.set_item("params", params)?;
        kwargs.set_item("dt", dt)?;
        kwargs.set_item("nominal_scale", nominal_scale)?;
        let mut cfg = hri_config_of(strategy, &kwargs, false)?;
        if let Some(q) = q0 {
            cfg.q0 = fixed::<4>("q0", q, false)?;
        }
        Ok(Self {
            inner: HriController::new(&cfg)?,
            dt: cfg.dt,
        })
    }

    /// One sample at ``t``: ``q, qd`` (4,), ``force`` (2,) N in the task plane, ``emg`` (8,).
    /// Returns the saturated joint torque (4,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Arg,
        qd: Arg,
        force: Arg,
        emg: Arg,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = finite_t(t)?;
        let q = fixed::<4>("q", q, false)?;
        let qd = fixed::<4>("qd", qd, false)?;
        let f = fixed::<2>("force", force, false)?;
        let e = fixed::<CHANNELS>("emg", emg, false)?;
        let tau = self.inner.step(t, self.dt, &q, &qd, &f, &e);
        Ok(svector_to_numpy(py, &tau))
    }

});

/// Registers the wing's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ARM_Q0", p002::Q0)?;
    m.add("HRI_START_POSE", interaction::START_POSE)?;
    crate::convert::add_to_module!(m;
        PyArmPdGravity, PyPrescribedPerformance, PyPpcStatus, PyArmRun, PyHriRun,
        PyInteractionController;
        simulate_arm, simulate_hri, simulate_hri_batch, hri_default_params, process_emg,
        emg_stiffness, synthesize_emg, hri_start_point, time_hri_step)
}
