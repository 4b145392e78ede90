//! `exoctl.controllers`: the five laws of paper 001, one pyclass each, written once by
//! [`law_class!`] (struct, gains table, `paper()`, `step`, `reset`, ...); only each
//! constructor's keywords are the law's own. The classes are registered with the core's
//! registry names (`papers::p001::LawKind`) as `_core.LAWS`, which `controllers.ALL` reads.
//! Users' docs: `_core.pyi`.

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, Controller, CtSmc,
    CtSmcGains, CtSuperTwisting, CtSuperTwistingGains, Discretisation, MotorLoopGains,
    MotorReference, PdGravity, PdGravityGains, Pid, PidGains, RealisationSpec, Sampled,
    SwitchingFeedforward, CASCADE_STATES,
};
use exo_core::model::SeaLeg;
use exo_core::papers::p001::{Law, LawKind};
use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{core_err, fixed, positive, svector_to_numpy, value_err};
use crate::reference::joint_sample;
use crate::sea_leg::PySeaLeg;

/// A pair of gains from a scalar or a pair; `None` gives `default`.
fn pair(
    name: &str,
    obj: Option<&Bound<'_, PyAny>>,
    default: Vector2<f64>,
) -> PyResult<Vector2<f64>> {
    obj.map_or(Ok(default), |v| fixed::<2>(name, v, true))
}

fn model_of(model: Option<PySeaLeg>) -> SeaLeg {
    model.map(|m| m.inner).unwrap_or_else(SeaLeg::paper)
}

/// A cascade's realisation and discretisation keywords (rules and defaults: the core's
/// [`Discretisation::from_name`] and [`RealisationSpec::resolve`]).
fn settings(
    spec: RealisationSpec<'_>,
    discretisation: &str,
    period: Option<f64>,
    default: MotorReference,
) -> PyResult<(MotorReference, Discretisation)> {
    let d = Discretisation::from_name(discretisation, period).map_err(core_err)?;
    Ok((spec.resolve(default).map_err(core_err)?, d))
}

/// How a cascaded law realises ``q_m^des'`` and ``q_m^des''`` (its ``motor_reference``).
#[pyclass(name = "MotorReference", module = "exoctl._core", frozen, get_all, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMotorReference {
    kind: &'static str,
    order: Option<usize>,
    bandwidth: Option<f64>,
    lipschitz: Option<f64>,
}

impl From<MotorReference> for PyMotorReference {
    fn from(r: MotorReference) -> Self {
        let (order, bandwidth, lipschitz) = match r {
            MotorReference::Analytic => (None, None, None),
            MotorReference::CommandFilter { order, bandwidth } => {
                (Some(order), Some(bandwidth), None)
            }
            MotorReference::Levant { order, lipschitz } => (Some(order), None, Some(lipschitz)),
        };
        Self {
            kind: r.kind(),
            order,
            bandwidth,
            lipschitz,
        }
    }
}

#[pymethods]
impl PyMotorReference {
    fn __repr__(&self) -> String {
        format!(
            "MotorReference(kind={:?}, order={:?}, bandwidth={:?}, lipschitz={:?})",
            self.kind, self.order, self.bandwidth, self.lipschitz
        )
    }
}

/// A short label of a realisation for tables and titles.
fn realisation_label(r: &MotorReference, d: Discretisation) -> String {
    let label = match *r {
        MotorReference::Analytic => "analytic q_m^des derivatives".to_string(),
        MotorReference::CommandFilter { order, bandwidth } => {
            format!("order-{order} command filter at {bandwidth} rad/s")
        }
        MotorReference::Levant { order, lipschitz } => {
            format!("order-{order} Levant differentiator, L={lipschitz:e}")
        }
    };
    match d {
        Discretisation::Explicit => label,
        Discretisation::Implicit { period } => {
            format!("{label}, implicit super-twisting at h={period} s")
        }
    }
}

/// The getters of a cascaded law's realisation.
macro_rules! realisation_methods {
    ($py_ty:ident) => {
        #[pymethods]
        impl $py_ty {
            /// How ``q_m^des'`` and ``q_m^des''`` are realised: ``kind`` (``"analytic"``,
            /// ``"filter"``, ``"levant"``) and its ``order`` and ``bandwidth`` (rad/s) or
            /// ``lipschitz`` (``None`` where the kind has none).
            #[getter]
            fn motor_reference(&self) -> PyMotorReference {
                self.inner.law().realisation().into()
            }

            /// The realisation as a short label (recorded in a result's ``setting``), with
            /// the discretisation when it is implicit.
            #[getter]
            fn realisation(&self) -> String {
                let law = self.inner.law();
                realisation_label(&law.realisation(), law.discretisation())
            }

            /// ``"explicit"`` or ``"implicit"`` (backward-Euler super-twisting terms).
            #[getter]
            fn discretisation(&self) -> &'static str {
                self.inner.law().discretisation().kind()
            }
        }
    };
}

