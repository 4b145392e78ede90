//! Simulation: integrators, the closed-loop engine and closed-loop linearisation.

pub mod engine;
pub mod integrator;
pub mod linearize;

pub use engine::{
    simulate, IdentitySensor, RunStatus, RunSummary, Sensor, SimConfig, TrajectoryLog,
};
pub use integrator::{HeldInput, Integrator, OdeSystem, Rk4};
pub use linearize::continuous_closed_loop_jacobian;
