//! `exoctl.SeaChain`: series elastic actuators on an `exoctl.SerialArm` of 1 to 7 joints
//! (`exo_core::model::SeaChain`). [`AnyChain`] holds one of the seven sizes and `with_sized!` (the arm
//! binding's) dispatches on it, its `L = 4 N` being the chain's state size. The user docs are in `_core.pyi`.

use exo_core::control::{
    sampled, BacksteppingSuperTwistingGains, ChainBacksteppingSuperTwisting, ChainCascadeGains,
    ChainCtSmc, ChainCtSuperTwisting, ContinuousController, Controller, CtSmcGains,
    CtSuperTwistingGains, Discretisation, MotorLoopGains, PdGravity, PdGravityGains, Pid, PidGains,
    RealisationSpec, Sampled, SeaChainCascade, CHAIN_DEFAULT_REALISATION,
};
use exo_core::model::{Plant, SeaActuators, SeaChain, SerialArm};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use exo_core::sim::{run_joint_tracking, JointRun, JointRunSpec, RunChecks};

use crate::arm::{with_sized, AnyArm, PySerialArm};
use crate::convert::{
    broadcast, core_err, count_arg, exact, getters, given, int_arg, real, scalar, text, type_err,
    value_err, Arg, Columns, OptArg, ToPython,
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

/// The chain's actuators from the constructor's keywords: each a scalar (every joint) or one
/// value per joint.
struct ActuatorArgs<'a, 'py> {
    stiffness: Arg<'a, 'py>,
    motor_inertia: Arg<'a, 'py>,
    motor_damping: OptArg<'a, 'py>,
    link_damping: OptArg<'a, 'py>,
    torque_limit: Arg<'a, 'py>,
}

/// A scalar or `N` values named `name`, zero when omitted.
fn or_zero<const N: usize>(name: &str, v: OptArg) -> PyResult<nalgebra::SVector<f64, N>> {
    Ok(given(name, v, broadcast::<N>)?.unwrap_or_else(nalgebra::SVector::zeros))
}

fn actuators<const N: usize>(a: &ActuatorArgs) -> PyResult<SeaActuators<N>> {
    Ok(SeaActuators {
        stiffness: broadcast("stiffness", a.stiffness)?,
        motor_inertia: broadcast("motor_inertia", a.motor_inertia)?,
        motor_damping: or_zero("motor_damping", a.motor_damping)?,
        link_damping: or_zero("link_damping", a.link_damping)?,
        torque_limit: broadcast("torque_limit", a.torque_limit)?,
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
        with_sized!(&self.inner, AnyChain, _c, N, _ARM, _NX => N)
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
        with_sized!(&self.inner, AnyChain, c, _N, _ARM, _NX => {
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
        with_sized!(&self.inner, AnyChain, c, N, _ARM, NX => {
            let (x, tau) = (exact::<NX>("x", x)?, exact::<N>("tau", tau)?);
            c.checked_derivative(t, &x, &tau).map_err(core_err)?.to_python(py)
        })
    }

    /// A state with the links at ``(q, qd)`` and the springs deflected to hold them against
    /// gravity (``qd`` defaults to zero).
    #[pyo3(signature = (q, qd = None))]
    fn state_on<'py>(&self, py: Python<'py>, q: Arg, qd: OptArg) -> PyResult<Bound<'py, PyAny>> {
        with_sized!(&self.inner, AnyChain, c, N, _ARM, _NX => {
            let q = exact::<N>("q", q)?;
            let qd = qd.map_or(Ok(nalgebra::SVector::zeros()), |v| exact::<N>("qd", v))?;
            c.state_on(&q, &qd).to_python(py)
        })
    }

    /// The spring torque ``K (q_m - q)`` of a state, shape (dof,).
    fn spring_torque<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_sized!(&self.inner, AnyChain, c, _N, _ARM, NX => c.spring_torque(&exact::<NX>("x", x)?).to_python(py))
    }

    /// The link accelerations of a state, shape (dof,).
    fn link_acceleration<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_sized!(&self.inner, AnyChain, c, _N, _ARM, NX => {
            let qdd = c.link_acceleration(&exact::<NX>("x", x)?);
            if !qdd.iter().all(|v| v.is_finite()) {
                return Err(value_err("x", "the link inertia matrix is singular at this state"));
            }
            qdd.to_python(py)
        })
    }

    /// Total mechanical energy of a state (link and motor kinetic, spring, gravity), J.
    fn energy<'py>(&self, py: Python<'py>, x: Arg) -> PyResult<Bound<'py, PyAny>> {
        with_sized!(&self.inner, AnyChain, c, _N, _ARM, NX => c.energy(&exact::<NX>("x", x)?).to_python(py))
    }

    fn __repr__(&self) -> String {
        let k = with_sized!(&self.inner, AnyChain, c, _N, _ARM, _NX => c.actuators().stiffness.as_slice().to_vec());
        format!("SeaChain({} joints, stiffness={k:?} N m/rad)", self.dof())
    }
}

