//! Paper 002 part 2 from Python: the interaction loop (`simulate_hri`, `simulate_hri_batch`)
//! and the sEMG processing (`process_emg`, `emg_stiffness`, `synthesize_emg`).

use exo_core::hri::{
    run, run_batch, EmgProcessor, EmgSettings, EmgSynth, HriConfig, HriController, HriLog,
    HumanParams, StiffnessMap, Strategy, CHANNELS,
};
use nalgebra::{SVector, Vector2};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};

use crate::convert::{core_err, fixed, positive, scalar, to_numpy1, to_numpy2, value_err};

fn strategy_of(name: &str) -> PyResult<Strategy> {
    match name {
        "C1" | "c1" => Ok(Strategy::C1),
        "C2" | "c2" => Ok(Strategy::C2),
        "C3" | "c3" => Ok(Strategy::C3),
        _ => Err(value_err(
            "strategy",
            format!("unknown controller {name:?}; expected 'C1', 'C2' or 'C3'"),
        )),
    }
}

/// One run's configuration from keyword dicts (unknown keys are errors).
fn config_of(
    strategy: &str,
    subject: Option<&Bound<'_, PyDict>>,
    params: Option<&Bound<'_, PyDict>>,
    duration: Option<f64>,
    dt: f64,
    nominal_scale: f64,
) -> PyResult<HriConfig> {
    let q0 = SVector::<f64, 4>::from([0.0, 0.2, 0.0, -2.0]);
    let mut human = HumanParams::nominal(HriConfig::start_point(&q0), 0);
    if let Some(d) = subject {
        for (key, value) in d.iter() {
            let name: String = key.extract()?;
            let v = &value;
            match name.as_str() {
                "centre" => human.centre = fixed::<2>("subject.centre", v, false)?,
                "amplitude" => human.amplitude = fixed::<2>("subject.amplitude", v, true)?,
                "period" => human.period = scalar("subject.period", v)?,
                "k_h0" => human.k_h0 = scalar("subject.k_h0", v)?,
                "k_gain" => human.k_gain = scalar("subject.k_gain", v)?,
                "c_lo" => human.c_lo = scalar("subject.c_lo", v)?,
                "c_hi" => human.c_hi = scalar("subject.c_hi", v)?,
                "tremor_rms" => human.tremor_rms = scalar("subject.tremor_rms", v)?,
                "seed" => human.seed = v.extract()?,
                _ => {
                    return Err(value_err(
                        "subject",
                        format!(
                            "unknown key {name:?}; known: centre, amplitude, period, k_h0, \
                             k_gain, c_lo, c_hi, tremor_rms, seed"
                        ),
                    ))
                }
            }
        }
    }
    let mut cfg = HriConfig::new(strategy_of(strategy)?, human);
    if let Some(d) = params {
        let p = &mut cfg.params;
        for (key, value) in d.iter() {
            let name: String = key.extract()?;
            let v = scalar(&format!("params.{name}"), &value)?;
            match name.as_str() {
                "mass" => p.mass = v,
                "c1_damping" => p.c1_damping = v,
                "c2_b_min" => p.c2_b_min = v,
                "c2_b_max" => p.c2_b_max = v,
                "c2_f_ref" => p.c2_f_ref = v,
                "c3_damping" => p.c3_damping = v,
                "rho" => p.rho = v,
                "varphi" => p.stiffness.varphi = v,
                "k_min" => p.stiffness.k_min = v,
                "k_max" => p.stiffness.k_max = v,
                "clik_gain" => p.clik_gain = v,
                "mp_weight" => p.mp_weight = v,
                "emg_rest" => p.emg_rest = v,
                "emg_noise" => p.emg_noise = v,
                "emg_window" => p.emg_window = v,
                "emg_cutoff" => p.emg_cutoff = v,
                "emg_mu_max" => p.emg_mu_max = v,
                _ => {
                    return Err(value_err(
                        "params",
                        format!("unknown key {name:?} (see exoctl.hri.DEFAULT_PARAMS)"),
                    ))
                }
            }
        }
    }
    cfg.duration = match duration {
        Some(d) => positive("duration", d)?,
        None => cfg.human.period,
    };
    cfg.dt = positive("dt", dt)?;
    cfg.nominal_scale = positive("nominal_scale", nominal_scale)?;
    Ok(cfg)
}

