//! The host's integration tests, one binary: the command line (`cli`, `exact_cli`,
//! `outputs`, `ensemble`, `accuracy`) and the reports (`bench`, `figure`, `plot`,
//! `validity`). Checks too slow for every run are in the slow tier
//! (`cargo test --workspace --profile opt-test -- --ignored`, run by `.ci/run`).

mod accuracy;
mod bench;
mod cli;
mod common;
mod ensemble;
mod exact_cli;
mod figure;
mod outputs;
mod plot;
mod validity;
