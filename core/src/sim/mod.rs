//! The Monte Carlo of the original impacting system (eqs. 1-2): Gaussian source,
//! fixed-step schemes with exact or located impacts, the chatter rule, and
//! fixed-capacity streaming statistics. It never calls [`crate::averaging`]: the
//! simulator stays an independent judge of the theory.
//!
//! - [`schedule`](Schedule), [`observer`](Observer), [`driver`](run_lanes): how long a
//!   path runs, what it reports, the lockstep loop;
//! - [`rng`](path_rng), [`increments`](IncrementLanes), [`ziggurat`](Ziggurat): one
//!   random stream per path and the increments drawn from it;
//! - [`scheme`](Scheme): the splitting and Euler steps, each with its per-lane state;
//! - [`tally`](LaneTally), [`histogram`](Histogram), [`compensated`](CompensatedSum):
//!   what a run accumulates;
//! - [`impact`]: the one impact rule, and the shapes of walls a loop is compiled for;
//! - [`coupled`](run_coupled): a scheme at steps `h` and `2h` on one noise.

mod compensated;
mod coupled;
mod driver;
mod histogram;
pub mod impact;
mod increments;
mod observer;
mod rng;
mod schedule;
mod scheme;
mod tally;
mod ziggurat;
// Generated (examples/gen_ziggurat_tables.rs) and checked against the generator, one
// value per line as printed.
#[rustfmt::skip]
mod ziggurat_tables;

pub use compensated::{CompensatedLanes, CompensatedSum};
pub use coupled::{run_coupled, CoupledSummary, Coupling};
pub use driver::{energy_scale, run_lanes, run_path};
pub use histogram::{Histogram, Histogram2};
pub use increments::{three_point, IncrementLanes, ThreePointLanes};
pub use observer::{MeansOnly, Observer, PathSummary};
pub use rng::{path_rng, Lane, XoshiroLanes};
pub use schedule::Schedule;
pub use scheme::{Chatter, Euler, KickCache, Scheme, Splitting, SplittingConstants, State, Step};
pub use tally::{ImpactTally, KernelTally, LaneTally, NoTally, TALLY_SLACK, TALLY_SPEEDS};
pub use ziggurat::Ziggurat;
