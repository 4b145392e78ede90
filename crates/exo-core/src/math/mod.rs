//! Numerical building blocks shared by models and controllers.

pub mod cholesky;
pub mod jet;
pub mod lu;

pub use cholesky::Cholesky;
pub use jet::{Jet, Real};
pub use lu::Lu;
