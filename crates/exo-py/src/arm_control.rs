//! Paper 002's controllers for the 4-joint arm (`exoctl.controllers.ArmPdGravity`,
//! `exoctl.controllers.PrescribedPerformance`) and its simulation entry point
//! (`exoctl._core.simulate_arm`).

use exo_core::control::{
    ArmPdGravity, Controller, OnBound, PerformanceForm, PpcGains, PpcStatus, PrescribedPerformance,
};
use exo_core::model::serial_arm::join_state;
use exo_core::model::SerialArm;
use exo_core::nn::RbfNetwork;
use exo_core::prelude::*;
use exo_core::reference::FourierReference;
use exo_core::sim::RunSummary;
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::arm::PySerialArm;
use crate::convert::{
    core_err, fixed, positive, svector_to_numpy, to_numpy1, to_numpy2, value_err,
};

type V4 = SVector<f64, 4>;
/// Lower and upper error bounds.
type Bounds<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn gains4(name: &str, obj: Option<&Bound<'_, PyAny>>, default: V4) -> PyResult<V4> {
    match obj {
        Some(v) => fixed::<4>(name, v, true),
        None => Ok(default),
    }
}

fn model_of(model: Option<PySerialArm>) -> SerialArm<4> {
    model.map(|m| m.inner).unwrap_or_else(SerialArm::panda4)
}

fn status_dict<'py>(py: Python<'py>, s: &PpcStatus) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("bound_samples", s.bound_samples)?;
    match s.first_bound {
        Some((t, j)) => {
            d.set_item("first_bound_time", t)?;
            d.set_item("first_bound_joint", j)?;
        }
        None => {
            d.set_item("first_bound_time", py.None())?;
            d.set_item("first_bound_joint", py.None())?;
        }
    }
    d.set_item("fallback_time", s.fallback_since)?;
    d.set_item("nonfinite_samples", s.nonfinite_samples)?;
    d.set_item("samples", s.samples)?;
    Ok(d)
}

/// A reference sample as a `(k, 4)` array-like, rows q, qd, qdd, ... (1 to 5 rows).
fn arm_sample(obj: &Bound<'_, PyAny>) -> PyResult<JointTrajectory<4>> {
    let (rows, data) = crate::convert::matrix("reference", obj, 4)?;
    if rows == 0 || rows > 5 {
        return Err(value_err(
            "reference",
            format!("expected 1 to 5 rows (q, qd, qdd, ...), got {rows}"),
        ));
    }
    let mut s = JointTrajectory::hold(V4::zeros());
    let slots = [&mut s.q, &mut s.qd, &mut s.qdd, &mut s.qddd, &mut s.qdddd];
    for (slot, row) in slots.into_iter().zip(data.chunks_exact(4)) {
        *slot = V4::from_column_slice(row);
    }
    Ok(s)
}

fn check_t(t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(value_err("t", "must be finite"))
    }
}

/// M1 of paper 002: PD with gravity compensation, `tau = -k_p e - k_d e' + G0(q)`,
/// `e = q - q_c`. ``model`` is the nominal arm supplying ``G0`` (default: ``SerialArm()``).
/// Gains: a scalar or 4 values.
#[pyclass(name = "ArmPdGravity", module = "exoctl._core", from_py_object)]
#[derive(Clone)]
pub struct PyArmPdGravity {
    pub inner: ArmPdGravity<4>,
}

#[pymethods]
impl PyArmPdGravity {
    #[new]
    #[pyo3(signature = (*, kp = None, kd = None, model = None, tau_max = 85.0))]
    fn new(
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        model: Option<PySerialArm>,
        tau_max: f64,
    ) -> PyResult<Self> {
        let kp = gains4("kp", kp, V4::repeat(135.0))?;
        let kd = gains4("kd", kd, V4::repeat(62.0))?;
        let tau_max = positive("tau_max", tau_max)?;
        Ok(Self {
            inner: ArmPdGravity::new(kp, kd, model_of(model), tau_max).map_err(core_err)?,
        })
    }

    /// Section IV.A: ``k_p = 135``, ``k_d = 62``, 85 N m.
    #[staticmethod]
    #[pyo3(signature = (model = None))]
    fn paper(model: Option<PySerialArm>) -> Self {
        Self {
            inner: ArmPdGravity::paper(model_of(model)),
        }
    }

