//! `exoctl._core` tuning: the swarm (ask/tell) and the gain problems, evaluated in parallel.

use exo_core::papers::p001::{CostWeights, GainObjective, GainProblem, LawKind, Normalization};
use exo_core::reference::FourierReference;
use exo_core::tune::{Objective, PsoConfig, Swarm};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    core_err, count_arg, keyword, keywords_dict, matrix, positive, scalar, set_keywords, to_numpy1,
    to_numpy2, value_err, vector, Keyword,
};
use crate::reference::PyGaitReference;
use crate::sea_leg::PySeaLeg;

/// Particle swarm of paper 001 (section 3.1) as an ask/tell state machine: ``ask()`` gives the
/// positions (particles, dims), ``tell(costs)`` takes their costs. Seeded; the run depends only
/// on the seed and the costs, so particles may be evaluated anywhere, in any order.
#[pyclass(name = "Swarm", module = "exoctl._core")]
pub struct PySwarm {
    inner: Swarm,
}

/// The swarm's settings by keyword, on top of the core's `PsoConfig::paper` (their one home).
const SWARM: [Keyword<PsoConfig>; 10] = [
    keyword!("particles": particles = at_least_one),
    keyword!("iterations": iterations = at_least_one),
    keyword!("cycles": cycles = at_least_one),
    keyword!("shrink": shrink = scalar),
    keyword!("w_start": w_start = scalar),
    keyword!("w_end": w_end = scalar),
    keyword!("c1": c1 = scalar),
    keyword!("c2": c2 = scalar),
    keyword!("max_velocity": max_velocity = scalar),
    keyword!("seed": seed = |n, v| count_arg(n, v, 0, i128::from(u64::MAX)).map(|s| s as u64)),
];

/// A count of at least one (any size a machine word holds: the swarm's budget check, which
/// names `particles` and the budget, decides what is too large).
fn at_least_one(name: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    count_arg(name, v, 1, i128::from(i64::MAX))
}

/// The core's default swarm settings (section 3.1), by keyword: the defaults of `Swarm` and
/// of `exoctl.tune.pso`.
#[pyfunction]
pub fn swarm_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    keywords_dict(py, &PsoConfig::paper(0), &SWARM)
}

#[pymethods]
impl PySwarm {
    #[new]
    #[pyo3(signature = (lower, upper, **settings))]
    fn new(
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut config = PsoConfig {
            lower: vector("lower", lower)?,
            upper: vector("upper", upper)?,
            ..PsoConfig::paper(0)
        };
        set_keywords(&mut config, settings, &SWARM, "swarm setting", false)?;
        Ok(Self {
            inner: Swarm::new(config).map_err(core_err)?,
        })
    }

    /// Positions to evaluate, shape (particles, dims).
    fn ask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy2(py, self.inner.ask().to_vec(), self.inner.dims())
    }

    /// Takes the costs of the last ``ask()`` (NaN counts as +inf).
    fn tell(&mut self, costs: &Bound<'_, PyAny>) -> PyResult<()> {
        let costs =
            numpy::PyArrayLike1::<f64, numpy::AllowTypeChange>::extract(costs.as_borrowed())
                .map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err("costs: expected a 1-D array")
                })?;
        let c: Vec<f64> = costs.as_array().iter().copied().collect();
        self.inner.tell(&c).map_err(core_err)
    }

    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    #[getter]
    fn best<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        to_numpy1(py, self.inner.best().to_vec())
    }

    #[getter]
    fn best_cost(&self) -> f64 {
        self.inner.best_cost()
    }

    /// Evaluations told so far that returned a finite cost (0: nothing was evaluated
    /// successfully, and ``best`` is only the first particle's starting point).
    #[getter]
    fn finite_evaluations(&self) -> usize {
        self.inner.finite_evaluations()
    }

    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        to_numpy1(py, self.inner.history().to_vec())
    }
}

/// One gain-tuning problem of paper 001: eq. (52) on one settling plus one scored gait cycle.
#[pyclass(name = "GainProblem", module = "exoctl._core", frozen)]
pub struct PyGainProblem {
    inner: GainObjective,
}

#[pymethods]
impl PyGainProblem {
    #[new]
    #[pyo3(signature = (controller, plant, model, reference, dt, control_period, continuous, weights, normalization, log_every = 1, tau_limit = 50.0, settle = None, window = None, jacobian_every = 1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        controller: &str,
        plant: PySeaLeg,
        model: PySeaLeg,
        reference: PyGaitReference,
        dt: f64,
        control_period: f64,
        continuous: bool,
        weights: (f64, f64, f64, f64),
        normalization: &Bound<'_, PyAny>,
        log_every: i64,
        tau_limit: f64,
        settle: Option<f64>,
        window: Option<f64>,
        jacobian_every: i64,
    ) -> PyResult<Self> {
        let kind = LawKind::from_name(controller).map_err(|_| {
            let known = LawKind::ALL.map(LawKind::name).join(", ");
            value_err(
                "controller",
                format!("unknown controller {controller:?}; known: {known}"),
            )
        })?;
        let (rows, n) = matrix("normalization", normalization, 2)?;
        if rows != 3 {
            return Err(value_err(
                "normalization",
                "expected 3 rows (mse_pos, mse_vel, jerk) of (lo, hi)",
            ));
        }
        if log_every < 1 {
            return Err(value_err("log_every", "must be at least 1"));
        }
        if jacobian_every < 1 {
            return Err(value_err("jacobian_every", "must be at least 1"));
        }
        let period = FourierReference::period(&reference.inner);
        let inner = GainProblem {
            plant: plant.inner,
            model: model.inner,
            reference: reference.inner,
            dt: positive("dt", dt)?,
            control_period: positive("control_period", control_period)?,
            continuous,
            settle: settle.unwrap_or(period),
            window: window.unwrap_or(period),
            log_every: log_every as usize,
            jacobian_every: jacobian_every as usize,
            weights: CostWeights {
                mse_pos: weights.0,
                mse_vel: weights.1,
                jerk: weights.2,
                torque: weights.3,
            },
            normalization: Normalization {
                mse_pos: (n[0], n[1]),
                mse_vel: (n[2], n[3]),
                jerk: (n[4], n[5]),
            },
            tau_limit,
        };
        inner.validate().map_err(core_err)?;
        Ok(Self {
            inner: GainObjective {
                kind,
                problem: inner,
            },
        })
    }

    /// Gain names in the order of a particle's coordinates (each a hip, knee pair).
    #[getter]
    fn gain_names(&self) -> Vec<String> {
        self.inner
            .kind
            .gain_names()
            .iter()
            .flat_map(|n| [format!("{n}[hip]"), format!("{n}[knee]")])
            .collect()
    }

    /// Costs of the rows of ``positions`` (n, dims), evaluated in parallel in Rust with the
    /// GIL released; the result does not depend on ``threads``.
    #[pyo3(signature = (positions, threads = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
        threads: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let threads = crate::guard::threads_arg("threads", threads)?;
        let objective = &self.inner;
        let dims = objective.dims();
        let (_, data) = matrix("positions", positions, dims)?;
        let costs = crate::guard::interruptible_in_pool(py, threads, || -> Vec<f64> {
            use rayon::prelude::*;
            data.par_chunks(dims)
                .map(|g| {
                    if exo_core::limits::interrupt_requested() {
                        f64::NAN
                    } else {
                        objective.cost(g)
                    }
                })
                .collect()
        })?;
        Ok(to_numpy1(py, costs))
    }
}
