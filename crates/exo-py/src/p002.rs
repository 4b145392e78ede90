//! Paper 002's wing from Python: M1-M3 on any arm of 1 to 7 joints (the paper's 4-joint arm
//! by default) and the tracking run (section IV.A; the general `sim::run_joint_tracking` for
//! another joint count), the interaction loop, its device-side controller and the sEMG
//! processing (section IV.B). Every default and rule lives in `exo_core::papers::p002` or the
//! general rooms; this file converts, delegates and maps errors. The user docs are in
//! `_core.pyi`.

use exo_core::control::{ArmPdGravity, Controller, PpcGains, PpcNodes, PpcSettings, PpcStatus};
use exo_core::interaction::{
    EmgProcessor, EmgSettings, EmgSynth, HumanParams, StiffnessMap, CHANNELS,
};
use exo_core::model::serial_arm::join_state;
use exo_core::model::SerialArm;
use exo_core::papers::p002::tracking::TrackingReference;
use exo_core::papers::p002::{
    self, interaction, ArmPpc, DesiredTrajectory, HriConfig, HriController, HriLog, HriParams,
    Strategy, TrackingLaw, TrackingRun, TrackingSpec,
};
use exo_core::reference::{JointReference, JointTrajectory, ReferenceSignal};
use exo_core::sim::{run_joint_tracking, JointRunSpec, RunChecks, RunSummary, TrajectoryLog};
use nalgebra::SVector;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};
use pyo3::IntoPyObjectExt;

use crate::arm::{sized_from, with_sized, AnyArm, PySerialArm};
use crate::convert::{
    broadcast, core_err, count_arg, exact, flag, for_entries, getters, given, keywords,
    keywords_dict, out_arg, repr_of, scalar, set_entries, set_keywords, svector_to_numpy,
    to_numpy1, to_numpy2, type_err, value_err, vector_out, Arg, Arr, Columns, Keyword, OptArg,
    PyArr, ToPython,
};
use crate::errors::BindResult;
use crate::reference::joint_reference;
use crate::results::{fields_by_name, RunOutcome, RunStatus};

/// The nominal arm `model` of a paper preset (paper 002's laws are written for its 4 joints),
/// the preset if not given.
fn model_of(model: Option<PySerialArm>) -> PyResult<SerialArm<4>> {
    model.map_or_else(|| Ok(p002::panda4()), |m| m.four("model"))
}

/// The nominal arm `model` of a law on any arm: paper 002's Panda-4 preset if not given.
fn any_model(model: Option<PySerialArm>) -> AnyArm {
    model.map_or(AnyArm::J4(p002::panda4()), |m| m.inner)
}

/// M1 on an arm of 1 to 7 joints, one variant per size. Held by value, as [`AnyArm`].
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum AnyPd {
    /// One joint.
    J1(ArmPdGravity<1>),
    /// Two joints.
    J2(ArmPdGravity<2>),
    /// Three joints.
    J3(ArmPdGravity<3>),
    /// Four joints (paper 002's).
    J4(ArmPdGravity<4>),
    /// Five joints.
    J5(ArmPdGravity<5>),
    /// Six joints.
    J6(ArmPdGravity<6>),
    /// Seven joints.
    J7(ArmPdGravity<7>),
}

sized_from!(AnyPd:
    J1 => ArmPdGravity<1>, J2 => ArmPdGravity<2>, J3 => ArmPdGravity<3>, J4 => ArmPdGravity<4>,
    J5 => ArmPdGravity<5>, J6 => ArmPdGravity<6>, J7 => ArmPdGravity<7>);

/// M2/M3 on an arm of 1 to 7 joints (`L = 4 N` network inputs), one variant per size; `J4` is
/// paper 002's [`ArmPpc`]. Held by value, as [`AnyArm`].
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum AnyPpc {
    /// One joint.
    J1(PpcNodes<1, 4>),
    /// Two joints.
    J2(PpcNodes<2, 8>),
    /// Three joints.
    J3(PpcNodes<3, 12>),
    /// Four joints (paper 002's).
    J4(ArmPpc),
    /// Five joints.
    J5(PpcNodes<5, 20>),
    /// Six joints.
    J6(PpcNodes<6, 24>),
    /// Seven joints.
    J7(PpcNodes<7, 28>),
}

sized_from!(AnyPpc:
    J1 => PpcNodes<1, 4>, J2 => PpcNodes<2, 8>, J3 => PpcNodes<3, 12>, J4 => ArmPpc,
    J5 => PpcNodes<5, 20>, J6 => PpcNodes<6, 24>, J7 => PpcNodes<7, 28>);