/// One law's pyclass: `$py` wraps `Sampled<$law, $nc>` as Python's `$name`;
/// `|g| { "key": value, .. }` is its gains table (the `gains` getter and `repr`).
macro_rules! law_class {
    ($(#[$doc:meta])* $py:ident($name:tt, $law:ty, $nc:expr)
     gains |$g:ident| { $($key:literal: $val:expr),* $(,)? }) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "exoctl._core", from_py_object)]
        #[derive(Clone)]
        pub struct $py {
            pub inner: Sampled<$law, $nc>,
        }

        impl $py {
            fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
                let $g = self.inner.law().gains();
                vec![$(($key, $val)),*]
            }

            fn built(law: exo_core::Result<$law>) -> PyResult<Self> {
                Ok(Self { inner: sampled(law.map_err(core_err)?) })
            }
        }

        #[pymethods]
        impl $py {
            /// The paper's preset (Table 4 gains, Table 2 model, 50 N m limit).
            #[staticmethod]
            fn paper() -> Self {
                Self { inner: sampled(<$law>::paper()) }
            }

            /// The gains, as a dict of (2,) arrays keyed by the constructor's argument names.
            #[getter]
            fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                for (name, v) in self.gain_items() {
                    d.set_item(name, svector_to_numpy(py, &v))?;
                }
                Ok(d)
            }

            /// Output limit per joint, N m, shape (2,).
            #[getter]
            fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                svector_to_numpy(py, self.inner.law().tau_max())
            }

            /// Internal states of the sampled controller (integrators), shape (NC,).
            #[getter]
            fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                PyArray1::from_slice(py, self.inner.state().as_slice())
            }

            /// One control step: `y` the measured state (8,), `reference` rows q, qd[, qdd,
            /// qddd, qdddd] of shape (k, 2) (missing rows are zero). Internal states advance
            /// by forward Euler over the time since the previous call. Returns the saturated
            /// torque command (2,).
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                y: &Bound<'py, PyAny>,
                reference: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                if !t.is_finite() {
                    return Err(value_err("t", "must be finite"));
                }
                let y = fixed::<8>("y", y, false)?;
                let r = joint_sample(reference)?;
                Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
            }

            /// Restores the initial internal state.
            fn reset(&mut self) {
                self.inner.reset();
            }

            /// ``"ok"``, or ``"held"`` when the latest ``step`` met a non-finite value inside
            /// the law (its command, or its states after a time jump): the states were not
            /// advanced and the last finite command (zero before the first) was returned.
            #[getter]
            fn step_status(&self) -> &'static str {
                if self.inner.last_step_held() { "held" } else { "ok" }
            }

            /// Steps since the last reset that held the last finite command.
            #[getter]
            fn held_steps(&self) -> usize {
                self.inner.held_steps()
            }

            fn __repr__(&self) -> String {
                let body: Vec<String> = self
                    .gain_items()
                    .iter()
                    .map(|(n, v)| format!("{n}=[{}, {}]", v[0], v[1]))
                    .collect();
                format!("{}({})", $name, body.join(", "))
            }
        }
    };
}

law_class! {
    /// PD with gravity compensation, paper 001 eq. (5) (docs: `_core.pyi`).
    PyPdGravity("PdGravity", PdGravity, 0)
    gains |g| { "kp": g.kp, "kd": g.kd, "motor_damping": g.motor_damping }
}

#[pymethods]
impl PyPdGravity {
    #[new]
    #[pyo3(signature = (kp, kd, motor_damping = None, model = None, tau_max = 50.0))]
    fn new(
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        motor_damping: Option<&Bound<'_, PyAny>>,
        model: Option<PySeaLeg>,
        tau_max: f64,
    ) -> PyResult<Self> {
        let gains = PdGravityGains {
            kp: fixed::<2>("kp", kp, true)?,
            kd: fixed::<2>("kd", kd, true)?,
            motor_damping: pair("motor_damping", motor_damping, Vector2::zeros())?,
        };
        Self::built(PdGravity::new(
            gains,
            model_of(model),
            positive("tau_max", tau_max)?,
        ))
    }

    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().kp)
    }

    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().kd)
    }

    #[getter]
    fn motor_damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().motor_damping)
    }

    #[getter]
    fn model(&self) -> PySeaLeg {
        PySeaLeg {
            inner: *self.inner.law().model(),
        }
    }
}

law_class! {
    /// PID, paper 001 eq. (11)-(12), conditional-integration anti-windup.
    PyPid("Pid", Pid, 2)
    gains |g| { "kp": g.kp, "ki": g.ki, "kd": g.kd }
}

