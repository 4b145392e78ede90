//! `exoctl._core.simulate`: the closed-loop engines, the GIL released while they run.

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, ContinuousController, CtSmc, CtSuperTwisting, PdGravity,
    Pid,
};
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use exo_core::sim::{
    continuous_closed_loop_jacobian, sampled_closed_loop_jacobian, simulate as simulate_sampled,
    simulate_continuous, RunChecks, RunSummary,
};
use exo_core::sim::{simulate_multirate, EncoderSensor, Sensor};
use nalgebra::{SVector, Vector2};
use numpy::PyArrayMethods;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::controllers::{
    PyBacksteppingSuperTwisting, PyCtSmc, PyCtSuperTwisting, PyPdGravity, PyPid,
};
use crate::convert::{core_err, fixed, kwarg, to_numpy1, to_numpy2, value_err, vector};
use crate::reference::PyGaitReference;
use crate::sea_leg::PySeaLeg;

fn plant_of(obj: &Bound<'_, PyAny>) -> PyResult<SeaLeg> {
    obj.extract::<PySeaLeg>()
        .map(|p| p.inner)
        .map_err(|_| PyTypeError::new_err("plant: expected an exoctl.SeaLeg"))
}

fn reference_of(obj: &Bound<'_, PyAny>) -> PyResult<PyGaitReference> {
    obj.extract::<PyGaitReference>()
        .map_err(|_| PyTypeError::new_err("reference: expected an exoctl.GaitReference"))
}

/// The laws the engines can run, one variant per concrete type (a pyclass cannot be generic,
/// so dispatch happens once per run, outside the loop).
#[derive(Clone)]
enum AnyLaw {
    PdGravity(PdGravity),
    Pid(Pid),
    CtSmc(CtSmc),
    CtSuperTwisting(CtSuperTwisting),
    Backstepping(BacksteppingSuperTwisting),
}

impl AnyLaw {
    /// `y` with the states a cascade drives through its inner loop moved onto the law's
    /// command (see `ContinuousController::consistent_start`).
    fn consistent_start(
        &self,
        t: f64,
        y: &SVector<f64, 8>,
        r: &JointTrajectory<2>,
    ) -> SVector<f64, 8> {
        fn with<
            C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>>,
            const NC: usize,
        >(
            law: &C,
            t: f64,
            y: &SVector<f64, 8>,
            r: &JointTrajectory<2>,
        ) -> SVector<f64, 8> {
            law.consistent_start(t, y, &law.initial_state(), r)
        }
        match self {
            Self::PdGravity(l) => with(l, t, y, r),
            Self::Pid(l) => with(l, t, y, r),
            Self::CtSmc(l) => with(l, t, y, r),
            Self::CtSuperTwisting(l) => with(l, t, y, r),
            Self::Backstepping(l) => with(l, t, y, r),
        }
    }

    /// Number of internal law states.
    fn states(&self) -> usize {
        match self {
            Self::PdGravity(_) => 0,
            Self::Pid(_) => 2,
            Self::CtSmc(_) | Self::CtSuperTwisting(_) | Self::Backstepping(_) => 10,
        }
    }
}

fn law_of(obj: &Bound<'_, PyAny>) -> PyResult<AnyLaw> {
    if let Ok(c) = obj.extract::<PyPdGravity>() {
        return Ok(AnyLaw::PdGravity(*c.inner.law()));
    }
    if let Ok(c) = obj.extract::<PyPid>() {
        return Ok(AnyLaw::Pid(*c.inner.law()));
    }
    if let Ok(c) = obj.extract::<PyCtSmc>() {
        return Ok(AnyLaw::CtSmc(*c.inner.law()));
    }
    if let Ok(c) = obj.extract::<PyCtSuperTwisting>() {
        return Ok(AnyLaw::CtSuperTwisting(*c.inner.law()));
    }
    if let Ok(c) = obj.extract::<PyBacksteppingSuperTwisting>() {
        return Ok(AnyLaw::Backstepping(*c.inner.law()));
    }
    Err(PyTypeError::new_err(
        "controller: expected a controller from exoctl.controllers",
    ))
}