/// `step`, `reset` and `dof` of the tracking laws (M1, M2/M3) on any arm.
macro_rules! law_step {
    ($($ty:ty => $any:ident),*) => {$(
        #[pymethods]
        impl $ty {
            /// One sample: ``y = [q, qd]`` (2 dof,), ``reference`` rows ``q_c, q_c'`` (1 to 5,
            /// dof); the torques (dof,), written into ``out`` if given.
            #[pyo3(signature = (t, y, reference, *, out = None))]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: Arg,
                y: Arg,
                reference: Arg,
                out: OptArg<'_, 'py>,
            ) -> PyArr<'py> {
                let t = scalar("t", t)?;
                with_sized!(&mut self.inner, $any, c, N, NX, _L => {
                    let y = exact::<NX>("y", y)?;
                    let r = crate::reference::joint_rows::<N>(reference)?;
                    let out = out_arg::<N>(out)?;
                    vector_out(py, &Controller::<NX, N>::step(c, t, &y, &r), out)
                })
            }

            /// Restores the state after construction.
            fn reset(&mut self) {
                with_sized!(&mut self.inner, $any, c, N, NX, _L => Controller::<NX, N>::reset(c))
            }

            /// Number of joints.
            #[getter]
            fn dof(&self) -> usize {
                with_sized!(&self.inner, $any, _c, N, _NX, _L => N)
            }
        }
    )*};
}
law_step!(PyArmPdGravity => AnyPd, PyPrescribedPerformance => AnyPpc);

/// M1 of paper 002: PD with gravity compensation, on any arm.
#[pyclass(name = "ArmPdGravity", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyArmPdGravity {
    pub inner: AnyPd,
}

/// A dict of named vectors (a law's gains).
fn vectors<'py>(py: Python<'py>, items: &[(&str, &[f64])]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in items {
        d.set_item(name, to_numpy1(py, v.to_vec()))?;
    }
    Ok(d)
}

getters!(PyArmPdGravity |c, py| {
    /// The output limit per joint, N m.
    tau_max: with_sized!(c, AnyPd, l, _N, _NX, _L => l.tau_max().as_slice().to_vec()),
    /// The gains: ``kp``, ``kd`` (dof,) each.
    gains: with_sized!(c, AnyPd, l, _N, _NX, _L => {
        vectors(py, &[("kp", l.kp().as_slice()), ("kd", l.kd().as_slice())])?
    }),
});

#[pymethods]
impl PyArmPdGravity {
    #[new]
    #[pyo3(signature = (*, kp = None, kd = None, model = None, tau_max = None))]
    fn new(
        kp: OptArg,
        kd: OptArg,
        model: Option<PySerialArm>,
        tau_max: OptArg,
    ) -> BindResult<Self> {
        let model = any_model(model);
        let inner = with_sized!(model, AnyArm, arm, N, _NX, _L => {
            let kp = given("kp", kp, broadcast::<N>)?.unwrap_or(SVector::repeat(p002::PD_KP));
            let kd = given("kd", kd, broadcast::<N>)?.unwrap_or(SVector::repeat(p002::PD_KD));
            let tau_max = given("tau_max", tau_max, scalar)?.unwrap_or(p002::TAU_MAX);
            AnyPd::from(ArmPdGravity::new(kp, kd, arm, tau_max)?)
        });
        Ok(Self { inner })
    }

    /// Section IV.A: ``k_p = 135``, ``k_d = 62``, 85 N m.
    #[staticmethod]
    #[pyo3(signature = (model = None))]
    fn paper(model: Option<PySerialArm>) -> PyResult<Self> {
        Ok(Self {
            inner: AnyPd::J4(p002::m1(model_of(model)?)),
        })
    }

    fn __repr__(&self) -> String {
        with_sized!(&self.inner, AnyPd, c, _N, _NX, _L => {
            let (kp, kd) = (c.kp().as_slice(), c.kd().as_slice());
            format!("ArmPdGravity(kp={kp:?}, kd={kd:?})")
        })
    }
}

/// The bound events of one run of M2/M3 (``None`` times when the event did not occur).
#[pyclass(name = "PpcStatus", module = "exoctl._core", frozen)]
#[derive(Clone)]
pub struct PyPpcStatus {
    inner: PpcStatus,
}

fields_by_name!(PyPpcStatus);
crate::convert::pyclass_to_python!(PyPpcStatus);

