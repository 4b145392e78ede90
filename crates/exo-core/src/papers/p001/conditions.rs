//! Paper 001's test conditions (section 3): how the plant differs from the controller's model
//! and how the loop is closed. One home for the presets (`ideal`, `nonideal`,
//! `hardware_like`), their defaults and their rules; the bindings and Python's
//! `exoctl.conditions.Condition` delegate here.
//!
//! - `ideal`: plant = controller model (Table 2), perfect full-state measurement.
//! - `nonideal`: section 3.1: link masses and inertias +20 % (with the human segments') and a
//!   viscous resistance `-D q_e'` on each link, `D = 0.5 N m s/rad` (not given in the paper;
//!   docs/assumptions.md).
//! - `hardware_like`: the non-ideal plant closed at 21 Hz (the paper's myRIO loop) through
//!   seeded encoders (4096 counts per revolution, 1e-4 rad noise), the cascades' motor loop in
//!   continuous time.

use super::run::EncoderSettings;
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, named, ExoError, Result};
use crate::model::SeaLegParams;

/// Names of the presets, in the paper's order.
pub const PRESETS: [&str; 3] = ["ideal", "nonideal", "hardware_like"];

/// A test condition; [`Condition::new`] holds the defaults (the ideal condition's).
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Label for reports.
    pub name: String,
    /// Factor on the plant's link masses and inertias (and the human segments'), in
    /// `[1e-3, 1e3]`.
    pub mass_scale: f64,
    /// Viscous resistance added on each link, N m s/rad (>= 0).
    pub link_damping: f64,
    /// Controller sampling period, s (`None`: every integration step).
    pub control_period: Option<f64>,
    /// Encoder resolution per joint revolution (`None`: perfect measurement).
    pub counts_per_rev: Option<f64>,
    /// Encoder angle noise, rad (>= 0; with `counts_per_rev`).
    pub angle_noise_std: f64,
    /// Noise seed.
    pub seed: u64,
    /// For the cascaded laws: motor loop in continuous time (`true`) or sampled with the
    /// whole law (`false`).
    pub continuous_inner_loop: bool,
}

impl Condition {
    /// The ideal condition under another name: every default.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            mass_scale: 1.0,
            link_damping: 0.0,
            control_period: None,
            counts_per_rev: None,
            angle_noise_std: 0.0,
            seed: 42,
            continuous_inner_loop: false,
        }
    }

    /// A preset by name ([`PRESETS`]).
    pub fn preset(name: &str) -> Result<Self> {
        let nonideal = Self {
            mass_scale: 1.2,
            link_damping: 0.5,
            ..Self::new(name)
        };
        match name {
            "ideal" => Ok(Self::new(name)),
            "nonideal" => Ok(nonideal),
            "hardware_like" => Ok(Self {
                control_period: Some(1.0 / 21.0),
                counts_per_rev: Some(4096.0),
                angle_noise_std: 1e-4,
                continuous_inner_loop: true,
                ..nonideal
            }),
            _ => Err(ExoError::invalid(
                "condition",
                "unknown condition; known: ideal, nonideal, hardware_like",
            )),
        }
    }

    /// Checks every field under its own name (not as the plant parameter it scales).
    pub fn validate(&self) -> Result<()> {
        ensure_finite("mass_scale", &[self.mass_scale])?;
        if !(1e-3..=1e3).contains(&self.mass_scale) {
            return Err(ExoError::out_of_range(
                "mass_scale",
                "must lie in [1e-3, 1e3] (a plausible leg)",
            ));
        }
        for (name, v) in named!(self => link_damping, angle_noise_std) {
            ensure_non_negative(name, v)?;
        }
        for (name, v) in named!(self => control_period, counts_per_rev) {
            if let Some(v) = v {
                ensure_positive(name, v)?;
            }
        }
        Ok(())
    }

    /// The plant's parameters under this condition, from `base`'s: masses and inertias (and the
    /// human's `mass_scale`) times `mass_scale`, `link_damping` added on each link. `base`
    /// itself when the condition changes neither.
    pub fn plant(&self, base: &SeaLegParams) -> SeaLegParams {
        let mut p = *base;
        if self.mass_scale == 1.0 && self.link_damping == 0.0 {
            return p;
        }
        let s = self.mass_scale;
        p.m1 *= s;
        p.m2 *= s;
        p.i1 *= s;
        p.i2 *= s;
        if let Some(h) = p.human.as_mut() {
            h.mass_scale *= s;
        }
        p.link_damping = p.link_damping.add_scalar(self.link_damping);
        p
    }

    /// The encoders, or `None` for perfect measurement.
    pub fn sensor(&self) -> Option<EncoderSettings> {
        self.counts_per_rev.map(|counts_per_rev| EncoderSettings {
            counts_per_rev,
            angle_noise_std: self.angle_noise_std,
            seed: self.seed,
        })
    }
}
