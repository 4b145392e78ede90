//! `exoctl.SeaChain`: series elastic actuators on an `exoctl.SerialArm` of 1 to 7 joints
//! (`exo_core::model::SeaChain`). [`AnyChain`] holds one of the seven sizes and `with_chain!`
//! dispatches on it. The user docs are in `_core.pyi`.

use exo_core::control::{sampled, Controller, PdGravity, PdGravityGains, Pid, PidGains, Sampled};
use exo_core::model::{Plant, SeaActuators, SeaChain, SerialArm};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use exo_core::sim::{run_joint_tracking, JointRun, JointRunSpec, RunChecks};

use crate::arm::{AnyArm, PySerialArm};
use crate::convert::{
    core_err, count_arg, exact, getters, scalar, type_err, value_err, Arg, Columns, OptArg,
    ToPython,
};
use crate::errors::BindResult;
use crate::reference::joint_reference;
use crate::results::RunOutcome;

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

macro_rules! chain_laws {
    ($(($n:literal, $nx:literal, $variant:ident, $pd:ident, $pid:ident)),+) => {
        /// PD+G (paper 001 eq. (5)) or PID (eq. (11)-(12)) on a chain of 1 to 7 joints,
        /// sampled for a device loop (internal states advance by forward Euler between calls).
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum AnyChainLaw {
            $(
                #[doc = concat!("PD+G on ", stringify!($n), " joints.")]
                $pd(Sampled<PdGravity<$n, SerialArm<$n>>, 0>),
                #[doc = concat!("PID on ", stringify!($n), " joints.")]
                $pid(Sampled<Pid<$n>, $n>),
            )+
        }

        impl AnyChainLaw {
            fn pd_gravity(chain: &AnyChain, g: &LawArgs) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = PdGravityGains::<$n> {
                            kp: per_joint("kp", g.get("kp")?)?,
                            kd: per_joint("kd", g.get("kd")?)?,
                            motor_damping: g.optional::<$n>("motor_damping")?,
                        };
                        let limit = g.limit(&c.actuators().torque_limit)?;
                        AnyChainLaw::$pd(sampled(PdGravity::with_limits(gains, *c, &limit)?))
                    })+
                })
            }

            fn pid(chain: &AnyChain, g: &LawArgs) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = PidGains::<$n> {
                            kp: per_joint("kp", g.get("kp")?)?,
                            ki: per_joint("ki", g.get("ki")?)?,
                            kd: per_joint("kd", g.get("kd")?)?,
                        };
                        let limit = g.limit(&c.actuators().torque_limit)?;
                        AnyChainLaw::$pid(sampled(Pid::with_limits(gains, &limit)?))
                    })+
                })
            }

            fn dof(&self) -> usize {
                match self {
                    $(AnyChainLaw::$pd(_) | AnyChainLaw::$pid(_) => $n,)+
                }
            }

            fn kind(&self) -> &'static str {
                match self {
                    $(AnyChainLaw::$pd(_) => "pd_gravity", AnyChainLaw::$pid(_) => "pid",)+
                }
            }

            fn step<'py>(&mut self, py: Python<'py>, t: f64, y: Arg, r: Arg) -> PyResult<Bound<'py, PyAny>> {
                match self {
                    $(
                        AnyChainLaw::$pd(c) => {
                            let (y, r) = (exact::<$nx>("y", y)?, crate::reference::joint_rows::<$n>(r)?);
                            c.step(t, &y, &r).to_python(py)
                        }
                        AnyChainLaw::$pid(c) => {
                            let (y, r) = (exact::<$nx>("y", y)?, crate::reference::joint_rows::<$n>(r)?);
                            c.step(t, &y, &r).to_python(py)
                        }
                    )+
                }
            }

            fn reset(&mut self) {
                match self {
                    $(AnyChainLaw::$pd(c) => c.reset(), AnyChainLaw::$pid(c) => c.reset(),)+
                }
            }

            fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                match self {
                    $(
                        AnyChainLaw::$pd(c) => {
                            let g = c.law().gains();
                            d.set_item("kp", g.kp.to_python(py)?)?;
                            d.set_item("kd", g.kd.to_python(py)?)?;
                            d.set_item("motor_damping", g.motor_damping.to_python(py)?)?;
                            d.set_item("tau_max", c.law().tau_max().to_python(py)?)?;
                        }
                        AnyChainLaw::$pid(c) => {
                            let g = c.law().gains();
                            d.set_item("kp", g.kp.to_python(py)?)?;
                            d.set_item("ki", g.ki.to_python(py)?)?;
                            d.set_item("kd", g.kd.to_python(py)?)?;
                            d.set_item("tau_max", c.law().tau_max().to_python(py)?)?;
                        }
                    )+
                }
                Ok(d)
            }
        }
    };
}
chain_laws!(
    (1, 4, J1, Pd1, Pid1),
    (2, 8, J2, Pd2, Pid2),
    (3, 12, J3, Pd3, Pid3),
    (4, 16, J4, Pd4, Pid4),
    (5, 20, J5, Pd5, Pid5),
    (6, 24, J6, Pd6, Pid6),
    (7, 28, J7, Pd7, Pid7)
);

