//! `exoctl._core` tuning: the swarm (ask/tell) and the gain problems, evaluated in parallel.

use exo_core::papers::p001::{CostWeights, GainObjective, GainProblem, LawKind, Normalization};
use exo_core::tune::{Objective, PsoConfig, Swarm};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    at_least_one, core_err, flag, getters, keyword, keyword_set, keywords_dict, matrix, scalar,
    seed_arg, set_keywords, to_numpy1, to_numpy2, value_err, vector, Arg, Keyword,
};
use crate::reference::PyGaitReference;
use crate::sea_leg::PySeaLeg;

/// Particle swarm of paper 001 (section 3.1), ask/tell (docs: `_core.pyi`).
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
    keyword!("seed": seed = seed_arg),
];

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

    fn ask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy2(py, self.inner.ask().to_vec(), self.inner.dims())
    }

    fn tell(&mut self, costs: &Bound<'_, PyAny>) -> PyResult<()> {
        let costs = costs.extract::<numpy::PyArrayLike1<'_, f64, numpy::AllowTypeChange>>();
        let costs = costs.map_err(|_| PyTypeError::new_err("costs: expected a 1-D array"))?;
        self.inner
            .tell(&costs.as_array().to_vec())
            .map_err(core_err)
    }
}

getters!(PySwarm {
    finished = |s, _py| s.finished();
    best = |s, py| to_numpy1(py, s.best().to_vec());
    best_cost = |s, _py| s.best_cost();
    finite_evaluations = |s, _py| s.finite_evaluations();
    history = |s, py| to_numpy1(py, s.history().to_vec());
});

/// One gain-tuning problem of paper 001, eq. (52) (docs: `_core.pyi`).
#[pyclass(name = "GainProblem", module = "exoctl._core", frozen)]
pub struct PyGainProblem {
    inner: GainObjective,
}

/// The problem's settings by keyword, on the core's `GainProblem::new` (its defaults; `None`
/// keeps one).
const PROBLEM: [Keyword<GainProblem>; 10] = [
    keyword!("dt": dt = scalar),
    keyword!("control_period": control_period = scalar),
    keyword!("continuous": continuous = flag),
    keyword_set!("weights": weights = weights_arg),
    keyword_set!("normalization": normalization = normalization_arg),
    keyword!("log_every": log_every = at_least_one),
    keyword!("tau_limit": tau_limit = scalar),
    keyword!("settle": settle = scalar),
    keyword!("window": window = scalar),
    keyword!("jacobian_every": jacobian_every = at_least_one),
];

/// Eq. (52)'s weights `(W1, W2, W3, W4)`.
fn weights_arg(name: &str, v: Arg<'_, '_>) -> PyResult<CostWeights> {
    let w = vector(name, v)?;
    let [mse_pos, mse_vel, jerk, torque] = w[..] else {
        return Err(value_err(name, "expected four numbers (W1, W2, W3, W4)"));
    };
    Ok(CostWeights {
        mse_pos,
        mse_vel,
        jerk,
        torque,
    })
}

/// The normalisation bounds, 3 rows (mse_pos, mse_vel, jerk) of `(lo, hi)`.
fn normalization_arg(name: &str, v: Arg<'_, '_>) -> PyResult<Normalization> {
    let (rows, n) = matrix(name, v, 2)?;
    if rows != 3 {
        return Err(value_err(
            name,
            "expected 3 rows (mse_pos, mse_vel, jerk) of (lo, hi)",
        ));
    }
    let (mse_pos, mse_vel, jerk) = ((n[0], n[1]), (n[2], n[3]), (n[4], n[5]));
    Ok(Normalization {
        mse_pos,
        mse_vel,
        jerk,
    })
}

#[pymethods]
impl PyGainProblem {
    #[new]
    #[pyo3(signature = (controller, plant, model, reference, **kwargs))]
    fn new(
        controller: &str,
        plant: PySeaLeg,
        model: PySeaLeg,
        reference: PyGaitReference,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let kind = LawKind::from_name(controller).map_err(core_err)?;
        let mut problem = GainProblem::new(plant.inner, model.inner, reference.inner);
        set_keywords(&mut problem, kwargs, &PROBLEM, "GainProblem setting", true)?;
        problem.validate().map_err(core_err)?;
        Ok(Self {
            inner: GainObjective { kind, problem },
        })
    }

    #[getter]
    fn gain_names(&self) -> Vec<String> {
        self.inner.kind.coordinate_names()
    }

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