getters!(PyPpcStatus |s| {
    bound_samples: s.bound_samples,
    first_bound_time: s.first_bound.map(|b| b.0),
    first_bound_joint: s.first_bound.map(|b| b.1),
    fallback_time: s.fallback_since,
    nonfinite_samples: s.nonfinite_samples,
    samples: s.samples,
});

repr_of!(
    PyPpcStatus,
    "PpcStatus",
    [bound_samples, first_bound_time, samples]
);

/// M2 / M3 of paper 002 (prescribed performance with neural backstepping, eq. (11)-(37)), on
/// any arm.
#[pyclass(
    name = "PrescribedPerformance",
    module = "exoctl._core",
    from_py_object
)]
#[derive(Clone)]
pub struct PyPrescribedPerformance {
    pub inner: AnyPpc,
}

/// M2/M3's gains by keyword on an `N`-joint arm: one table for the constructor and `gains`.
fn ppc_gains<const N: usize>() -> [Keyword<PpcGains<N>>; 10] {
    keywords![
        [k1, k2, r1, r2, h1, h2, gamma] = broadcast::<N>;
        [p, delta, lambda_max] = scalar;
    ]
}

/// Writes keyword `name` into `spec` (the gains, the network, the scalars of
/// [`PpcSettings::set_scalar`]); `TypeError` for a name that is none of them.
fn set_ppc<const N: usize>(spec: &mut PpcSettings<N>, name: &str, v: Arg) -> PyResult<()> {
    if let Some(k) = ppc_gains::<N>().iter().find(|k| k.name == name) {
        return (k.set)(&mut spec.gains, name, v);
    }
    match name {
        "nodes" => spec.nodes = v.extract().map_err(|_| type_err(name, "an integer"))?,
        "use_network" => spec.use_network = flag(name, v)?,
        "centre_range" => {
            spec.centre_range = v.extract().map_err(|_| type_err(name, "a pair (lo, hi)"))?;
        }
        _ if PpcSettings::<N>::SCALARS.contains(&name) => {
            spec.set_scalar(name, scalar(name, v)?);
        }
        _ => {
            let reason = format!("{name}: not a keyword argument of PrescribedPerformance");
            return Err(PyTypeError::new_err(reason));
        }
    }
    Ok(())
}

getters!(PyPrescribedPerformance |c, py| {
    /// The network size.
    nodes: with_sized!(c, AnyPpc, l, _N, _NX, _L => l.nodes()),
    /// ``"predefined"`` (M3) or ``"shifted"`` (M2).
    form: with_sized!(c, AnyPpc, l, N, _NX, _L => PpcSettings::<N>::form_name(&l.form())),
    /// Whether the network term is used.
    use_network: with_sized!(c, AnyPpc, l, _N, _NX, _L => l.uses_network()),
    /// ``"continue"`` or ``"fallback"``.
    on_bound: with_sized!(c, AnyPpc, l, N, _NX, _L => {
        PpcSettings::<N>::on_bound_name(&l.on_bound())
    }),
    /// The initial error ``e(0)`` of the current run.
    initial_error: with_sized!(c, AnyPpc, l, _N, _NX, _L => {
        l.initial_error().as_slice().to_vec()
    }),
    /// The gains: ``k1, k2, r1, r2, h1, h2, gamma`` (dof,) each, ``p``, ``delta``,
    /// ``lambda_max``.
    gains: with_sized!(c, AnyPpc, l, N, _NX, _L => {
        keywords_dict(py, &l.gains(), &ppc_gains::<N>())?
    }),
    /// Bound events of the current run.
    status: PyPpcStatus {
        inner: with_sized!(c, AnyPpc, l, _N, _NX, _L => l.status()),
    },
});
repr_of!(
    PyPrescribedPerformance,
    "PrescribedPerformance",
    [form, nodes, use_network]
);

#[pymethods]
impl PyPrescribedPerformance {
    #[new]
    #[pyo3(signature = (form = "predefined", *, model = None, on_bound = "continue", **kwargs))]
    fn new(
        form: &str,
        model: Option<PySerialArm>,
        on_bound: &str,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let model = any_model(model);
        let inner = with_sized!(model, AnyArm, arm, N, _NX, L => {
            let mut spec = p002::ppc_settings::<N>(form)?;
            let (mut kp, mut kd) = (None, None);
            for (key, v) in kwargs
                .into_iter()
                .flat_map(|d| d.iter())
                .filter(|(_, v)| !v.is_none())
            {
                match key.extract::<String>()?.as_str() {
                    "fallback_kp" => kp = Some(broadcast::<N>("fallback_kp", &v)?),
                    "fallback_kd" => kd = Some(broadcast::<N>("fallback_kd", &v)?),
                    name => set_ppc(&mut spec, name, &v)?,
                }
            }
            spec.on_bound = p002::on_bound_for::<N>(on_bound, kp, kd)?;
            AnyPpc::from(spec.build::<L>(arm)?)
        });
        Ok(Self { inner })
    }