/// A law constructor's keyword arguments by name.
struct LawArgs<'a, 'py> {
    given: &'a [(&'static str, OptArg<'a, 'py>)],
}

impl<'a, 'py> LawArgs<'a, 'py> {
    fn lookup(&self, name: &str) -> OptArg<'a, 'py> {
        self.given
            .iter()
            .find(|(n, _)| *n == name)
            .and_then(|(_, v)| *v)
    }

    /// A required gain.
    fn get(&self, name: &str) -> PyResult<Arg<'a, 'py>> {
        self.lookup(name)
            .ok_or_else(|| value_err(name, "is required (a scalar or one value per joint)"))
    }

    /// An optional gain, zero when omitted.
    fn optional<const N: usize>(&self, name: &str) -> PyResult<nalgebra::SVector<f64, N>> {
        self.lookup(name)
            .map_or(Ok(nalgebra::SVector::zeros()), |v| per_joint::<N>(name, v))
    }

    /// `tau_max`, the chain's torque limit when omitted.
    fn limit<const N: usize>(
        &self,
        default: &nalgebra::SVector<f64, N>,
    ) -> PyResult<nalgebra::SVector<f64, N>> {
        self.lookup("tau_max")
            .map_or(Ok(*default), |v| per_joint::<N>("tau_max", v))
    }
}

/// A law for a series-elastic chain of any size, steppable from a device loop.
#[pyclass(name = "ChainLaw", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyChainLaw {
    pub inner: AnyChainLaw,
}

#[pymethods]
impl PyChainLaw {
    /// PD with gravity compensation, eq. (5) of paper 001, on ``chain``.
    #[staticmethod]
    #[pyo3(signature = (chain, *, kp, kd, motor_damping = None, tau_max = None))]
    fn pd_gravity<'py>(
        chain: PyRef<'_, PySeaChain>,
        kp: Arg<'_, 'py>,
        kd: Arg<'_, 'py>,
        motor_damping: OptArg<'_, 'py>,
        tau_max: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let given = [
            ("kp", Some(kp)),
            ("kd", Some(kd)),
            ("motor_damping", motor_damping),
            ("tau_max", tau_max),
        ];
        let args = LawArgs { given: &given };
        Ok(Self {
            inner: AnyChainLaw::pd_gravity(&chain.inner, &args)?,
        })
    }

    /// PID, eq. (11)-(12) of paper 001, for ``chain``.
    #[staticmethod]
    #[pyo3(signature = (chain, *, kp, ki, kd, tau_max = None))]
    fn pid<'py>(
        chain: PyRef<'_, PySeaChain>,
        kp: Arg<'_, 'py>,
        ki: Arg<'_, 'py>,
        kd: Arg<'_, 'py>,
        tau_max: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let given = [
            ("kp", Some(kp)),
            ("ki", Some(ki)),
            ("kd", Some(kd)),
            ("tau_max", tau_max),
        ];
        let args = LawArgs { given: &given };
        Ok(Self {
            inner: AnyChainLaw::pid(&chain.inner, &args)?,
        })
    }

    /// ``"pd_gravity"`` or ``"pid"``.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The gains and the output limit, each (dof,).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.inner.gains(py)
    }

    /// One sample of the device loop: ``y = [q, qd, q_m, qd_m]`` (4 dof,), ``reference`` rows
    /// ``q, qd, ...`` (1 to 5, dof); the motor torques (dof,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: Arg,
        y: Arg,
        reference: Arg,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.inner
            .step(py, crate::convert::scalar("t", t)?, y, reference)
    }

    /// Restores the internal states after construction.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "ChainLaw({}, {} joints)",
            self.inner.kind(),
            self.inner.dof()
        )
    }
}

