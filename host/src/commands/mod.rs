//! One module per subcommand (and what several of them share: the theory chosen, the
//! warnings on a run).

pub mod analytic;
pub mod bench;
pub mod compare;
pub mod figure;
pub mod guards;
pub mod plot;
pub mod simulate;
pub mod validity;
