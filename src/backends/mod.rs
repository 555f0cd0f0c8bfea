//! Numerical solvers behind the generic problem layers.
//!
//! - [`ipopt`] (feature `ipopt`): interior-point NLP solver for any [`crate::nlp::Nlp`].
//! - [`ilqr`]: iLQR/DDP/FDDP on a [`crate::shooting::ShootingProblem`].
//! - [`clarabel`]: convex QP / conic interior-point solver, set up once and updated per frame.

pub mod clarabel;
pub mod ilqr;
#[cfg(feature = "ipopt")]
pub mod ipopt;

/// Setup failures of a backend. Non-convergence is *not* an error: it is a
/// [`crate::nlp::SolveStatus`] inside the solution.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    /// A setting is out of range.
    #[error("invalid solver setting '{name}': {reason}")]
    InvalidSetting {
        /// Setting name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The solver rejected an option.
    #[error("Ipopt rejected option '{name}' = {value} (unknown option or value out of range)")]
    InvalidOption {
        /// Option name.
        name: String,
        /// Value as text.
        value: String,
    },
    /// The problem's dimensions or sparsity are inconsistent.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// The log file could not be opened.
    #[error("cannot open solver log file '{0}'")]
    LogFile(String),
    /// The solver library could not be loaded (it is opened at first use).
    #[error("{0}")]
    Unavailable(String),
}
