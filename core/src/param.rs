//! Every parameter vibro takes, named once. The core's errors name the core's (the
//! model, the step, the schedule, a density's argument); the host's requests name the
//! rest. A command line or a binding turns an identifier into its own spelling (a
//! flag, a keyword argument): nothing below it knows those.

use core::fmt;

/// A parameter, by identity. [`Param::name`] is a neutral spelling for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Param {
    /// Linear stiffness `a`.
    A,
    /// Damping `b`.
    B,
    /// Cubic stiffness `c`.
    C,
    /// Noise intensity `f`.
    F,
    /// Restitution `r` (of the lower stop, and of the upper unless it has its own).
    R,
    /// The lower stop's position.
    Stop,
    /// The upper stop's position.
    UpperStop,
    /// The upper stop's restitution.
    UpperR,
    /// The paper's small-parameter scale `eps`.
    Eps,
    /// An energy `H` at which a density is evaluated.
    Energy,
    /// A displacement `x1` at which a density is evaluated.
    Displacement,
    /// A velocity `x2` at which a density is evaluated.
    Velocity,
    /// The step of a Monte Carlo scheme.
    Dt,
    /// The burn-in time of a path.
    Burn,
    /// The sampled time of a path.
    Time,
    /// Steps between two samples of a path.
    SampleEvery,
    /// The chatter rule's factor.
    Stick,
    /// Bins of a one-dimensional histogram.
    Bins,
    /// Bins per axis of the joint histogram.
    JointBins,
    /// A histogram's range.
    Range,
    /// The ladder of impact speeds.
    ImpactSpeeds,
    /// Paths of a study.
    Paths,
    /// The slice of paths a run covers.
    PathRange,
    /// The seed of a study.
    Seed,
    /// Worker threads.
    Threads,
    /// Which scheme a run steps with.
    Scheme,
    /// What a run computes.
    Outputs,
    /// The Monte Carlo's target total error of the mean energy.
    Tol,
    /// The exact solver's target relative error.
    ExactTol,
    /// Which stationary law (an averaged theory or the exact one).
    Theory,
    /// The points a density is evaluated at.
    Points,
    /// The size of an evaluation grid.
    Grid,
    /// The end of an evaluation grid.
    Max,
    /// The parameter a family of curves varies.
    Vary,
    /// The values that parameter takes.
    Values,
    /// A file written or read.
    File,
    /// A folder written into.
    Folder,
    /// The parameter `m = k^2` of a complete elliptic integral.
    EllipticM,
    /// Its complement `1 - m`.
    EllipticM1,
    /// A quadrature's relative tolerance.
    RelTol,
    /// A quadrature's integrand.
    Integrand,
    /// A count of iteration steps.
    Steps,
}

impl Param {
    /// The parameter's name in messages of the library itself (`"r"`, `"dt"`,
    /// `"impact-speeds"`, `"x1"`).
    pub fn name(self) -> &'static str {
        match self {
            Param::A => "a",
            Param::B => "b",
            Param::C => "c",
            Param::F => "f",
            Param::R => "r",
            Param::Stop => "stop",
            Param::UpperStop => "upper-stop",
            Param::UpperR => "upper-r",
            Param::Eps => "eps",
            Param::Energy => "H",
            Param::Displacement => "x1",
            Param::Velocity => "x2",
            Param::Dt => "dt",
            Param::Burn => "burn",
            Param::Time => "time",
            Param::SampleEvery => "sample-every",
            Param::Stick => "stick",
            Param::Bins => "bins",
            Param::JointBins => "joint-bins",
            Param::Range => "range",
            Param::ImpactSpeeds => "impact-speeds",
            Param::Paths => "paths",
            Param::PathRange => "path-range",
            Param::Seed => "seed",
            Param::Threads => "threads",
            Param::Scheme => "scheme",
            Param::Outputs => "outputs",
            Param::Tol => "tol",
            Param::ExactTol => "exact-tol",
            Param::Theory => "theory",
            Param::Points => "points",
            Param::Grid => "grid",
            Param::Max => "max",
            Param::Vary => "vary",
            Param::Values => "values",
            Param::File => "file",
            Param::Folder => "folder",
            Param::EllipticM => "m",
            Param::EllipticM1 => "m1",
            Param::RelTol => "rel_tol",
            Param::Integrand => "integrand",
            Param::Steps => "steps",
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
