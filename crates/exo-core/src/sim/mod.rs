//! Simulation: integrators, the closed-loop engine and closed-loop linearisation.

pub mod continuous;
pub mod engine;
pub mod integrator;
pub mod linearize;
pub mod multirate;
pub mod sensor;

pub use continuous::{simulate_continuous, ClosedLoop};
pub use engine::{
    simulate, IdentitySensor, LeadingStateSensor, RunChecks, RunStatus, RunSummary, Sensor,
    SimConfig, TrajectoryLog,
};
pub use integrator::{HeldInput, Integrator, OdeSystem, Rk4, Ros2};
pub use linearize::{
    continuous_closed_loop_jacobian, sampled_closed_loop_jacobian, sampled_closed_loop_map,
};
pub use multirate::simulate_multirate;
pub use sensor::EncoderSensor;
