//! Gain tuning: the particle swarm optimiser of paper 001 and its objective, eq. (52).

pub mod objective;
pub mod pso;

pub use objective::{CostWeights, GainProblem, Normalization, TunableLaw};
pub use pso::{minimize, PsoConfig, Swarm};
