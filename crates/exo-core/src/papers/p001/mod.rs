//! Paper 001: a 2-DOF leg with series elastic actuators and five tracking laws.
//!
//! - [`two_rate`]: the hardware-like two-rate loop of a cascaded law (outer stage sampled at
//!   the myRIO's 21 Hz, motor loop in continuous time).

pub mod two_rate;

pub use two_rate::simulate_multirate;
