//! The averaged stationary response of the paper's default setting, from the core API.
//! Run: cargo run --release --example stationary_pdfs

use vibro_core::Statistic;
use vibro_core::{Averaged, LossModel, Params};

fn main() -> Result<(), vibro_core::Error> {
    // a = b = c = 1, f = 1, r = 0.9, eps = 0.01: the paper's Figs 2(a)/3(a).
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
    let model = Averaged::new(params, LossModel::Paper)?;
    let m = model.moments()?;
    println!(
        "E[H] = {:.6}, E[x1] = {:.6}, E[x2^2] = {:.6}, impacts per unit time = {:.6}",
        m[Statistic::MeanEnergy].unwrap(),
        m[Statistic::MeanDisplacement].unwrap(),
        m[Statistic::VelocityVariance].unwrap(),
        m[Statistic::ImpactRate].unwrap()
    );
    println!(
        "{:>6} {:>12} {:>12} {:>12}",
        "x", "p(H = x)", "p_X1(x)", "p_X2(x)"
    );
    for i in 0..=8 {
        let x = 0.1 * f64::from(i);
        println!(
            "{x:>6.2} {:>12.6} {:>12.6} {:>12.6}",
            model.pdf_energy(x)?,
            model.pdf_displacement(x)?,
            model.pdf_velocity(x)?
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn example_runs() {
        super::main().unwrap();
    }
}
