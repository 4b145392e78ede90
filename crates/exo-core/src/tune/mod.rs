//! Gain tuning: a particle swarm (ask/tell, [`Swarm`]; [`minimize`] runs it in parallel) and
//! the [`Objective`] trait it minimises ([`costs`]: many vectors in parallel), over any plant
//! and law. A paper's own objective
//! lives in its wing (paper 001's eq. (52): `crate::papers::p001::GainObjective`).

pub mod pso;

pub use pso::{minimize, PsoConfig, Swarm};

/// A cost over a flat parameter vector of `dims()` entries, evaluated from many threads at
/// once (each call independent of the others, so a swarm's result does not depend on the
/// thread count). An invalid vector should cost `+inf`, not fail.
pub trait Objective: Sync {
    /// Parameters per vector.
    fn dims(&self) -> usize;
    /// The cost of `x` (`x.len() == dims()`).
    fn cost(&self, x: &[f64]) -> f64;
}

/// The costs of the rows of `positions` (row-major, `dims()` columns), in parallel (rayon); a
/// row reached after an interrupt request costs NaN (the caller reports the interrupt).
pub fn costs<O: Objective>(objective: &O, positions: &[f64]) -> Vec<f64> {
    use rayon::prelude::*;
    let rows = positions.par_chunks(objective.dims().max(1));
    rows.map(|g| {
        if crate::limits::interrupt_requested() {
            f64::NAN
        } else {
            objective.cost(g)
        }
    })
    .collect()
}

/// Runs the swarm of `config` on `objective` (see [`minimize`]).
pub fn minimize_objective<O: Objective>(
    config: PsoConfig,
    objective: &O,
    on_iteration: impl FnMut(usize, usize, f64),
) -> crate::Result<Swarm> {
    if config.lower.len() != objective.dims() {
        return Err(crate::ExoError::ShapeMismatch {
            name: "dims",
            expected: objective.dims(),
            got: config.lower.len(),
        });
    }
    minimize(config, |x| objective.cost(x), on_iteration)
}