fn limit_of(obj: Option<&Bound<'_, PyAny>>, plant: &SeaLeg) -> PyResult<Vector2<f64>> {
    let limit = match obj {
        Some(v) => fixed::<2>("u_limit", v, true)?,
        None => Vector2::repeat(plant.params().tau_rated),
    };
    if limit.iter().any(|v| *v <= 0.0) {
        return Err(value_err("u_limit", "must be strictly positive"));
    }
    Ok(limit)
}

/// The initial state: `x0` if given; otherwise the links on the reference at `t0`, the springs
/// deflected to hold them against gravity, and, for a cascaded law, the motors on its virtual
/// reference.
fn x0_of(
    obj: Option<&Bound<'_, PyAny>>,
    plant: &SeaLeg,
    law: &AnyLaw,
    reference: &PyGaitReference,
    t0: f64,
) -> PyResult<SVector<f64, 8>> {
    match obj {
        Some(v) => fixed::<8>("x0", v, false),
        None => {
            let r0 = reference.inner.sample(t0);
            Ok(law.consistent_start(t0, &plant.state_on(&r0.q, &r0.qd), &r0))
        }
    }
}

/// The sensors a sampled run can use (dispatch per measurement is negligible next to a step).
enum AnySensor {
    Identity,
    Encoder(Box<EncoderSensor<8>>),
}

impl Sensor<8, 8> for AnySensor {
    #[inline]
    fn measure(&mut self, t: f64, x: &SVector<f64, 8>) -> SVector<f64, 8> {
        match self {
            Self::Identity => *x,
            Self::Encoder(s) => s.measure(t, x),
        }
    }
    fn reset(&mut self) {
        if let Self::Encoder(s) = self {
            s.reset();
        }
    }
}

fn sensor_of(obj: Option<&Bound<'_, PyDict>>) -> PyResult<AnySensor> {
    let Some(d) = obj else {
        return Ok(AnySensor::Identity);
    };
    let mut counts = None;
    let mut noise = 0.0;
    let mut seed = 42u64;
    for (key, value) in d.iter() {
        let name: String = key.extract()?;
        match name.as_str() {
            "counts_per_rev" => {
                counts = Some(crate::convert::scalar("sensor.counts_per_rev", &value)?)
            }
            "angle_noise_std" => noise = crate::convert::scalar("sensor.angle_noise_std", &value)?,
            "seed" => {
                seed = value
                    .extract::<u64>()
                    .map_err(|_| value_err("sensor.seed", "expected a non-negative integer"))?
            }
            _ => {
                return Err(value_err(
                    "sensor",
                    format!("unknown key {name:?}; known: counts_per_rev, angle_noise_std, seed"),
                ))
            }
        }
    }
    let counts = counts.ok_or_else(|| value_err("sensor", "needs counts_per_rev"))?;
    let s = EncoderSensor::<8>::sea_leg(counts, noise, seed).map_err(core_err)?;
    Ok(AnySensor::Encoder(Box::new(s)))
}

/// Which engine and integrator a run uses.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Method {
    Rk4,
    Ros2 { refresh_every: usize },
}

fn method_of(integrator: &str, jacobian_every: i64) -> PyResult<Method> {
    if jacobian_every < 1 {
        return Err(value_err("jacobian_every", "must be at least 1"));
    }
    match integrator {
        "rk4" => Ok(Method::Rk4),
        "ros2" => Ok(Method::Ros2 {
            refresh_every: jacobian_every as usize,
        }),
        _ => Err(value_err(
            "integrator",
            format!("unknown integrator {integrator:?}; expected 'rk4' or 'ros2'"),
        )),
    }
}

type Run = exo_core::Result<(RunSummary, TrajectoryLog)>;

