//! `vibro-core`: the stochastic vibro-impact Duffing oscillator of the seed paper
//! ("Stochastic responses of vibro-impact Duffing oscillator excited by additive
//! Gaussian noise"), without `std` and without a heap.
//!
//! * [`model`]: the parameters `a, b, c, f, r, eps` of eqs. 1-4, validated once into
//!   effective coefficients, and the potential, energy and amplitude of eqs. 12-13, 23.
//! * [`averaging`]: the quasi-conservative averaging result of eqs. 18-34 (with the
//!   misprints of eqs. 29, 33, 34 fixed): `p(H)`, the joint and marginal densities
//!   and the moments.
//! * [`special`]: complete elliptic integrals from one AGM, Gauss-Kronrod quadrature
//!   from const tables. It knows nothing of oscillators.
//!
//! Every fallible entry point returns [`Error`], a small `Copy` enum that names the
//! offending parameter; nothing here panics on user-controlled values.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod averaging;
pub mod error;
pub mod model;
pub mod special;

pub use averaging::{Averaged, LossModel, Moments};
pub use error::Error;
pub use model::Params;