#[pymethods]
impl PyPid {
    #[new]
    #[pyo3(signature = (kp, ki, kd, tau_max = 50.0))]
    fn new(
        kp: &Bound<'_, PyAny>,
        ki: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        tau_max: f64,
    ) -> PyResult<Self> {
        let gains = PidGains {
            kp: fixed::<2>("kp", kp, true)?,
            ki: fixed::<2>("ki", ki, true)?,
            kd: fixed::<2>("kd", kd, true)?,
        };
        Self::built(Pid::new(gains, positive("tau_max", tau_max)?))
    }
}

law_class! {
    /// Computed-torque sliding mode control, paper 001 eq. (17)-(26).
    PyCtSmc("CtSmc", CtSmc, CASCADE_STATES)
    gains |g| {
        "k": g.k, "lambda_": g.lambda, "kp_motor": g.motor.kp, "kv_motor": g.motor.kv,
        "phi": Vector2::repeat(g.phi),
    }
}
realisation_methods!(PyCtSmc);

#[pymethods]
impl PyCtSmc {
    #[new]
    #[pyo3(signature = (k = None, lambda_ = None, kp_motor = None, kv_motor = None, phi = None, model = None, tau_max = 50.0, motor_reference = None, reference_order = None, bandwidth = None, lipschitz = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        k: Option<&Bound<'_, PyAny>>,
        lambda_: Option<&Bound<'_, PyAny>>,
        kp_motor: Option<&Bound<'_, PyAny>>,
        kv_motor: Option<&Bound<'_, PyAny>>,
        phi: Option<&Bound<'_, PyAny>>,
        model: Option<PySeaLeg>,
        tau_max: f64,
        motor_reference: Option<&str>,
        reference_order: Option<i64>,
        bandwidth: Option<f64>,
        lipschitz: Option<f64>,
    ) -> PyResult<Self> {
        let spec = RealisationSpec {
            kind: motor_reference,
            order: reference_order,
            bandwidth,
            lipschitz,
        };
        let (realisation, _) = settings(spec, "explicit", None, CtSmc::DEFAULT_REALISATION)?;
        let p = CtSmcGains::paper();
        // One boundary layer for both joints; `gains` reports it as a pair like every gain,
        // so a pair of equal values is accepted too (params round-trip into the constructor).
        let phi = pair("phi", phi, Vector2::repeat(p.phi))?;
        if phi[0] != phi[1] {
            return Err(value_err(
                "phi",
                "one boundary layer for both joints (equal values)",
            ));
        }
        let gains = CtSmcGains {
            k: pair("k", k, p.k)?,
            lambda: pair("lambda_", lambda_, p.lambda)?,
            phi: positive("phi", phi[0])?,
            motor: MotorLoopGains {
                kp: pair("kp_motor", kp_motor, p.motor.kp)?,
                kv: pair("kv_motor", kv_motor, p.motor.kv)?,
            },
        };
        Self::built(
            CtSmc::new(gains, model_of(model), positive("tau_max", tau_max)?)
                .and_then(|l| l.with_realisation(realisation)),
        )
    }
}

law_class! {
    /// Computed-torque super-twisting sliding mode control, paper 001 eq. (27)-(33).
    PyCtSuperTwisting("CtSuperTwisting", CtSuperTwisting, CASCADE_STATES)
    gains |g| {
        "k1": g.k1, "k2": g.k2, "lambda_": g.lambda, "kp_motor": g.motor.kp,
        "kv_motor": g.motor.kv,
    }
}
realisation_methods!(PyCtSuperTwisting);

#[pymethods]
impl PyCtSuperTwisting {
    #[new]
    #[pyo3(signature = (k1 = None, k2 = None, lambda_ = None, kp_motor = None, kv_motor = None, sqrt_floor = 1e-6, feedforward = "full", model = None, tau_max = 50.0, motor_reference = None, reference_order = None, bandwidth = None, lipschitz = None, discretisation = "explicit", period = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        k1: Option<&Bound<'_, PyAny>>,
        k2: Option<&Bound<'_, PyAny>>,
        lambda_: Option<&Bound<'_, PyAny>>,
        kp_motor: Option<&Bound<'_, PyAny>>,
        kv_motor: Option<&Bound<'_, PyAny>>,
        sqrt_floor: f64,
        feedforward: &str,
        model: Option<PySeaLeg>,
        tau_max: f64,
        motor_reference: Option<&str>,
        reference_order: Option<i64>,
        bandwidth: Option<f64>,
        lipschitz: Option<f64>,
        discretisation: &str,
        period: Option<f64>,
    ) -> PyResult<Self> {
        let spec = RealisationSpec {
            kind: motor_reference,
            order: reference_order,
            bandwidth,
            lipschitz,
        };
        let (realisation, discretisation) = settings(
            spec,
            discretisation,
            period,
            CtSuperTwisting::DEFAULT_REALISATION,
        )?;
        let p = CtSuperTwistingGains::paper();
        let feedforward = match feedforward {
            "full" => SwitchingFeedforward::Full,
            "value" => SwitchingFeedforward::ValueOnly,
            _ => {
                return Err(value_err(
                    "feedforward",
                    format!("unknown mode {feedforward:?}; expected 'full' or 'value'"),
                ))
            }
        };
        let gains = CtSuperTwistingGains {
            k1: pair("k1", k1, p.k1)?,
            k2: pair("k2", k2, p.k2)?,
            lambda: pair("lambda_", lambda_, p.lambda)?,
            sqrt_floor: positive("sqrt_floor", sqrt_floor)?,
            motor: MotorLoopGains {
                kp: pair("kp_motor", kp_motor, p.motor.kp)?,
                kv: pair("kv_motor", kv_motor, p.motor.kv)?,
            },
            feedforward,
        };
        Self::built(
            CtSuperTwisting::new(gains, model_of(model), positive("tau_max", tau_max)?)
                .and_then(|l| l.with_realisation(realisation))
                .and_then(|l| l.with_discretisation(discretisation)),
        )
    }
}

