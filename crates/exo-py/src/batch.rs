//! Batches of runs of any plant (`exoctl.simulate_batch`): the arm and chain runs go through
//! a Python thread pool (each of their calls releases the GIL in `guard::interruptible`), so
//! a Ctrl-C reaches the main thread in Python, not in Rust; this function lets the pool stop
//! the runs in flight, as `guard::interruptible` does on a signal.

use pyo3::prelude::*;

/// Asks every run in progress to stop at its next check (`exo_core::limits::request_interrupt`):
/// each returns its interrupt error within a few milliseconds. The request is cleared when
/// the last run in flight ends. Docs: `_core.pyi`.
#[pyfunction]
pub fn request_interrupt() {
    exo_core::limits::request_interrupt();
}

/// Registers the batch functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(request_interrupt, m)?)
}