    /// The gains as a dict.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kp", svector_to_numpy(py, self.inner.kp()))?;
        d.set_item("kd", svector_to_numpy(py, self.inner.kd()))?;
        Ok(d)
    }

    /// The output limit per joint, N m.
    #[getter]
    fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, self.inner.tau_max())
    }

    /// One sample: ``y = [q, qd]`` (8,), ``reference`` rows ``q_c, q_c'`` (2 to 5, 4).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        y: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = check_t(t)?;
        let y = fixed::<8>("y", y, false)?;
        let r = arm_sample(reference)?;
        Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
    }

    /// Nothing to reset (no internal state).
    fn reset(&mut self) {}

    fn __repr__(&self) -> String {
        format!(
            "ArmPdGravity(kp={:?}, kd={:?})",
            self.inner.kp().as_slice(),
            self.inner.kd().as_slice()
        )
    }
}

/// One concrete controller per network size (3, 7 or 15 nodes; a pyclass cannot be
/// generic). The size difference is a few kB, copied once per run: not worth boxing.
#[derive(Clone)]
#[allow(clippy::large_enum_variant)]
pub enum AnyPpc {
    N3(PrescribedPerformance<4, 16, 3>),
    N7(PrescribedPerformance<4, 16, 7>),
    N15(PrescribedPerformance<4, 16, 15>),
}

macro_rules! each_ppc {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            AnyPpc::N3($c) => $body,
            AnyPpc::N7($c) => $body,
            AnyPpc::N15($c) => $body,
        }
    };
}

impl AnyPpc {
    #[allow(clippy::too_many_arguments)]
    fn build(
        form: PerformanceForm,
        gains: PpcGains<4>,
        model: SerialArm<4>,
        nodes: usize,
        range: (f64, f64),
        width: f64,
        use_network: bool,
        tau_max: f64,
        on_bound: OnBound<4>,
    ) -> exo_core::Result<Self> {
        macro_rules! make {
            ($d:literal, $v:ident) => {
                AnyPpc::$v(
                    PrescribedPerformance::<4, 16, $d>::new(
                        form,
                        gains,
                        model,
                        RbfNetwork::diagonal(range.0, range.1, width)?,
                        use_network,
                        tau_max,
                    )?
                    .with_on_bound(on_bound)?,
                )
            };
        }
        Ok(match nodes {
            3 => make!(3, N3),
            7 => make!(7, N7),
            15 => make!(15, N15),
            _ => {
                return Err(exo_core::ExoError::invalid(
                    "nodes",
                    "must be one of 3, 7, 15 (the compiled network sizes)",
                ))
            }
        })
    }

    fn nodes(&self) -> usize {
        match self {
            Self::N3(_) => 3,
            Self::N7(_) => 7,
            Self::N15(_) => 15,
        }
    }

    fn status(&self) -> PpcStatus {
        each_ppc!(self, c => *c.status())
    }

    fn form(&self) -> PerformanceForm {
        each_ppc!(self, c => *c.form())
    }

    fn gains(&self) -> PpcGains<4> {
        each_ppc!(self, c => *c.gains())
    }

    fn on_bound(&self) -> OnBound<4> {
        each_ppc!(self, c => *c.on_bound())
    }

    fn uses_network(&self) -> bool {
        each_ppc!(self, c => c.uses_network())
    }

    fn initial_error(&self) -> V4 {
        each_ppc!(self, c => *c.initial_error())
    }

    fn step(&mut self, t: f64, y: &SVector<f64, 8>, r: &JointTrajectory<4>) -> V4 {
        each_ppc!(self, c => c.step(t, y, r))
    }

    fn reset(&mut self) {
        each_ppc!(self, c => PrescribedPerformance::reset(c))
    }
}

/// M2 / M3 of paper 002 (prescribed performance with neural backstepping, eq. (11)-(37)).
///
/// ``form="predefined"`` is M3 (eq. (12)-(15): ``t_conv``, ``phi``, ``rho_inf``);
/// ``form="shifted"`` is M2 (eq. (11) on the shifted error ``e - psi(t) e(0)``: ``rho0``,
/// ``rho_inf``, ``phi``, ``t_shift``). Gains (a scalar or 4 values): ``k1, k2, r1, r2, h1, h2,
/// gamma``; ``p`` the leakage of (37); ``delta`` the regularisation of (36)'s Moore-Penrose
/// term; ``lambda_max`` the clamp of ``|lambda|`` (reaching it is reported in ``status``).
/// Network: ``nodes`` in (3, 7, 15) centres on the diagonal of ``[lo, hi]^16`` with width
/// ``width``; ``use_network=False`` drops it. ``model``: the nominal arm ``M0, C0, G0``.
/// ``on_bound``: what to do once an error reaches its bound (always reported in ``status``):
/// ``"continue"`` with the clamped law (the paper's), or ``"fallback"`` to PD + G0 with
/// ``fallback_kp``, ``fallback_kd`` for the rest of the run.
#[pyclass(
    name = "PrescribedPerformance",
    module = "exoctl._core",
    from_py_object
)]
#[derive(Clone)]
pub struct PyPrescribedPerformance {
    pub inner: AnyPpc,
}

