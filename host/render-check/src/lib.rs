//! Nothing: the package holds the slow tier's render check (`tests/render.rs`).