    /// The error bounds ``(lower, upper)`` at times ``t`` for initial error ``e0``.
    #[pyo3(signature = (t, e0 = 0.0))]
    fn error_bounds<'py>(
        &self,
        py: Python<'py>,
        t: Arg,
        e0: f64,
    ) -> PyResult<(Arr<'py>, Arr<'py>)> {
        let t = crate::convert::vector("t", t)?;
        if !e0.is_finite() {
            return Err(value_err("e0", "must be finite"));
        }
        let form = with_sized!(&self.inner, AnyPpc, l, _N, _NX, _L => l.form());
        let (lo, hi): (Vec<f64>, Vec<f64>) = t.iter().map(|t| form.error_bounds(*t, e0)).unzip();
        Ok((to_numpy1(py, lo), to_numpy1(py, hi)))
    }
}

/// M2/M3's bound events and `e(0)` after a run (`None` for M1).
type PpcReport = Option<(PpcStatus, Vec<f64>)>;

/// A finished tracking run of an arm of any size, as the bindings show it.
struct ArmOutcome {
    summary: RunSummary,
    log: TrajectoryLog,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    joints: usize,
    /// M2/M3's bound events and `e(0)`; `None` for M1.
    ppc: PpcReport,
}

impl From<TrackingRun> for ArmOutcome {
    fn from(r: TrackingRun) -> Self {
        Self {
            summary: r.summary,
            log: r.log,
            q_ref: r.q_ref,
            qd_ref: r.qd_ref,
            joints: 4,
            ppc: r.ppc.map(|(s, e0)| (s, e0.as_slice().to_vec())),
        }
    }
}

/// One tracking run: the log, the desired trajectory, how the run ended, the control samples
/// and, for M2/M3, the bound events and ``e(0)``.
#[pyclass(name = "ArmRun", module = "exoctl._core", frozen)]
pub struct PyArmRun {
    inner: ArmOutcome,
}

getters!(PyArmRun |r, py| {
    t: Columns(&r.log.t, 1),
    x: to_numpy2(py, r.log.x.clone(), 2 * r.joints)?,
    u: to_numpy2(py, r.log.u.clone(), r.joints)?,
    q_ref: to_numpy2(py, r.q_ref.clone(), r.joints)?,
    qd_ref: to_numpy2(py, r.qd_ref.clone(), r.joints)?,
    outcome: RunOutcome::from(&r.summary),
    saturated_samples: r.summary.saturated_samples,
    control_samples: r.summary.control_samples,
    ppc_status: r.ppc.as_ref().map(|(inner, _)| PyPpcStatus { inner: *inner }),
    initial_error: r.ppc.as_ref().map(|(_, e0)| e0.clone()),
});

/// Eq. (44)'s keys (``reference=`` of :func:`simulate_arm`).
const TRAJECTORY: [Keyword<DesiredTrajectory>; 4] = keywords![
    [period] = scalar;
    [offset, cos, sin] = broadcast::<4>;
];

/// :func:`simulate_arm`'s keywords, on `TrackingSpec::default` (section IV.A).
const TRACKING: [Keyword<TrackingSpec>; 7] = keywords![
    [duration, dt] = scalar;
    [q0, qd0] = exact::<4>;
    [u_limit] = scalar;
    use Keyword {
        name: "reference",
        get: |s, py| match &s.reference {
            TrackingReference::Harmonic(d) => keywords_dict(py, d, &TRAJECTORY)?.to_python(py),
            TrackingReference::Signal(_) => Ok(py.None().into_bound(py)),
        },
        set: |s, n, v| {
            if let Ok(p) = v.extract::<crate::reference::PyPiecewiseReference>() {
                s.reference = TrackingReference::Signal(p.fixed::<4>(n)?.into());
                return Ok(());
            }
            let mut d = match &s.reference {
                TrackingReference::Harmonic(d) => *d,
                TrackingReference::Signal(_) => DesiredTrajectory::default(),
            };
            set_entries(&mut d, n, v, &TRAJECTORY, false)?;
            s.reference = TrackingReference::Harmonic(d);
            Ok(())
        },
    };
    "log_every": log_every = |n, v| count_arg(n, v, 0, 1 << 62);
];

