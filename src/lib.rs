//! sinew: trajectory optimisation and predictive simulation of musculoskeletal systems.
//!
//! Layers follow the data flow (see `README.md`): `model` (physics, generic over
//! [`scalar::Real`]) and `dynamics` (ẋ = f(x,u) and costs) → `ocp` (phases, bounds, goals)
//! → `transcription` (collocation) → `nlp` (generic sparse NLP) → `backends` (Ipopt, ...).
//! `ad` computes exact derivatives by forward-mode AD, `numdiff` is the finite-difference
//! test oracle, `observe` reports progress.
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate rejects NaN together with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use error::Error;

pub mod ad;
pub mod backends;
pub mod dynamics;
mod error;
pub mod model;
pub mod nlp;
pub mod numdiff;
pub mod observe;
pub mod ocp;
#[cfg(feature = "plot")]
pub mod plot;
pub mod scalar;
pub mod shooting;
pub mod spec;
pub mod tools;
pub mod trajectory;
pub mod transcription;