macro_rules! sampled_run {
    ($law:expr, $nc:literal, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        // The perfect sensor gets its own monomorphised loop: dispatching on the sensor at
        // every sample costs about 20 % of a PD+G step.
        match $sensor {
            AnySensor::Identity => {
                sampled_run!(@with $law, $nc, $plant, $reference, &mut IdentitySensor, $method, $x0, $limit, $config, $log)
            }
            AnySensor::Encoder(encoder) => {
                sampled_run!(@with $law, $nc, $plant, $reference, encoder.as_mut(), $method, $x0, $limit, $config, $log)
            }
        }
    }};
    (@with $law:expr, $nc:literal, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        let mut controller = sampled::<_, 8, 2, $nc>($law);
        let mut log = $log;
        let s = match $method {
            Method::Rk4 => simulate_sampled(
                $plant,
                &mut controller,
                $reference,
                $sensor,
                &mut Rk4,
                $x0,
                $limit,
                $config,
                &mut log,
            ),
            Method::Ros2 { refresh_every } => simulate_sampled(
                $plant,
                &mut controller,
                $reference,
                $sensor,
                &mut Ros2::<8>::with_refresh(refresh_every),
                $x0,
                $limit,
                $config,
                &mut log,
            ),
        };
        s.map(|s| (s, log))
    }};
}

macro_rules! multirate_run {
    ($law:expr, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        let mut log = $log;
        let s = match $method {
            Method::Rk4 => simulate_multirate(
                $plant, &$law, $reference, $sensor, &mut Rk4, $x0, $limit, $config, &mut log,
            ),
            Method::Ros2 { refresh_every } => simulate_multirate(
                $plant,
                &$law,
                $reference,
                $sensor,
                &mut Ros2::<10>::with_refresh(refresh_every),
                $x0,
                $limit,
                $config,
                &mut log,
            ),
        };
        s.map(|s| (s, log))
    }};
}

macro_rules! continuous_run {
    ($law:expr, $nc:literal, $na:literal, $plant:expr, $reference:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        let mut log = $log;
        let s = match $method {
            Method::Rk4 => simulate_continuous::<_, _, _, _, 8, $nc, 2, $na>(
                $plant, &$law, $reference, &mut Rk4, $x0, $limit, $config, &mut log,
            ),
            Method::Ros2 { refresh_every } => simulate_continuous::<_, _, _, _, 8, $nc, 2, $na>(
                $plant,
                &$law,
                $reference,
                &mut Ros2::<$na>::with_refresh(refresh_every),
                $x0,
                $limit,
                $config,
                &mut log,
            ),
        };
        s.map(|s| (s, log))
    }};
}

/// One run, parsed and checked on the GIL; `execute` needs no Python.
struct RunSpec {
    plant: SeaLeg,
    law: AnyLaw,
    reference: exo_core::reference::FourierReference<2>,
    method: Method,
    sensor: AnySensor,
    two_rate: bool,
    continuous: bool,
    config: SimConfig,
    log: TrajectoryLog,
    checks: RunChecks,
    limit: Vector2<f64>,
    x0: SVector<f64, 8>,
}