/// :func:`simulate_arm`'s settings on an `N`-joint arm other than paper 002's.
struct GeneralRun<const N: usize> {
    duration: f64,
    dt: f64,
    q0: Option<SVector<f64, N>>,
    qd0: SVector<f64, N>,
    u_limit: f64,
    log_every: usize,
    reference: Option<JointReference<N>>,
}

fn general_keys<const N: usize>() -> [Keyword<GeneralRun<N>>; 7] {
    keywords![
        "duration": duration = scalar;
        "dt": dt = scalar;
        "q0": q0 = |n, v| exact::<N>(n, v).map(Some);
        "qd0": qd0 = exact::<N>;
        "u_limit": u_limit = scalar;
        "reference": reference = |n, v| joint_reference::<N>(n, v).map(Some), write_only;
        "log_every": log_every = |n, v| count_arg(n, v, 0, 1 << 62);
    ]
}

/// The tracking run of `law` on the `N`-joint arm `plant` with the keywords `kwargs` (the
/// defaults of section IV.A's where they carry over; see `_core.pyi`); `ppc` reads M2/M3's
/// bound events after the run.
fn run_general<C, const N: usize, const NX: usize>(
    py: Python<'_>,
    plant: AnyArm,
    mut law: C,
    kwargs: Option<&Bound<'_, PyDict>>,
    ppc: fn(&C) -> PpcReport,
) -> BindResult<ArmOutcome>
where
    C: Controller<NX, N, Reference = JointTrajectory<N>> + Send,
    SerialArm<N>: exo_core::model::Plant<NX, N> + TryFrom<AnyArm>,
{
    let dof = plant.dof();
    let plant = SerialArm::<N>::try_from(plant).map_err(|_| {
        value_err(
            "plant",
            format!("the arm has {dof} joints, the controller {N}"),
        )
    })?;
    let paper = TrackingSpec::default();
    let mut run = GeneralRun::<N> {
        duration: paper.duration,
        dt: paper.dt,
        q0: None,
        qd0: SVector::zeros(),
        u_limit: paper.u_limit,
        log_every: paper.log_every,
        reference: None,
    };
    let what = "simulate_arm argument";
    set_keywords(&mut run, kwargs, &general_keys::<N>(), what, true)?;
    let reference = run.reference.ok_or_else(|| {
        let reason = format!("required for a {N}-joint arm (eq. (44) is paper 002's 4 joints)");
        value_err("reference", reason)
    })?;
    let q0 = run.q0.unwrap_or(reference.sample(0.0).q);
    let spec = JointRunSpec::<N, NX> {
        duration: run.duration,
        dt: run.dt,
        x0: join_state(&q0, &run.qd0),
        u_limit: SVector::repeat(run.u_limit),
        log_every: run.log_every,
        checks: RunChecks::default(),
    };
    spec.validate()?;
    let limits = *plant.limits();
    let (out, law) = crate::guard::interruptible(py, move || {
        let out = run_joint_tracking(&plant, &mut law, &reference, &limits, &spec);
        (out, law)
    })?;
    let out = out?;
    Ok(ArmOutcome {
        summary: out.summary,
        log: out.log,
        q_ref: out.q_ref,
        qd_ref: out.qd_ref,
        joints: N,
        ppc: ppc(&law),
    })
}

