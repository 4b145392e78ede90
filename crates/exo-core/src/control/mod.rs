//! Controllers: state machines sampled by the engine, `step(t, measurement, reference)`.
//!
//! All working memory is taken at construction; `step` never allocates and never panics on
//! finite input. Output saturation to the actuator limit is each controller's last stage.

pub mod pd_gravity;

use nalgebra::SVector;

pub use pd_gravity::{PdGravity, PdGravityGains};

/// A sampled feedback controller producing `NU` commands from an `NY`-dimensional measurement.
pub trait Controller<const NY: usize, const NU: usize> {
    /// The reference sample the controller tracks.
    type Reference: Copy;
    /// Computes the command at time `t`. Called once per control period.
    fn step(&mut self, t: f64, y: &SVector<f64, NY>, r: &Self::Reference) -> SVector<f64, NU>;
    /// Restores the state the controller had right after construction.
    fn reset(&mut self);
}

/// Clips every channel of `u` to `[-limit_i, limit_i]`; NaN commands become 0 so that a fault
/// upstream can never command an unbounded torque.
#[inline]
pub fn saturate<const N: usize>(u: &SVector<f64, N>, limit: &SVector<f64, N>) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| {
        let v = u[i];
        if v.is_nan() {
            0.0
        } else {
            v.clamp(-limit[i], limit[i])
        }
    })
}
