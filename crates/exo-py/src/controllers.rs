//! `exoctl.controllers`: the control laws of paper 001, one pyclass each.
//!
//! Each class wraps the law's sampled form (`Sampled<Law, NC>`) so that `step` can be called
//! from a device loop; `exoctl.simulate` copies the law out and runs it sampled or in
//! continuous time. Gains are keyword arguments named after the paper's symbols (`lambda_`
//! because `lambda` is a Python keyword); a scalar applies to both joints, a pair is
//! `(hip, knee)`.

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, Controller, CtSmc,
    CtSmcGains, CtSuperTwisting, CtSuperTwistingGains, Discretisation, MotorLoopGains,
    MotorReference, PdGravity, PdGravityGains, Pid, PidGains, RealisationSpec, Sampled,
    SwitchingFeedforward, CASCADE_STATES,
};
use exo_core::model::SeaLeg;
use nalgebra::Vector2;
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
    match obj {
        Some(v) => fixed::<2>(name, v, true),
        None => Ok(default),
    }
}

fn model_of(model: Option<PySeaLeg>) -> SeaLeg {
    model.map(|m| m.inner).unwrap_or_else(SeaLeg::paper)
}

fn gains_dict<'py>(
    py: Python<'py>,
    items: &[(&str, Vector2<f64>)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in items {
        d.set_item(*name, svector_to_numpy(py, v))?;
    }
    Ok(d)
}

fn step_checked<C: Controller<8, 2, Reference = exo_core::reference::JointTrajectory<2>>>(
    c: &mut C,
    t: f64,
    y: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
) -> PyResult<Vector2<f64>> {
    if !t.is_finite() {
        return Err(value_err("t", "must be finite"));
    }
    let y = fixed::<8>("y", y, false)?;
    let r = joint_sample(reference)?;
    Ok(c.step(t, &y, &r))
}

/// The realisation the keywords name (the rules and defaults are the core's,
/// [`RealisationSpec::resolve`]).
fn realisation_of(
    kind: Option<&str>,
    order: Option<i64>,
    bandwidth: Option<f64>,
    lipschitz: Option<f64>,
    default: MotorReference,
) -> PyResult<MotorReference> {
    let spec = RealisationSpec {
        kind,
        order,
        bandwidth,
        lipschitz,
    };
    spec.resolve(default).map_err(core_err)
}

/// `{"kind": ..., "order": ..., "bandwidth" | "lipschitz": ...}`.
fn realisation_dict<'py>(py: Python<'py>, r: &MotorReference) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", r.kind())?;
    match *r {
        MotorReference::Analytic => {}
        MotorReference::CommandFilter { order, bandwidth } => {
            d.set_item("order", order)?;
            d.set_item("bandwidth", bandwidth)?;
        }
        MotorReference::Levant { order, lipschitz } => {
            d.set_item("order", order)?;
            d.set_item("lipschitz", lipschitz)?;
        }
    }
    Ok(d)
}

/// A short label of a realisation for tables and titles.
fn realisation_label(r: &MotorReference) -> String {
    match *r {
        MotorReference::Analytic => "analytic q_m^des derivatives".to_string(),
        MotorReference::CommandFilter { order, bandwidth } => {
            format!("order-{order} command filter at {bandwidth} rad/s")
        }
        MotorReference::Levant { order, lipschitz } => {
            format!("order-{order} Levant differentiator, L={lipschitz:e}")
        }
    }
}

/// Getters of a cascaded law's realisation.
macro_rules! realisation_methods {
    ($py_ty:ident) => {
        #[pymethods]
        impl $py_ty {
            /// How ``q_m^des'`` and ``q_m^des''`` are realised: a dict with ``kind``
            /// (``"analytic"``, ``"filter"``, ``"levant"``) and its ``order`` and ``bandwidth``
            /// (rad/s) or ``lipschitz``.
            #[getter]
            fn motor_reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                realisation_dict(py, &self.inner.law().realisation())
            }

            /// The realisation as a short label (recorded in a result's ``setting``), with
            /// the discretisation when it is implicit.
            #[getter]
            fn realisation(&self) -> String {
                let law = self.inner.law();
                let label = realisation_label(&law.realisation());
                match law.discretisation() {
                    Discretisation::Explicit => label,
                    Discretisation::Implicit { period } => {
                        format!("{label}, implicit super-twisting at h={period} s")
                    }
                }
            }

            /// ``"explicit"`` or ``"implicit"`` (backward-Euler super-twisting terms).
            #[getter]
            fn discretisation(&self) -> &'static str {
                self.inner.law().discretisation().kind()
            }
        }
    };
}

