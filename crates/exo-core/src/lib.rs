//! # exo-core
//!
//! Allocation-free models, controllers, references, integrators and metrics for rehabilitation
//! exoskeletons and physical human-robot interaction.
//!
//! - [`model`]: plants `x' = f(t, x, u)` over fixed-size vectors (the SEA leg of paper 001,
//!   the hybrid FES + motor exoskeleton of paper 000).
//! - [`allocation`]: the model-predictive FES / motor torque allocation of paper 000 (Clarabel
//!   QP, SQP, and the paper's gradient method).
//! - [`control`]: control laws (paper 001: PD+G, PID, CT-SMC, CT-ST-SMC, BS-ST-SMC), run
//!   sampled or in continuous time.
//! - [`math`]: Taylor jets (exact time derivatives), a fixed-size LU.
//! - [`nn`]: the Gaussian RBF network of paper 002.
//! - [`interaction`]: human-robot interaction pieces: admittance + CLIK, a simulated human, sEMG.
//! - [`mod@reference`]: references with analytic derivatives (Fourier series, Winter gait).
//! - [`sim`]: integrators (RK4, ROS2), the sampled and continuous-time engines, sensors,
//!   linearisation.
//! - [`metrics`]: the seven tracking metrics of paper 001.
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
