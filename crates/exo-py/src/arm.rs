//! `exoctl.SerialArm`: a 4-joint rigid arm, by default paper 002's Panda-4 preset (joints 1-4
//! of a Franka Emika Panda, `exo_core::papers::p002::panda4`), and its typed parameters. The
//! user docs are in `_core.pyi`.

use exo_core::model::serial_arm::{join_state, Link, SerialArmParams};
use exo_core::model::{Plant, SerialArm};
use exo_core::papers::p002;
use pyo3::prelude::*;

use crate::convert::{
    array_methods, core_err, exact, getters, given, svector_to_numpy, value_err, Arg, OptArg, PyArr,
};
use crate::errors::BindResult;

/// The 4-joint rigid arm of paper 002's tracking experiment, eq. (1) and (4).
#[pyclass(name = "SerialArm", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySerialArm {
    pub inner: SerialArm<4>,
}

/// One link: modified DH parameters and mass properties.
#[pyclass(name = "ArmLink", module = "exoctl._core", frozen)]
pub struct PyArmLink {
    inner: Link,
}

/// The arm's parameters: its links, gravity and the task point.
#[pyclass(name = "SerialArmParams", module = "exoctl._core", frozen)]
pub struct PySerialArmParams {
    inner: SerialArmParams<4>,
}

crate::results::fields_by_name!(PyArmLink, PySerialArmParams);

getters!(PyArmLink |l| {
    a: l.joint.modified_dh().map(|j| j.0),
    alpha: l.joint.modified_dh().map(|j| j.1),
    d: l.joint.modified_dh().map(|j| j.2),
    offset: l.joint.modified_dh().map(|j| j.3),
    mass: l.mass,
    com: l.com,
    inertia: l.inertia,
});

getters!(PySerialArmParams |p| { gravity: p.gravity, tool: p.tool });

#[pymethods]
impl PySerialArmParams {
    #[getter]
    fn links(&self) -> Vec<PyArmLink> {
        self.inner
            .links
            .iter()
            .map(|&inner| PyArmLink { inner })
            .collect()
    }
}

getters!(PySerialArm |arm| {
    /// Number of joints (4).
    dof: arm.params().links.len(),
    /// Number of states (8).
    state_dim: 2 * arm.params().links.len(),
});

array_methods!(PySerialArm {
    /// The inertia matrix M(q), shape (4, 4).
    fn mass_matrix(q: 4) = |arm| arm.mass_matrix(&q);
    /// The Coriolis and centripetal torque C(q, qd) qd, shape (4,).
    fn coriolis(q: 4, qd: 4) = |arm| arm.coriolis(&q, &qd);
    /// The gravity torque G(q), shape (4,).
    fn gravity(q: 4) = |arm| arm.gravity(&q);
    /// Inverse dynamics M qdd + C qd + G, shape (4,).
    fn inverse_dynamics(q: 4, qd: 4, qdd: 4) = |arm| arm.rnea(&q, &qd, &qdd, 1.0);
    /// The geometric Jacobian of the task point, shape (6, 4).
    fn jacobian(q: 4) = |arm| arm.jacobian(&q);
    /// The joint torque ``J_v^T F_h`` of a force ``force`` (3,) at the task point, N m.
    fn human_torque(q: 4, force: 3) = |arm| arm.human_torque(&q, &force);
    /// Forward kinematics, eq. (4): ``(position (3,), rotation (3, 3))``.
    fn forward_kinematics(q: 4) = |arm| arm.forward_kinematics(&q);
    /// Total mechanical energy qd^T M qd / 2 + U(q), J.
    fn energy(q: 4, qd: 4) = |arm| arm.energy(&q, &qd);
    ;;
    #[new]
    #[pyo3(signature = (mass_scale = 1.0))]
    fn new(mass_scale: f64) -> BindResult<Self> {
        exo_core::error::ensure_positive("mass_scale", mass_scale)?;
        let arm = SerialArm::new(p002::panda4_params().scaled(mass_scale))?;
        Ok(Self { inner: arm })
    }

    /// The preset arm (``mass_scale = 1``).
    #[staticmethod]
    fn panda4() -> Self {
        Self { inner: p002::panda4() }
    }

    /// This arm with masses and inertias multiplied by ``scale``.
    fn scaled(&self, scale: f64) -> BindResult<Self> {
        Ok(Self { inner: self.inner.scaled(scale)? })
    }

    /// The parameters: links, gravity, tool.
    #[getter]
    fn params(&self) -> PySerialArmParams {
        PySerialArmParams { inner: *self.inner.params() }
    }

    /// Forward dynamics qdd = M^-1 (tau - C qd - G), shape (4,).
    fn forward_dynamics<'py>(&self, py: Python<'py>, q: Arg, qd: Arg, tau: Arg) -> PyArr<'py> {
        let (q, qd, tau) = (exact::<4>("q", q)?, exact::<4>("qd", qd)?, exact::<4>("tau", tau)?);
        let qdd = self.inner.forward_dynamics(&q, &qd, &tau);
        let qdd = qdd.ok_or_else(|| value_err("q", "the inertia matrix is singular here"))?;
        Ok(svector_to_numpy(py, &qdd))
    }

    /// The state derivative f(t, x, tau + tau_h), shape (8,) (eq. (2), (6)).
    #[pyo3(signature = (x, tau, t = 0.0, tau_h = None))]
    fn derivative<'py>(&self, x: Arg<'_, 'py>, tau: Arg, t: f64, tau_h: OptArg) -> PyArr<'py> {
        let (py, x) = (x.py(), exact::<8>("x", x)?);
        let mut tau = exact::<4>("tau", tau)?;
        if let Some(h) = tau_h {
            tau += exact::<4>("tau_h", h)?;
        }
        let dx = self.inner.checked_derivative(t, &x, &tau).map_err(core_err)?;
        Ok(svector_to_numpy(py, &dx))
    }

    /// The state ``[q, qd]`` (``qd`` defaults to zero), shape (8,).
    #[pyo3(signature = (q, qd = None))]
    fn state<'py>(&self, py: Python<'py>, q: Arg, qd: OptArg) -> PyArr<'py> {
        let q = exact::<4>("q", q)?;
        let qd = given("qd", qd, exact::<4>)?.unwrap_or_default();
        Ok(svector_to_numpy(py, &join_state::<4, 8>(&q, &qd)))
    }

    fn __repr__(&self) -> String {
        let m: f64 = self.inner.params().links.iter().map(|l| l.mass).sum();
        format!("SerialArm(panda4, total_mass={m:.4} kg)")
    }
});

/// Registers the arm's classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PySerialArm, PySerialArmParams, PyArmLink;)
}