/// The result of :func:`exoctl.simulate_chain`.
#[pyclass(name = "ChainRun", module = "exoctl._core", frozen)]
pub struct PyChainRun {
    inner: JointRun,
}

getters!(PyChainRun |r| {
    t: Columns(&r.log.t, 1),
    x: Columns(&r.log.x, r.log.widths().0),
    u: Columns(&r.log.u, r.log.widths().1),
    q_ref: Columns(&r.q_ref, r.log.widths().1),
    qd_ref: Columns(&r.qd_ref, r.log.widths().1),
    u_limit: r.u_limit.clone(),
    outcome: RunOutcome::from(&r.summary),
    saturated_samples: r.summary.saturated_samples,
    control_samples: r.summary.control_samples,
});

macro_rules! simulate_sizes {
    ($(($n:literal, $nx:literal, $variant:ident, $pd:ident, $pid:ident)),+) => {
        /// Runs `law` on `chain` (same joint count) along `reference`.
        #[allow(clippy::too_many_arguments)]
        fn run_chain(
            py: Python<'_>,
            chain: &AnyChain,
            law: &AnyChainLaw,
            reference: Arg,
            duration: f64,
            dt: f64,
            q0: OptArg,
            qd0: OptArg,
            u_limit: OptArg,
            log_every: usize,
        ) -> BindResult<JointRun> {
            match chain {
                $(AnyChain::$variant(c) => {
                    let reference = joint_reference::<$n>("reference", reference)?;
                    let r0 = exo_core::reference::ReferenceSignal::sample(&reference, 0.0);
                    let q0 = q0.map_or(Ok(r0.q), |v| exact::<$n>("q0", v))?;
                    let qd0 = qd0.map_or(Ok(r0.qd), |v| exact::<$n>("qd0", v))?;
                    let u_limit = u_limit.map_or(Ok(c.actuators().torque_limit), |v| per_joint::<$n>("u_limit", v))?;
                    let spec = JointRunSpec::<$n, $nx> {
                        duration,
                        dt,
                        x0: c.state_on(&q0, &qd0),
                        u_limit,
                        log_every,
                        checks: RunChecks::default(),
                    };
                    let limits = *c.links().limits();
                    let plant = *c;
                    macro_rules! go {
                        ($law:expr) => {{
                            let mut law = $law.clone();
                            crate::guard::interruptible(py, move || {
                                run_joint_tracking(&plant, &mut law, &reference, &limits, &spec)
                            })??
                        }};
                    }
                    Ok(match law {
                        AnyChainLaw::$pd(l) => go!(l),
                        AnyChainLaw::$pid(l) => go!(l),
                        other => {
                            let why = format!(
                                "a law for {} joints, the chain has {}",
                                other.dof(),
                                $n
                            );
                            return Err(value_err("controller", why).into());
                        }
                    })
                })+
            }
        }
    };
}
simulate_sizes!(
    (1, 4, J1, Pd1, Pid1),
    (2, 8, J2, Pd2, Pid2),
    (3, 12, J3, Pd3, Pid3),
    (4, 16, J4, Pd4, Pid4),
    (5, 20, J5, Pd5, Pid5),
    (6, 24, J6, Pd6, Pid6),
    (7, 28, J7, Pd7, Pid7)
);

/// A tracking run of a series-elastic chain under a chain law (docs: `_core.pyi`).
#[pyfunction]
#[pyo3(signature = (plant, controller, *, reference, duration, dt = 1e-3, q0 = None, qd0 = None,
                    u_limit = None, log_every = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_chain(
    py: Python<'_>,
    plant: PyRef<'_, PySeaChain>,
    controller: PyRef<'_, PyChainLaw>,
    reference: Arg,
    duration: Arg,
    dt: f64,
    q0: OptArg,
    qd0: OptArg,
    u_limit: OptArg,
    log_every: OptArg,
) -> BindResult<PyChainRun> {
    let duration = scalar("duration", duration)?;
    let log_every = log_every.map_or(Ok(1), |v| count_arg("log_every", v, 1, 1 << 40))?;
    let inner = run_chain(
        py,
        &plant.inner,
        &controller.inner,
        reference,
        duration,
        dt,
        q0,
        qd0,
        u_limit,
        log_every,
    )?;
    Ok(PyChainRun { inner })
}

/// Registers the chain's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate_chain, m)?)?;
    crate::convert::add_to_module!(m; PySeaChain, PyChainLaw, PyChainRun;)
}