fn repr(name: &str, items: &[(&str, Vector2<f64>)]) -> String {
    let body: Vec<String> = items
        .iter()
        .map(|(n, v)| format!("{n}=[{}, {}]", v[0], v[1]))
        .collect();
    format!("{name}({})", body.join(", "))
}

/// Methods every controller class shares: `paper()`, `gains`, `tau_max`, `step`, `reset`,
/// `state`, `__repr__`.
macro_rules! common_methods {
    ($py_ty:ident, $law:ty, $label:literal) => {
        #[pymethods]
        impl $py_ty {
            /// The paper's preset (Table 4 gains, Table 2 model, 50 N m limit).
            #[staticmethod]
            fn paper() -> Self {
                Self {
                    inner: sampled(<$law>::paper()),
                }
            }

            /// The gains, as a dict of (2,) arrays keyed by the constructor's argument names.
            #[getter]
            fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                gains_dict(py, &self.gain_items())
            }

            /// Output limit per joint, N m, shape (2,).
            #[getter]
            fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
                svector_to_numpy(py, self.inner.law().tau_max())
            }

            /// Internal states of the sampled controller (integrators), shape (NC,).
            #[getter]
            fn state<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
                numpy::PyArray1::from_slice(py, self.inner.state().as_slice())
            }

            /// One control step: `y` the measured state (8,), `reference` rows q, qd[, qdd,
            /// qddd, qdddd] of shape (k, 2) (missing rows are zero). Internal states advance by
            /// forward Euler over the time since the previous call. Returns the saturated
            /// torque command (2,).
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                y: &Bound<'py, PyAny>,
                reference: &Bound<'py, PyAny>,
            ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
                let u = step_checked(&mut self.inner, t, y, reference)?;
                Ok(svector_to_numpy(py, &u))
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
                if self.inner.last_step_held() {
                    "held"
                } else {
                    "ok"
                }
            }

            /// Steps since the last reset that held the last finite command.
            #[getter]
            fn held_steps(&self) -> usize {
                self.inner.held_steps()
            }

            fn __repr__(&self) -> String {
                repr($label, &self.gain_items())
            }
        }
    };
}

/// PD with gravity compensation, paper 001 eq. (5): ``tau = Kp e + Kd e' + g(q_e)``,
/// ``e = q_e^des - q_e``. ``motor_damping`` (default 0, the paper's law) adds
/// ``-D_m (q_m' - q_e^des')``, damping on the motor side of the spring; it is not in the paper.
#[pyclass(name = "PdGravity", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyPdGravity {
    pub inner: Sampled<PdGravity, 0>,
}

impl PyPdGravity {
    fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
        let g = self.inner.law().gains();
        vec![
            ("kp", g.kp),
            ("kd", g.kd),
            ("motor_damping", g.motor_damping),
        ]
    }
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
        let law = PdGravity::new(gains, model_of(model), positive("tau_max", tau_max)?)
            .map_err(core_err)?;
        Ok(Self {
            inner: sampled(law),
        })
    }

    /// Proportional gains, shape (2,).
    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().kp)
    }

    /// Derivative gains, shape (2,).
    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().kd)
    }

    /// Motor-side damping, shape (2,) (0 in the paper's law).
    #[getter]
    fn motor_damping<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.law().gains().motor_damping)
    }

    /// The controller's model of the leg.
    #[getter]
    fn model(&self) -> PySeaLeg {
        PySeaLeg {
            inner: *self.inner.law().model(),
        }
    }
}
common_methods!(PyPdGravity, PdGravity, "PdGravity");

/// PID, paper 001 eq. (11)-(12): ``tau = Kp e + Kd e' + Ki xi``, ``xi' = e``,
/// ``e = q_e^des - q_e``, no gravity compensation. Anti-windup by conditional integration
/// (the integral of a joint is frozen while its command saturates in the error's direction).
#[pyclass(name = "Pid", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyPid {
    pub inner: Sampled<Pid, 2>,
}

impl PyPid {
    fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
        let g = self.inner.law().gains();
        vec![("kp", g.kp), ("ki", g.ki), ("kd", g.kd)]
    }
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
        let law = Pid::new(gains, positive("tau_max", tau_max)?).map_err(core_err)?;
        Ok(Self {
            inner: sampled(law),
        })
    }
}
common_methods!(PyPid, Pid, "Pid");

/// Computed-torque sliding mode control, paper 001 eq. (17)-(26): link law
/// ``u_d = M (q_des'' - Lambda e' - k sat(s/phi)) + C q' + g``, ``s = e' + Lambda e``,
/// ``e = q_e - q_des``; motor reference ``q_m^des = K^-1 u_d + q_e``; motor loop
/// ``tau = J q_m^des'' - Kv e_m' - Kp e_m + B q_m' + K (q_m - q_e)``. ``phi``: boundary
/// layer (not given in the paper; default 0.01 rad/s).
#[pyclass(name = "CtSmc", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyCtSmc {
    pub inner: Sampled<CtSmc, CASCADE_STATES>,
}

