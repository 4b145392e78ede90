//! Simulation: integrators, the sampled and continuous-time closed-loop engines (one loop,
//! `engine::run_loop`, with a body per engine; a wing's engine reuses it), sensors and
//! closed-loop linearisation (the Jacobians of [`ClosedLoop`]), written against the plant and controller traits (never against
//! a law or a paper). A paper's own set-ups (paper 001's two-rate loop) live in its wing.

pub mod continuous;
pub mod engine;
pub mod integrator;
pub mod joint_run;
pub mod sensor;

pub use continuous::{simulate_continuous, simulate_continuous_recorded, ClosedLoop};
pub use engine::{
    simulate, simulate_recorded, IdentitySensor, LeadingStateSensor, Recorder, RunChecks,
    RunStatus, RunSummary, Sensor, SimConfig, TrajectoryLog,
};
pub use integrator::{HeldInput, Integrator, OdeSystem, Rk4, Ros2};
pub use joint_run::{run_joint_tracking, JointRun, JointRunSpec};
pub use sensor::EncoderSensor;
