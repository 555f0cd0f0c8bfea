//! Hill-type musculotendon actuators: from neural excitation to generalised force.
//!
//! Signal chain (seed ch 3, §5.1): excitation `u` →([`activation`]) activation `a` →
//! ([`hill`], curves in [`curves`]) tendon force `F_T(a, ℓMT, vMT, fiber state)` →
//! ([`path`]) generalised forces `τ = R(q) F_T`, with `R = −∂ℓMT/∂q` (seed eq 5.1–5.2).
//!
//! Sign conventions: lengths positive, lengthening velocities positive (fiber velocity < 0 is
//! shortening), tendon force ≥ 0 pulls the attachments together; a positive moment arm means
//! the muscle produces positive generalised force (it shortens when `q` increases).
//!
//! Per muscle the states are `a` (unless activation dynamics is off) and, for a compliant
//! tendon, either the normalised tendon force f̃T or the normalised fiber length ℓM/ℓ0; see
//! [`params::TendonModel`]. Every function is generic over [`crate::scalar::Real`] so duals give
//! exact derivatives, takes fixed-size arguments and never allocates.
//!
//! Millard 2012: not implemented; [`millard::map_millard_to_degroote`] maps it onto
//! De Groote–Fregly and returns a warning to print.

pub mod activation;
pub mod curves;
pub mod damped;
pub mod effort;
pub mod equilibrium;
pub mod hill;
pub(crate) mod math;
pub mod metabolics;
pub mod millard;
pub mod params;
pub mod path;
pub mod pennation;
pub mod polynomial;
pub mod set;

pub use activation::{ActivationKind, ActivationModel};
pub use curves::{CurveModel, DgfCurves, ThelenCurves};
pub use damped::DampingInversion;
pub use hill::{Muscle, MuscleOutputs};
pub use params::{MuscleParams, TendonModel};

/// Errors of the muscle layer; every message names the muscle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MuscleError {
    /// A parameter is out of its domain.
    #[error("muscle '{muscle}': {message}")]
    InvalidParameter {
        /// Muscle name.
        muscle: String,
        /// What is wrong.
        message: String,
    },
    /// The initial fiber equilibrium could not be found.
    #[error("muscle '{muscle}': fiber equilibrium not found: {reason}")]
    Equilibrium {
        /// Muscle name.
        muscle: String,
        /// Why (no sign change in the bracket, non-convergence, ...).
        reason: String,
    },
    /// A path refers to something that does not exist.
    #[error("muscle '{muscle}': path: {message}")]
    Path {
        /// Muscle name.
        muscle: String,
        /// What is wrong.
        message: String,
    },
}