impl RunSpec {
    #[allow(clippy::too_many_arguments)]
    fn parse(
        plant: &Bound<'_, PyAny>,
        controller: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        duration: f64,
        dt: f64,
        control_period: Option<f64>,
        x0: Option<&Bound<'_, PyAny>>,
        u_limit: Option<&Bound<'_, PyAny>>,
        log_every: i64,
        t0: f64,
        integrator: &str,
        continuous: bool,
        jacobian_every: i64,
        sensor: Option<&Bound<'_, PyDict>>,
        inner_loop: &str,
        checks: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let checks = checks_of(checks)?;
        let plant = plant_of(plant)?;
        let law = law_of(controller)?;
        let reference = reference_of(reference)?;
        let method = method_of(integrator, jacobian_every)?;
        let sensor = sensor_of(sensor)?;
        let two_rate = match inner_loop {
            "sampled" => false,
            "continuous" => true,
            _ => {
                return Err(value_err(
                    "inner_loop",
                    format!("unknown mode {inner_loop:?}; expected 'sampled' or 'continuous'"),
                ))
            }
        };
        if two_rate && (continuous || matches!(law, AnyLaw::PdGravity(_) | AnyLaw::Pid(_))) {
            return Err(value_err(
                "inner_loop",
                "'continuous' applies to a sampled run of a cascaded law (CtSmc, \
                 CtSuperTwisting, BacksteppingSuperTwisting)",
            ));
        }
        if continuous && !matches!(sensor, AnySensor::Identity) {
            return Err(value_err(
                "sensor",
                "a continuous-time run measures the state exactly (no sampled sensor)",
            ));
        }
        if log_every < 1 {
            return Err(value_err("log_every", "must be at least 1"));
        }
        if continuous && control_period.is_some() {
            return Err(value_err(
                "control_period",
                "a continuous-time run has no control period (pass None)",
            ));
        }
        let config = SimConfig {
            t0,
            duration,
            dt,
            control_period: control_period.unwrap_or(dt),
            log_every: log_every as usize,
        };
        let rows = config.counts().map_err(core_err)?.rows;
        let limit = limit_of(u_limit, &plant)?;
        let x0 = x0_of(x0, &plant, &law, &reference, t0)?;
        let logged = if continuous {
            law.states()
        } else if two_rate {
            2
        } else {
            0
        };
        // Reserved here, before any run of a batch starts: a log too large for the limit or
        // the machine is a ValueError naming log_every, never an abort.
        let log = TrajectoryLog::try_new(rows, 8 + logged, 2, 0).map_err(core_err)?;
        Ok(Self {
            plant,
            law,
            reference: reference.inner,
            method,
            sensor,
            two_rate,
            continuous,
            config,
            log,
            checks,
            limit,
            x0,
        })
    }

    /// Internal law states logged beside the plant's.
    fn logged_states(&self) -> usize {
        if self.continuous {
            self.law.states()
        } else if self.two_rate {
            2
        } else {
            0
        }
    }

    fn integrator_name(&self) -> &'static str {
        match self.method {
            Method::Rk4 => "rk4",
            Method::Ros2 { .. } => "ros2",
        }
    }

    /// Runs the simulation and applies the run checks (no Python involved: safe to call
    /// with the GIL released).
    fn execute(self) -> Run {
        let (checks, limit, reference) = (self.checks, self.limit, self.reference.clone());
        let (mut summary, log) = self.run()?;
        assess(&mut summary, &log, &limit, &reference, &checks);
        Ok((summary, log))
    }

    fn run(mut self) -> Run {
        let (p, r, x, l, c, rows) = (
            &self.plant,
            &self.reference,
            &self.x0,
            &self.limit,
            &self.config,
            self.log,
        );
        let method = self.method;
        let se = &mut self.sensor;
        if self.two_rate {
            return match self.law {
                AnyLaw::CtSmc(law) => multirate_run!(law, p, r, se, method, x, l, c, rows),
                AnyLaw::CtSuperTwisting(law) => {
                    multirate_run!(law, p, r, se, method, x, l, c, rows)
                }
                AnyLaw::Backstepping(law) => multirate_run!(law, p, r, se, method, x, l, c, rows),
                AnyLaw::PdGravity(_) | AnyLaw::Pid(_) => Err(exo_core::ExoError::invalid(
                    "inner_loop",
                    "needs a cascaded law",
                )),
            };
        }
        match (self.continuous, self.law) {
            (false, AnyLaw::PdGravity(law)) => {
                sampled_run!(law, 0, p, r, se, method, x, l, c, rows)
            }
            (false, AnyLaw::Pid(law)) => sampled_run!(law, 2, p, r, se, method, x, l, c, rows),
            (false, AnyLaw::CtSmc(law)) => sampled_run!(law, 10, p, r, se, method, x, l, c, rows),
            (false, AnyLaw::CtSuperTwisting(law)) => {
                sampled_run!(law, 10, p, r, se, method, x, l, c, rows)
            }
            (false, AnyLaw::Backstepping(law)) => {
                sampled_run!(law, 10, p, r, se, method, x, l, c, rows)
            }
            (true, AnyLaw::PdGravity(law)) => {
                continuous_run!(law, 0, 8, p, r, method, x, l, c, rows)
            }
            (true, AnyLaw::Pid(law)) => continuous_run!(law, 2, 10, p, r, method, x, l, c, rows),
            (true, AnyLaw::CtSmc(law)) => {
                continuous_run!(law, 10, 18, p, r, method, x, l, c, rows)
            }
            (true, AnyLaw::CtSuperTwisting(law)) => {
                continuous_run!(law, 10, 18, p, r, method, x, l, c, rows)
            }
            (true, AnyLaw::Backstepping(law)) => {
                continuous_run!(law, 10, 18, p, r, method, x, l, c, rows)
            }
        }
    }
}

