//! PyO3 bindings of exo-core: the `exoctl._core` extension module.
//!
//! Conversion and error mapping only; no control logic lives here. Shared files: `convert`
//! (numpy <-> nalgebra, argument checks), `errors` (the one `ExoError` -> exception
//! mapping), `results` (`RunStatus`, `RunOutcome`), `guard` (GIL release, Ctrl-C, thread
//! pools, limits). Paper 001's wing: `p001` (runs and their typed result), with its plant
//! (`sea_leg`), laws (`controllers`), gait (`reference`) and tuning problem (`tune`).

mod allocation;
mod arm;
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
    m.add_function(wrap_pyfunction!(guard::set_limits, m)?)?;
    m.add_function(wrap_pyfunction!(guard::get_limits, m)?)?;
    m.add_function(wrap_pyfunction!(guard::default_limits, m)?)?;
    m.add_class::<sea_leg::PySeaLeg>()?;
    m.add_class::<sea_leg::PySeaLegParams>()?;
    m.add_class::<sea_leg::PyHumanSegments>()?;
    arm::register(m)?;
    p002::register(m)?;
    reference::register(m)?;
    controllers::register(m)?;
    p000::register(m)?;
    allocation::register(m)?;
    m.add_class::<tune::PySwarm>()?;
    m.add_function(wrap_pyfunction!(tune::swarm_defaults, m)?)?;
    m.add_class::<tune::PyGainProblem>()?;
    m.add_class::<p001::PySeaLegRun>()?;
    m.add_class::<p001::PyTestCondition>()?;
    m.add_function(wrap_pyfunction!(p001::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(p001::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(p001::closed_loop_jacobian, m)?)?;
    metrics::register(m)?;
    Ok(())
}