#[pymethods]
impl PyPrescribedPerformance {
    #[new]
    #[pyo3(signature = (
        form = "predefined", *, model = None, k1 = None, k2 = None, r1 = None, r2 = None,
        h1 = None, h2 = None, gamma = None, p = 1.0, delta = 1e-3, lambda_max = 0.999999,
        t_conv = 3.0, phi = 3.0, rho_inf = 0.02, rho0 = 1.0, t_shift = 3.0, nodes = 7,
        centre_range = (-3.0, 3.0), width = 10.0, use_network = true, tau_max = 85.0,
        on_bound = "continue", fallback_kp = None, fallback_kd = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        form: &str,
        model: Option<PySerialArm>,
        k1: Option<&Bound<'_, PyAny>>,
        k2: Option<&Bound<'_, PyAny>>,
        r1: Option<&Bound<'_, PyAny>>,
        r2: Option<&Bound<'_, PyAny>>,
        h1: Option<&Bound<'_, PyAny>>,
        h2: Option<&Bound<'_, PyAny>>,
        gamma: Option<&Bound<'_, PyAny>>,
        p: f64,
        delta: f64,
        lambda_max: f64,
        t_conv: f64,
        phi: f64,
        rho_inf: f64,
        rho0: f64,
        t_shift: f64,
        nodes: usize,
        centre_range: (f64, f64),
        width: f64,
        use_network: bool,
        tau_max: f64,
        on_bound: &str,
        fallback_kp: Option<&Bound<'_, PyAny>>,
        fallback_kd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let on_bound = match on_bound {
            "continue" => OnBound::Continue,
            "fallback" => OnBound::Fallback {
                kp: gains4("fallback_kp", fallback_kp, V4::repeat(135.0))?,
                kd: gains4("fallback_kd", fallback_kd, V4::repeat(62.0))?,
            },
            _ => {
                return Err(value_err(
                    "on_bound",
                    format!("unknown policy {on_bound:?}; expected 'continue' or 'fallback'"),
                ))
            }
        };
        let d = PpcGains::paper();
        let gains = PpcGains {
            k1: gains4("k1", k1, d.k1)?,
            k2: gains4("k2", k2, d.k2)?,
            r1: gains4("r1", r1, d.r1)?,
            r2: gains4("r2", r2, d.r2)?,
            h1: gains4("h1", h1, d.h1)?,
            h2: gains4("h2", h2, d.h2)?,
            gamma: gains4("gamma", gamma, d.gamma)?,
            p,
            delta,
            lambda_max,
        };
        let form = match form {
            "predefined" => PerformanceForm::PredefinedTime {
                t_conv,
                phi,
                rho_inf,
            },
            "shifted" => PerformanceForm::Shifted {
                rho0,
                rho_inf,
                phi,
                t_shift,
            },
            _ => {
                return Err(value_err(
                    "form",
                    format!("unknown form {form:?}; expected 'predefined' (M3) or 'shifted' (M2)"),
                ))
            }
        };
        let inner = AnyPpc::build(
            form,
            gains,
            model_of(model),
            nodes,
            centre_range,
            width,
            use_network,
            tau_max,
            on_bound,
        )
        .map_err(core_err)?;
        Ok(Self { inner })
    }

    /// The network size.
    #[getter]
    fn nodes(&self) -> usize {
        self.inner.nodes()
    }

    /// ``"predefined"`` (M3) or ``"shifted"`` (M2).
    #[getter]
    fn form(&self) -> &'static str {
        match self.inner.form() {
            PerformanceForm::PredefinedTime { .. } => "predefined",
            PerformanceForm::Shifted { .. } => "shifted",
        }
    }

    /// Whether the network term is used.
    #[getter]
    fn use_network(&self) -> bool {
        self.inner.uses_network()
    }

    /// ``"continue"`` or ``"fallback"``.
    #[getter]
    fn on_bound(&self) -> &'static str {
        match self.inner.on_bound() {
            OnBound::Continue => "continue",
            OnBound::Fallback { .. } => "fallback",
        }
    }

    /// The gains as a dict.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.inner.gains();
        let d = PyDict::new(py);
        for (n, v) in [
            ("k1", g.k1),
            ("k2", g.k2),
            ("r1", g.r1),
            ("r2", g.r2),
            ("h1", g.h1),
            ("h2", g.h2),
            ("gamma", g.gamma),
        ] {
            d.set_item(n, svector_to_numpy(py, &v))?;
        }
        d.set_item("p", g.p)?;
        d.set_item("delta", g.delta)?;
        d.set_item("lambda_max", g.lambda_max)?;
        Ok(d)
    }

    /// Bound events of the current run: ``bound_samples``, ``first_bound_time``,
    /// ``first_bound_joint``, ``fallback_time``, ``nonfinite_samples``, ``samples``.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        status_dict(py, &self.inner.status())
    }

    /// The initial error ``e(0)`` of the current run.
    #[getter]
    fn initial_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        svector_to_numpy(py, &self.inner.initial_error())
    }

    /// The error bounds ``(lower, upper)`` at times ``t`` (since the start) for initial error
    /// ``e0`` of one joint: eq. (18) for M3, ``psi e0 -+ rho`` for M2.
    #[pyo3(signature = (t, e0 = 0.0))]
    fn error_bounds<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        e0: f64,
    ) -> PyResult<Bounds<'py>> {
        let t = crate::convert::vector("t", t)?;
        if !e0.is_finite() {
            return Err(value_err("e0", "must be finite"));
        }
        let form = self.inner.form();
        let (lo, hi): (Vec<f64>, Vec<f64>) = t.iter().map(|t| form.error_bounds(*t, e0)).unzip();
        Ok((to_numpy1(py, lo), to_numpy1(py, hi)))
    }

    /// One sample: ``y = [q, qd]`` (8,), ``reference`` rows ``q_c, q_c'`` (2 to 5, 4).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        y: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = check_t(t)?;
        let y = fixed::<8>("y", y, false)?;
        let r = arm_sample(reference)?;
        Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
    }

    /// Restores the state after construction.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "PrescribedPerformance(form={:?}, nodes={}, use_network={})",
            self.form(),
            self.nodes(),
            self.use_network()
        )
    }
}