/// The run checks from a `checks` dict (keys: saturation_share, tracking_bound, max_angle,
/// max_velocity; missing keys keep their defaults).
fn checks_of(obj: Option<&Bound<'_, PyDict>>) -> PyResult<RunChecks> {
    let mut checks = RunChecks::default();
    if let Some(d) = obj {
        for (key, value) in d.iter() {
            let name: String = key.extract()?;
            let full = format!("checks.{name}");
            let v: f64 = value
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{full}: expected a real number")))?;
            match name.as_str() {
                "saturation_share" => checks.saturation_share = v,
                "tracking_bound" => checks.tracking_bound = v,
                "max_angle" => checks.max_angle = v,
                "max_velocity" => checks.max_velocity = v,
                _ => {
                    return Err(value_err(
                        "checks",
                        format!(
                            "unknown key {name:?}; known: saturation_share, tracking_bound, \
                             max_angle, max_velocity"
                        ),
                    ))
                }
            }
        }
    }
    checks.validate().map_err(core_err)?;
    Ok(checks)
}

/// The checks beyond divergence on a SEA-leg run's log: link and motor angles and velocities
/// inside the envelope, the torque at its limit for at most the settable share of the control
/// samples, the link angles within the tracking bound of the reference.
fn assess(
    summary: &mut RunSummary,
    log: &TrajectoryLog,
    limit: &Vector2<f64>,
    reference: &exo_core::reference::FourierReference<2>,
    checks: &RunChecks,
) {
    summary.check_log(log, &[0, 1, 4, 5], &[2, 3, 6, 7], limit.as_slice(), checks);
    let width = log.widths().0;
    summary.check_tracking(
        log,
        |i| {
            let q = reference.sample(log.t[i]).q;
            (0..2)
                .map(|j| (q[j] - log.x[i * width + j]).abs())
                .fold(0.0, f64::max)
        },
        checks,
    );
}

/// Runs one closed-loop simulation; returns a dict of numpy arrays and run facts.
///
/// Rows are every ``log_every`` integration steps: ``t`` (n,), ``x`` (n, 8), ``xc`` (n, NC) the
/// law's internal states (continuous and two-rate runs; empty for sampled runs), ``u`` (n, 2)
/// the applied (saturated) torque. The reference is not logged (sample it at ``t``).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, duration, dt, control_period = None, x0 = None, u_limit = None, log_every = 1, t0 = 0.0, integrator = "rk4", continuous = false, jacobian_every = 1, sensor = None, inner_loop = "sampled", checks = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    duration: f64,
    dt: f64,
    control_period: Option<f64>,
    x0: Option<&Bound<'py, PyAny>>,
    u_limit: Option<&Bound<'py, PyAny>>,
    log_every: i64,
    t0: f64,
    integrator: &str,
    continuous: bool,
    jacobian_every: i64,
    sensor: Option<&Bound<'py, PyDict>>,
    inner_loop: &str,
    checks: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = RunSpec::parse(
        plant,
        controller,
        reference,
        duration,
        dt,
        control_period,
        x0,
        u_limit,
        log_every,
        t0,
        integrator,
        continuous,
        jacobian_every,
        sensor,
        inner_loop,
        checks,
    )?;
    let (name, states) = (spec.integrator_name(), spec.logged_states());
    let (summary, log) =
        crate::guard::interruptible(py, move || spec.execute())?.map_err(core_err)?;
    result_dict(py, summary, log, name, states)
}