/// Runs the tracking loop: `plant` under a copy of `controller`; paper 002's (section IV.A)
/// on a 4-joint arm, the general one on any other.
#[pyfunction]
#[pyo3(signature = (plant, controller, **kwargs))]
pub fn simulate_arm(
    py: Python<'_>,
    plant: Arg,
    controller: Arg,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<PyArmRun> {
    let plant = plant.extract::<PySerialArm>();
    let plant = plant.map_err(|_| type_err("plant", "an exoctl.SerialArm"))?;
    let pd = controller.extract::<PyArmPdGravity>().map(|c| c.inner);
    let ppc = controller
        .extract::<PyPrescribedPerformance>()
        .map(|c| c.inner);
    let inner = match (pd, ppc) {
        (Ok(AnyPd::J4(c)), _) => paper_run(py, &plant, TrackingLaw::Pd(c), kwargs)?,
        (_, Ok(AnyPpc::J4(c))) => paper_run(py, &plant, TrackingLaw::Ppc(c), kwargs)?,
        (Ok(law), _) => with_sized!(law, AnyPd, c, N, NX, _L => {
            run_general::<_, N, NX>(py, plant.inner, c, kwargs, |_| None)?
        }),
        (_, Ok(law)) => with_sized!(law, AnyPpc, c, N, NX, _L => {
            run_general::<_, N, NX>(py, plant.inner, c, kwargs, |c| {
                Some((c.status(), c.initial_error().as_slice().to_vec()))
            })?
        }),
        _ => {
            let what = "exoctl.controllers.ArmPdGravity or PrescribedPerformance";
            return Err(type_err("controller", what).into());
        }
    };
    Ok(PyArmRun { inner })
}

/// Paper 002's tracking loop (section IV.A) of a 4-joint `law` on `plant`.
fn paper_run(
    py: Python<'_>,
    plant: &PySerialArm,
    mut law: TrackingLaw,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<ArmOutcome> {
    let mut spec = TrackingSpec::default();
    set_keywords(&mut spec, kwargs, &TRACKING, "simulate_arm argument", true)?;
    spec.validate()?;
    let dof = plant.dof();
    let plant = SerialArm::<4>::try_from(plant.inner).map_err(|_| {
        value_err(
            "plant",
            format!("the arm has {dof} joints, the controller 4"),
        )
    })?;
    let run =
        crate::guard::interruptible(py, move || p002::run_tracking(&plant, &mut law, &spec))??;
    Ok(run.into())
}

/// One interaction run: one row per logged sample of the hand, the stiffnesses, the envelope
/// and the joints.
#[pyclass(name = "HriRun", module = "exoctl._core", frozen)]
pub struct PyHriRun {
    inner: HriLog,
}

getters!(PyHriRun |l| {
    t: Columns(&l.t, 1),
    x: Columns(&l.x, 2),
    v: Columns(&l.v, 2),
    x_d: Columns(&l.x_d, 2),
    x_c: Columns(&l.x_c, 2),
    x_hat: Columns(&l.x_hat, 2),
    force: Columns(&l.force, 2),
    k_x: Columns(&l.k_x, 1),
    k_h: Columns(&l.k_h, 1),
    mu_bar: Columns(&l.mu_bar, 1),
    damping: Columns(&l.damping, 2),
    tau: Columns(&l.tau, 4),
    q: Columns(&l.q, 4),
    qd: Columns(&l.qd, 4),
    q_c: Columns(&l.q_c, 4),
    /// ``COMPLETED``, or ``DIVERGED`` (at ``diverged_at``).
    status: l.diverged_at.map_or(RunStatus::Completed, |_| RunStatus::Diverged),
    diverged_at: l.diverged_at,
    bound_samples: l.bound_samples,
});

/// The overrides of the simulated subject (``subject=``).
fn set_subject(h: &mut HumanParams, arg: &str, d: Arg) -> PyResult<()> {
    for_entries(arg, d, |key, n, value| {
        match key {
            "centre" => h.centre = exact::<2>(n, value)?,
            "amplitude" => h.amplitude = broadcast::<2>(n, value)?,
            "seed" => h.seed = value.extract()?,
            _ => h.set(key, scalar(n, value)?).map_err(core_err)?,
        }
        Ok(())
    })
}

/// The overrides of the controllers' parameters (``params=``, by `HriParams::named`).
fn set_params(p: &mut HriParams, arg: &str, d: Arg) -> PyResult<()> {
    for_entries(arg, d, |key, n, value| {
        p.set(key, scalar(n, value)?).map_err(core_err)
    })
}

/// :func:`simulate_hri`'s keywords besides ``strategy`` and ``log_every``, on
/// `HriConfig::study` (``subject`` reads back as ``None``: it is written only).
const HRI: [Keyword<HriConfig>; 5] = keywords![
    use Keyword {
        name: "subject",
        get: |_, py| Ok(py.None().into_bound(py)),
        set: |c, n, v| set_subject(&mut c.human, n, v),
    };
    use Keyword {
        name: "params",
        get: |c, py| c.params.named().into_bound_py_any(py),
        set: |c, n, v| set_params(&mut c.params, n, v),
    };
    [duration, dt, nominal_scale] = scalar;
];

/// One run's configuration: the study's set-up for `strategy` with the overrides `d`
/// (:func:`simulate_hri`'s keywords, or, with `batch`, an entry of ``runs``: its errors name
/// ``runs``). ``duration`` defaults to the subject's period.
fn hri_config(strategy: &str, d: &Bound<'_, PyDict>, batch: bool) -> BindResult<HriConfig> {
    let mut cfg = HriConfig::study(strategy.parse::<Strategy>()?, 0);
    for (k, _) in d.copy()?.iter().filter(|(_, v)| v.is_none()) {
        d.del_item(k)?;
    }
    match batch {
        true => set_entries(&mut cfg, "runs", d, &HRI, false)?,
        false => set_keywords(&mut cfg, Some(d), &HRI, "simulate_hri argument", true)?,
    }
    if !d.contains("duration")? {
        cfg.duration = cfg.human.period;
    }
    cfg.validate()?;
    Ok(cfg)
}

/// Runs paper 002's interaction loop (section IV.B) for controller ``strategy``.
#[pyfunction]
#[pyo3(signature = (strategy, *, log_every = 1, **kwargs))]
pub fn simulate_hri(
    py: Python<'_>,
    strategy: &str,
    log_every: usize,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<PyHriRun> {
    let d = kwargs.map_or_else(|| Ok(PyDict::new(py)), |d| d.copy())?;
    let cfg = hri_config(strategy, &d, false)?;
    let log = crate::guard::interruptible(py, move || interaction::run(&cfg, log_every))??;
    Ok(PyHriRun { inner: log })
}

/// Runs many interaction loops in parallel (rayon), results in input order.
#[pyfunction]
#[pyo3(signature = (runs, *, log_every = 1))]
pub fn simulate_hri_batch<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyList>,
    log_every: usize,
) -> BindResult<Vec<PyHriRun>> {
    let mut configs = Vec::with_capacity(runs.len());
    for item in runs.iter() {
        let d = item
            .cast::<PyDict>()
            .map_err(|_| value_err("runs", "expected a list of dicts"))?;
        let d = d.copy()?;
        let strategy = d.get_item("strategy")?.filter(|v| !v.is_none());
        let strategy = strategy.ok_or_else(|| value_err("runs", "every run needs a 'strategy'"))?;
        let strategy: String = strategy.extract()?;
        d.del_item("strategy")?;
        configs.push(hri_config(&strategy, &d, true)?);
    }
    let logs =
        crate::guard::interruptible(py, move || interaction::run_batch(&configs, log_every))?;
    let runs = logs
        .into_iter()
        .map(|log| log.map(|inner| PyHriRun { inner }));
    Ok(runs.collect::<exo_core::Result<_>>()?)
}

/// The study's controller parameters, by the names :func:`simulate_hri`'s ``params`` takes.
#[pyfunction]
pub fn hri_default_params() -> Vec<(&'static str, f64)> {
    HriParams::paper().named()
}

/// The envelope of eq. (40)-(41) of a recorded ``(n, 8)`` sEMG array (not normalised).
#[pyfunction]
#[pyo3(signature = (emg, rate, window, cutoff = None))]
pub fn process_emg<'py>(
    py: Python<'py>,
    emg: Arg,
    rate: f64,
    window: usize,
    cutoff: OptArg,
) -> BindResult<Arr<'py>> {
    let (rows, data) = crate::convert::matrix("emg", emg, CHANNELS)?;
    let cutoff = given("cutoff", cutoff, scalar)?.unwrap_or(HriParams::paper().emg_cutoff);
    let mut proc = EmgProcessor::new(EmgSettings {
        rate,
        window,
        cutoff,
        mu_max: 1.0,
    })?;
    let mut out = vec![0.0; rows];
    proc.process(&data, &mut out)?;
    Ok(to_numpy1(py, out))
}

