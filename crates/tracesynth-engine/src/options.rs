//! How one search runs besides its costs and limits: Probe, equivalence, the beam.

use crate::beam::ShapeBeam;
use crate::equivalence::Equivalence;
use crate::probe::Probe;
use serde::{Deserialize, Serialize};

/// How one search runs, besides its costs and limits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Probe cost updates, or none.
    pub probe: Option<Probe>,
    /// Equivalence: none, observational, or trace signatures.
    #[serde(default)]
    pub equivalence: Equivalence,
    /// The thesis' shape beam, or `None` for exact cost-ordered enumeration.
    #[serde(default)]
    pub beam: Option<ShapeBeam>,
}
