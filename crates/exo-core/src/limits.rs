//! Settable limits on what one call may allocate or loop over, and the interrupt flag that
//! stops long runs.
//!
//! Every size a call derives from its arguments (log rows, integration steps, particles times
//! iterations, network nodes, horizon, threads) is computed with checked arithmetic and
//! compared with one of these limits *before* anything is reserved; a call over a limit
//! returns [`ExoError::TooLarge`] saying how much it asked for and how to ask for less.
//! Buffers are then reserved fallibly ([`try_vec`]), so that even a size these checks did not
//! foresee returns an error instead of aborting the process.
//!
//! The limits are process-wide (atomics; reading one costs a relaxed load). The defaults are
//! generous for every study of the project and small enough that no call can exhaust a
//! laptop's memory or run for days:
//!
//! | key | default | bounds |
//! |---|---|---|
//! | `max_bytes` | 2 GiB | one buffer (a run's log, a dense matrix copy) |
//! | `max_steps` | 1e9 | integration / rest steps of one run |
//! | `max_threads` | 256 | worker threads of one call |
//! | `max_evaluations` | 1e7 | objective evaluations of one PSO (particles x iterations x cycles) |
//! | `max_nodes` | 2000 | nodes of a learning network grid (NN-ILC `omega_nodes`) |
//! | `max_horizon` | 2000 | steps of an MPC horizon |

use core::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use crate::error::{ExoError, Result};

/// One settable limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// Bytes of one buffer.
    MaxBytes,
    /// Steps of one run.
    MaxSteps,
    /// Worker threads of one call.
    MaxThreads,
    /// Objective evaluations of one optimisation.
    MaxEvaluations,
    /// Nodes of a learning network.
    MaxNodes,
    /// Steps of a prediction horizon.
    MaxHorizon,
}

/// Every limit, in a fixed order.
pub const ALL: [Limit; 6] = [
    Limit::MaxBytes,
    Limit::MaxSteps,
    Limit::MaxThreads,
    Limit::MaxEvaluations,
    Limit::MaxNodes,
    Limit::MaxHorizon,
];

static VALUES: [AtomicU64; 6] = [
    AtomicU64::new(Limit::MaxBytes.default_value()),
    AtomicU64::new(Limit::MaxSteps.default_value()),
    AtomicU64::new(Limit::MaxThreads.default_value()),
    AtomicU64::new(Limit::MaxEvaluations.default_value()),
    AtomicU64::new(Limit::MaxNodes.default_value()),
    AtomicU64::new(Limit::MaxHorizon.default_value()),
];

impl Limit {
    const fn index(self) -> usize {
        match self {
            Self::MaxBytes => 0,
            Self::MaxSteps => 1,
            Self::MaxThreads => 2,
            Self::MaxEvaluations => 3,
            Self::MaxNodes => 4,
            Self::MaxHorizon => 5,
        }
    }

