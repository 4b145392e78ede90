//! `exoctl.SerialArm`: a 4-joint rigid arm, by default paper 002's Panda-4 preset (joints 1-4
//! of a Franka Emika Panda, `exo_core::papers::p002::panda4`), and its typed parameters.

use exo_core::model::serial_arm::{join_state, Link};
use exo_core::model::{Plant, SerialArm};
use exo_core::papers::p002;
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{array_methods, fixed, svector_to_numpy, value_err, Arg, OptArg, ToPython};
use crate::errors::BindResult;
use crate::results::field_by_name;

/// The 4-joint rigid arm of paper 002's tracking experiment, eq. (1) and (4): joints 1-4 of a
/// Franka Emika Panda with the identified parameters of Gaz et al. (2019), links 5-7 lumped at
/// the wrist centre. ``mass_scale`` multiplies every mass and inertia (a nominal model
/// ``M0, C0, G0`` of eq. (2) is ``SerialArm(mass_scale=0.8)`` when the true arm is
/// ``SerialArm()``). State ``[q (4), qd (4)]``; input: joint torque (add a human torque
/// ``tau_h = J^T F_h`` to it).
#[pyclass(name = "SerialArm", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySerialArm {
    pub inner: SerialArm<4>,
}

/// One link: modified DH ``a, alpha, d, offset``, ``mass``, ``com`` (3,) and ``inertia``
/// (3, 3) about the centre of mass in the link frame.
#[pyclass(name = "ArmLink", module = "exoctl._core", frozen, get_all)]
pub struct PyArmLink {
    a: f64,
    alpha: f64,
    d: f64,
    offset: f64,
    mass: f64,
    com: Py<PyAny>,
    inertia: Py<PyAny>,
}

/// The arm's parameters: its ``links``, ``gravity`` (3,) and ``tool`` (3,) (the task point in
/// the last link's frame).
#[pyclass(name = "SerialArmParams", module = "exoctl._core", frozen, get_all)]
pub struct PySerialArmParams {
    links: Vec<Py<PyArmLink>>,
    gravity: Py<PyAny>,
    tool: Py<PyAny>,
}

impl PyArmLink {
    fn new(py: Python<'_>, l: &Link) -> PyResult<Self> {
        Ok(Self {
            a: l.a,
            alpha: l.alpha,
            d: l.d,
            offset: l.offset,
            mass: l.mass,
            com: l.com.to_python(py)?.unbind(),
            inertia: l.inertia.to_python(py)?.unbind(),
        })
    }
}

#[pymethods]
impl PyArmLink {
    /// A field by name (``link["mass"]``), as the former dict allowed.
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        field_by_name(slf, key)
    }
}

#[pymethods]
impl PySerialArmParams {
    /// A field by name (``params["links"]``), as the former dict allowed.
    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        field_by_name(slf, key)
    }
}

array_methods!(PySerialArm {
    /// The inertia matrix M(q), shape (4, 4).
    fn mass_matrix(q: 4) = |arm| arm.mass_matrix(&q);
    /// The Coriolis and centripetal torque C(q, qd) qd, shape (4,).
    fn coriolis(q: 4, qd: 4) = |arm| arm.coriolis(&q, &qd);
    /// The gravity torque G(q), shape (4,).
    fn gravity(q: 4) = |arm| arm.gravity(&q);
    /// Inverse dynamics M qdd + C qd + G, shape (4,).
    fn inverse_dynamics(q: 4, qd: 4, qdd: 4) = |arm| arm.rnea(&q, &qd, &qdd, 1.0);
    /// The geometric Jacobian of the task point, shape (6, 4): rows linear velocity (3) then
    /// angular velocity (3), in the base frame.
    fn jacobian(q: 4) = |arm| arm.jacobian(&q);
    /// The joint torque ``J_v^T F_h`` of a force ``force`` (3,) at the task point, N m.
    fn human_torque(q: 4, force: 3) = |arm| arm.human_torque(&q, &force);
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

    /// Number of joints (4).
    #[getter]
    fn dof(&self) -> usize {
        4
    }

    /// Number of states (8).
    #[getter]
    fn state_dim(&self) -> usize {
        8
    }

    /// The parameters: ``links`` (modified DH, inertia about the centre of mass in the link
    /// frame), ``gravity`` and ``tool`` (the task point in the last link's frame).
    #[getter]
    fn params(&self, py: Python<'_>) -> PyResult<PySerialArmParams> {
        let p = self.inner.params();
        let links = p.links.iter().map(|l| Py::new(py, PyArmLink::new(py, l)?));
        Ok(PySerialArmParams {
            links: links.collect::<PyResult<_>>()?,
            gravity: p.gravity.to_python(py)?.unbind(),
            tool: p.tool.to_python(py)?.unbind(),
        })
    }

    /// Forward dynamics qdd = M^-1 (tau - C qd - G), shape (4,).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Arg,
        qd: Arg,
        tau: Arg,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, tau) = (q4("q", q)?, q4("qd", qd)?, q4("tau", tau)?);
        let qdd = self
            .inner
            .forward_dynamics(&q, &qd, &tau)
            .ok_or_else(|| value_err("q", "the inertia matrix is singular here"))?;
        Ok(svector_to_numpy(py, &qdd))
    }

    /// Forward kinematics, eq. (4): ``(position (3,), rotation (3, 3))`` of the task point
    /// and the last link, in the base frame.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: Arg,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (p, r) = self.inner.forward_kinematics(&q4("q", q)?);
        Ok((p.to_python(py)?, r.to_python(py)?))
    }

    /// The state derivative f(t, x, tau + tau_h), shape (8,); ``tau_h`` is a human joint
    /// torque (eq. (2), (6); default zero).
    #[pyo3(signature = (x, tau, t = 0.0, tau_h = None))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        x: Arg,
        tau: Arg,
        t: f64,
        tau_h: OptArg,
    ) -> BindResult<Bound<'py, PyArray1<f64>>> {
        let x = fixed::<8>("x", x, false)?;
        let mut tau = q4("tau", tau)?;
        if let Some(h) = tau_h {
            tau += q4("tau_h", h)?;
        }
        Ok(svector_to_numpy(py, &self.inner.checked_derivative(t, &x, &tau)?))
    }

    /// Total mechanical energy qd^T M qd / 2 + U(q), J.
    fn energy(&self, q: Arg, qd: Arg) -> PyResult<f64> {
        Ok(self.inner.energy(&q4("q", q)?, &q4("qd", qd)?))
    }

    /// The state ``[q, qd]`` (``qd`` defaults to zero), shape (8,).
    #[pyo3(signature = (q, qd = None))]
    fn state<'py>(
        &self,
        py: Python<'py>,
        q: Arg,
        qd: OptArg,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q4("q", q)?;
        let qd = qd.map_or(Ok(SVector::zeros()), |v| q4("qd", v))?;
        Ok(svector_to_numpy(py, &join_state::<4, 8>(&q, &qd)))
    }

    fn __repr__(&self) -> String {
        let m: f64 = self.inner.params().links.iter().map(|l| l.mass).sum();
        format!("SerialArm(panda4, total_mass={m:.4} kg)")
    }
});

fn q4(name: &str, obj: Arg) -> PyResult<SVector<f64, 4>> {
    fixed::<4>(name, obj, false)
}

/// Registers the arm's classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PySerialArm, PySerialArmParams, PyArmLink;)
}
