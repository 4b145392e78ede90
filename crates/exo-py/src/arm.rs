//! `exoctl.SerialArm`: a 4-joint rigid arm, by default paper 002's Panda-4 preset (joints 1-4
//! of a Franka Emika Panda, `exo_core::papers::p002::panda4`).

use exo_core::model::serial_arm::join_state;
use exo_core::model::{Plant, SerialArm};
use exo_core::papers::p002;
use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{fixed, svector_to_numpy, value_err};
use crate::errors::BindResult;

/// A position `(3,)` and a rotation `(3, 3)`.
type Pose<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A numpy `(R, C)` array from a fixed-size matrix.
pub fn smatrix_to_numpy<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    Ok(PyArray2::from_vec2(py, &rows)?)
}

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

fn q4(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<SVector<f64, 4>> {
    fixed::<4>(name, obj, false)
}

#[pymethods]
impl PySerialArm {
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
        Self {
            inner: p002::panda4(),
        }
    }

    /// This arm with masses and inertias multiplied by ``scale``.
    fn scaled(&self, scale: f64) -> BindResult<Self> {
        Ok(Self {
            inner: self.inner.scaled(scale)?,
        })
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

    /// The parameters: ``links`` (a list of dicts with ``a, alpha, d, offset, mass, com,
    /// inertia``; modified DH, inertia about the centre of mass in the link frame),
    /// ``gravity`` and ``tool`` (the task point in the last link's frame).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.params();
        let links = PyList::empty(py);
        for l in p.links.iter() {
            let d = PyDict::new(py);
            d.set_item("a", l.a)?;
            d.set_item("alpha", l.alpha)?;
            d.set_item("d", l.d)?;
            d.set_item("offset", l.offset)?;
            d.set_item("mass", l.mass)?;
            d.set_item("com", svector_to_numpy(py, &l.com))?;
            d.set_item("inertia", smatrix_to_numpy(py, &l.inertia)?)?;
            links.append(d)?;
        }
        let d = PyDict::new(py);
        d.set_item("links", links)?;
        d.set_item("gravity", svector_to_numpy(py, &p.gravity))?;
        d.set_item("tool", svector_to_numpy(py, &p.tool))?;
        Ok(d)
    }

    /// The inertia matrix M(q), shape (4, 4).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        smatrix_to_numpy(py, &self.inner.mass_matrix(&q4("q", q)?))
    }

    /// The Coriolis and centripetal torque C(q, qd) qd, shape (4,).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (q4("q", q)?, q4("qd", qd)?);
        Ok(svector_to_numpy(py, &self.inner.coriolis(&q, &qd)))
    }

    /// The gravity torque G(q), shape (4,).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(svector_to_numpy(py, &self.inner.gravity(&q4("q", q)?)))
    }

    /// Inverse dynamics M qdd + C qd + G, shape (4,).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (q4("q", q)?, q4("qd", qd)?, q4("qdd", qdd)?);
        Ok(svector_to_numpy(py, &self.inner.rnea(&q, &qd, &qdd, 1.0)))
    }

    /// Forward dynamics qdd = M^-1 (tau - C qd - G), shape (4,).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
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
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Pose<'py>> {
        let (p, r) = self.inner.forward_kinematics(&q4("q", q)?);
        Ok((svector_to_numpy(py, &p), smatrix_to_numpy(py, &r)?))
    }

    /// The geometric Jacobian of the task point, shape (6, 4): rows linear velocity (3) then
    /// angular velocity (3), in the base frame.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        smatrix_to_numpy(py, &self.inner.jacobian(&q4("q", q)?))
    }

    /// The state derivative f(t, x, tau + tau_h), shape (8,); ``tau_h`` is a human joint
    /// torque (eq. (2), (6); default zero).
    #[pyo3(signature = (x, tau, t = 0.0, tau_h = None))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        t: f64,
        tau_h: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = fixed::<8>("x", x, false)?;
        let mut tau = q4("tau", tau)?;
        if let Some(h) = tau_h {
            tau += q4("tau_h", h)?;
        }
        let dx = self
            .inner
            .checked_derivative(t, &x, &tau)
            .map_err(crate::errors::to_pyerr)?;
        Ok(svector_to_numpy(py, &dx))
    }

    /// The joint torque ``J_v^T F_h`` of a force ``force`` (3,) at the task point, N m.
    fn human_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q4("q", q)?;
        let f = fixed::<3>("force", force, false)?;
        Ok(svector_to_numpy(py, &self.inner.human_torque(&q, &f)))
    }

    /// Total mechanical energy qd^T M qd / 2 + U(q), J.
    fn energy(&self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.energy(&q4("q", q)?, &q4("qd", qd)?))
    }

    /// The state ``[q, qd]`` (``qd`` defaults to zero), shape (8,).
    #[pyo3(signature = (q, qd = None))]
    fn state<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q4("q", q)?;
        let qd = match qd {
            Some(v) => q4("qd", v)?,
            None => SVector::zeros(),
        };
        Ok(svector_to_numpy(py, &join_state::<4, 8>(&q, &qd)))
    }

    fn __repr__(&self) -> String {
        let m: f64 = self.inner.params().links.iter().map(|l| l.mass).sum();
        format!("SerialArm(panda4, total_mass={m:.4} kg)")
    }
}
