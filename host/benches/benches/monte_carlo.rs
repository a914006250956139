//! Monte Carlo throughput in path-steps per second, per scheme, on one and two threads,
//! with all histograms on (docs/performance.md has the targets and the results).
//!
//! Run: `cargo bench -p vibro-benches --bench monte_carlo`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use vibro::engine::{self, EnsembleSpec, SchemeKind};
use vibro::named::Named;
use vibro_core::Params;

fn spec(scheme: SchemeKind) -> EnsembleSpec {
    EnsembleSpec::builder(Params::paper_default())
        .scheme(scheme)
        .burn(0.0)
        .time(500.0)
        .sample_every(4)
        .paths(64)
        .joint_bins(50)
        .build()
        .unwrap()
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("path-steps");
    group.sample_size(10);
    for scheme in [SchemeKind::Splitting, SchemeKind::Euler] {
        let spec = spec(scheme);
        let steps = 64 * 50_000;
        group.throughput(Throughput::Elements(steps));
        for threads in [1, 2] {
            group.bench_function(format!("{} on {threads} thread(s)", scheme.name()), |b| {
                b.iter(|| engine::run(&spec, threads).unwrap().path_steps)
            });
        }
    }
    group.finish();
}

criterion_group!(monte_carlo, benches);
criterion_main!(monte_carlo);
