//! Paper 002: neuroadaptive admittance control of a 4-joint arm with intention estimation and
//! sEMG stiffness. The wing holds everything that is the paper's, built on the general rooms
//! (`model::SerialArm`, `control::{ArmPdGravity, PrescribedPerformance}`, `nn::RbfNetwork`,
//! `interaction`, `sim`):
//!
//! - [`arm`]: the Panda-4 preset, the paper's values of M1-M3 and of the RBF network, and
//!   [`PpcSpec`], M2/M3's builder for the 4-joint arm ([`ArmPpc`]: one size per network),
//!   and the paper's values carried to an arm of any size ([`ppc_settings`], [`on_bound_for`]);
//! - [`tracking`]: the desired trajectory eq. (44), [`TrackingSpec`] and [`run_tracking`]
//!   (section IV.A);
//! - [`interaction`]: the interaction loop (Fig. 1, Algorithm 1), the C1/C2/C3 strategies,
//!   the start pose and the study's subject, single and parallel runs (section IV.B).

pub mod arm;
pub mod interaction;
pub mod tracking;

pub use arm::{
    form_of, m1, m2_form, m3_form, network, on_bound_for, panda4, panda4_params, ppc_gains,
    ppc_gains_for, ppc_settings, ArmPpc, PpcSpec, PD_KD, PD_KP, TAU_MAX,
};
pub use interaction::{
    nominal_subject, run, run_batch, start_point, time_controller, HriConfig, HriController,
    HriLog, HriLoop, HriParams, HriSample, Strategy, START_POSE,
};
pub use tracking::{run_tracking, DesiredTrajectory, TrackingLaw, TrackingRun, TrackingSpec, Q0};