fn log_dict<'py>(py: Python<'py>, log: HriLog) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", to_numpy1(py, log.t))?;
    for (name, v, cols) in [
        ("x", log.x, 2),
        ("v", log.v, 2),
        ("x_d", log.x_d, 2),
        ("x_c", log.x_c, 2),
        ("x_hat", log.x_hat, 2),
        ("force", log.force, 2),
        ("damping", log.damping, 2),
        ("tau", log.tau, 4),
        ("q", log.q, 4),
        ("qd", log.qd, 4),
        ("q_c", log.q_c, 4),
    ] {
        d.set_item(name, to_numpy2(py, v, cols)?)?;
    }
    d.set_item("k_x", to_numpy1(py, log.k_x))?;
    d.set_item("k_h", to_numpy1(py, log.k_h))?;
    d.set_item("mu_bar", to_numpy1(py, log.mu_bar))?;
    d.set_item("diverged_at", log.diverged_at)?;
    d.set_item("bound_samples", log.bound_samples)?;
    Ok(d)
}

/// Runs paper 002's interaction loop (section IV.B) for controller ``strategy`` ('C1', 'C2',
/// 'C3') and one simulated subject. ``subject``: overrides of the human (``centre``,
/// ``amplitude``, ``period``, ``k_h0``, ``k_gain``, ``c_lo``, ``c_hi``, ``tremor_rms``,
/// ``seed``); ``params``: overrides of the controllers' parameters. ``duration`` defaults to
/// one period of the figure eight. Returns a dict of arrays (one row per logged sample).
#[pyfunction]
#[pyo3(signature = (strategy, *, subject = None, params = None, duration = None, dt = 1e-3,
                    nominal_scale = 0.8, log_every = 1))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_hri<'py>(
    py: Python<'py>,
    strategy: &str,
    subject: Option<&Bound<'py, PyDict>>,
    params: Option<&Bound<'py, PyDict>>,
    duration: Option<f64>,
    dt: f64,
    nominal_scale: f64,
    log_every: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_of(strategy, subject, params, duration, dt, nominal_scale)?;
    let log = crate::guard::interruptible(py, move || run(&cfg, log_every))?.map_err(core_err)?;
    log_dict(py, log)
}

/// Runs many interaction loops in parallel (rayon); ``runs`` is a list of dicts with the
/// keyword arguments of :func:`simulate_hri` (``strategy`` required). Results in input order,
/// identical to the serial runs whatever the thread count.
#[pyfunction]
#[pyo3(signature = (runs, *, log_every = 1))]
pub fn simulate_hri_batch<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyList>,
    log_every: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let mut configs = Vec::with_capacity(runs.len());
    for item in runs.iter() {
        let d = item
            .cast::<PyDict>()
            .map_err(|_| value_err("runs", "expected a list of dicts"))?;
        let get = |k: &str| d.get_item(k).map(|o| o.filter(|v| !v.is_none()));
        let strategy: String = match get("strategy")? {
            Some(s) => s.extract()?,
            None => return Err(value_err("runs", "every run needs a 'strategy'")),
        };
        let subject = get("subject")?;
        let subject = subject
            .as_ref()
            .map(|s| s.cast::<PyDict>())
            .transpose()
            .map_err(|_| value_err("runs.subject", "expected a dict"))?;
        let params = get("params")?;
        let params = params
            .as_ref()
            .map(|s| s.cast::<PyDict>())
            .transpose()
            .map_err(|_| value_err("runs.params", "expected a dict"))?;
        let duration = get("duration")?.map(|v| v.extract::<f64>()).transpose()?;
        let dt = get("dt")?
            .map(|v| v.extract::<f64>())
            .transpose()?
            .unwrap_or(1e-3);
        let scale = get("nominal_scale")?
            .map(|v| v.extract::<f64>())
            .transpose()?
            .unwrap_or(0.8);
        for k in d.keys().iter() {
            let k: String = k.extract()?;
            if ![
                "strategy",
                "subject",
                "params",
                "duration",
                "dt",
                "nominal_scale",
            ]
            .contains(&k.as_str())
            {
                return Err(value_err("runs", format!("unknown key {k:?}")));
            }
        }
        configs.push(config_of(&strategy, subject, params, duration, dt, scale)?);
    }
    let logs = crate::guard::interruptible(py, move || run_batch(&configs, log_every))?;
    logs.into_iter()
        .map(|r| log_dict(py, r.map_err(core_err)?))
        .collect()
}

