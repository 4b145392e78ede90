//! Paper 001: a 2-DOF leg with series elastic actuators and five tracking laws.
//!
//! - [`laws`]: the five-law registry ([`LawKind`], [`Law`]), used by simulation, tuning and
//!   the bindings alike.
//! - [`objective`]: the tuning objective, eq. (52), and the problem each particle solves.
//! - [`jacobian`]: the closed-loop Jacobian about a point (what `exoctl.linearize` reads).
//! - [`plant`]: the plausibility rule of a leg's parameters (`SeaLeg(unchecked=False)`).
//! - [`run`]: one run's spec (defaults and run-mode rules, `validate()`) and its execution.
//! - [`two_rate`]: the hardware-like two-rate loop of a cascaded law (outer stage sampled at
//!   the myRIO's 21 Hz, motor loop in continuous time).

pub mod conditions;
pub mod jacobian;
pub mod laws;
pub mod objective;
pub mod plant;
pub mod run;
pub mod two_rate;

pub use jacobian::{closed_loop_jacobian, JacobianAt};
pub use laws::{
    feedforward_from_name, one_boundary_layer, realisation_label, realisation_settings, BuildLaw,
    Law, LawKind, LawSettings,
};
pub use objective::{
    CostWeights, GainObjective, GainProblem, Normalization, TunableLaw, DIVERGED_COST,
};
pub use plant::check_plausible;
pub use run::{
    inner_loop_from_name, inner_loop_name, split_states, EncoderSettings, Integration, PreparedRun,
    RunSpec,
};
pub use two_rate::simulate_multirate;
