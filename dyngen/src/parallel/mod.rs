//! Parallel mechanisms: a platform on legs (UPS, SPS, RRS, RUS, PUS), dynamics in platform
//! coordinates.
//!
//! - `parse` reads and checks a mechanism file into the IR ([`model`]);
//! - [`expr`] holds the expressions that give dependent pose parameters (paper 001);
//! - `kinematics` is the closed-form inverse kinematics over any scalar, with its
//!   workspace and singularity checks;
//! - `dynamics` traces M, C, G, the load, generalised and actuator forces and energies;
//! - `generate` holds the mechanism's rows of the generation contract (every function
//!   returns `Result<_, PoseError>`);
//! - `reference` (feature `reference`) solves the loop closure numerically instead and
//!   computes the same quantities body by body, as the yardstick.

#[cfg(feature = "analysis")]
pub mod analysis;
pub(crate) mod dynamics;
pub mod expr;
pub(crate) mod generate;
pub(crate) mod kinematics;
pub mod model;
pub(crate) mod parse;
#[cfg(feature = "reference")]
pub mod reference;
#[cfg(feature = "analysis")]
pub mod runtime;

pub use model::Mechanism;

/// Why a pose has no result: what the generated functions return as `Err`, and the graph
/// runtime too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseError {
    Unreachable { leg: usize },
    LegSingular { leg: usize },
    ActuationSingular,
    MassSingular,
    Undefined,
}

impl PoseError {
    /// Each variant's name and documentation, in the order the generated enum lists them.
    pub const VARIANTS: [(&'static str, &'static str); 5] = [
        (
            "Unreachable",
            "Leg `leg` (0-based) cannot reach the pose: its length or slide is out of range, or its crank and link cannot close.",
        ),
        (
            "LegSingular",
            "Leg `leg` is at a singularity of its own joints (a universal joint folded onto its first axis, or the platform point on a crank axis).",
        ),
        (
            "ActuationSingular",
            "The actuation Jacobian loses rank: the actuators cannot hold the platform.",
        ),
        (
            "MassSingular",
            "The mass matrix is not positive definite here.",
        ),
        (
            "Undefined",
            "A pose expression is undefined here: a division by zero, or the square root, `asin` or `acos` of a value out of range.",
        ),
    ];

    pub fn name(self) -> &'static str {
        match self {
            PoseError::Unreachable { .. } => "Unreachable",
            PoseError::LegSingular { .. } => "LegSingular",
            PoseError::ActuationSingular => "ActuationSingular",
            PoseError::MassSingular => "MassSingular",
            PoseError::Undefined => "Undefined",
        }
    }

    /// The leg at fault, for the errors that have one.
    pub fn leg(self) -> Option<usize> {
        match self {
            PoseError::Unreachable { leg } | PoseError::LegSingular { leg } => Some(leg),
            _ => None,
        }
    }
}

impl std::fmt::Display for PoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let doc = PoseError::VARIANTS
            .iter()
            .find(|(name, _)| *name == self.name())
            .map_or("", |(_, doc)| doc);
        match self.leg() {
            Some(leg) => write!(f, "{} (leg {leg}): {doc}", self.name()),
            None => write!(f, "{}: {doc}", self.name()),
        }
    }
}

impl std::error::Error for PoseError {}
