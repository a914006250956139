//! The committed ziggurat tables (`core/src/sim/ziggurat_tables.rs`) are exactly what
//! their generator prints: regenerate with
//! `cargo run --example gen_ziggurat_tables > core/src/sim/ziggurat_tables.rs`.

#[path = "../../examples/gen_ziggurat_tables.rs"]
mod generator;

use vibro_core::sim::Ziggurat;

#[test]
fn committed_tables_are_the_generators_output() {
    let committed = include_str!("../../core/src/sim/ziggurat_tables.rs");
    let generated = generator::tables_source();
    let first_difference = committed
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b);
    assert_eq!(
        first_difference, None,
        "the tables differ from the generator's"
    );
    assert_eq!(committed, generated);
}

/// The tables the sampler reads are those generated: the edges the AVX-512 kernel
/// looks up, `x[1] = R` where the tail begins, and the ratios `x[i+1] / x[i]`.
#[test]
fn sampler_reads_the_generated_edges() {
    let (edges, ratios) = Ziggurat::new().tables();
    assert_eq!(edges[1], 3.654_152_885_361_009);
    assert_eq!(edges[256], 0.0);
    for i in 0..256 {
        assert_eq!(
            ratios[i].to_bits(),
            (edges[i + 1] / edges[i]).to_bits(),
            "layer {i}"
        );
    }
}
