//! `exoctl.AdmittanceLoop`: the admittance (3) and CLIK (5) around M1 or M2/M3 on any arm of
//! 1 to 7 joints (`exo_core::interaction::AdmittanceLoop`), stepped from a device loop. One
//! variant per inner law and size; the user docs are in `_core.pyi`.

use exo_core::control::{ArmPdGravity, PpcNodes};
use exo_core::interaction::{AdmittanceLoop, AdmittanceSettings, Damping};
use nalgebra::Vector2;
use pyo3::prelude::*;

use crate::arm::{AnyArm, PySerialArm};
use crate::convert::{broadcast, exact, given, out_arg, scalar, type_err, value_err, vector_out};
use crate::convert::{Arg, OptArg, PyArr, ToPython};
use crate::errors::BindResult;
use crate::p002::{AnyPd, AnyPpc, PyArmPdGravity, PyPrescribedPerformance};

/// The loop around one inner law of one size, by value.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
enum AnyLoop {
    Pd1(AdmittanceLoop<1, 2, ArmPdGravity<1>>),
    Pd2(AdmittanceLoop<2, 4, ArmPdGravity<2>>),
    Pd3(AdmittanceLoop<3, 6, ArmPdGravity<3>>),
    Pd4(AdmittanceLoop<4, 8, ArmPdGravity<4>>),
    Pd5(AdmittanceLoop<5, 10, ArmPdGravity<5>>),
    Pd6(AdmittanceLoop<6, 12, ArmPdGravity<6>>),
    Pd7(AdmittanceLoop<7, 14, ArmPdGravity<7>>),
    Ppc1(AdmittanceLoop<1, 2, PpcNodes<1, 4>>),
    Ppc2(AdmittanceLoop<2, 4, PpcNodes<2, 8>>),
    Ppc3(AdmittanceLoop<3, 6, PpcNodes<3, 12>>),
    Ppc4(AdmittanceLoop<4, 8, PpcNodes<4, 16>>),
    Ppc5(AdmittanceLoop<5, 10, PpcNodes<5, 20>>),
    Ppc6(AdmittanceLoop<6, 12, PpcNodes<6, 24>>),
    Ppc7(AdmittanceLoop<7, 14, PpcNodes<7, 28>>),
}

/// `$body` with `$l` bound to the loop, `N` and `NX` to its sizes.
macro_rules! with_loop {
    ($value:expr, $l:ident, $n:ident, $nx:ident => $body:expr) => {
        with_loop!(@ $value, $l, $n, $nx, $body;
            Pd1 1 2, Pd2 2 4, Pd3 3 6, Pd4 4 8, Pd5 5 10, Pd6 6 12, Pd7 7 14,
            Ppc1 1 2, Ppc2 2 4, Ppc3 3 6, Ppc4 4 8, Ppc5 5 10, Ppc6 6 12, Ppc7 7 14)
    };
    (@ $value:expr, $l:ident, $n:ident, $nx:ident, $body:expr; $($v:ident $sn:literal $snx:literal),+) => {
        match $value {
            $(AnyLoop::$v($l) => {
                #[allow(dead_code)]
                const $n: usize = $sn;
                #[allow(dead_code)]
                const $nx: usize = $snx;
                $body
            })+
        }
    };
}

/// The settings of every size, from the constructor's keywords.
struct LoopArgs<'a, 'py> {
    mass: Arg<'a, 'py>,
    damping: Arg<'a, 'py>,
    stiffness: OptArg<'a, 'py>,
    clik_gain: f64,
    period: f64,
    q0: Arg<'a, 'py>,
    rest_point: OptArg<'a, 'py>,
}

impl LoopArgs<'_, '_> {
    fn settings<const N: usize>(&self) -> PyResult<AdmittanceSettings<N>> {
        Ok(AdmittanceSettings {
            mass: broadcast("mass", self.mass)?,
            damping: Damping::Constant(broadcast("damping", self.damping)?),
            stiffness: given("stiffness", self.stiffness, broadcast::<2>)?
                .unwrap_or_else(Vector2::zeros),
            clik_gain: self.clik_gain,
            period: self.period,
            q0: exact::<N>("q0", self.q0)?,
        })
    }

    /// The loop on `arm` around `inner`, its rest point set if given.
    fn build<const N: usize, const NX: usize, C>(
        &self,
        arm: exo_core::model::SerialArm<N>,
        inner: C,
    ) -> BindResult<AdmittanceLoop<N, NX, C>>
    where
        C: exo_core::control::Controller<
            NX,
            N,
            Reference = exo_core::reference::JointTrajectory<N>,
        >,
    {
        let l = AdmittanceLoop::new(arm, inner, self.settings::<N>()?)?;
        Ok(match given("rest_point", self.rest_point, exact::<2>)? {
            Some(p) => l.with_rest_point(p)?,
            None => l,
        })
    }
}

