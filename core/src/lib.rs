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
//!
//! ```
//! use vibro_core::{Averaged, LossModel, Params};
//! // a = b = c = 1, f = 1, r = 0.9, eps = 0.01 (the paper's Figs 2(a)/3(a)).
//! let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
//! let model = Averaged::new(params, LossModel::Paper)?;
//! let p = model.pdf_displacement(0.5)?;
//! assert!(p > 0.0 && p.is_finite());
//! # Ok::<(), vibro_core::Error>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod averaging;
pub mod error;
pub mod model;
pub mod param;
pub mod sim;
pub mod special;
pub mod statistic;

pub use averaging::{Averaged, LossModel, Moments};
pub use error::Error;
pub use model::Params;
pub use param::Param;
pub use statistic::{Statistic, Statistics};
