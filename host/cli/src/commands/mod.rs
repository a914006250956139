//! One module per kind of subcommand: the densities and moments of a law, the Monte
//! Carlo and its merge, a comparison, and the reports.

pub mod analytic;
pub mod compare;
pub mod reports;
pub mod simulate;