/// A chain cascade's realisation of `q_m^des'`, `q_m^des''` and discretisation of its
/// super-twisting terms, from the keywords `motor_reference`, `reference_order`, `bandwidth`,
/// `lipschitz`, `discretisation` and `period` (the core's `RealisationSpec` and
/// `Discretisation::from_name` hold the defaults and rules).
struct CascadeOptions {
    kind: Option<String>,
    order: Option<i64>,
    bandwidth: Option<f64>,
    lipschitz: Option<f64>,
    discretisation: Option<String>,
    period: Option<f64>,
}

impl CascadeOptions {
    fn from_args(
        motor_reference: OptArg,
        reference_order: OptArg,
        bandwidth: OptArg,
        lipschitz: OptArg,
        discretisation: OptArg,
        period: OptArg,
    ) -> PyResult<Self> {
        Ok(Self {
            kind: given("motor_reference", motor_reference, text)?,
            // Any integer: below 1 the core refuses it, naming the argument.
            order: given("reference_order", reference_order, |n, v| {
                Ok(int_arg(n, v)?.clamp(-1, 1 << 40) as i64)
            })?,
            bandwidth: given("bandwidth", bandwidth, real)?,
            lipschitz: given("lipschitz", lipschitz, real)?,
            discretisation: given("discretisation", discretisation, text)?,
            period: given("period", period, real)?,
        })
    }

    /// `law` with these settings (defaults: the chain's filter, explicit terms).
    fn apply<const N: usize, G: ChainCascadeGains<N>>(
        &self,
        law: SeaChainCascade<N, SerialArm<N>, G>,
    ) -> BindResult<SeaChainCascade<N, SerialArm<N>, G>> {
        let spec = RealisationSpec {
            kind: self.kind.as_deref(),
            order: self.order,
            bandwidth: self.bandwidth,
            lipschitz: self.lipschitz,
        };
        let law = law.with_realisation(spec.resolve(CHAIN_DEFAULT_REALISATION)?)?;
        let kind = self.discretisation.as_deref().unwrap_or("explicit");
        Ok(law.with_discretisation(Discretisation::from_name(kind, self.period)?)?)
    }
}

/// The motor loop of eq. (26) from `kp_motor`, `kv_motor`.
fn motor_loop<const N: usize>(kp: Arg, kv: Arg) -> PyResult<MotorLoopGains<N>> {
    Ok(MotorLoopGains {
        kp: broadcast("kp_motor", kp)?,
        kv: broadcast("kv_motor", kv)?,
    })
}