/// The loop of `arm`'s size around `inner` (an M1 or M2/M3 law of the same size).
fn build(arm: &AnyArm, inner: &Bound<'_, PyAny>, args: &LoopArgs) -> BindResult<AnyLoop> {
    macro_rules! pairs {
        ($laws:expr, $family:ident: $($v:ident => $loop:ident),+) => {
            match (arm, $laws) {
                $(
                    (AnyArm::$v(a), $family::$v(c)) => Ok(AnyLoop::$loop(args.build(*a, c.clone())?)),
                )+
                _ => Err(value_err("inner", "a law of as many joints as the arm").into()),
            }
        };
    }
    if let Ok(pd) = inner.extract::<PyRef<PyArmPdGravity>>() {
        pairs!(&pd.inner, AnyPd: J1 => Pd1, J2 => Pd2, J3 => Pd3, J4 => Pd4, J5 => Pd5, J6 => Pd6, J7 => Pd7)
    } else if let Ok(ppc) = inner.extract::<PyRef<PyPrescribedPerformance>>() {
        pairs!(&ppc.inner, AnyPpc: J1 => Ppc1, J2 => Ppc2, J3 => Ppc3, J4 => Ppc4, J5 => Ppc5, J6 => Ppc6, J7 => Ppc7)
    } else {
        Err(type_err(
            "inner",
            "an exoctl.ArmPdGravity or exoctl.PrescribedPerformance",
        )
        .into())
    }
}

/// Paper 002's admittance (3) and CLIK (5) around a joint-space law, for a device loop.
#[pyclass(name = "AdmittanceLoop", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyAdmittanceLoop {
    inner: AnyLoop,
}

#[pymethods]
impl PyAdmittanceLoop {
    #[new]
    #[pyo3(signature = (arm, inner, *, mass, damping, clik_gain, q0, stiffness = None,
                        period = None, rest_point = None))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        arm: PyRef<'_, PySerialArm>,
        inner: Arg<'_, 'py>,
        mass: Arg<'_, 'py>,
        damping: Arg<'_, 'py>,
        clik_gain: Arg<'_, 'py>,
        q0: Arg<'_, 'py>,
        stiffness: OptArg<'_, 'py>,
        period: OptArg<'_, 'py>,
        rest_point: OptArg<'_, 'py>,
    ) -> BindResult<Self> {
        let args = LoopArgs {
            mass,
            damping,
            stiffness,
            clik_gain: scalar("clik_gain", clik_gain)?,
            // A 1 kHz device loop unless told.
            period: given("period", period, scalar)?.unwrap_or(1e-3),
            q0,
            rest_point,
        };
        Ok(Self {
            inner: build(&arm.inner, inner, &args)?,
        })
    }

    /// One control sample: ``y = [q, qd]`` (2 dof,), the sensed handle force ``force`` (2,),
    /// N, in the task plane; the joint torques (dof,), written into ``out`` if given (checked
    /// before the loop steps, as the other laws' ``out``).
    #[pyo3(signature = (t, y, force, *, out = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: Arg,
        y: Arg,
        force: Arg,
        out: OptArg<'_, 'py>,
    ) -> PyArr<'py> {
        let t = scalar("t", t)?;
        let force = exact::<2>("force", force)?;
        with_loop!(&mut self.inner, l, N, NX => {
            let y = exact::<NX>("y", y)?;
            let out = out_arg::<N>(out)?;
            let (q, qd) = exo_core::model::serial_arm::split_state::<N, NX>(&y);
            vector_out(py, &l.step(t, &q, &qd, &force), out)
        })
    }

    /// Back to the state after construction.
    fn reset(&mut self) {
        with_loop!(&mut self.inner, l, _N, _NX => l.reset())
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        with_loop!(&self.inner, _l, N, _NX => N)
    }

    /// The admittance's output ``x_c`` (2,), m.
    #[getter]
    fn x_c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_loop!(&self.inner, l, _N, _NX => l.commanded_position().to_python(py))
    }

    /// The CLIK's joint command ``q_c`` (dof,), rad.
    #[getter]
    fn q_c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_loop!(&self.inner, l, _N, _NX => l.joint_command().to_python(py))
    }

    /// The rest point ``x_d`` (2,), m.
    #[getter]
    fn rest_point<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        with_loop!(&self.inner, l, _N, _NX => l.rest_point().to_python(py))
    }

    fn __repr__(&self) -> String {
        format!("AdmittanceLoop({} joints)", self.dof())
    }
}

/// Registers the class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PyAdmittanceLoop;)
}
