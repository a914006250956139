//! Solves one model with the exact solver and prints every level (a development aid:
//! `cargo run --release -p vibro --example exact_probe -- A B C F R EPS TOL`).
use vibro::exact::{Exact, Target};
use vibro_core::Params;
use vibro_core::Statistic;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("a number"))
        .collect();
    let p = Params::new(args[0], args[1], args[2], args[3], args[4], args[5]).expect("valid");
    let target = Target {
        tol: args[6],
        ..Target::default()
    };
    match Exact::solve(&p, &target) {
        Ok(exact) => {
            for l in exact.levels() {
                let m = l.moments;
                println!(
                    "n {:4} cells {:7} {:7.3}s  E[H] {:.10} E[x] {:.10} E[v2] {:.10} nu {:.10} speed {:.10}",
                    l.n, l.cells, l.seconds, m[Statistic::MeanEnergy], m[Statistic::MeanDisplacement], m[Statistic::VelocityVariance], m[Statistic::ImpactRate], m[Statistic::MeanImpactSpeed]
                );
            }
            println!("estimate {:?}", exact.error_estimate());
        }
        Err(e) => println!("error: {e}"),
    }
}