impl PyCtSmc {
    fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
        let g = self.inner.law().gains();
        vec![
            ("k", g.k),
            ("lambda_", g.lambda),
            ("kp_motor", g.motor.kp),
            ("kv_motor", g.motor.kv),
            ("phi", Vector2::repeat(g.phi)),
        ]
    }
}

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
        let realisation = realisation_of(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
            CtSmc::DEFAULT_REALISATION,
        )?;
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
        let law = CtSmc::new(gains, model_of(model), positive("tau_max", tau_max)?)
            .and_then(|l| l.with_realisation(realisation))
            .map_err(core_err)?;
        Ok(Self {
            inner: sampled(law),
        })
    }
}
common_methods!(PyCtSmc, CtSmc, "CtSmc");
realisation_methods!(PyCtSmc);

/// Computed-torque super-twisting sliding mode control, paper 001 eq. (27)-(33):
/// ``u = M (q_des'' - Lambda e' + v) + C q' + g`` with ``v = -k1 |s|^(1/2) sign(s) + z``,
/// ``z' = -k2 sign(s)``; the motor reference and loop as CtSmc. ``sqrt_floor`` regularises the
/// derivatives of ``|s|^(1/2)`` fed forward to the motor loop (default 1e-6 rad/s).
#[pyclass(name = "CtSuperTwisting", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyCtSuperTwisting {
    pub inner: Sampled<CtSuperTwisting, CASCADE_STATES>,
}

impl PyCtSuperTwisting {
    fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
        let g = self.inner.law().gains();
        vec![
            ("k1", g.k1),
            ("k2", g.k2),
            ("lambda_", g.lambda),
            ("kp_motor", g.motor.kp),
            ("kv_motor", g.motor.kv),
        ]
    }
}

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
        let discretisation = Discretisation::from_name(discretisation, period).map_err(core_err)?;
        let realisation = realisation_of(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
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
        let law = CtSuperTwisting::new(gains, model_of(model), positive("tau_max", tau_max)?)
            .and_then(|l| l.with_realisation(realisation))
            .and_then(|l| l.with_discretisation(discretisation))
            .map_err(core_err)?;
        Ok(Self {
            inner: sampled(law),
        })
    }
}
common_methods!(PyCtSuperTwisting, CtSuperTwisting, "CtSuperTwisting");
realisation_methods!(PyCtSuperTwisting);

/// Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49):
/// ``q_m^des = q_e + K^-1 [M V' + C V + g - Kd r]``, ``V = q_des' - Lambda e``,
/// ``r = q_e' - V``; motor surface ``s = e_m' + e_m`` and
/// ``tau = B q_m' + K (q_m - q_e) + J q_m^des'' - J e_m' - J (K1 |s|^(1/2) sign(s) +
/// K2 integral |s|^(1/2) sign(s))``. ``k1``, ``k2`` are controller gains, not springs.
#[pyclass(
    name = "BacksteppingSuperTwisting",
    module = "exoctl._core",
    from_py_object
)]
#[derive(Clone)]
pub struct PyBacksteppingSuperTwisting {
    pub inner: Sampled<BacksteppingSuperTwisting, CASCADE_STATES>,
}

impl PyBacksteppingSuperTwisting {
    fn gain_items(&self) -> Vec<(&'static str, Vector2<f64>)> {
        let g = self.inner.law().gains();
        vec![
            ("kd", g.kd),
            ("lambda_", g.lambda),
            ("k1", g.k1),
            ("k2", g.k2),
        ]
    }
}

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
        let discretisation = Discretisation::from_name(discretisation, period).map_err(core_err)?;
        let realisation = realisation_of(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
            BacksteppingSuperTwisting::DEFAULT_REALISATION,
        )?;
        let p = BacksteppingSuperTwistingGains::paper();
        let gains = BacksteppingSuperTwistingGains {
            kd: pair("kd", kd, p.kd)?,
            lambda: pair("lambda_", lambda_, p.lambda)?,
            k1: pair("k1", k1, p.k1)?,
            k2: pair("k2", k2, p.k2)?,
        };
        let law =
            BacksteppingSuperTwisting::new(gains, model_of(model), positive("tau_max", tau_max)?)
                .and_then(|l| l.with_realisation(realisation))
                .and_then(|l| l.with_discretisation(discretisation))
                .map_err(core_err)?;
        Ok(Self {
            inner: sampled(law),
        })
    }
}
common_methods!(
    PyBacksteppingSuperTwisting,
    BacksteppingSuperTwisting,
    "BacksteppingSuperTwisting"
);
realisation_methods!(PyBacksteppingSuperTwisting);
