//! `--outputs LIST`: what a `vibro simulate` run computes and writes. The engine runs
//! the lockstep loop with the least observer the list needs (a monomorphised choice per
//! path group, never a branch per step): no observer at all for the means, the impact
//! counter by speed for the impact statistics, the histograms when any is asked for.
//! The means themselves (`E[H]`, the moments) are summed on the sample grid by the core
//! in every run, so they are bit for bit the same whatever else is asked for.

use crate::engine::EngineError;
use serde_json::Value;
use vibro_core::Param;

/// One thing a run can compute and write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// `E[H]`.
    MeanEnergy,
    /// The total impact and stick rates and the rates above each ladder speed.
    ImpactRate,
    /// The other sampled means: `E[x]`, `E[x^2]`, `E[v^2]`.
    Moments,
    /// The histogram of `H`.
    Energy,
    /// The histogram of `x`.
    Displacement,
    /// The histogram of `v`.
    Velocity,
    /// The histogram of the incoming impact speeds.
    ImpactSpeed,
    /// The joint `(x, v)` histogram (which needs `joint-bins`).
    Joint,
    /// The per-path values (which `vibro merge` needs).
    Paths,
}

impl Output {
    /// Every output, in the order `sim.outputs` lists them.
    pub const ALL: [Output; 9] = [
        Output::MeanEnergy,
        Output::ImpactRate,
        Output::Moments,
        Output::Energy,
        Output::Displacement,
        Output::Velocity,
        Output::ImpactSpeed,
        Output::Joint,
        Output::Paths,
    ];

    /// The name a list of outputs takes (`histograms` stands for the four one-dimensional
    /// histograms).
    pub fn name(self) -> &'static str {
        match self {
            Output::MeanEnergy => "mean_energy",
            Output::ImpactRate => "impact_rate",
            Output::Moments => "moments",
            Output::Energy => "energy",
            Output::Displacement => "displacement",
            Output::Velocity => "velocity",
            Output::ImpactSpeed => "impact_speed",
            Output::Joint => "joint",
            Output::Paths => "paths",
        }
    }

    /// The keys of a run's JSON (and the sections of its CSV, the rows of its text)
    /// that the output keeps.
    fn sections(self) -> &'static [&'static str] {
        match self {
            Output::MeanEnergy => &["mean_energy"],
            Output::ImpactRate => &[
                "impact_rate",
                "impacts",
                "stick_rate",
                "impact_rate_above",
                "impact_speed_rate",
            ],
            Output::Moments => &[
                "mean_displacement",
                "mean_square_displacement",
                "velocity_variance",
            ],
            Output::Energy => &["energy"],
            Output::Displacement => &["displacement"],
            Output::Velocity => &["velocity"],
            Output::ImpactSpeed => &["impact_speed"],
            Output::Joint => &["joint"],
            Output::Paths => &["paths"],
        }
    }

    /// The four one-dimensional histograms.
    const HISTOGRAMS: [Output; 4] = [
        Output::Energy,
        Output::Displacement,
        Output::Velocity,
        Output::ImpactSpeed,
    ];

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// What a run computes: a set of [`Output`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outputs {
    set: u16,
}

/// The observer a run needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observing {
    /// Nothing beyond the core's own sums and impact counts.
    Nothing,
    /// Each impact's speed (the impact-speed histogram and the ladder's counts).
    Impacts,
    /// Every sample into the histograms, and every impact.
    Everything,
}

impl Outputs {
    /// Everything: what a run without a list of outputs writes (the joint histogram
    /// where `joint` says it has one).
    pub fn all(joint: bool) -> Self {
        let outputs = Self::of_list(&Output::ALL);
        if joint {
            outputs
        } else {
            outputs.without(Output::Joint)
        }
    }

    /// Exactly these outputs.
    pub fn of_list(list: &[Output]) -> Self {
        Outputs {
            set: list.iter().fold(0, |set, o| set | o.bit()),
        }
    }

    fn without(self, output: Output) -> Self {
        Outputs {
            set: self.set & !output.bit(),
        }
    }

    /// Whether `output` is computed.
    pub fn has(self, output: Output) -> bool {
        self.set & output.bit() != 0
    }