macro_rules! chain_laws {
    ($(($n:literal, $nx:literal, $nc:literal, $variant:ident, $pd:ident, $pid:ident, $ct:ident,
        $st:ident, $bs:ident)),+) => {
        /// PD+G (paper 001 eq. (5)), PID (eq. (11)-(12)) or a cascade (CT-SMC, CT-ST-SMC,
        /// BS-ST-SMC) on a chain of 1 to 7 joints, sampled for a device loop (internal states
        /// advance by forward Euler between calls).
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum AnyChainLaw {
            $(
                #[doc = concat!("PD+G on ", stringify!($n), " joints.")]
                $pd(Sampled<PdGravity<$n, SerialArm<$n>>, 0>),
                #[doc = concat!("PID on ", stringify!($n), " joints.")]
                $pid(Sampled<Pid<$n>, $n>),
                #[doc = concat!("CT-SMC on ", stringify!($n), " joints.")]
                $ct(Sampled<ChainCtSmc<$n, SerialArm<$n>>, $nc>),
                #[doc = concat!("CT-ST-SMC on ", stringify!($n), " joints.")]
                $st(Sampled<ChainCtSuperTwisting<$n, SerialArm<$n>>, $nc>),
                #[doc = concat!("BS-ST-SMC on ", stringify!($n), " joints.")]
                $bs(Sampled<ChainBacksteppingSuperTwisting<$n, SerialArm<$n>>, $nc>),
            )+
        }

        impl AnyChainLaw {
            fn pd_gravity(
                chain: &AnyChain,
                kp: Arg,
                kd: Arg,
                motor_damping: OptArg,
                tau_max: OptArg,
            ) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = PdGravityGains::<$n> {
                            kp: broadcast("kp", kp)?,
                            kd: broadcast("kd", kd)?,
                            motor_damping: or_zero("motor_damping", motor_damping)?,
                        };
                        let limit = given("tau_max", tau_max, broadcast::<$n>)?
                            .unwrap_or(c.actuators().torque_limit);
                        AnyChainLaw::$pd(sampled(PdGravity::with_limits(gains, *c, &limit)?))
                    })+
                })
            }

            fn pid(chain: &AnyChain, kp: Arg, ki: Arg, kd: Arg, tau_max: OptArg) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = PidGains::<$n> {
                            kp: broadcast("kp", kp)?,
                            ki: broadcast("ki", ki)?,
                            kd: broadcast("kd", kd)?,
                        };
                        let limit = given("tau_max", tau_max, broadcast::<$n>)?
                            .unwrap_or(c.actuators().torque_limit);
                        AnyChainLaw::$pid(sampled(Pid::with_limits(gains, &limit)?))
                    })+
                })
            }

            #[allow(clippy::too_many_arguments)]
            fn ct_smc(
                chain: &AnyChain,
                k: Arg,
                lambda: Arg,
                kp_motor: Arg,
                kv_motor: Arg,
                phi: f64,
                tau_max: OptArg,
                options: &CascadeOptions,
            ) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = CtSmcGains::<$n> {
                            k: broadcast("k", k)?,
                            lambda: broadcast("lambda_", lambda)?,
                            phi,
                            motor: motor_loop(kp_motor, kv_motor)?,
                        };
                        let limit = given("tau_max", tau_max, broadcast::<$n>)?
                            .unwrap_or(c.actuators().torque_limit);
                        let law = options.apply(SeaChainCascade::new(gains, *c, &limit)?)?;
                        AnyChainLaw::$ct(sampled(law))
                    })+
                })
            }

            #[allow(clippy::too_many_arguments)]
            fn ct_super_twisting(
                chain: &AnyChain,
                k1: Arg,
                k2: Arg,
                lambda: Arg,
                kp_motor: Arg,
                kv_motor: Arg,
                tau_max: OptArg,
                options: &CascadeOptions,
            ) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = CtSuperTwistingGains::<$n> {
                            k1: broadcast("k1", k1)?,
                            k2: broadcast("k2", k2)?,
                            lambda: broadcast("lambda_", lambda)?,
                            motor: motor_loop(kp_motor, kv_motor)?,
                            // The analytic realisation's settings, unused on a chain.
                            sqrt_floor: 1e-6,
                            feedforward: exo_core::control::SwitchingFeedforward::ValueOnly,
                        };
                        let limit = given("tau_max", tau_max, broadcast::<$n>)?
                            .unwrap_or(c.actuators().torque_limit);
                        let law = options.apply(SeaChainCascade::new(gains, *c, &limit)?)?;
                        AnyChainLaw::$st(sampled(law))
                    })+
                })
            }

            #[allow(clippy::too_many_arguments)]
            fn backstepping_super_twisting(
                chain: &AnyChain,
                kd: Arg,
                lambda: Arg,
                k1: Arg,
                k2: Arg,
                tau_max: OptArg,
                options: &CascadeOptions,
            ) -> BindResult<Self> {
                Ok(match chain {
                    $(AnyChain::$variant(c) => {
                        let gains = BacksteppingSuperTwistingGains::<$n> {
                            kd: broadcast("kd", kd)?,
                            lambda: broadcast("lambda_", lambda)?,
                            k1: broadcast("k1", k1)?,
                            k2: broadcast("k2", k2)?,
                        };
                        let limit = given("tau_max", tau_max, broadcast::<$n>)?
                            .unwrap_or(c.actuators().torque_limit);
                        let law = options.apply(SeaChainCascade::new(gains, *c, &limit)?)?;
                        AnyChainLaw::$bs(sampled(law))
                    })+
                })
            }

            fn dof(&self) -> usize {
                match self {
                    $(AnyChainLaw::$pd(_) | AnyChainLaw::$pid(_) | AnyChainLaw::$ct(_)
                      | AnyChainLaw::$st(_) | AnyChainLaw::$bs(_) => $n,)+
                }
            }

            fn kind(&self) -> &'static str {
                match self {
                    $(
                        AnyChainLaw::$pd(_) => "pd_gravity",
                        AnyChainLaw::$pid(_) => "pid",
                        AnyChainLaw::$ct(_) => "ct_smc",
                        AnyChainLaw::$st(_) => "ct_super_twisting",
                        AnyChainLaw::$bs(_) => "backstepping_super_twisting",
                    )+
                }
            }

            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                y: Arg,
                r: Arg,
                out: OptArg<'_, 'py>,
            ) -> PyResult<Bound<'py, PyAny>> {
                // The same conversion and call for either law of a size.
                macro_rules! step_at {
                    ($c:expr, $size:literal, $state:literal) => {{
                        let y = exact::<$state>("y", y)?;
                        let r = crate::reference::joint_rows::<$size>(r)?;
                        let out = crate::convert::out_arg::<$size>(out)?;
                        let u = $c.step(t, &y, &r);
                        Ok(crate::convert::vector_out(py, &u, out)?.into_any())
                    }};
                }
                match self {
                    $(
                        AnyChainLaw::$pd(c) => step_at!(c, $n, $nx),
                        AnyChainLaw::$pid(c) => step_at!(c, $n, $nx),
                        AnyChainLaw::$ct(c) => step_at!(c, $n, $nx),
                        AnyChainLaw::$st(c) => step_at!(c, $n, $nx),
                        AnyChainLaw::$bs(c) => step_at!(c, $n, $nx),
                    )+
                }
            }

            fn reset(&mut self) {
                match self {
                    $(
                        AnyChainLaw::$pd(c) => c.reset(),
                        AnyChainLaw::$pid(c) => c.reset(),
                        AnyChainLaw::$ct(c) => c.reset(),
                        AnyChainLaw::$st(c) => c.reset(),
                        AnyChainLaw::$bs(c) => c.reset(),
                    )+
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
                        AnyChainLaw::$ct(c) => {
                            let g = c.law().gains();
                            d.set_item("k", g.k.to_python(py)?)?;
                            d.set_item("lambda_", g.lambda.to_python(py)?)?;
                            d.set_item("phi", g.phi)?;
                            d.set_item("kp_motor", g.motor.kp.to_python(py)?)?;
                            d.set_item("kv_motor", g.motor.kv.to_python(py)?)?;
                            d.set_item("tau_max", c.law().tau_max().to_python(py)?)?;
                        }
                        AnyChainLaw::$st(c) => {
                            let g = c.law().gains();
                            d.set_item("k1", g.k1.to_python(py)?)?;
                            d.set_item("k2", g.k2.to_python(py)?)?;
                            d.set_item("lambda_", g.lambda.to_python(py)?)?;
                            d.set_item("kp_motor", g.motor.kp.to_python(py)?)?;
                            d.set_item("kv_motor", g.motor.kv.to_python(py)?)?;
                            d.set_item("tau_max", c.law().tau_max().to_python(py)?)?;
                        }
                        AnyChainLaw::$bs(c) => {
                            let g = c.law().gains();
                            d.set_item("kd", g.kd.to_python(py)?)?;
                            d.set_item("lambda_", g.lambda.to_python(py)?)?;
                            d.set_item("k1", g.k1.to_python(py)?)?;
                            d.set_item("k2", g.k2.to_python(py)?)?;
                            d.set_item("tau_max", c.law().tau_max().to_python(py)?)?;
                        }
                    )+
                }
                Ok(d)
            }

            /// A cascade's realisation and discretisation, `None` for PD+G and PID.
            fn cascade_setting(&self) -> Option<(exo_core::control::MotorReference, Discretisation)> {
                match self {
                    $(
                        AnyChainLaw::$ct(c) => Some((c.law().realisation(), c.law().discretisation())),
                        AnyChainLaw::$st(c) => Some((c.law().realisation(), c.law().discretisation())),
                        AnyChainLaw::$bs(c) => Some((c.law().realisation(), c.law().discretisation())),
                    )+
                    _ => None,
                }
            }
        }
    };
}
chain_laws!(
    (1, 4, 5, J1, Pd1, Pid1, Ct1, St1, Bs1),
    (2, 8, 10, J2, Pd2, Pid2, Ct2, St2, Bs2),
    (3, 12, 15, J3, Pd3, Pid3, Ct3, St3, Bs3),
    (4, 16, 20, J4, Pd4, Pid4, Ct4, St4, Bs4),
    (5, 20, 25, J5, Pd5, Pid5, Ct5, St5, Bs5),
    (6, 24, 30, J6, Pd6, Pid6, Ct6, St6, Bs6),
    (7, 28, 35, J7, Pd7, Pid7, Ct7, St7, Bs7)
);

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
        Ok(Self {
            inner: AnyChainLaw::pd_gravity(&chain.inner, kp, kd, motor_damping, tau_max)?,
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
        Ok(Self {
            inner: AnyChainLaw::pid(&chain.inner, kp, ki, kd, tau_max)?,
        })
    }

    /// Computed-torque sliding mode, paper 001 eq. (17)-(26), on ``chain``.
    #[staticmethod]
    #[pyo3(signature = (chain, *, k, lambda_, kp_motor, kv_motor, phi = None, tau_max = None,
                        motor_reference = None, reference_order = None, bandwidth = None,
                        lipschitz = None))]
    #[allow(clippy::too_many_arguments)]
    fn ct_smc<'py>(
        chain: PyRef<'_, PySeaChain>,
        k: Arg<'_, 'py>,
        lambda_: Arg<'_, 'py>,
        kp_motor: Arg<'_, 'py>,
        kv_motor: Arg<'_, 'py>,
        phi: OptArg<'_, 'py>,
        tau_max: OptArg<'_, 'py>,
        motor_reference: OptArg<'_, 'py>,
        reference_order: OptArg<'_, 'py>,
        bandwidth: OptArg<'_, 'py>,
        lipschitz: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let options = CascadeOptions::from_args(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
            None,
            None,
        )?;
        // The paper's default boundary layer (Table 4 gives none), rad/s.
        let phi = given("phi", phi, real)?.unwrap_or(CtSmcGains::paper().phi);
        Ok(Self {
            inner: AnyChainLaw::ct_smc(
                &chain.inner,
                k,
                lambda_,
                kp_motor,
                kv_motor,
                phi,
                tau_max,
                &options,
            )?,
        })
    }

    /// Computed-torque super-twisting sliding mode, paper 001 eq. (27)-(33), on ``chain``.
    #[staticmethod]
    #[pyo3(signature = (chain, *, k1, k2, lambda_, kp_motor, kv_motor, tau_max = None,
                        motor_reference = None, reference_order = None, bandwidth = None,
                        lipschitz = None, discretisation = None, period = None))]
    #[allow(clippy::too_many_arguments)]
    fn ct_super_twisting<'py>(
        chain: PyRef<'_, PySeaChain>,
        k1: Arg<'_, 'py>,
        k2: Arg<'_, 'py>,
        lambda_: Arg<'_, 'py>,
        kp_motor: Arg<'_, 'py>,
        kv_motor: Arg<'_, 'py>,
        tau_max: OptArg<'_, 'py>,
        motor_reference: OptArg<'_, 'py>,
        reference_order: OptArg<'_, 'py>,
        bandwidth: OptArg<'_, 'py>,
        lipschitz: OptArg<'_, 'py>,
        discretisation: OptArg<'_, 'py>,
        period: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let options = CascadeOptions::from_args(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
            discretisation,
            period,
        )?;
        Ok(Self {
            inner: AnyChainLaw::ct_super_twisting(
                &chain.inner,
                k1,
                k2,
                lambda_,
                kp_motor,
                kv_motor,
                tau_max,
                &options,
            )?,
        })
    }

    /// Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49), on ``chain``.
    #[staticmethod]
    #[pyo3(signature = (chain, *, kd, lambda_, k1, k2, tau_max = None, motor_reference = None,
                        reference_order = None, bandwidth = None, lipschitz = None,
                        discretisation = None, period = None))]
    #[allow(clippy::too_many_arguments)]
    fn backstepping_super_twisting<'py>(
        chain: PyRef<'_, PySeaChain>,
        kd: Arg<'_, 'py>,
        lambda_: Arg<'_, 'py>,
        k1: Arg<'_, 'py>,
        k2: Arg<'_, 'py>,
        tau_max: OptArg<'_, 'py>,
        motor_reference: OptArg<'_, 'py>,
        reference_order: OptArg<'_, 'py>,
        bandwidth: OptArg<'_, 'py>,
        lipschitz: OptArg<'_, 'py>,
        discretisation: OptArg<'_, 'py>,
        period: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let options = CascadeOptions::from_args(
            motor_reference,
            reference_order,
            bandwidth,
            lipschitz,
            discretisation,
            period,
        )?;
        Ok(Self {
            inner: AnyChainLaw::backstepping_super_twisting(
                &chain.inner,
                kd,
                lambda_,
                k1,
                k2,
                tau_max,
                &options,
            )?,
        })
    }

    /// A cascade's realisation of ``q_m^des'``, ``q_m^des''`` (``None`` for PD+G and PID).
    #[getter]
    fn motor_reference(&self) -> Option<crate::controllers::PyMotorReference> {
        self.inner
            .cascade_setting()
            .map(|(r, _)| crate::controllers::PyMotorReference { inner: r })
    }

    /// A cascade's discretisation of its super-twisting terms, ``"explicit"`` or
    /// ``"implicit"`` (``None`` for PD+G and PID).
    #[getter]
    fn discretisation(&self) -> Option<&'static str> {
        self.inner.cascade_setting().map(|(_, d)| d.kind())
    }

    /// ``"pd_gravity"``, ``"pid"``, ``"ct_smc"``, ``"ct_super_twisting"`` or
    /// ``"backstepping_super_twisting"``.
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
    /// ``q, qd, ...`` (1 to 5, dof); the motor torques (dof,), written into ``out`` if given.
    #[pyo3(signature = (t, y, reference, *, out = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: Arg,
        y: Arg,
        reference: Arg,
        out: OptArg<'_, 'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.inner
            .step(py, crate::convert::scalar("t", t)?, y, reference, out)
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
    ($(($n:literal, $nx:literal, $nc:literal, $variant:ident, $pd:ident, $pid:ident, $ct:ident,
        $st:ident, $bs:ident)),+) => {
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
                    let u_limit = given("u_limit", u_limit, broadcast::<$n>)?
                        .unwrap_or(c.actuators().torque_limit);
                    let held = c.state_on(&q0, &qd0);
                    let mut spec = JointRunSpec::<$n, $nx> {
                        duration,
                        dt,
                        x0: held,
                        u_limit,
                        log_every,
                        checks: RunChecks::default(),
                    };
                    let limits = *c.links().limits();
                    let plant = *c;
                    // A cascade starts with its motors on its virtual reference (as paper
                    // 001's leg runs do); PD+G and PID from the springs holding the links.
                    macro_rules! go_cascade {
                        ($law:expr) => {{
                            let first = $law.law();
                            let xc0 = first.start_states(0.0, &held, &first.initial_state(), &r0);
                            spec.x0 = first.consistent_start(0.0, &held, &xc0, &r0);
                            go!($law)
                        }};
                    }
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
                        AnyChainLaw::$ct(l) => go_cascade!(l),
                        AnyChainLaw::$st(l) => go_cascade!(l),
                        AnyChainLaw::$bs(l) => go_cascade!(l),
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
    (1, 4, 5, J1, Pd1, Pid1, Ct1, St1, Bs1),
    (2, 8, 10, J2, Pd2, Pid2, Ct2, St2, Bs2),
    (3, 12, 15, J3, Pd3, Pid3, Ct3, St3, Bs3),
    (4, 16, 20, J4, Pd4, Pid4, Ct4, St4, Bs4),
    (5, 20, 25, J5, Pd5, Pid5, Ct5, St5, Bs5),
    (6, 24, 30, J6, Pd6, Pid6, Ct6, St6, Bs6),
    (7, 28, 35, J7, Pd7, Pid7, Ct7, St7, Bs7)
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
