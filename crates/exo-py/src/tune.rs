//! `exoctl._core` tuning: the swarm (ask/tell) and the gain problems, evaluated in parallel.

use exo_core::metrics::Column;
use exo_core::papers::p001::{
    window_cost, CostWeights, GainObjective, GainProblem, LawKind, Normalization,
};
use exo_core::tune::{costs, Objective, PsoConfig, Swarm};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    at_least_one, core_err, flag, getters, keywords, keywords_dict, matrix, positive, scalar,
    seed_arg, set_keywords, shape_err, to_numpy1, to_numpy2, type_err, vector, Keyword,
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

/// Eq. (52)'s cost of one logged window of any plant's run (docs: `_core.pyi`): `q`, `qd`,
/// `q_ref`, `qd_ref`, `u` of shape (rows, dof), sampled every `sample` seconds.
#[pyfunction]
#[pyo3(signature = (q, qd, q_ref, qd_ref, u, sample, *, weights = None, normalization = None,
    tau_limit = None))]
#[allow(clippy::too_many_arguments)] // the Python signature: five arrays and the settings
pub fn paper001_window_cost(
    q: &Bound<'_, PyAny>,
    qd: &Bound<'_, PyAny>,
    q_ref: &Bound<'_, PyAny>,
    qd_ref: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    sample: &Bound<'_, PyAny>,
    weights: Option<&Bound<'_, PyAny>>,
    normalization: Option<&Bound<'_, PyAny>>,
    tau_limit: Option<&Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let dof = q
        .extract::<numpy::PyArrayLike2<'_, f64, numpy::AllowTypeChange>>()
        .map_err(|_| type_err("q", "a 2-D array (rows, dof) of real numbers"))?
        .as_array()
        .ncols();
    if !(1..=7).contains(&dof) {
        return Err(shape_err("q", format!("expected 1 to 7 joints, got {dof}")));
    }
    let (rows, q) = matrix("q", q, dof)?;
    let mut series = vec![q];
    for (name, obj) in [("qd", qd), ("q_ref", q_ref), ("qd_ref", qd_ref), ("u", u)] {
        let (n, data) = matrix(name, obj, dof)?;
        if n != rows {
            return Err(shape_err(
                name,
                format!("expected {rows} rows as q, got {n}"),
            ));
        }
        series.push(data);
    }
    let sample = positive("sample", scalar("sample", sample)?)?;
    let tau_limit = match tau_limit.filter(|t| !t.is_none()) {
        Some(t) => positive("tau_limit", scalar("tau_limit", t)?)?,
        None => GainProblem::DEFAULT_TAU_LIMIT,
    };
    let weights = match weights.filter(|w| !w.is_none()) {
        Some(w) => CostWeights::from_slice(&vector("weights", w)?).map_err(core_err)?,
        None => CostWeights::paper(),
    };
    let normalization = match normalization.filter(|n| !n.is_none()) {
        Some(n) => Normalization::from_rows(&matrix("normalization", n, 2)?.1).map_err(core_err)?,
        None => Normalization::paper(),
    };
    let column = |k: usize, j: usize| Column::new(&series[k], dof, j, 0, rows).map_err(core_err);
    let joints = (0..dof)
        .map(|j| Ok([column(0, j)?, column(1, j)?, column(2, j)?, column(3, j)?]))
        .collect::<PyResult<Vec<_>>>()?;
    window_cost(
        &weights,
        &normalization,
        tau_limit,
        sample,
        &joints,
        &series[4],
    )
    .map_err(core_err)
}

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
