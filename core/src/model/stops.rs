//! The stops of a scene: where the walls are and how they return the mass.
//!
//! A scene has a lower stop (the paper's, at `x = 0` by default), an upper stop, both
//! or none. At a stop the velocity is reversed and scaled by the stop's restitution
//! (eq. 2 of the paper, `v -> -r v`), whichever side the stop is on.

use crate::error::{finite, Error};
use crate::param::Param;

/// One stop: its position and its restitution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    position: f64,
    r: f64,
}

impl Stop {
    /// A stop at `position` with restitution `r` in `(0, 1]`; `which` names the
    /// parameters in errors (the position's and the restitution's).
    pub(crate) fn new(position: f64, r: f64, which: (Param, Param)) -> Result<Self, Error> {
        finite(which.0, position)?;
        finite(which.1, r)?;
        if !(r > 0.0 && r <= 1.0) {
            return Err(Error::OutOfRange {
                param: which.1,
                allowed: "(0, 1]",
            });
        }
        Ok(Stop { position, r })
    }

    /// Where the wall is.
    #[inline]
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Its restitution `r`: the rebound speed over the incoming one.
    #[inline]
    pub fn r(&self) -> f64 {
        self.r
    }
}

/// Which stops a scene has: the shape a Monte Carlo loop is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    /// A lower stop only (the paper's shape).
    Lower,
    /// An upper stop only.
    Upper,
    /// A lower and an upper stop.
    Both,
    /// No stop: the free Duffing oscillator.
    Free,
}

/// The stops of a scene: a lower one, an upper one above it, both or none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stops {
    lower: Option<Stop>,
    upper: Option<Stop>,
}

impl Stops {
    /// The paper's stop: a lower stop at `x = 0` with restitution `r`.
    pub(crate) fn paper(r: f64) -> Self {
        Stops {
            lower: Some(Stop { position: 0.0, r }),
            upper: None,
        }
    }

    /// `lower` and `upper`, validated: an upper stop lies above the lower one.
    pub(crate) fn new(lower: Option<Stop>, upper: Option<Stop>) -> Result<Self, Error> {
        if let (Some(lo), Some(hi)) = (lower, upper) {
            if hi.position <= lo.position {
                return Err(Error::OutOfRange {
                    param: Param::UpperStop,
                    allowed: "(stop, inf), above the lower stop",
                });
            }
        }
        Ok(Stops { lower, upper })
    }

    /// The lower stop, if any.
    #[inline]
    pub fn lower(&self) -> Option<Stop> {
        self.lower
    }

    /// The upper stop, if any.
    #[inline]
    pub fn upper(&self) -> Option<Stop> {
        self.upper
    }

    /// Which stops there are.
    pub fn shape(&self) -> Shape {
        match (self.lower, self.upper) {
            (Some(_), None) => Shape::Lower,
            (None, Some(_)) => Shape::Upper,
            (Some(_), Some(_)) => Shape::Both,
            (None, None) => Shape::Free,
        }
    }

    /// Every stop, lower first.
    pub fn iter(&self) -> impl Iterator<Item = Stop> {
        self.lower.into_iter().chain(self.upper)
    }

    /// The least restitution of the stops (1 without a stop): the slowest-impact corner,
    /// which sets what an impact count means.
    pub fn least_r(&self) -> f64 {
        self.iter().fold(1.0, |least, s| least.min(s.r()))
    }

    /// The displacements the mass may take: `[lower, upper]`, infinite where there is no
    /// stop.
    pub fn domain(&self) -> (f64, f64) {
        (
            self.lower.map_or(f64::NEG_INFINITY, |s| s.position),
            self.upper.map_or(f64::INFINITY, |s| s.position),
        )
    }

    /// `x` moved into the domain (the nearest wall where it lies beyond one).
    pub fn clamp(&self, x: f64) -> f64 {
        let (lo, hi) = self.domain();
        x.max(lo).min(hi)
    }

    /// The scene mirrored by `x -> -x`: the stops exchanged, each keeping its restitution.
    pub fn mirrored(&self) -> Self {
        let flip = |s: Stop| Stop {
            position: -s.position,
            r: s.r,
        };
        Stops {
            lower: self.upper.map(flip),
            upper: self.lower.map(flip),
        }
    }
}