    /// The key users spell (`exoctl.set_limits(max_bytes=...)`).
    pub const fn key(self) -> &'static str {
        match self {
            Self::MaxBytes => "max_bytes",
            Self::MaxSteps => "max_steps",
            Self::MaxThreads => "max_threads",
            Self::MaxEvaluations => "max_evaluations",
            Self::MaxNodes => "max_nodes",
            Self::MaxHorizon => "max_horizon",
        }
    }

    /// The limit by its key.
    pub fn from_key(key: &str) -> Option<Self> {
        ALL.into_iter().find(|l| l.key() == key)
    }

    /// The value a fresh process starts with.
    pub const fn default_value(self) -> u64 {
        match self {
            Self::MaxBytes => 2 << 30,
            Self::MaxSteps => 1_000_000_000,
            Self::MaxThreads => 256,
            Self::MaxEvaluations => 10_000_000,
            Self::MaxNodes => 2000,
            Self::MaxHorizon => 2000,
        }
    }

    /// The current value.
    pub fn get(self) -> u64 {
        VALUES[self.index()].load(Ordering::Relaxed)
    }

    /// Sets the value (at least 1).
    pub fn set(self, value: u64) -> Result<()> {
        if value == 0 {
            return Err(ExoError::invalid(self.key(), "must be at least 1"));
        }
        VALUES[self.index()].store(value, Ordering::Relaxed);
        Ok(())
    }

    /// `asked` (`None` when computing it overflowed) if it is within the limit, else
    /// [`ExoError::TooLarge`] naming `name` with `hint` (how to ask for less).
    pub fn check(
        self,
        name: &'static str,
        asked: Option<u64>,
        unit: &'static str,
        hint: &'static str,
    ) -> Result<u64> {
        let limit = self.get();
        match asked {
            Some(a) if a <= limit => Ok(a),
            a => Err(ExoError::TooLarge {
                name,
                asked: a.unwrap_or(u64::MAX),
                limit,
                unit,
                hint,
            }),
        }
    }
}

/// `a * b * ...` with overflow reported as `None`.
pub fn product(factors: &[usize]) -> Option<u64> {
    factors
        .iter()
        .try_fold(1u64, |acc, f| acc.checked_mul(u64::try_from(*f).ok()?))
}

/// A vector of `len` copies of `value`, reserved fallibly after checking its size against
/// [`Limit::MaxBytes`].
pub fn try_vec<T: Clone>(
    name: &'static str,
    len: usize,
    value: T,
    hint: &'static str,
) -> Result<Vec<T>> {
    let mut v = try_with_capacity(name, len, hint)?;
    v.resize(len, value);
    Ok(v)
}

/// An empty vector with room for `len` elements, reserved fallibly after checking its size
/// against [`Limit::MaxBytes`].
pub fn try_with_capacity<T>(name: &'static str, len: usize, hint: &'static str) -> Result<Vec<T>> {
    let bytes = product(&[len, core::mem::size_of::<T>()]);
    let bytes = Limit::MaxBytes.check(name, bytes, "bytes", hint)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| ExoError::TooLarge {
        name,
        asked: bytes,
        limit: Limit::MaxBytes.get(),
        unit: "bytes",
        hint: "the machine could not reserve that much memory",
    })?;
    Ok(v)
}

static INTERRUPT: AtomicBool = AtomicBool::new(false);
static ACTIVE: AtomicU64 = AtomicU64::new(0);

/// Asks every long run in progress to stop at its next check (a few milliseconds); they
/// return [`ExoError::Interrupted`].
pub fn request_interrupt() {
    INTERRUPT.store(true, Ordering::Relaxed);
}

/// True once [`request_interrupt`] was called and not yet cleared.
#[inline]
pub fn interrupt_requested() -> bool {
    INTERRUPT.load(Ordering::Relaxed)
}

/// `Err(Interrupted)` when an interrupt was requested.
#[inline]
pub fn check_interrupt() -> Result<()> {
    if interrupt_requested() {
        Err(ExoError::Interrupted)
    } else {
        Ok(())
    }
}

/// Marks a long call in progress; the interrupt flag is cleared when the last one ends, so
/// that one Ctrl-C stops every run in flight and none after.
#[derive(Debug)]
pub struct ActiveRun(());

impl ActiveRun {
    /// Enters a long call.
    pub fn enter() -> Self {
        if ACTIVE.fetch_add(1, Ordering::AcqRel) == 0 {
            INTERRUPT.store(false, Ordering::Relaxed);
        }
        Self(())
    }
}

impl Drop for ActiveRun {
    fn drop(&mut self) {
        if ACTIVE.fetch_sub(1, Ordering::AcqRel) == 1 {
            INTERRUPT.store(false, Ordering::Relaxed);
        }
    }
}

/// Steps between two interrupt checks in the engines' loops.
pub const CHECK_EVERY: usize = 256;
