//! The cross-crate tests, one binary: the core's analytic kernels and averaged theory,
//! the Monte Carlo and the exact solver against exact results and references with
//! provenance (`tests/reference/`). Checks too slow for every run are in the slow tier
//! (`cargo test --workspace --profile opt-test -- --ignored`, run by `.ci/run`).

mod averaged;
mod coupled;
mod default_answers;
mod elliptic;
mod exact;
mod fidelity;
mod hard_cases;
mod impacts;
mod properties;
mod scenes;
mod simulation;
mod ziggurat_tables;