/// Eq. (42)-(43)'s keywords, on the study's map.
const STIFFNESS: [Keyword<StiffnessMap>; 3] = keywords![[varphi, k_min, k_max] = scalar;];

/// Eq. (42)-(43): the admittance stiffness ``K_x`` for normalised envelopes ``mu_bar``.
#[pyfunction]
#[pyo3(signature = (mu_bar, **kwargs))]
pub fn emg_stiffness<'py>(
    py: Python<'py>,
    mu_bar: Arg,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> BindResult<Arr<'py>> {
    let m = crate::convert::vector("mu_bar", mu_bar)?;
    let mut s = HriParams::paper().stiffness;
    set_keywords(&mut s, kwargs, &STIFFNESS, "emg_stiffness argument", true)?;
    let map = StiffnessMap::new(s.varphi, s.k_min, s.k_max)?;
    Ok(to_numpy1(py, m.iter().map(|v| map.stiffness(*v)).collect()))
}

/// Synthetic 8-channel sEMG (rows of 8) for the co-contraction levels ``c``.
#[pyfunction]
#[pyo3(signature = (c, *, seed = 0, rest = None, noise = None))]
pub fn synthesize_emg<'py>(
    py: Python<'py>,
    c: Arg,
    seed: u64,
    rest: OptArg,
    noise: OptArg,
) -> BindResult<Bound<'py, PyAny>> {
    let c = crate::convert::vector("c", c)?;
    let p = HriParams::paper();
    let rest = given("rest", rest, scalar)?.unwrap_or(p.emg_rest);
    let noise = given("noise", noise, scalar)?.unwrap_or(p.emg_noise);
    let mut synth = EmgSynth::new(rest, noise, seed)?;
    let mut out = Vec::with_capacity(c.len() * CHANNELS);
    for v in c.iter() {
        out.extend_from_slice(synth.sample(*v).as_slice());
    }
    Ok(to_numpy2(py, out, CHANNELS)?)
}