/// Runs many independent simulations in parallel (rayon), each described by a dict of
/// `simulate`'s keyword arguments. Results come back in the order of `runs`, each identical to
/// the same run made alone, whatever `threads` is (each run is sequential and deterministic).
#[pyfunction]
#[pyo3(signature = (runs, threads = None))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    runs: Vec<Bound<'py, PyDict>>,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let threads = crate::guard::threads_arg("threads", threads)?;
    const KNOWN: [&str; 16] = [
        "plant",
        "controller",
        "reference",
        "duration",
        "dt",
        "control_period",
        "x0",
        "u_limit",
        "log_every",
        "t0",
        "integrator",
        "continuous",
        "jacobian_every",
        "sensor",
        "inner_loop",
        "checks",
    ];
    let mut specs = Vec::with_capacity(runs.len());
    for (i, d) in runs.iter().enumerate() {
        for key in d.keys() {
            let k: String = key.extract()?;
            if !KNOWN.contains(&k.as_str()) {
                return Err(value_err(
                    &format!("runs[{i}]"),
                    format!("unknown argument {k:?}"),
                ));
            }
        }
        let need = |k: &str| -> PyResult<Bound<'py, PyAny>> {
            kwarg(d, k)?.ok_or_else(|| value_err(&format!("runs[{i}]"), format!("needs {k:?}")))
        };
        let f64_of = |k: &str, default: Option<f64>| -> PyResult<Option<f64>> {
            match kwarg(d, k)? {
                Some(v) => Ok(Some(v.extract::<f64>().map_err(|_| {
                    value_err(&format!("runs[{i}].{k}"), "expected a real number")
                })?)),
                None => Ok(default),
            }
        };
        let str_of = |k: &str, default: &str| -> PyResult<String> {
            match kwarg(d, k)? {
                Some(v) => v.extract::<String>(),
                None => Ok(default.to_string()),
            }
        };
        let int_of = |k: &str| -> PyResult<i64> {
            match kwarg(d, k)? {
                Some(v) => {
                    let n = crate::convert::int_arg(&format!("runs[{i}].{k}"), &v)?;
                    Ok(n.clamp(i64::MIN as i128, i64::MAX as i128) as i64)
                }
                None => Ok(1),
            }
        };
        let dict_of = |k: &str| -> PyResult<Option<Bound<'py, PyDict>>> {
            match kwarg(d, k)? {
                Some(v) => Ok(Some(v.cast_into::<PyDict>().map_err(|_| {
                    PyTypeError::new_err(format!("runs[{i}].{k}: expected a dict"))
                })?)),
                None => Ok(None),
            }
        };
        let sensor = dict_of("sensor")?;
        let checks = dict_of("checks")?;
        let spec = RunSpec::parse(
            &need("plant")?,
            &need("controller")?,
            &need("reference")?,
            f64_of("duration", None)?
                .ok_or_else(|| value_err(&format!("runs[{i}]"), "needs \"duration\""))?,
            f64_of("dt", Some(1e-3))?.unwrap_or(1e-3),
            f64_of("control_period", None)?,
            kwarg(d, "x0")?.as_ref(),
            kwarg(d, "u_limit")?.as_ref(),
            int_of("log_every")?,
            f64_of("t0", Some(0.0))?.unwrap_or(0.0),
            &str_of("integrator", "rk4")?,
            kwarg(d, "continuous")?
                .map(|v| v.is_truthy())
                .transpose()?
                .unwrap_or(false),
            int_of("jacobian_every")?,
            sensor.as_ref(),
            &str_of("inner_loop", "sampled")?,
            checks.as_ref(),
        )
        .map_err(|e| {
            let msg = e.to_string();
            value_err(&format!("runs[{i}]"), msg)
        })?;
        specs.push(spec);
    }
    let meta: Vec<(&'static str, usize)> = specs
        .iter()
        .map(|s| (s.integrator_name(), s.logged_states()))
        .collect();
    let outcomes =
        crate::guard::interruptible(py, move || -> core::result::Result<Vec<Run>, String> {
            use rayon::prelude::*;
            let work = move || {
                specs
                    .into_par_iter()
                    .map(RunSpec::execute)
                    .collect::<Vec<_>>()
            };
            match threads {
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map(|pool| pool.install(work))
                    .map_err(|e| e.to_string()),
                None => Ok(work()),
            }
        })?;
    let outcomes = outcomes.map_err(|e| value_err("threads", e))?;
    outcomes
        .into_iter()
        .zip(meta)
        .enumerate()
        .map(|(i, (run, (name, states)))| {
            let (summary, log) = run.map_err(|e| match e {
                exo_core::ExoError::Interrupted => core_err(e),
                e => value_err(&format!("runs[{i}]"), e.to_string()),
            })?;
            result_dict(py, summary, log, name, states)
        })
        .collect()
}

