//! Criterion benchmarks of the analytic path: K and E, p(H) at one point, a 200-point
//! p_X1 grid (docs/performance.md has the targets and the results).
//!
//! Run: `cargo bench -p vibro-benches --bench analytic`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vibro_core::special::complete_elliptic;
use vibro_core::{Averaged, LossModel, Params};

fn benches(c: &mut Criterion) {
    c.bench_function("K and E at m = 0.3", |b| {
        b.iter(|| complete_elliptic(black_box(0.3), black_box(0.7)))
    });
    c.bench_function("K and E at m = 1 - 1e-12", |b| {
        b.iter(|| complete_elliptic(black_box(1.0 - 1e-12), black_box(1e-12)))
    });
    let model = Averaged::new(Params::paper_default(), LossModel::Paper).unwrap();
    c.bench_function("Averaged::new (normalisation), paper default", |b| {
        b.iter(|| Averaged::new(black_box(Params::paper_default()), LossModel::Paper))
    });
    c.bench_function("p(H) at H = 0.07, paper default", |b| {
        b.iter(|| model.pdf_energy(black_box(0.07)))
    });
    c.bench_function("p(H) at H = 3 (m > 1/4 branch), stiff c_e = 100", |b| {
        let stiff = Averaged::new(
            Params::new(1.0, 0.01, 100.0, 0.1, 0.7, 1.0).unwrap(),
            LossModel::Paper,
        )
        .unwrap();
        b.iter(|| stiff.pdf_energy(black_box(3.0)))
    });
    let mut group = c.benchmark_group("grids");
    group.sample_size(20);
    group.bench_function("p_X1 on 200 points of [0, 1.2], paper default", |b| {
        b.iter(|| {
            (0..200)
                .map(|i| {
                    model
                        .pdf_displacement(black_box(1.2 * f64::from(i) / 199.0))
                        .unwrap()
                })
                .sum::<f64>()
        })
    });
    group.bench_function("moments, paper default", |b| b.iter(|| model.moments()));
    group.finish();
}

criterion_group!(analytic, benches);
criterion_main!(analytic);