/// The desired trajectory: eq. (44) unless overridden (one harmonic of period `period`).
fn reference_of(obj: Option<&Bound<'_, PyDict>>) -> PyResult<FourierReference<4>> {
    let mut period = core::f64::consts::TAU;
    let mut offset = V4::from([0.0, 0.3, 0.0, 1.57]);
    let mut cos = V4::from([0.3, 0.0, -0.3, 0.3]);
    let mut sin = V4::from([0.1, 0.1, 0.1, 0.0]);
    if let Some(d) = obj {
        for (key, value) in d.iter() {
            let name: String = key.extract()?;
            match name.as_str() {
                "period" => period = crate::convert::scalar("reference.period", &value)?,
                "offset" => offset = fixed::<4>("reference.offset", &value, true)?,
                "cos" => cos = fixed::<4>("reference.cos", &value, true)?,
                "sin" => sin = fixed::<4>("reference.sin", &value, true)?,
                _ => {
                    return Err(value_err(
                        "reference",
                        format!("unknown key {name:?}; known: period, offset, cos, sin"),
                    ))
                }
            }
        }
    }
    FourierReference::new(period, offset, vec![cos], vec![sin]).map_err(core_err)
}

#[allow(clippy::large_enum_variant)]
enum ArmLaw {
    Pd(ArmPdGravity<4>),
    Ppc(AnyPpc),
}

fn run_one<C: Controller<8, 4, Reference = JointTrajectory<4>>>(
    plant: &SerialArm<4>,
    c: &mut C,
    reference: &FourierReference<4>,
    x0: &SVector<f64, 8>,
    limit: &V4,
    config: &SimConfig,
    rows: usize,
) -> exo_core::Result<(RunSummary, TrajectoryLog)> {
    let mut log = TrajectoryLog::try_new(rows, 8, 4, 0)?;
    let s = simulate(
        plant,
        c,
        reference,
        &mut IdentitySensor,
        &mut Rk4,
        x0,
        limit,
        config,
        &mut log,
    )?;
    Ok((s, log))
}