law_class! {
    /// Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49).
    PyBacksteppingSuperTwisting("BacksteppingSuperTwisting", BacksteppingSuperTwisting, CASCADE_STATES)
    gains |g| { "kd": g.kd, "lambda_": g.lambda, "k1": g.k1, "k2": g.k2 }
}
realisation_methods!(PyBacksteppingSuperTwisting);

#[pymethods]
impl PyBacksteppingSuperTwisting {
    #[new]
    #[pyo3(signature = (kd = None, lambda_ = None, k1 = None, k2 = None, model = None, tau_max = 50.0, motor_reference = None, reference_order = None, bandwidth = None, lipschitz = None, discretisation = "explicit", period = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kd: Option<&Bound<'_, PyAny>>,
        lambda_: Option<&Bound<'_, PyAny>>,
        k1: Option<&Bound<'_, PyAny>>,
        k2: Option<&Bound<'_, PyAny>>,
        model: Option<PySeaLeg>,
        tau_max: f64,
        motor_reference: Option<&str>,
        reference_order: Option<i64>,
        bandwidth: Option<f64>,
        lipschitz: Option<f64>,
        discretisation: &str,
        period: Option<f64>,
    ) -> PyResult<Self> {
        let spec = RealisationSpec {
            kind: motor_reference,
            order: reference_order,
            bandwidth,
            lipschitz,
        };
        let default = BacksteppingSuperTwisting::DEFAULT_REALISATION;
        let (realisation, discretisation) = settings(spec, discretisation, period, default)?;
        let p = BacksteppingSuperTwistingGains::paper();
        let gains = BacksteppingSuperTwistingGains {
            kd: pair("kd", kd, p.kd)?,
            lambda: pair("lambda_", lambda_, p.lambda)?,
            k1: pair("k1", k1, p.k1)?,
            k2: pair("k2", k2, p.k2)?,
        };
        Self::built(
            BacksteppingSuperTwisting::new(gains, model_of(model), positive("tau_max", tau_max)?)
                .and_then(|l| l.with_realisation(realisation))
                .and_then(|l| l.with_discretisation(discretisation)),
        )
    }
}

/// The registry: the law of a controller object (one dispatch per run, outside the loop),
/// and `register`, which adds the five classes, `MotorReference`, `LAWS` (the
/// `(registry name, class)` pairs in the order of `LawKind::ALL`) and `CASCADE_LAWS`.
macro_rules! registry {
    ($($kind:ident => $py:ident),* $(,)?) => {
        /// The registry law of a controller object.
        pub fn law_of(obj: &Bound<'_, PyAny>) -> PyResult<Law> {
            $(if let Ok(c) = obj.extract::<$py>() {
                return Ok(Law::$kind(*c.inner.law()));
            })*
            Err(PyTypeError::new_err("controller: expected a controller from exoctl.controllers"))
        }

        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            m.add_class::<PyMotorReference>()?;
            $(m.add_class::<$py>()?;)*
            let class = |kind: LawKind| match kind {
                $(LawKind::$kind => m.py().get_type::<$py>(),)*
            };
            let laws: Vec<_> = LawKind::ALL.into_iter().map(|k| (k.name(), class(k))).collect();
            m.add("LAWS", laws)?;
            let cascades = LawKind::ALL.into_iter().filter(|k| k.is_cascade()).map(class);
            m.add("CASCADE_LAWS", cascades.collect::<Vec<_>>())
        }
    };
}

registry! {
    PdGravity => PyPdGravity,
    Pid => PyPid,
    CtSmc => PyCtSmc,
    CtSuperTwisting => PyCtSuperTwisting,
    Backstepping => PyBacksteppingSuperTwisting,
}
