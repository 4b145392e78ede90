//! PyO3 bindings of exo-core: the `exoctl._core` extension module.
//!
//! Conversion and error mapping only; no control logic lives here. Shared files: `convert`
//! (numpy <-> nalgebra, argument checks), `errors` (the one `ExoError` -> exception
//! mapping), `results` (`RunStatus`, `RunOutcome`), `guard` (GIL release, Ctrl-C, thread
//! pools, limits). Paper 001's wing: `p001` (runs and their typed result), with its plant
//! (`sea_leg`), laws (`controllers`), gait (`reference`) and tuning problem (`tune`). General
//! rooms: `arm` (any serial arm), `chain` (series-elastic chains, their laws and run),
//! `admittance` (the admittance loop around an arm law),
//! `allocation`, `metrics`.

mod admittance;
mod allocation;
mod arm;
mod batch;
mod chain;
mod controllers;
mod convert;
mod errors;
mod guard;
mod metrics;
mod p000;
mod p001;
mod p002;
mod reference;
mod results;
mod sea_leg;
mod tune;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    results::register(m)?;
    arm::register(m)?;
    batch::register(m)?;
    chain::register(m)?;
    admittance::register(m)?;
    p002::register(m)?;
    reference::register(m)?;
    controllers::register(m)?;
    p000::register(m)?;
    allocation::register(m)?;
    metrics::register(m)?;
    convert::add_to_module!(m;
        sea_leg::PySeaLeg, sea_leg::PySeaLegParams, sea_leg::PyHumanSegments, tune::PySwarm,
        tune::PyGainProblem, p001::PySeaLegRun, p001::PyTestCondition;
        guard::set_limits, guard::get_limits, guard::default_limits, tune::swarm_defaults,
        tune::paper001_window_cost, p001::simulate, p001::simulate_batch, p001::closed_loop_jacobian)
}