/// Runs paper 002's tracking loop: the arm `plant` under `controller` (ArmPdGravity or
/// PrescribedPerformance) on eq. (44)'s trajectory (or `reference`), explicit RK4 at `dt`,
/// controller sampled every step, torques clipped to `u_limit`. Returns a dict with `t`,
/// `x` (rows `[q, qd]`), `u`, `q_ref`, `qd_ref`, `status`, `diverged_at`, `saturated_samples`,
/// and for the prescribed-performance laws `ppc_status` and `initial_error`.
#[pyfunction]
#[pyo3(signature = (plant, controller, *, duration, dt = 1e-3, q0 = None, qd0 = None,
                    u_limit = 85.0, reference = None, log_every = 1))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_arm<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    duration: f64,
    dt: f64,
    q0: Option<&Bound<'py, PyAny>>,
    qd0: Option<&Bound<'py, PyAny>>,
    u_limit: f64,
    reference: Option<&Bound<'py, PyDict>>,
    log_every: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let plant = plant
        .extract::<PySerialArm>()
        .map_err(|_| PyTypeError::new_err("plant: expected an exoctl.SerialArm"))?
        .inner;
    let law = if let Ok(c) = controller.extract::<PyArmPdGravity>() {
        ArmLaw::Pd(c.inner)
    } else if let Ok(c) = controller.extract::<PyPrescribedPerformance>() {
        ArmLaw::Ppc(c.inner)
    } else {
        return Err(PyTypeError::new_err(
            "controller: expected exoctl.controllers.ArmPdGravity or PrescribedPerformance",
        ));
    };
    let reference = reference_of(reference)?;
    let q0 = match q0 {
        Some(v) => fixed::<4>("q0", v, false)?,
        None => V4::from([0.0, 0.3, 0.0, 1.57]),
    };
    let qd0 = match qd0 {
        Some(v) => fixed::<4>("qd0", v, false)?,
        None => V4::zeros(),
    };
    let limit = V4::repeat(positive("u_limit", u_limit)?);
    let mut config = SimConfig::new(duration, dt);
    config.log_every = log_every;
    let counts = config.counts().map_err(core_err)?;
    let x0: SVector<f64, 8> = join_state(&q0, &qd0);
    let reference_run = reference.clone();
    let (result, ppc) = crate::guard::interruptible(py, move || match law {
        ArmLaw::Pd(mut c) => (
            run_one(
                &plant,
                &mut c,
                &reference_run,
                &x0,
                &limit,
                &config,
                counts.rows,
            ),
            None,
        ),
        ArmLaw::Ppc(mut c) => {
            let r = each_ppc!(&mut c, law =>
                run_one(&plant, law, &reference_run, &x0, &limit, &config, counts.rows));
            (r, Some(c))
        }
    })?;
    let (mut summary, log) = result.map_err(core_err)?;
    let out = PyDict::new(py);
    let rows = log.rows();
    let mut q_ref = Vec::with_capacity(rows * 4);
    let mut qd_ref = Vec::with_capacity(rows * 4);
    for t in log.t.iter() {
        let s = reference.sample(*t);
        q_ref.extend_from_slice(s.q.as_slice());
        qd_ref.extend_from_slice(s.qd.as_slice());
    }
    out.set_item("q_ref", to_numpy2(py, q_ref.clone(), 4)?)?;
    out.set_item("qd_ref", to_numpy2(py, qd_ref, 4)?)?;
    out.set_item("t", to_numpy1(py, log.t.clone()))?;
    out.set_item("x", to_numpy2(py, log.x.clone(), 8)?)?;
    out.set_item("u", to_numpy2(py, log.u.clone(), 4)?)?;
    let checks = exo_core::sim::RunChecks::default();
    summary.check_log(
        &log,
        &[0, 1, 2, 3],
        &[4, 5, 6, 7],
        limit.as_slice(),
        &checks,
    );
    summary.check_tracking(
        &log,
        |i| {
            (0..4)
                .map(|j| (q_ref[i * 4 + j] - log.x[i * 8 + j]).abs())
                .fold(0.0, f64::max)
        },
        &checks,
    );
    crate::convert::set_status(&out, &summary)?;
    out.set_item("saturated_samples", summary.saturated_samples)?;
    out.set_item("control_samples", summary.control_samples)?;
    if let Some(c) = ppc {
        out.set_item("ppc_status", status_dict(py, &c.status())?)?;
        out.set_item("initial_error", svector_to_numpy(py, &c.initial_error()))?;
    }
    Ok(out)
}
