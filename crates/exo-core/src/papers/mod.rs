//! The papers' wings: each owns its presets, default poses, law registry, run specs and
//! experiments, built on the general rooms. No general room imports a wing.
//!
//! - [`p000`]: the hybrid FES + motor sit-to-stand exoskeleton (paper 000).
//! - [`p001`]: the 2-DOF SEA leg and its five laws (paper 001).
//! - [`p002`]: neuroadaptive admittance control of a 4-joint arm (paper 002).
pub mod p000;
pub mod p001;
pub mod p002;
