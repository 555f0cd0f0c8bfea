//! Transcriptions: a checked optimal-control problem ([`crate::ocp`]) → sparse NLP.
//!
//! - [`Collocation`]: direct collocation of a single-phase [`crate::ocp::Ocp`] with the
//!   [`trapezoidal`] or separated [`hermite_simpson`] scheme on a uniform or user
//!   [`mesh::Mesh`], named by a [`layout::Layout`]. Exact sparse Jacobian and Lagrangian
//!   Hessian from per-point forward-mode AD ([`crate::ad`]) of the generic-scalar dynamics and
//!   goals; the sparsity is built once from per-point blocks.

mod assemble;
mod collocation;
mod eval;
pub mod hermite_simpson;
pub mod layout;
pub mod mesh;
mod nlp_impl;
pub mod pattern;
pub mod point;
mod ratio;
pub mod stencil;
pub mod trapezoidal;

pub use collocation::{Collocation, CollocationSettings, MeshSpec, MidpointControls, Scheme};
pub use pattern::SparsityDetection;

use crate::ocp::OcpError;

/// Why a problem cannot be transcribed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TranscriptionError {
    /// The problem itself is ill posed.
    #[error(transparent)]
    Ocp(#[from] OcpError),
    /// Only single-phase problems are transcribed so far.
    #[error("collocation transcribes single-phase problems; this one has {0} phases")]
    MultiPhase(usize),
    /// A bad mesh.
    #[error("mesh: {0}")]
    Mesh(String),
    /// A bad initial guess.
    #[error("initial guess: {0}")]
    Guess(String),
}
