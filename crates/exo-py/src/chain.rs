//! `exoctl.SeaChain`: series elastic actuators on an `exoctl.SerialArm` of 1 to 7 joints
//! (`exo_core::model::SeaChain`). [`AnyChain`] holds one of the seven sizes and `with_chain!`
//! dispatches on it. The user docs are in `_core.pyi`.

use exo_core::model::{Plant, SeaActuators, SeaChain, SerialArm};
use pyo3::prelude::*;

use crate::arm::{AnyArm, PySerialArm};
use crate::convert::{core_err, exact, type_err, value_err, Arg, OptArg, ToPython};
use crate::errors::BindResult;

/// A [`SeaChain`] on a [`SerialArm`] of 1 to 7 joints, by value.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyChain {
    /// One joint.
    J1(SeaChain<1, SerialArm<1>>),
    /// Two joints.
    J2(SeaChain<2, SerialArm<2>>),
    /// Three joints.
    J3(SeaChain<3, SerialArm<3>>),
    /// Four joints.
    J4(SeaChain<4, SerialArm<4>>),
    /// Five joints.
    J5(SeaChain<5, SerialArm<5>>),
    /// Six joints.
    J6(SeaChain<6, SerialArm<6>>),
    /// Seven joints.
    J7(SeaChain<7, SerialArm<7>>),
}

/// `with_chain!(chain, c, N, NX => body)`: `body` with `c` the chain of its size, `N` its joint
/// count and `NX` its state size (`4 N`) as constants.
macro_rules! with_chain {
    ($chain:expr, $c:ident, $n:ident, $nx:ident => $body:expr) => {
        match $chain {
            AnyChain::J1($c) => with_chain!(@ 1, 4, $n, $nx, $body),
            AnyChain::J2($c) => with_chain!(@ 2, 8, $n, $nx, $body),
            AnyChain::J3($c) => with_chain!(@ 3, 12, $n, $nx, $body),
            AnyChain::J4($c) => with_chain!(@ 4, 16, $n, $nx, $body),
            AnyChain::J5($c) => with_chain!(@ 5, 20, $n, $nx, $body),
            AnyChain::J6($c) => with_chain!(@ 6, 24, $n, $nx, $body),
            AnyChain::J7($c) => with_chain!(@ 7, 28, $n, $nx, $body),
        }
    };
    (@ $v:literal, $vx:literal, $n:ident, $nx:ident, $body:expr) => {{
        #[allow(dead_code)]
        const $n: usize = $v;
        #[allow(dead_code)]
        const $nx: usize = $vx;
        $body
    }};
}

/// The chain's actuators from the constructor's keywords: each a scalar (every joint) or one
/// value per joint.
struct ActuatorArgs<'a, 'py> {
    stiffness: Arg<'a, 'py>,
    motor_inertia: Arg<'a, 'py>,
    motor_damping: OptArg<'a, 'py>,
    link_damping: OptArg<'a, 'py>,
    torque_limit: Arg<'a, 'py>,
}

/// A scalar or `N` values, named `name`.
fn per_joint<const N: usize>(name: &str, v: Arg) -> PyResult<nalgebra::SVector<f64, N>> {
    crate::convert::broadcast::<N>(name, v)
}

fn actuators<const N: usize>(a: &ActuatorArgs) -> PyResult<SeaActuators<N>> {
    let zero = |name: &str, v: OptArg| {
        v.map_or(Ok(nalgebra::SVector::zeros()), |v| per_joint::<N>(name, v))
    };
    Ok(SeaActuators {
        stiffness: per_joint("stiffness", a.stiffness)?,
        motor_inertia: per_joint("motor_inertia", a.motor_inertia)?,
        motor_damping: zero("motor_damping", a.motor_damping)?,
        link_damping: zero("link_damping", a.link_damping)?,
        torque_limit: per_joint("torque_limit", a.torque_limit)?,
    })
}

macro_rules! chain_on {
    ($($variant:ident),+) => {
        /// The chain of `arm`'s size with the given actuators.
        fn chain_on(arm: &AnyArm, a: &ActuatorArgs) -> BindResult<AnyChain> {
            Ok(match arm {
                $(AnyArm::$variant(arm) => {
                    AnyChain::$variant(SeaChain::with_actuators(*arm, actuators(a)?)?)
                })+
            })
        }
    };
}
chain_on!(J1, J2, J3, J4, J5, J6, J7);

