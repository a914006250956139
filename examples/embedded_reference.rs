//! The host's side of the firmware and WASM checks (examples/firmware/run.sh,
//! examples/wasm/run.sh): the fixed inputs of `vibro-reference`, printed as
//! `name decimal bits`.
//! Run: cargo run --release --example embedded_reference

fn main() -> Result<(), vibro_reference::ReportError> {
    let mut text = String::new();
    vibro_reference::analytic(&mut text)?;
    vibro_reference::monte_carlo(&mut text)?;
    print!("{text}");
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn reference_runs() {
        super::main().unwrap();
    }
}