fn result_dict<'py>(
    py: Python<'py>,
    summary: RunSummary,
    log: TrajectoryLog,
    integrator: &str,
    nc: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let TrajectoryLog { t, x, u, .. } = log;
    let width = 8 + nc;
    let (plant_x, law_x): (Vec<f64>, Vec<f64>) = if nc == 0 {
        (x, Vec::new())
    } else {
        let mut px = Vec::with_capacity(t.len() * 8);
        let mut lx = Vec::with_capacity(t.len() * nc);
        for row in x.chunks_exact(width) {
            px.extend_from_slice(&row[..8]);
            lx.extend_from_slice(&row[8..]);
        }
        (px, lx)
    };
    let out = PyDict::new(py);
    let rows = t.len();
    out.set_item("t", to_numpy1(py, t))?;
    out.set_item("x", to_numpy2(py, plant_x, 8)?)?;
    out.set_item(
        "xc",
        to_numpy1(py, law_x)
            .reshape([rows, nc])
            .map(|a| a.into_any())?,
    )?;
    out.set_item("u", to_numpy2(py, u, 2)?)?;
    crate::convert::set_status(&out, &summary)?;
    out.set_item("steps", summary.steps)?;
    out.set_item("saturated_samples", summary.saturated_samples)?;
    out.set_item("control_samples", summary.control_samples)?;
    out.set_item("integrator", integrator)?;
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn jacobian_with<C, const NC: usize, const NA: usize>(
    plant: &SeaLeg,
    law: &C,
    reference: &exo_core::reference::FourierReference<2>,
    t: f64,
    x: &SVector<f64, 8>,
    xc: &[f64],
    limit: &Vector2<f64>,
    sampling: Option<(f64, f64)>,
) -> PyResult<Vec<f64>>
where
    C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>>,
{
    let xc = if xc.is_empty() {
        law.start_states(t, x, &law.initial_state(), &reference.sample(t))
    } else if xc.len() == NC {
        SVector::<f64, NC>::from_column_slice(xc)
    } else {
        return Err(value_err(
            "xc",
            format!("expected {NC} internal states, got {}", xc.len()),
        ));
    };
    let z = SVector::<f64, NA>::from_fn(|i, _| if i < 8 { x[i] } else { xc[i - 8] });
    let jac = match sampling {
        None => continuous_closed_loop_jacobian::<_, _, _, 8, NC, 2, NA>(
            plant, law, reference, t, &z, limit,
        ),
        Some((period, dt)) => sampled_closed_loop_jacobian::<_, _, _, 8, NC, 2, NA>(
            plant, law, reference, t, &z, period, dt, limit,
        ),
    }
    .map_err(core_err)?;
    // nalgebra is column-major; numpy wants row-major.
    Ok((0..NA)
        .flat_map(|i| (0..NA).map(move |j| (i, j)))
        .map(|(i, j)| jac[(i, j)])
        .collect())
}

