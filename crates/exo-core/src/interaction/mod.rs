//! Physical human-robot interaction building blocks: an admittance model and a closed-loop
//! inverse kinematics (CLIK), a simulated human operator, and surface-EMG synthesis and
//! processing (after paper 002, eq. (3)-(6) and (40)-(43)).
//!
//! - [`admittance`]: the task-space admittance model (3) (constant or force-adapted
//!   damping) and the CLIK (5) over [`SerialArm`](crate::model::SerialArm)'s forward
//!   kinematics (4) and Jacobian;
//! - [`admittance_loop`]: the two around any joint-space law on any arm of 1 to 7 joints;
//! - [`human`]: a simulated operator, the stiffness model (6) at the hand with a periodic
//!   figure-eight intention, co-contraction-dependent stiffness and seeded 8-12 Hz tremor;
//! - [`semg`]: synthetic 8-channel sEMG and the processing (40)-(43).
//!
//! Paper 002's experiment built on them (Algorithm 1, C1/C2/C3) is in
//! `papers::p002::interaction`.

pub mod admittance;
pub mod admittance_loop;
pub mod human;
pub mod semg;

pub use admittance::{Admittance, Clik, Damping};
pub use admittance_loop::{AdmittanceLoop, AdmittanceSettings};
pub use human::{Human, HumanArm, HumanParams};
pub use semg::{EmgProcessor, EmgSettings, EmgSynth, StiffnessMap, CHANNELS};
