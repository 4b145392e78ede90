//! Long calls that stay responsive: the work runs on a worker thread with the GIL released
//! while the calling thread checks for signals every few milliseconds, so Ctrl-C stops any
//! run within a fraction of a second with `KeyboardInterrupt` (a run known to be short runs on
//! the calling thread instead, the GIL released: [`interruptible_unless_short`]); and the
//! settable limits of `exo_core::limits` as `exoctl.set_limits` / `exoctl.get_limits`.

use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

use exo_core::limits::{self, ActiveRun, Limit};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

use crate::convert::value_err;

/// How often the calling thread looks for a pending signal.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` on a worker thread, the GIL released, checking for signals (Ctrl-C) every
/// 20 ms on the calling thread. On a signal, every run in flight is asked to stop
/// (`exo_core::limits::request_interrupt`), the worker is joined, and the signal's exception
/// (`KeyboardInterrupt`) is raised.
pub fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    let _active = ActiveRun::enter();
    let slot: (Mutex<Option<T>>, Condvar) = (Mutex::new(None), Condvar::new());
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let value = work();
            let (lock, ready) = &slot;
            *lock.lock().unwrap_or_else(PoisonError::into_inner) = Some(value);
            ready.notify_one();
        });
        loop {
            let value = py.detach(|| {
                let (lock, ready) = &slot;
                let guard = lock.lock().unwrap_or_else(PoisonError::into_inner);
                let (mut guard, _) = ready
                    .wait_timeout_while(guard, POLL, |v| v.is_none() && !worker.is_finished())
                    .unwrap_or_else(PoisonError::into_inner);
                guard.take()
            });
            if let Some(value) = value {
                let _ = py.detach(|| worker.join());
                return Ok(value);
            }
            if worker.is_finished() {
                // It may have stored its value after the wait timed out: look once more.
                let _ = py.detach(|| worker.join());
                let (lock, _) = &slot;
                let value = lock.lock().unwrap_or_else(PoisonError::into_inner).take();
                return value.ok_or_else(worker_panicked);
            }
            if let Err(signal) = py.check_signals() {
                limits::request_interrupt();
                let _ = py.detach(|| worker.join());
                return Err(signal);
            }
        }
    })
}

/// The longest run, in explicit integration steps, that [`interruptible_unless_short`] runs on
/// the calling thread. Why: handing a run to a new worker thread costs about 15 us on a quiet
/// machine and, on a loaded one, a wait for the scheduler that was measured at milliseconds,
/// longer than a 10 s PD+G run at 1 ms takes (docs/assumptions.md Y). 10,000 steps of paper
/// 001's costliest explicit step (a cascade's, about 3 us) keep a Ctrl-C waiting no longer
/// than the worker's polling period would, about 30 ms.
pub const INLINE_STEPS: usize = 10_000;

/// [`interruptible`], except that a `short` run (see [`INLINE_STEPS`]) runs on the calling
/// thread with the GIL released: a Ctrl-C during it is raised (`KeyboardInterrupt`) as soon as
/// it returns. A panic is the same `RuntimeError` on either path.
pub fn interruptible_unless_short<T, F>(py: Python<'_>, short: bool, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    if !short {
        return interruptible(py, work);
    }
    let _active = ActiveRun::enter();
    let value = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    value.map_err(|_| worker_panicked())
}

/// The error of a run that panicked (a bug: no run may panic on checked input).
fn worker_panicked() -> PyErr {
    PyRuntimeError::new_err(
        "the worker thread stopped without a result (it panicked: a bug, please report it)",
    )
}

/// A `threads` argument: `None` (all cores) or an integer in `[1, max_threads]`.
/// [`interruptible`] on a rayon pool of `threads` threads (`None`: the global pool, every
/// core); a pool that cannot be built is a `ValueError` naming `threads`.
pub fn interruptible_in_pool<T, F>(py: Python<'_>, threads: Option<usize>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    let out = interruptible(py, move || match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| e.to_string()),
        None => Ok(work()),
    })?;
    out.map_err(|e| value_err("threads", e))
}

/// The `threads` argument: `None`, or an integer in `1..=max_threads`.
pub fn threads_arg(name: &str, threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(obj) = threads.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let n = crate::convert::int_arg(name, obj)?;
    let max = Limit::MaxThreads.get();
    if n < 1 {
        return Err(value_err(name, format!("must be at least 1, got {n}")));
    }
    if n as u128 > max as u128 {
        return Err(value_err(
            name,
            format!(
                "asks for {n} threads, above the limit of {max}; use fewer (None uses every \
                 core), or raise exoctl.set_limits(max_threads=...)"
            ),
        ));
    }
    Ok(Some(n as usize))
}

/// Sets process-wide limits on what one call may allocate or loop over (keys: ``max_bytes``,
/// ``max_steps``, ``max_threads``, ``max_evaluations``, ``max_nodes``, ``max_horizon``; each a
/// positive integer). Returns the limits now in force.
#[pyfunction]
#[pyo3(signature = (**limits))]
pub fn set_limits<'py>(
    py: Python<'py>,
    limits: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(d) = limits {
        let mut parsed = Vec::new();
        for (key, value) in d.iter() {
            let name: String = key.extract()?;
            let Some(limit) = Limit::from_key(&name) else {
                let known = limits::ALL.iter().map(|l| l.key());
                return Err(crate::convert::unknown_keyword(py, &name, "limit", known));
            };
            let v = crate::convert::int_arg(&name, &value)?;
            if v < 1 || v > u64::MAX as i128 {
                return Err(value_err(&name, "must be a positive integer"));
            }
            parsed.push((limit, v as u64));
        }
        for (limit, v) in parsed {
            limit.set(v).map_err(crate::convert::core_err)?;
        }
    }
    get_limits(py)
}

/// Every limit's key and `value(limit)`, as a dict.
fn limits_dict(py: Python<'_>, value: fn(Limit) -> u64) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for limit in limits::ALL {
        d.set_item(limit.key(), value(limit))?;
    }
    Ok(d)
}

/// The limits in force, as a dict (see :func:`set_limits`).
#[pyfunction]
pub fn get_limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    limits_dict(py, Limit::get)
}

/// The limits' default values, as a dict.
#[pyfunction]
pub fn default_limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    limits_dict(py, Limit::default_value)
}
