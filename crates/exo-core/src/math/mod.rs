//! Numerical building blocks shared by models and controllers.

pub mod jet;
pub mod lu;

pub use jet::{Jet, Real};
pub use lu::Lu;
