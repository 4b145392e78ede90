//! Paper 000's wing: a hybrid FES + motor exoskeleton for sit-to-stand (NN-ILC, MPC allocation).
//!
//! - [`preset`]: the documented 2-DOF sit-to-stand exoskeleton
//!   ([`SitToStandExo::sit_to_stand`](crate::model::SitToStandExo::sit_to_stand)), its
//!   postures, the trial's phase schedule and manifold, the default hip profile.
//! - [`nn_ilc`]: the paper's neural-network iterative learning controller, eq. (9)-(28), on
//!   that exoskeleton, with the MPC's FES shares.
//! - [`plant`]: the plant's named parameters ([`PLANT_PARAMS`], one table for setting and
//!   reading them), a checked start state, and its FES torque and inverse dynamics over many
//!   samples at once.
//! - [`trial`]: one sit-to-stand trial ([`TrialSpec`] with `validate()`, [`run_trial`] under
//!   the computed-torque baseline with the MPC allocation, [`run_ilc_trial`] under the
//!   NN-ILC) and the seated [`rest`] between trials.
//!
//! Built on the general rooms: `model::hybrid` (the plant), `control::hybrid` (the
//! computed-torque law against a `TorqueSplit`), `allocation` (the MPC and its
//! `FesMotorSplit`), `reference::virtual_constraint`, `nn` and `sim`.

pub mod nn_ilc;
pub mod plant;
pub mod preset;
pub mod trial;

pub use nn_ilc::{EbSign, NnIlc, NnIlcParams, NnIlcStep};
pub use plant::{fes_torque_rows, inverse_dynamics_rows, state_at, PlantParam, PLANT_PARAMS};
pub use preset::{posture, sit_stand_trial, HipCoefficients, DEFAULT_HIP};
pub use trial::{rest, run_ilc_trial, run_trial, SitToStandController, TrialRun, TrialSpec};
