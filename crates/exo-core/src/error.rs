//! The one error type of the core.
//!
//! Everything a caller can get wrong (a non-positive time step, a parameter out of its
//! physical range, buffers of the wrong size) is reported as an [`ExoError`]; the core never
//! panics on finite input. The payloads are `&'static str` so that the type is `Copy` and
//! creating an error never allocates.

use core::fmt;

/// An error returned by a fallible core operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExoError {
    /// A scalar or vector argument has a value outside its admissible range.
    InvalidArgument {
        /// Name of the offending argument, as the caller spells it.
        name: &'static str,
        /// What was expected of it.
        reason: &'static str,
    },
    /// A number lies outside its admissible interval (a non-positive step, a share above 1).
    OutOfRange {
        /// Name of the offending argument.
        name: &'static str,
        /// The interval it must lie in, in words.
        reason: &'static str,
    },
    /// A numerical solver (Clarabel) refused or failed a problem that passed the checks.
    SolverFailed {
        /// What was being solved, as the caller names it.
        name: &'static str,
        /// What the solver reported.
        reason: &'static str,
    },
    /// A slice or buffer has the wrong length.
    ShapeMismatch {
        /// Name of the offending argument.
        name: &'static str,
        /// Expected length.
        expected: usize,
        /// Length received.
        got: usize,
    },
    /// A numeric argument holds NaN or an infinity.
    NonFinite {
        /// Name of the offending argument.
        name: &'static str,
    },
    /// A call would allocate or loop over more than a settable limit (see
    /// [`crate::limits`]), or more memory than the machine could reserve.
    TooLarge {
        /// Name of the argument that sets the size.
        name: &'static str,
        /// How much the call asked for, in `unit`.
        asked: u64,
        /// The limit, in `unit`.
        limit: u64,
        /// What is counted (`"bytes"`, `"steps"`, ...).
        unit: &'static str,
        /// How to ask for less, or which limit to raise.
        hint: &'static str,
    },
    /// The run was stopped by an interrupt request ([`crate::limits::request_interrupt`]).
    Interrupted,
}

impl ExoError {
    /// Shorthand for [`ExoError::InvalidArgument`].
    pub const fn invalid(name: &'static str, reason: &'static str) -> Self {
        Self::InvalidArgument { name, reason }
    }

    /// Shorthand for [`ExoError::OutOfRange`].
    pub const fn out_of_range(name: &'static str, reason: &'static str) -> Self {
        Self::OutOfRange { name, reason }
    }

    /// The name of the argument the error is about.
    pub const fn argument(&self) -> &'static str {
        match self {
            Self::InvalidArgument { name, .. }
            | Self::OutOfRange { name, .. }
            | Self::SolverFailed { name, .. }
            | Self::ShapeMismatch { name, .. }
            | Self::NonFinite { name }
            | Self::TooLarge { name, .. } => name,
            Self::Interrupted => "interrupt",
        }
    }
}

impl fmt::Display for ExoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidArgument { name, reason } | Self::OutOfRange { name, reason } => {
                write!(f, "{name}: {reason}")
            }
            Self::SolverFailed { name, reason } => write!(f, "{name}: solver failed: {reason}"),
            Self::ShapeMismatch {
                name,
                expected,
                got,
            } => write!(f, "{name}: expected length {expected}, got {got}"),
            Self::NonFinite { name } => write!(f, "{name}: must be finite (no NaN or infinity)"),
            Self::TooLarge {
                name,
                asked,
                limit,
                unit,
                hint,
            } => write!(
                f,
                "{name}: asks for {asked} {unit}, above the limit of {limit} {unit}; {hint}"
            ),
            Self::Interrupted => write!(f, "interrupted"),
        }
    }
}

impl std::error::Error for ExoError {}

/// Result alias used throughout the core.
pub type Result<T> = core::result::Result<T, ExoError>;

/// Checks that every value is finite.
pub fn ensure_finite(name: &'static str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ExoError::NonFinite { name })
    }
}

/// Checks that a scalar is finite and strictly positive.
pub fn ensure_positive(name: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        Err(ExoError::NonFinite { name })
    } else if value <= 0.0 {
        Err(ExoError::out_of_range(name, "must be strictly positive"))
    } else {
        Ok(())
    }
}

/// Checks that a scalar is finite and not negative.
pub fn ensure_non_negative(name: &'static str, value: f64) -> Result<()> {
    if !value.is_finite() {
        Err(ExoError::NonFinite { name })
    } else if value < 0.0 {
        Err(ExoError::out_of_range(name, "must not be negative"))
    } else {
        Ok(())
    }
}

/// Fields of a struct, each with its own name (the last segment of its path), as
/// `[(&'static str, value)]` for the `ensure_*` checks and the by-name setters:
/// `named!(self => a, b.c)` is `[("a", self.a), ("c", self.b.c)]`, `named!(&mut self => a)` is
/// `[("a", &mut self.a)]`.
macro_rules! named {
    (&mut $s:ident => $($head:ident $(. $tail:ident)*),+ $(,)?) => {
        [$(($crate::error::named!(@last $head $(. $tail)*), &mut $s.$head $(. $tail)*)),+]
    };
    ($s:ident => $($head:ident $(. $tail:ident)*),+ $(,)?) => {
        [$(($crate::error::named!(@last $head $(. $tail)*), $s.$head $(. $tail)*)),+]
    };
    (@last $last:ident) => {
        stringify!($last)
    };
    (@last $first:ident $(. $rest:ident)+) => {
        $crate::error::named!(@last $($rest).+)
    };
}
pub(crate) use named;

/// Fieldless enums whose variants go by names (a setting's values): each variant written once
/// with its doc and its name gives the variant and its entry in the enum's `NAMES` table
/// (`[(name, variant)]`, in declaration order; `names` is that table's doc).
macro_rules! named_enum {
    ($(
        $(#[$doc:meta])*
        pub enum $name:ident ($names:literal) {
            $($(#[$vdoc:meta])* $variant:ident = $label:literal,)+
        }
    )+) => {$(
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name {
            $($(#[$vdoc])* $variant,)+
        }

        impl $name {
            #[doc = $names]
            pub const NAMES: [(&'static str, Self); [$($label),+].len()] =
                [$(($label, Self::$variant)),+];
        }
    )+};
}
pub(crate) use named_enum;

/// Checks a slice length.
pub fn ensure_len(name: &'static str, got: usize, expected: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(ExoError::ShapeMismatch {
            name,
            expected,
            got,
        })
    }
}