/// The envelope ``mu_f`` of eq. (40)-(41) and the low-pass filter for a recorded
/// ``(n, 8)`` sEMG array sampled at ``rate`` Hz (moving average over ``window`` samples,
/// Butterworth cut-off ``cutoff`` Hz). Not normalised.
#[pyfunction]
#[pyo3(signature = (emg, rate, window, cutoff = 2.5))]
pub fn process_emg<'py>(
    py: Python<'py>,
    emg: &Bound<'py, PyAny>,
    rate: f64,
    window: usize,
    cutoff: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (rows, data) = crate::convert::matrix("emg", emg, CHANNELS)?;
    let settings = EmgSettings {
        rate: positive("rate", rate)?,
        window,
        cutoff: positive("cutoff", cutoff)?,
        mu_max: 1.0,
    };
    let mut proc = EmgProcessor::new(settings).map_err(core_err)?;
    let mut out = vec![0.0; rows];
    proc.process(&data, &mut out).map_err(core_err)?;
    Ok(to_numpy1(py, out))
}

/// Eq. (42)-(43): the admittance stiffness ``K_x`` for normalised envelopes ``mu_bar``.
#[pyfunction]
#[pyo3(signature = (mu_bar, *, varphi = 3.0, k_min = 200.0, k_max = 600.0))]
pub fn emg_stiffness<'py>(
    py: Python<'py>,
    mu_bar: &Bound<'py, PyAny>,
    varphi: f64,
    k_min: f64,
    k_max: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = crate::convert::vector("mu_bar", mu_bar)?;
    let map = StiffnessMap::new(varphi, k_min, k_max).map_err(core_err)?;
    Ok(to_numpy1(py, m.iter().map(|v| map.stiffness(*v)).collect()))
}

/// Synthetic 8-channel sEMG (rows of 8) for the co-contraction levels ``c`` (one per sample):
/// amplitude-modulated Gaussian noise, channel gains and noise from ``seed``.
#[pyfunction]
#[pyo3(signature = (c, *, seed = 0, rest = 0.05, noise = 0.01))]
pub fn synthesize_emg<'py>(
    py: Python<'py>,
    c: &Bound<'py, PyAny>,
    seed: u64,
    rest: f64,
    noise: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let c = crate::convert::vector("c", c)?;
    let mut synth = EmgSynth::new(rest, noise, seed).map_err(core_err)?;
    let mut out = Vec::with_capacity(c.len() * CHANNELS);
    for v in c.iter() {
        out.extend_from_slice(synth.sample(*v).as_slice());
    }
    to_numpy2(py, out, CHANNELS)
}

/// The figure-eight start point (task plane) of the study's initial pose.
#[pyfunction]
pub fn hri_start_point() -> (f64, f64) {
    let p: Vector2<f64> = HriConfig::start_point(&SVector::<f64, 4>::from([0.0, 0.2, 0.0, -2.0]));
    (p[0], p[1])
}

