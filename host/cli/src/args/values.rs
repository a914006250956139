//! Flag values typed at parse time: counts (`1e6`), lists of numbers, density points,
//! a slice of paths, a sampling interval, the library's named choices. A bad value is
//! clap's error, naming the flag, before any work starts.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use vibro::engine::outputs::Outputs;
use vibro::engine::EngineError;
use vibro::named::Named;

/// A value parser for a library choice: its names, each with its help line.
pub fn choice<T: Named + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::ALL
        .iter()
        .map(|v| PossibleValue::new(v.name()).help(v.help()));
    PossibleValuesParser::new(values)
        .map(|name| T::from_name(&name).expect("clap checked the name against the list"))
}

/// A count: a whole number, also in exponent form (`1e6`), as counts are often typed.
pub fn count<T: TryFrom<u64>>(text: &str) -> Result<T, String> {
    let bad = || format!("expected a whole number such as 200 or 1e6, got `{text}`");
    let n = match text.trim().parse::<u64>() {
        Ok(n) => n,
        Err(_) => {
            let x: f64 = text.trim().parse().map_err(|_| bad())?;
            // Up to 2^53, where every whole f64 is exact.
            if !(x >= 0.0 && x.fract() == 0.0 && x <= 9_007_199_254_740_992.0) {
                return Err(bad());
            }
            x as u64
        }
    };
    T::try_from(n).map_err(|_| bad())
}

/// How often a run samples its state: `auto`, or every so many steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleEvery {
    /// About eight samples per impact cycle ([`vibro::engine::auto_sample_every`]).
    Auto,
    /// Every this many steps (at least 1).
    Steps(u64),
}

/// `auto` or a positive step count.
pub fn sample_every(text: &str) -> Result<SampleEvery, String> {
    if text == "auto" {
        return Ok(SampleEvery::Auto);
    }
    match count::<u64>(text) {
        Ok(n) if n >= 1 => Ok(SampleEvery::Steps(n)),
        _ => Err(format!(
            "expected `auto` or a whole number of steps >= 1, got `{text}`"
        )),
    }
}

/// A stop's position (`--stop`, `--upper-stop`): a number, or `none` for no stop there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopAt(pub Option<f64>);

/// A finite number or `none`.
pub fn stop_at(text: &str) -> Result<StopAt, String> {
    if text == "none" {
        return Ok(StopAt(None));
    }
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(StopAt(Some(x))),
        _ => Err(format!(
            "expected a position (a finite number) or `none`, got `{text}`"
        )),
    }
}

/// A comma-separated list of finite numbers (`--impact-speeds`, `--values`).
#[derive(Debug, Clone, PartialEq)]
pub struct Numbers(pub Vec<f64>);

/// Parses [`Numbers`].
pub fn numbers(text: &str) -> Result<Numbers, String> {
    let items = items(text)?;
    Ok(Numbers(
        items.iter().map(|i| number(i)).collect::<Result<_, _>>()?,
    ))
}

/// The points of `--at`: numbers, or `x1:x2` pairs for the joint density.
#[derive(Debug, Clone, PartialEq)]
pub enum Points {
    /// Energies, displacements or velocities.
    Line(Vec<f64>),
    /// `(x1, x2)` pairs.
    Plane(Vec<(f64, f64)>),
}

/// Parses [`Points`]: pairs where the first item is one, numbers otherwise.
pub fn points(text: &str) -> Result<Points, String> {
    let items = items(text)?;
    if !items[0].contains(':') {
        return Ok(Points::Line(
            items.iter().map(|i| number(i)).collect::<Result<_, _>>()?,
        ));
    }
    let pair = |item: &str| {
        let (x1, x2) = item.split_once(':').ok_or_else(|| {
            format!("'{item}' is not an x1:x2 pair (joint points look like 0.5:-0.2)")
        })?;
        Ok::<_, String>((number(x1)?, number(x2)?))
    };
    Ok(Points::Plane(
        items.iter().map(|i| pair(i)).collect::<Result<_, _>>()?,
    ))
}

/// The slice `START..END` of a study's paths (its bounds against `--paths` are the
/// run's to check).
pub fn path_range(text: &str) -> Result<(u64, u64), String> {
    let bad = || format!("'{text}' is not START..END with whole numbers START < END");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let start: u64 = a.trim().parse().map_err(|_| bad())?;
    let end: u64 = b.trim().parse().map_err(|_| bad())?;
    if start >= end {
        return Err(bad());
    }
    Ok((start, end))
}

/// What a run computes (`--outputs`): names the run knows, comma-separated.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputNames(pub String);

/// Parses [`OutputNames`], refusing a name the run does not know.
pub fn output_names(text: &str) -> Result<OutputNames, String> {
    items(text)?;
    // Whether `joint` has its bins is the run's to check, with `--joint-bins`.
    match Outputs::parse(text, 1) {
        Ok(_) => Ok(OutputNames(text.to_string())),
        Err(EngineError::Invalid { reason, .. }) => Err(reason),
        Err(other) => Err(other.to_string()),
    }
}

/// The items of a comma-separated list, none empty.
fn items(text: &str) -> Result<Vec<&str>, String> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().all(|item| item.is_empty()) {
        return Err("the list is empty; give comma-separated values such as 0,0.5,1".into());
    }
    if let Some(pos) = items.iter().position(|item| item.is_empty()) {
        return Err(format!("item {} of the list is empty", pos + 1));
    }
    Ok(items)
}

/// A finite number.
fn number(item: &str) -> Result<f64, String> {
    let value: f64 = (item.trim().parse()).map_err(|_| format!("'{item}' is not a number"))?;
    if !value.is_finite() {
        return Err(format!("'{item}' is not a finite number"));
    }
    Ok(value)
}
