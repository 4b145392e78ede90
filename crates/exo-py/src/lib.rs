//! PyO3 bindings of exo-core: the `exoctl._core` extension module.
//!
//! Conversion and error mapping only; no control logic lives here.

mod allocation;
mod arm;
mod arm_control;
mod controllers;
mod convert;
mod errors;
mod guard;
mod hri;
mod metrics;
mod p000;
mod reference;
mod results;
mod sea_leg;
mod simulate;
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
    m.add_class::<arm::PySerialArm>()?;
    m.add_class::<arm_control::PyArmPdGravity>()?;
    m.add_class::<arm_control::PyPrescribedPerformance>()?;
    m.add_function(wrap_pyfunction!(arm_control::simulate_arm, m)?)?;
    m.add_function(wrap_pyfunction!(hri::simulate_hri, m)?)?;
    m.add_function(wrap_pyfunction!(hri::simulate_hri_batch, m)?)?;
    m.add_function(wrap_pyfunction!(hri::process_emg, m)?)?;
    m.add_function(wrap_pyfunction!(hri::emg_stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(hri::synthesize_emg, m)?)?;
    m.add_function(wrap_pyfunction!(hri::hri_start_point, m)?)?;
    m.add_function(wrap_pyfunction!(hri::time_hri_step, m)?)?;
    m.add_class::<hri::PyInteractionController>()?;
    m.add_class::<reference::PyGaitReference>()?;
    m.add_class::<controllers::PyPdGravity>()?;
    m.add_class::<controllers::PyPid>()?;
    m.add_class::<controllers::PyCtSmc>()?;
    m.add_class::<controllers::PyCtSuperTwisting>()?;
    m.add_class::<controllers::PyBacksteppingSuperTwisting>()?;
    p000::register(m)?;
    allocation::register(m)?;
    m.add_class::<tune::PySwarm>()?;
    m.add_class::<tune::PyGainProblem>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::closed_loop_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::mse, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::peak_error, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::jerk_index, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::peak_torque, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::peak_power, m)?)?;
    m.add_function(wrap_pyfunction!(metrics::phase_lag_deg, m)?)?;
    Ok(())
}
