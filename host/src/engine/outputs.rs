//! `--outputs LIST`: what a `vibro simulate` run computes and writes. The engine runs
//! the lockstep loop with the least observer the list needs (a monomorphised choice per
//! path group, never a branch per step): no observer at all for the means, the impact
//! counter by speed for the impact statistics, the histograms when any is asked for.
//! The means themselves (`E[H]`, the moments) are summed on the sample grid by the core
//! in every run, so they are bit for bit the same whatever else is asked for.

use crate::engine::EngineError;
use serde_json::Value;
use vibro_core::Param;

/// The outputs of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outputs {
    pub mean_energy: bool,
    /// The total impact and stick rates and the rates above each ladder speed.
    pub impact_rate: bool,
    /// The mean displacement and the velocity variance.
    pub moments: bool,
    pub energy: bool,
    pub displacement: bool,
    pub velocity: bool,
    pub impact_speed: bool,
    /// The joint histogram (which needs `--joint-bins`).
    pub joint: bool,
    /// The per-path values (which `vibro merge` needs).
    pub paths: bool,
}

/// The names `--outputs` takes, in the order `sim.outputs` lists them; `histograms`
/// stands for the four one-dimensional histograms.
pub const NAMES: [&str; 9] = [
    "mean_energy",
    "impact_rate",
    "moments",
    "energy",
    "displacement",
    "velocity",
    "impact_speed",
    "joint",
    "paths",
];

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
    /// Everything: what a run without `--outputs` writes (the joint histogram where
    /// `--joint-bins` asks for it).
    pub fn all(joint: bool) -> Self {
        Outputs {
            mean_energy: true,
            impact_rate: true,
            moments: true,
            energy: true,
            displacement: true,
            velocity: true,
            impact_speed: true,
            joint,
            paths: true,
        }
    }

    fn none() -> Self {
        Self::from_flags([false; 9])
    }

    fn flags(self) -> [bool; 9] {
        [
            self.mean_energy,
            self.impact_rate,
            self.moments,
            self.energy,
            self.displacement,
            self.velocity,
            self.impact_speed,
            self.joint,
            self.paths,
        ]
    }

    fn from_flags(f: [bool; 9]) -> Self {
        let [mean_energy, impact_rate, moments, energy, displacement, velocity, impact_speed, joint, paths] =
            f;
        Outputs {
            mean_energy,
            impact_rate,
            moments,
            energy,
            displacement,
            velocity,
            impact_speed,
            joint,
            paths,
        }
    }

    /// Parses `--outputs`: names from [`NAMES`] or `histograms`, comma-separated;
    /// `joint` only with `joint_bins > 0`.
    pub fn parse(list: &str, joint_bins: usize) -> Result<Self, EngineError> {
        let mut flags = Self::none().flags();
        for name in list.split(',').map(str::trim) {
            match name {
                "histograms" => flags[3..7].iter_mut().for_each(|f| *f = true),
                _ => match NAMES.iter().position(|&n| n == name) {
                    Some(k) => flags[k] = true,
                    None => {
                        return Err(EngineError::invalid(
                            Param::Outputs,
                            format!(
                                "lists an unknown output '{name}'; the outputs are {} and histograms (the four one-dimensional ones)",
                                NAMES.join(", ")
                            ),
                        ))
                    }
                },
            }
        }
        let outputs = Self::from_flags(flags);
        if outputs.joint && joint_bins == 0 {
            return Err(EngineError::invalid(
                Param::Outputs,
                "joint needs `joint-bins` N (N > 0): the joint histogram's bins per axis",
            ));
        }
        Ok(outputs)
    }

    /// `--outputs` if given, else every output.
    pub fn of(list: Option<&str>, joint_bins: usize) -> Result<Self, EngineError> {
        list.map_or(Ok(Self::all(joint_bins > 0)), |l| {
            Self::parse(l, joint_bins)
        })
    }

    /// The names of what is computed, in [`NAMES`]'s order (`sim.outputs`).
    pub fn names(self) -> Vec<&'static str> {
        (NAMES.iter().zip(self.flags()))
            .filter_map(|(&n, on)| on.then_some(n))
            .collect()
    }

    /// Whether any histogram of the samples is asked for.
    fn samples_histograms(self) -> bool {
        self.energy || self.displacement || self.velocity || self.joint
    }

    /// The least observer that computes these outputs.
    pub fn observing(self) -> Observing {
        if self.samples_histograms() {
            Observing::Everything
        } else if self.impact_speed || self.impact_rate || self.paths {
            // The per-path values include each path's counts above each speed.
            Observing::Impacts
        } else {
            Observing::Nothing
        }
    }
}

/// The keys of a run's JSON (and the sections of its CSV, the rows of its text) that
/// each flag of [`Outputs`] keeps, in the order of [`NAMES`].
const SECTIONS: [&[&str]; 9] = [
    &["mean_energy"],
    &[
        "impact_rate",
        "impacts",
        "stick_rate",
        "impact_rate_above",
        "impact_speed_rate",
    ],
    &["mean_displacement", "velocity_variance"],
    &["energy"],
    &["displacement"],
    &["velocity"],
    &["impact_speed"],
    &["joint"],
    &["paths"],
];

impl Outputs {
    /// Whether a section of a run's output (a JSON key, a CSV section) is asked for.
    pub fn wants(self, section: &str) -> bool {
        (SECTIONS.iter().zip(self.flags())).any(|(keys, on)| on && keys.contains(&section))
    }

    /// Removes from a run's JSON what is not asked for, and records the list in
    /// `sim.outputs`.
    pub fn retain_json(self, value: &mut Value) {
        if let Some(object) = value.as_object_mut() {
            let sections = SECTIONS.iter().flat_map(|keys| keys.iter());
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