/// A cascade's Jacobian restricted to the plant and the internal states that carry dynamics
/// (its own, if any, and its realisation's; see `exo_core::control::active_states`).
#[allow(clippy::too_many_arguments)]
fn cascade_jacobian<C>(
    plant: &SeaLeg,
    law: &C,
    reference: &exo_core::reference::FourierReference<2>,
    t: f64,
    x: &SVector<f64, 8>,
    xc: &[f64],
    limit: &Vector2<f64>,
    sampling: Option<(f64, f64)>,
) -> PyResult<(Vec<f64>, usize)>
where
    C: ContinuousController<8, 2, 10, Reference = JointTrajectory<2>>
        + exo_core::control::CascadeLaw,
{
    let (idx, n) = exo_core::control::active_states(law.own_states(), &law.realisation());
    let keep: Vec<usize> = (0..8).chain(idx[..n].iter().map(|i| 8 + i)).collect();
    let full_xc: Vec<f64> = if xc.is_empty() || xc.len() == 10 {
        xc.to_vec()
    } else if xc.len() == keep.len() - 8 {
        let mut v = vec![0.0; 10];
        for (k, i) in idx[..n].iter().enumerate() {
            v[*i] = xc[k];
        }
        v
    } else {
        return Err(value_err(
            "xc",
            format!(
                "expected {} internal states, got {}",
                keep.len() - 8,
                xc.len()
            ),
        ));
    };
    let full = jacobian_with::<_, 10, 18>(plant, law, reference, t, x, &full_xc, limit, sampling)?;
    let mut rows = Vec::with_capacity(keep.len() * keep.len());
    for i in &keep {
        for j in &keep {
            rows.push(full[i * 18 + j]);
        }
    }
    Ok((rows, keep.len()))
}

/// Jacobian of the continuous-time closed loop (plant states, then the law's internal states)
/// at time ``t`` about state ``x`` (default: the gravity-consistent state on the reference)
/// and internal states ``xc`` (default: their initial values), shape (8 + NC, 8 + NC). With
/// ``control_period``: the Jacobian of the sampled loop's one-period map instead (plant
/// integrated with RK4 steps of ``dt``).
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, t = 0.0, x = None, xc = None, u_limit = None, control_period = None, dt = 1e-5))]
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_jacobian<'py>(
    py: Python<'py>,
    plant: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    t: f64,
    x: Option<&Bound<'py, PyAny>>,
    xc: Option<&Bound<'py, PyAny>>,
    u_limit: Option<&Bound<'py, PyAny>>,
    control_period: Option<f64>,
    dt: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let sampling = match control_period {
        Some(p) => Some((
            crate::convert::positive("control_period", p)?,
            crate::convert::positive("dt", dt)?,
        )),
        None => None,
    };
    let plant = plant_of(plant)?;
    let law = law_of(controller)?;
    let reference = reference_of(reference)?;
    if !t.is_finite() {
        return Err(value_err("t", "must be finite"));
    }
    let limit = limit_of(u_limit, &plant)?;
    let x = x0_of(x, &plant, &law, &reference, t)?;
    let xc = match xc {
        Some(v) => vector("xc", v)?,
        None => Vec::new(),
    };
    let r = &reference.inner;
    let (rows, width) = match &law {
        AnyLaw::PdGravity(l) => (
            jacobian_with::<_, 0, 8>(&plant, l, r, t, &x, &xc, &limit, sampling)?,
            8,
        ),
        AnyLaw::Pid(l) => (
            jacobian_with::<_, 2, 10>(&plant, l, r, t, &x, &xc, &limit, sampling)?,
            10,
        ),
        AnyLaw::CtSmc(l) => cascade_jacobian(&plant, l, r, t, &x, &xc, &limit, sampling)?,
        AnyLaw::CtSuperTwisting(l) => cascade_jacobian(&plant, l, r, t, &x, &xc, &limit, sampling)?,
        AnyLaw::Backstepping(l) => cascade_jacobian(&plant, l, r, t, &x, &xc, &limit, sampling)?,
    };
    to_numpy2(py, rows, width)
}
