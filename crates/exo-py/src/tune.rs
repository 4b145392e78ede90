//! `exoctl._core` tuning: the swarm (ask/tell) and the gain problems, evaluated in parallel.

use exo_core::papers::p001::{CostWeights, GainObjective, GainProblem, LawKind, Normalization};
use exo_core::tune::{costs, Objective, PsoConfig, Swarm};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    at_least_one, core_err, flag, getters, keywords, keywords_dict, matrix, scalar, seed_arg,
    set_keywords, to_numpy1, to_numpy2, vector, Keyword,
};
use crate::reference::PyGaitReference;
use crate::sea_leg::PySeaLeg;

/// The swarm's settings by keyword, on top of the core's `PsoConfig::paper` (their one home).
const SWARM: [Keyword<PsoConfig>; 10] = keywords![
    [particles, iterations, cycles] = at_least_one;
    [shrink, w_start, w_end, c1, c2, max_velocity] = scalar;
    [seed] = seed_arg;
];

/// The core's default swarm settings (section 3.1), by keyword: the defaults of `Swarm` and
/// of `exoctl.tune.pso`.
#[pyfunction]
pub fn swarm_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    keywords_dict(py, &PsoConfig::paper(0), &SWARM)
}

/// Particle swarm of paper 001 (section 3.1), ask/tell (docs: `_core.pyi`).
#[pyclass(name = "Swarm", module = "exoctl._core")]
pub struct PySwarm {
    inner: Swarm,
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

getters!(PySwarm |s| {
    finished: s.finished(),
    best: s.best().to_vec(),
    best_cost: s.best_cost(),
    finite_evaluations: s.finite_evaluations(),
    history: s.history().to_vec(),
});

/// One gain-tuning problem of paper 001, eq. (52) (docs: `_core.pyi`).
#[pyclass(name = "GainProblem", module = "exoctl._core", frozen)]
pub struct PyGainProblem {
    inner: GainObjective,
}

/// The problem's settings by keyword, on the core's `GainProblem::new` (its defaults; `None`
/// keeps one).
const PROBLEM: [Keyword<GainProblem>; 10] = keywords![
    [dt, control_period, tau_limit, settle, window] = scalar;
    [continuous] = flag;
    [log_every, jacobian_every] = at_least_one;
    "weights": weights = |n, v| CostWeights::from_slice(&vector(n, v)?).map_err(core_err), write_only;
    "normalization": normalization = |n, v| {
        Normalization::from_rows(&matrix(n, v, 2)?.1).map_err(core_err)
    }, write_only;
];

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
        let (_, data) = matrix("positions", positions, self.inner.dims())?;
        let costs = crate::guard::interruptible_in_pool(py, threads, || costs(&self.inner, &data))?;
        Ok(to_numpy1(py, costs))
    }
}
