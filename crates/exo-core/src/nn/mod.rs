//! Function approximators for adaptive and learning controllers: a one-hidden-layer
//! perceptron ([`Mlp`], used by paper 000's NN-ILC) and Gaussian radial-basis networks
//! ([`GaussianBasis`], [`RbfNetwork`], used by paper 000's input-gain estimate and paper 002's
//! neuroadaptive law).

pub mod mlp;
pub mod rbf;

pub use mlp::Mlp;
pub use rbf::{GaussianBasis, RbfNetwork};