/// Series elastic actuators on a rigid arm: paper 001's eq. (1) for 1 to 7 joints.
#[pyclass(name = "SeaChain", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySeaChain {
    pub inner: AnyChain,
    /// The arm it was built on (with a URDF's joint names and limits).
    arm: PySerialArm,
}

#[pymethods]
impl PySeaChain {
    #[new]
    #[pyo3(signature = (arm, *, stiffness, motor_inertia, torque_limit, motor_damping = None,
                        link_damping = None))]
    fn new<'py>(
        arm: Arg<'_, 'py>,
        stiffness: Arg<'_, 'py>,
        motor_inertia: Arg<'_, 'py>,
        torque_limit: Arg<'_, 'py>,
        motor_damping: OptArg<'_, 'py>,
        link_damping: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let arm = arm
            .extract::<PySerialArm>()
            .map_err(|_| type_err("arm", "an exoctl.SerialArm"))?;
        let args = ActuatorArgs {
            stiffness,
            motor_inertia,
            motor_damping,
            link_damping,
            torque_limit,
        };
        Ok(Self {
            inner: chain_on(&arm.inner, &args)?,
            arm,
        })
    }

    /// The link side, an ``exoctl.SerialArm``.
    #[getter]
    fn arm(&self) -> PySerialArm {
        self.arm.clone()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        with_chain!(&self.inner, _c, N, _NX => N)
    }

    /// Number of states (``4 dof``: ``[q, qd, q_m, qd_m]``).
    #[getter]
    fn state_dim(&self) -> usize {
        4 * self.dof()
    }

    /// The actuators: ``stiffness``, ``motor_inertia``, ``motor_damping``, ``link_damping``
    /// and ``torque_limit``, each (dof,).
    #[getter]
    fn actuators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        with_chain!(&self.inner, c, _N, _NX => {
            let a = c.actuators();
            d.set_item("stiffness", a.stiffness.to_python(py)?)?;
            d.set_item("motor_inertia", a.motor_inertia.to_python(py)?)?;
            d.set_item("motor_damping", a.motor_damping.to_python(py)?)?;
            d.set_item("link_damping", a.link_damping.to_python(py)?)?;
            d.set_item("torque_limit", a.torque_limit.to_python(py)?)?;
        });
        Ok(d)
    }

    /// The state derivative f(t, x, tau), eq. (1), shape (4 dof,).
    #[pyo3(signature = (x, tau, t = 0.0))]
    fn derivative<'py>(&self, x: Arg<'_, 'py>, tau: Arg, t: f64) -> PyResult<Bound<'py, PyAny>> {
        let py = x.py();
        with_chain!(&self.inner, c, N, NX => {
            let (x, tau) = (exact::<NX>("x", x)?, exact::<N>("tau", tau)?);
            c.checked_derivative(t, &x, &tau).map_err(core_err)?.to_python(py)
        })
    }

    /// A state with the links at ``(q, qd)`` and the springs deflected to hold them against
    /// gravity (``qd`` defaults to zero).
    #[pyo3(signature = (q, qd = None))]
    fn state_on<'py>(&self, py: Python<'py>, q: Arg, qd: OptArg) -> PyResult<Bound<'py, PyAny>> {
        with_chain!(&self.inner, c, N, _NX => {
            let q = exact::<N>("q", q)?;
            let qd = qd.map_or(Ok(nalgebra::SVector::zeros()), |v| exact::<N>("qd", v))?;
            c.state_on(&q, &qd).to_python(py)
        })
    }

    /// The spring torque ``K (q_m - q)`` of a state, shape (dof,).
    fn spring_torque<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_chain!(&self.inner, c, _N, NX => c.spring_torque(&exact::<NX>("x", x)?).to_python(py))
    }

    /// The link accelerations of a state, shape (dof,).
    fn link_acceleration<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_chain!(&self.inner, c, _N, NX => {
            let qdd = c.link_acceleration(&exact::<NX>("x", x)?);
            if !qdd.iter().all(|v| v.is_finite()) {
                return Err(value_err("x", "the link inertia matrix is singular at this state"));
            }
            qdd.to_python(py)
        })
    }

    /// Total mechanical energy of a state (link and motor kinetic, spring, gravity), J.
    fn energy<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_chain!(&self.inner, c, _N, NX => c.energy(&exact::<NX>("x", x)?).to_python(py))
    }

    fn __repr__(&self) -> String {
        let k = with_chain!(&self.inner, c, _N, _NX => c.actuators().stiffness.as_slice().to_vec());
        format!("SeaChain({} joints, stiffness={k:?} N m/rad)", self.dof())
    }
}

/// Registers the chain's class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PySeaChain;)
}
