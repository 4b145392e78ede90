//! # exo-core
//!
//! Allocation-free models, controllers, references, integrators and metrics for rehabilitation
//! exoskeletons and physical human-robot interaction.
//!
//! General rooms (they know no paper; a paper named here is a citation):
//!
//! - [`math`], [`error`], [`limits`]: Taylor jets, a fixed-size LU, the error type, run limits.
//! - [`model`]: plants `x' = f(t, x, u)` over fixed-size vectors (SEA chains, serial arms, the
//!   hybrid FES + motor joint and its muscles).
//! - [`mod@reference`]: references with analytic derivatives (Fourier series, Winter gait,
//!   virtual constraints).
//! - [`nn`]: function approximators (the Gaussian RBF network, the MLP).
//! - [`feedback`]: the [`feedback::Controller`] and [`feedback::ContinuousController`]
//!   traits, [`feedback::Sampled`] and saturation: what the engines depend on.
//! - [`control`]: control laws written against the traits (PD+G, PID, the cascaded sliding
//!   mode and backstepping laws, PPC, hybrid computed torque, NN-ILC).
//! - [`sim`]: integrators (RK4, ROS2), the sampled and continuous-time engines, sensors,
//!   linearisation.
//! - [`allocation`]: the FES / motor horizon QP (Clarabel), SQP and the gradient method.
//! - [`tune`]: the particle swarm (ask/tell) and an objective trait over any plant and law.
//! - [`metrics`]: tracking metrics on any log.
//! - [`interaction`]: human-robot interaction pieces: admittance + CLIK, a simulated human,
//!   sEMG processing and the stiffness map.
//!
//! Wings ([`papers`]): one per paper, built on the general rooms; no general room imports a
//! wing, and `sim` never imports `control` (`tests/architecture.rs` enforces both).
//!
//! Nothing here allocates in a plant derivative or a controller step, and nothing panics on
//! finite input: fallible operations return [`ExoError`].
//!
//! ```
//! use exo_core::prelude::*;
//! let plant = SeaLeg::paper();
//! let mut controller = sampled(PdGravity::paper());
//! let reference = GaitReference::paper().build().unwrap();
//! let r0 = reference.sample(0.0);
//! let x0 = plant.state_on(&r0.q, &r0.qd);
//! let config = SimConfig::new(1.0, 1e-3);
//! let rows = config.counts().unwrap().rows;
//! let mut log = TrajectoryLog::new(rows, 8, 2, 10);
//! let limit = nalgebra::Vector2::repeat(50.0);
//! let summary = simulate(&plant, &mut controller, &reference, &mut IdentitySensor, &mut Rk4,
//!                        &x0, &limit, &config, &mut log).unwrap();
//! assert_eq!(summary.rows, 1001);
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod allocation;
pub mod control;
pub mod error;
pub mod feedback;
pub mod interaction;
pub mod limits;
pub mod math;
pub mod metrics;
pub mod model;
pub mod nn;
pub mod papers;
pub mod reference;
pub mod sim;
pub mod tune;

pub use error::{ExoError, Result};

/// The names most programs need.
pub mod prelude {
    pub use crate::control::{
        sampled, BacksteppingSuperTwisting, ContinuousController, Controller, CtSmc,
        CtSuperTwisting, PdGravity, PdGravityGains, Pid, Sampled,
    };
    pub use crate::error::{ExoError, Result};
    pub use crate::model::{Plant, SeaLeg, SeaLegParams};
    pub use crate::reference::{FourierReference, GaitReference, JointTrajectory, ReferenceSignal};
    pub use crate::sim::{
        simulate, simulate_continuous, IdentitySensor, Rk4, Ros2, RunStatus, SimConfig,
        TrajectoryLog,
    };
}