/// The figure-eight start point (task plane) of the study's start pose.
#[pyfunction]
pub fn hri_start_point() -> (f64, f64) {
    let p = interaction::start_point();
    (p[0], p[1])
}

/// Benchmark helper: wall seconds for `steps` control samples of the robot side of
/// `strategy`, timed in Rust (``exo_core::papers::p002::interaction::time_controller``).
#[pyfunction]
#[pyo3(signature = (strategy, steps = 10_000))]
pub fn time_hri_step(py: Python<'_>, strategy: &str, steps: usize) -> BindResult<f64> {
    let strategy = strategy.parse::<Strategy>()?;
    Ok(py.detach(move || interaction::time_controller(strategy, steps))?)
}

/// The robot side of paper 002's interaction controller, for a device loop.
#[pyclass(name = "InteractionController", module = "exoctl._core")]
pub struct PyInteractionController {
    inner: HriController,
    dt: f64,
}

getters!(PyInteractionController |c| {
    /// The admittance output ``x_c`` (2,), m.
    x_c: *c.admittance().position(),
    /// The intention estimate ``x_hat_d`` (2,), m (C3; the start point otherwise).
    x_hat: c.intention_estimate().0,
    /// The CLIK's joint command ``q_c`` (4,), rad.
    q_c: *c.clik().position(),
    /// ``K_x`` of the last sample (C3), N/m.
    stiffness: c.stiffness(),
    /// The normalised sEMG envelope of the last sample.
    envelope: c.envelope(),
});

#[pymethods]
impl PyInteractionController {
    #[new]
    #[pyo3(signature = (strategy, *, params = None, q0 = None, dt = None, nominal_scale = None,
                        seed = 0))]
    fn new(
        strategy: &str,
        params: OptArg,
        q0: OptArg,
        dt: OptArg,
        nominal_scale: OptArg,
        seed: u64,
    ) -> BindResult<Self> {
        let mut cfg = HriConfig::study(strategy.parse::<Strategy>()?, seed);
        if let Some(p) = params {
            set_params(&mut cfg.params, "params", p)?;
        }
        cfg.dt = given("dt", dt, scalar)?.unwrap_or(cfg.dt);
        cfg.nominal_scale =
            given("nominal_scale", nominal_scale, scalar)?.unwrap_or(cfg.nominal_scale);
        cfg.validate()?;
        if let Some(q) = q0 {
            cfg.q0 = exact::<4>("q0", q)?;
        }
        Ok(Self {
            inner: HriController::new(&cfg)?,
            dt: cfg.dt,
        })
    }

    /// One sample at ``t``: ``q, qd`` (4,), ``force`` (2,) N, ``emg`` (8,); the joint torque.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: Arg,
        q: Arg,
        qd: Arg,
        force: Arg,
        emg: Arg,
    ) -> PyArr<'py> {
        let (t, q, qd) = (scalar("t", t)?, exact::<4>("q", q)?, exact::<4>("qd", qd)?);
        let (f, e) = (exact::<2>("force", force)?, exact::<CHANNELS>("emg", emg)?);
        Ok(svector_to_numpy(
            py,
            &self.inner.step(t, self.dt, &q, &qd, &f, &e),
        ))
    }
}

/// Registers the wing's classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ARM_Q0", p002::Q0)?;
    m.add("HRI_START_POSE", interaction::START_POSE)?;
    crate::convert::add_to_module!(m;
        PyArmPdGravity, PyPrescribedPerformance, PyPpcStatus, PyArmRun, PyHriRun,
        PyInteractionController;
        simulate_arm, simulate_hri, simulate_hri_batch, hri_default_params, process_emg,
        emg_stiffness, synthesize_emg, hri_start_point, time_hri_step)
}
