//! Special functions and quadrature. Pure mathematics: nothing here knows the oscillator.

pub mod elliptic;
pub mod quadrature;

pub use elliptic::{complete_elliptic, complete_elliptic_steps, CompleteElliptic};
pub use quadrature::{integrate, integrate_split, Estimate, Rule, Tolerance, GK15, GK21};