/// Benchmark helper: wall seconds for `steps` control samples of the robot side (sEMG
/// envelope, intention estimate, admittance (3), CLIK (5) and M3's (36)) of `strategy`, at
/// the start pose with a slowly varying force, timed in Rust (no Python in the loop).
#[pyfunction]
#[pyo3(signature = (strategy, steps = 10_000))]
pub fn time_hri_step(py: Python<'_>, strategy: &str, steps: usize) -> PyResult<f64> {
    let q0 = SVector::<f64, 4>::from([0.0, 0.2, 0.0, -2.0]);
    let cfg = HriConfig::new(
        strategy_of(strategy)?,
        HumanParams::nominal(HriConfig::start_point(&q0), 1),
    );
    let mut c = HriController::new(&cfg).map_err(core_err)?;
    let mut synth = EmgSynth::new(0.05, 0.01, 1).map_err(core_err)?;
    let emg: Vec<SVector<f64, CHANNELS>> = (0..steps).map(|_| synth.sample(0.3)).collect();
    let elapsed = py.detach(move || {
        let qd = SVector::<f64, 4>::zeros();
        let start = std::time::Instant::now();
        let mut acc = 0.0;
        for (k, e) in emg.iter().enumerate() {
            let t = k as f64 * 1e-3;
            let f = Vector2::new((3.0 * t).sin(), (2.0 * t).cos());
            acc += c.step(t, 1e-3, &q0, &qd, &f, e)[0];
        }
        std::hint::black_box(acc);
        start.elapsed().as_secs_f64()
    });
    Ok(elapsed)
}

/// The robot side of paper 002's interaction controller, for a device loop: one call per
/// control sample with the measured joint state, handle force and 8-channel sEMG sample
/// (eq. (40)-(43), (38), (3), (5) and M3's (36)).
///
/// ``strategy``: 'C1', 'C2' or 'C3'; ``params``: overrides of ``exoctl.hri.DEFAULT_PARAMS``
/// (set ``emg_mu_max`` from a calibration trial on real data; 0 calibrates on a simulated
/// subject of seed ``seed``); ``q0``: the start pose (the CLIK and the admittance start at its
/// task point); ``dt``: the control period, s; ``nominal_scale``: M3's nominal model.
#[pyclass(name = "InteractionController", module = "exoctl._core")]
pub struct PyInteractionController {
    inner: HriController,
    dt: f64,
}

#[pymethods]
impl PyInteractionController {
    #[new]
    #[pyo3(signature = (strategy, *, params = None, q0 = None, dt = 1e-3, nominal_scale = 0.8,
                        seed = 0))]
    fn new(
        py: Python<'_>,
        strategy: &str,
        params: Option<&Bound<'_, PyDict>>,
        q0: Option<&Bound<'_, PyAny>>,
        dt: f64,
        nominal_scale: f64,
        seed: u64,
    ) -> PyResult<Self> {
        let subject = PyDict::new(py);
        subject.set_item("seed", seed)?;
        let mut cfg = config_of(strategy, Some(&subject), params, None, dt, nominal_scale)?;
        if let Some(q) = q0 {
            cfg.q0 = fixed::<4>("q0", q, false)?;
        }
        Ok(Self {
            inner: HriController::new(&cfg).map_err(core_err)?,
            dt: cfg.dt,
        })
    }

    /// One sample at ``t``: ``q, qd`` (4,), ``force`` (2,) N in the task plane, ``emg`` (8,).
    /// Returns the saturated joint torque (4,).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
        emg: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(value_err("t", "must be finite"));
        }
        let q = fixed::<4>("q", q, false)?;
        let qd = fixed::<4>("qd", qd, false)?;
        let f = fixed::<2>("force", force, false)?;
        let e = fixed::<CHANNELS>("emg", emg, false)?;
        let tau = self.inner.step(t, self.dt, &q, &qd, &f, &e);
        Ok(crate::convert::svector_to_numpy(py, &tau))
    }

    /// The admittance output ``x_c`` (2,), m.
    #[getter]
    fn x_c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        crate::convert::svector_to_numpy(py, self.inner.admittance().position())
    }

    /// The intention estimate ``x_hat_d`` (2,), m (C3; the start point otherwise).
    #[getter]
    fn x_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        crate::convert::svector_to_numpy(py, &self.inner.intention_estimate().0)
    }

    /// The CLIK's joint command ``q_c`` (4,), rad.
    #[getter]
    fn q_c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        crate::convert::svector_to_numpy(py, self.inner.clik().position())
    }

    /// ``K_x`` of the last sample (C3), N/m.
    #[getter]
    fn stiffness(&self) -> f64 {
        self.inner.stiffness()
    }

    /// The normalised sEMG envelope of the last sample.
    #[getter]
    fn envelope(&self) -> f64 {
        self.inner.envelope()
    }
}
