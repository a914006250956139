//! The host's side of the firmware and WASM checks (examples/firmware/run.sh,
//! examples/wasm/run.sh): the same fixed inputs, printed as `name decimal bits`.
//! Run: cargo run --release --example embedded_reference

use vibro_core::sim::{path_rng, run_path, Chatter, Schedule, Splitting, Ziggurat};
use vibro_core::{Averaged, LossModel, Params};

fn line(name: &str, value: f64) {
    println!("{name} {value:e} {:016x}", value.to_bits());
}

fn main() -> Result<(), vibro_core::Error> {
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
    let model = Averaged::new(params, LossModel::Paper)?;
    line("pdf_energy_0.05", model.pdf_energy(0.05)?);
    line("pdf_displacement_0.2", model.pdf_displacement(0.2)?);
    line("pdf_velocity_-0.1", model.pdf_velocity(-0.1)?);
    let m = model.moments()?;
    line("mean_energy", m.mean_energy);
    line("mean_displacement", m.mean_displacement);
    line("velocity_variance", m.velocity_variance);
    line("impact_rate", m.impact_rate);
    let corrected = Averaged::new(params, LossModel::CORRECTED)?;
    line("corrected_mean_energy", corrected.moments()?.mean_energy);
    let scheme = Splitting::new(&params, 0.01, Chatter::default())?;
    let schedule = Schedule::new(0.01, 10.0, 100.0, 4)?;
    let mut rng = path_rng(7, 0);
    let s = run_path(
        &scheme,
        &params,
        &Ziggurat::new(),
        &mut rng,
        &schedule,
        &mut (),
    )?;
    line("mc_mean_energy", s.mean_energy());
    line("mc_velocity_variance", s.velocity_variance());
    println!("mc_impacts {}", s.impacts);
    println!("mc_steps {}", s.steps);
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn reference_runs() {
        super::main().unwrap();
    }
}