    /// Parses a comma-separated list of names ([`Output::name`], or `histograms`);
    /// `joint` only with `joint_bins > 0`.
    pub fn parse(list: &str, joint_bins: usize) -> Result<Self, EngineError> {
        let mut outputs = Vec::new();
        for name in list.split(',').map(str::trim) {
            if name == "histograms" {
                outputs.extend(Output::HISTOGRAMS);
                continue;
            }
            match Output::ALL.into_iter().find(|o| o.name() == name) {
                Some(output) => outputs.push(output),
                None => {
                    let names: Vec<&str> = Output::ALL.iter().map(|o| o.name()).collect();
                    return Err(EngineError::invalid(
                        Param::Outputs,
                        format!(
                            "lists an unknown output '{name}'; the outputs are {} and histograms (the four one-dimensional ones)",
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
        let outputs = Self::of_list(&outputs);
        if outputs.has(Output::Joint) && joint_bins == 0 {
            return Err(EngineError::invalid(
                Param::Outputs,
                "joint needs `joint-bins` N (N > 0): the joint histogram's bins per axis",
            ));
        }
        Ok(outputs)
    }

    /// The list if given, else every output.
    pub fn of(list: Option<&str>, joint_bins: usize) -> Result<Self, EngineError> {
        list.map_or(Ok(Self::all(joint_bins > 0)), |l| {
            Self::parse(l, joint_bins)
        })
    }

    /// The names of what is computed, in [`Output::ALL`]'s order (`sim.outputs`).
    pub fn names(self) -> Vec<&'static str> {
        (Output::ALL.into_iter())
            .filter(|&o| self.has(o))
            .map(Output::name)
            .collect()
    }

    /// Whether any histogram of the samples is asked for.
    fn samples_histograms(self) -> bool {
        [
            Output::Energy,
            Output::Displacement,
            Output::Velocity,
            Output::Joint,
        ]
        .into_iter()
        .any(|o| self.has(o))
    }

    /// The least observer that computes these outputs.
    pub fn observing(self) -> Observing {
        if self.samples_histograms() {
            Observing::Everything
        } else if [Output::ImpactSpeed, Output::ImpactRate, Output::Paths]
            .into_iter()
            .any(|o| self.has(o))
        {
            // The per-path values include each path's counts above each speed.
            Observing::Impacts
        } else {
            Observing::Nothing
        }
    }

    /// Whether a section of a run's output (a JSON key, a CSV section) is asked for.
    pub fn wants(self, section: &str) -> bool {
        (Output::ALL.into_iter()).any(|o| self.has(o) && o.sections().contains(&section))
    }

    /// Removes from a run's JSON what is not asked for, and records the list in
    /// `sim.outputs`.
    pub fn retain_json(self, value: &mut Value) {
        if let Some(object) = value.as_object_mut() {
            let sections = Output::ALL.into_iter().flat_map(|o| o.sections().iter());
            for key in sections.filter(|k| !self.wants(k)) {
                object.remove(*key);
            }
            if let Some(Value::Object(histograms)) = object.get_mut("histograms") {
                histograms.retain(|name, _| self.wants(name));
                if histograms.is_empty() {
                    object.remove("histograms");
                }
            }
        }
        value["sim"]["outputs"] = self.names().into();
    }
}

#[cfg(test)]
mod tests {
    use super::{Observing, Outputs};

    #[test]
    fn a_list_names_what_is_computed_and_the_least_observer_for_it() {
        let o = Outputs::parse("mean_energy", 0).unwrap();
        assert_eq!(o.names(), ["mean_energy"]);
        assert_eq!(o.observing(), Observing::Nothing);
        let o = Outputs::parse("impact_rate, paths", 0).unwrap();
        assert_eq!(o.names(), ["impact_rate", "paths"]);
        assert_eq!(o.observing(), Observing::Impacts);
        let o = Outputs::parse("mean_energy,moments", 0).unwrap();
        assert_eq!(o.observing(), Observing::Nothing);
        let o = Outputs::parse("histograms", 0).unwrap();
        assert_eq!(
            o.names(),
            ["energy", "displacement", "velocity", "impact_speed"]
        );
        assert_eq!(o.observing(), Observing::Everything);
        assert_eq!(Outputs::all(false).names().len(), 8);
        assert_eq!(
            Outputs::parse(&Outputs::all(true).names().join(","), 40).unwrap(),
            Outputs::all(true)
        );
    }

    #[test]
    fn unknown_names_and_a_joint_without_bins_are_refused() {
        let e = Outputs::parse("mean_energy,energies", 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown output 'energies'"), "{e}");
        let e = Outputs::parse("joint", 0).unwrap_err().to_string();
        assert!(e.contains("`joint-bins`"), "{e}");
    }
}
