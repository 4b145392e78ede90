//! `exoctl.controllers`: the controllers of paper 001.

use exo_core::control::{Controller, PdGravity, PdGravityGains};
use exo_core::model::SeaLeg;
use pyo3::prelude::*;

use crate::convert::{core_err, fixed, positive, svector_to_numpy, value_err};
use crate::reference::joint_sample;
use crate::sea_leg::PySeaLeg;

/// PD control with gravity compensation, paper 001 eq. (5):
/// ``tau = Kp e + Kd e' + g(q_e)`` with ``e = q_e^des - q_e``.
///
/// ``motor_damping`` (default 0, the paper's law) adds ``-D_m (q_m' - q_e^des')``, damping on
/// the motor side of the spring; it is not in the paper. ``model`` is the controller's
/// knowledge of the leg for ``g(q_e)`` (default: Table 2). ``tau_max`` saturates the output.
#[pyclass(name = "PdGravity", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyPdGravity {
    pub inner: PdGravity,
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
            motor_damping: match motor_damping {
                Some(v) => fixed::<2>("motor_damping", v, true)?,
                None => nalgebra::Vector2::zeros(),
            },
        };
        for (name, g) in [
            ("kp", gains.kp),
            ("kd", gains.kd),
            ("motor_damping", gains.motor_damping),
        ] {
            if g.iter().any(|v| *v < 0.0) {
                return Err(value_err(name, "gains must not be negative"));
            }
        }
        let model = model.map(|m| m.inner).unwrap_or_else(SeaLeg::paper);
        let inner =
            PdGravity::new(gains, model, positive("tau_max", tau_max)?).map_err(core_err)?;
        Ok(Self { inner })
    }

    /// Table 4's gains (hip Kp 209.4915, Kd 0.8808; knee Kp 8.9701, Kd 0) on Table 2's model.
    #[staticmethod]
    fn paper() -> Self {
        Self {
            inner: PdGravity::paper(),
        }
    }

    /// Proportional gains, shape (2,).
    #[getter]
    fn kp<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.gains().kp)
    }

    /// Derivative gains, shape (2,).
    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.gains().kd)
    }

    /// Motor-side damping, shape (2,) (0 in the paper's law).
    #[getter]
    fn motor_damping<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.gains().motor_damping)
    }

    /// Output limit per joint, N m, shape (2,).
    #[getter]
    fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        svector_to_numpy(py, self.inner.tau_max())
    }

    /// The controller's model of the leg.
    #[getter]
    fn model(&self) -> PySeaLeg {
        PySeaLeg {
            inner: *self.inner.model(),
        }
    }

    /// One control step: ``y`` the measured state (8,), ``reference`` rows q, qd[, qdd, ...]
    /// of shape (k, 2). Returns the saturated torque command (2,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        y: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(value_err("t", "must be finite"));
        }
        let y = fixed::<8>("y", y, false)?;
        let r = joint_sample(reference)?;
        Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
    }

    /// Restores the initial controller state.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        let g = self.inner.gains();
        format!(
            "PdGravity(kp=[{}, {}], kd=[{}, {}], motor_damping=[{}, {}])",
            g.kp[0], g.kp[1], g.kd[0], g.kd[1], g.motor_damping[0], g.motor_damping[1]
        )
    }
}
