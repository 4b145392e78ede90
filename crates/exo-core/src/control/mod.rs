//! Control laws written once in continuous time against the plant traits, run either sampled
//! (as on a device, through [`Sampled`]) or inside the integrator (continuous-time closed
//! loop, `sim::simulate_continuous`).
//!
//! - SEA-leg laws: [`PdGravity`] (eq. (5) of paper 001), [`Pid`], the cascaded
//!   [`CtSmc`], [`CtSuperTwisting`], [`BacksteppingSuperTwisting`] (their shared pieces in
//!   [`cascade`], the realisations of the virtual motor reference in [`realisation`]).
//! - Serial-arm laws: [`ArmPdGravity`], [`PrescribedPerformance`].
//! - Hybrid FES + motor laws: [`HybridComputedTorque`], [`NnIlc`].
//!
//! The traits ([`Controller`], [`ContinuousController`]), [`Sampled`] and the saturation
//! helpers live in `crate::feedback`, below the engines, and are re-exported here.
//! All working memory is taken at construction; nothing allocates or panics on finite input.
//! Output saturation to the actuator limit is each law's last stage.
//!
//! [`NnIlc`]: crate::papers::p000::NnIlc

pub mod arm_pd;
pub mod backstepping;
pub mod cascade;
pub mod chain_cascade;
pub mod discretisation;
pub mod hybrid;
pub mod pd_gravity;
pub mod pid;
pub mod ppc;
pub mod realisation;
pub mod smc;

pub use crate::feedback::{
    clip, sampled, saturate, ContinuousController, Controller, Sampled, MAX_HELD,
};
pub use arm_pd::ArmPdGravity;
pub use backstepping::{BacksteppingSuperTwisting, BacksteppingSuperTwistingGains};
pub use cascade::{CascadeLaw, MotorLoopGains};
pub use chain_cascade::{
    ChainBacksteppingSuperTwisting, ChainCascadeGains, ChainCtSmc, ChainCtSuperTwisting,
    SeaChainCascade, CHAIN_DEFAULT_REALISATION,
};
pub use discretisation::Discretisation;
pub use hybrid::{HybridComputedTorque, HybridGains, TorqueSplit};
pub use pd_gravity::{PdGravity, PdGravityGains};
pub use pid::{Pid, PidGains};
pub use ppc::{
    HumanInput, OnBound, PerformanceForm, PpcGains, PpcNodes, PpcSettings, PpcStatus,
    PrescribedPerformance,
};
pub use realisation::{
    active_states, CascadeState, LevantDifferentiator, MotorReference, RealisationSpec,
    CASCADE_STATES, FILTER_DEFAULT_BANDWIDTH, FILTER_DEFAULT_ORDER, LEVANT_DEFAULT_LIPSCHITZ,
    LEVANT_DEFAULT_ORDER, LEVANT_MAX_ORDER,
};
pub use smc::{CtSmc, CtSmcGains, CtSuperTwisting, CtSuperTwistingGains, SwitchingFeedforward};

/// Checks a gain vector: finite and not negative.
pub(crate) fn check_gains<const N: usize>(
    name: &'static str,
    g: &nalgebra::SVector<f64, N>,
) -> crate::Result<()> {
    for v in g.iter() {
        crate::error::ensure_non_negative(name, *v)?;
    }
    Ok(())
}

/// The gains struct of a joint-space law whose gains are all one value per joint (paper 001's
/// `[hip, knee]` pairs at `N = 2`, the default): each gain written once, with its doc and its
/// Table 4 values, gives the `SVector<f64, N>` field, its entry in `paper()` (`N = 2`), its
/// argument of `repeat()` (the same value on every joint) and its check in `validate()`
/// ([`check_gains`], named by the field).
macro_rules! pair_gains {
    (
        $(#[$doc:meta])*
        $name:ident { $( $(#[$fdoc:meta])* $field:ident: [$hip:expr, $knee:expr], )+ }
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name<const N: usize = 2> {
            $( $(#[$fdoc])* pub $field: nalgebra::SVector<f64, N>, )+
        }

        impl $name<2> {
            /// Table 4 of paper 001 (hip, knee).
            pub fn paper() -> Self {
                Self { $( $field: nalgebra::Vector2::new($hip, $knee), )+ }
            }
        }

        impl<const N: usize> $name<N> {
            /// The same value of each gain on every joint.
            pub fn repeat($( $field: f64 ),+) -> Self {
                Self { $( $field: nalgebra::SVector::repeat($field), )+ }
            }

            /// Checks every gain (finite, not negative), named by its field.
            pub fn validate(&self) -> $crate::Result<()> {
                $( $crate::control::check_gains(stringify!($field), &self.$field)?; )+
                Ok(())
            }
        }
    };
}
pub(crate) use pair_gains;

/// `Controller<2N, N>` for a serial-arm law at each size `(N, 2N) => Law` (with the impl's
/// generics in brackets): the measured state split into `(q, q')` and handed to
/// `|law, t, q, qd, r| command`; `reset` runs `|law| reset`.
macro_rules! arm_controller {
    (
        $generics:tt $(($n:literal, $nx:literal) => $law:ty),+;
        |$this:ident, $t:pat_param, $q:ident, $qd:ident, $r:ident| $command:expr,
        |$reset_this:pat_param| $reset:expr
    ) => {
        $($crate::control::arm_controller!(
            @one $generics ($n, $nx) $law;
            |$this, $t, $q, $qd, $r| $command,
            |$reset_this| $reset
        );)+
    };
    (
        @one [$($generics:tt)*] ($n:literal, $nx:literal) $law:ty;
        |$this:ident, $t:pat_param, $q:ident, $qd:ident, $r:ident| $command:expr,
        |$reset_this:pat_param| $reset:expr
    ) => {
        impl<$($generics)*> $crate::feedback::Controller<$nx, $n> for $law {
            type Reference = JointTrajectory<$n>;
            #[inline]
            fn step(
                &mut self,
                $t: f64,
                y: &SVector<f64, $nx>,
                $r: &JointTrajectory<$n>,
            ) -> SVector<f64, $n> {
                let ($q, $qd) = $crate::model::serial_arm::split_state::<$n, $nx>(y);
                let $this = self;
                $command
            }
            fn reset(&mut self) {
                let $reset_this = self;
                $reset
            }
        }
    };
}
pub(crate) use arm_controller;

/// Checks an output limit: finite and strictly positive; the same on every joint.
pub(crate) fn check_limit<const N: usize>(
    tau_max: f64,
) -> crate::Result<nalgebra::SVector<f64, N>> {
    crate::error::ensure_positive("tau_max", tau_max)?;
    Ok(nalgebra::SVector::repeat(tau_max))
}

/// Checks a per-joint output limit: each finite and strictly positive.
pub(crate) fn check_limits<const N: usize>(
    tau_max: &nalgebra::SVector<f64, N>,
) -> crate::Result<nalgebra::SVector<f64, N>> {
    for v in tau_max.iter() {
        crate::error::ensure_positive("tau_max", *v)?;
    }
    Ok(*tau_max)
}
