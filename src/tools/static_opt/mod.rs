//! Static optimisation: per-frame muscle-force sharing (seed §6.2.1, eq 6.4; OpenSim's
//! StaticOptimization with "use muscle physiology").
//!
//! At each frame, with `nc` coordinates, `nm` muscles and `nr` reserve actuators:
//!
//! ```text
//! minimise    Σᵢ wᵢ aᵢᵖ + Σᵣ wᵣ |cᵣ|ᵖ                              (p ≥ 1)
//! subject to  Σᵢ R_ji (Fᵃᵢ aᵢ + Fᵖᵢ) + Σᵣ B_jr F°ᵣ cᵣ = τ_j   (j = 1..nc, τ from inverse dynamics)
//!             a_minᵢ ≤ aᵢ ≤ a_maxᵢ (default 0 ≤ a ≤ 1),   c_minᵣ ≤ cᵣ ≤ c_maxᵣ
//! ```
//!
//! `R` is the moment-arm matrix (N·m per N, column-major `nc × nm`: `r[i*nc + j]`), `Fᵃᵢ` the
//! force muscle i transmits at full activation and `Fᵖᵢ` its passive force, both along the
//! tendon: with a rigid tendon `Fᵃ = F0 f_L(ℓ̃M) f_V(ṽM) cos α` and `Fᵖ = F0 (f_PE + β ṽM) cos α`
//! from the path length and lengthening speed ([`forces::ForceModel::Physiology`], OpenSim's
//! convention), or `Fᵃ = F0`, `Fᵖ = 0` ([`forces::ForceModel::MaxIsometric`], the seed's
//! F ≤ F0 form). A reserve r produces the generalised force `B_:r F°ᵣ cᵣ` (N·m or N) with its
//! optimal force F°ᵣ and control cᵣ; its cost is `cᵣᵖ` like any OpenSim actuator.
//!
//! Solved with Clarabel ([`crate::backends::clarabel`]), set up once, with only `A` (the
//! `R Fᵃ` block and per-frame reserve columns) and `b` (τ − R Fᵖ) changing between frames:
//! - p = 2: a QP, `P = diag(2w)`.
//! - p = 1: an LP with epigraph variables `tₖ ≥ |xₖ|`.
//! - any other p > 1: exactly, with one 3-D power cone per actuator:
//!   `(tₖ, 1, xₖ) ∈ K_pow(1/p)` ⇔ `tₖ ≥ |xₖ|ᵖ`, minimising `Σ wₖ tₖ`. No NLP is involved.
//!
//! Warm start (default): each frame is first solved by Newton's method on the KKT system
//! from the previous frame's solution and active bounds (`polish.rs`); a frame whose result
//! passes the KKT check at `kkt_tolerance` is marked [`FrameStatus::Warm`] and Clarabel is
//! skipped. The problem is strictly convex, so that point is the optimum Clarabel would reach.
//! On the measured gait trial (1 ms frames) all frames but the first of each thread are warm.
//!
//! Accuracy: Clarabel runs at a loose tolerance (1e-6) and each solution is then
//! Newton-polished on the original smooth problem with Clarabel's active bounds
//! (`polish.rs`; in the cone form the tiny epigraph values of weakly active muscles otherwise
//! cap the accuracy at ~1e-5). Each frame's first-order optimality is checked in the original
//! variables ([`kkt`]); a frame missing `kkt_tolerance` is re-solved at `retry_tolerance`.
//!
//! A frame Clarabel finds infeasible (e.g. no reserves and τ beyond the muscles' capacity) is
//! re-solved once with an elastic torque per coordinate (a heavily weighted free reserve);
//! the frame is marked [`FrameStatus::Infeasible`] with the coordinate of largest elastic
//! torque; the trial continues. Nothing panics.
//!
//! ```
//! use sinew::tools::static_opt::{trial::FrameData, SoMuscle, StaticOptSettings, StaticOptimization};
//! // One elbow coordinate, two flexors with F = a F0 (moment arms 4 and 3 cm), α = 3.
//! let muscles = vec![SoMuscle::new("biceps"), SoMuscle::new("brachialis")];
//! let so = StaticOptimization::new(vec!["elbow".into()], muscles, vec![],
//!     StaticOptSettings::with_exponent(3.0))?;
//! let f = FrameData { time: 0.0, moment_arms: vec![0.04, 0.03], active_force: vec![624.3, 987.26],
//!     passive_force: vec![0.0; 2], tau: vec![15.0], reserve_columns: None };
//! let mut d = so.create_data(&f.as_frame())?;
//! assert!(so.solve_frame(&mut d, &f.as_frame())?.is_solved());
//! // Stationarity 3aᵢ² ∝ rᵢF0ᵢ: a₁/a₀ = sqrt(29.62/24.97).
//! assert!((d.activations[1] / d.activations[0] - (29.6178f64 / 24.972).sqrt()).abs() < 1e-6);
//! # Ok::<(), sinew::tools::static_opt::StaticOptError>(())
//! ```

mod build;
mod diagnose;
mod fill;
pub mod forces;
pub mod frames;
pub mod kkt;
mod polish;
pub mod report;
pub mod reserves;
mod solve;
pub mod synthetic;
pub mod trial;

pub use build::{Formulation, StaticOptSettings};
pub use solve::{FrameStatus, StaticOptimizationData};

use crate::backends::clarabel::ConicProblem;
use crate::backends::BackendError;

/// Setup failures; every message names the offending item.
#[derive(Debug, thiserror::Error)]
pub enum StaticOptError {
    /// Bad input: a dimension, a bound, a weight, a name.
    #[error("static optimisation: {0}")]
    Invalid(String),
    /// The conic backend refused the problem.
    #[error("static optimisation: {0}")]
    Backend(#[from] BackendError),
    /// An actuators XML file could not be read or understood.
    #[error("actuators XML {file}: {message}")]
    Xml {
        /// The file (or `<text>`).
        file: String,
        /// What is wrong, naming the element.
        message: String,
    },
}

/// A muscle as static optimisation sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct SoMuscle {
    /// Name (used in outputs, e.g. `/forceset/soleus_r/activation`).
    pub name: String,
    /// Cost weight wᵢ > 0.
    pub weight: f64,
    /// Lower activation bound.
    pub min_activation: f64,
    /// Upper activation bound.
    pub max_activation: f64,
    /// Indices of the coordinates the muscle spans (its moment arms elsewhere must be 0), or
    /// `None` for all. Declaring them keeps Clarabel's KKT matrix sparse.
    pub coordinates: Option<Vec<usize>>,
}

impl SoMuscle {
    /// Weight 1, bounds [0, 1].
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            weight: 1.0,
            min_activation: 0.0,
            max_activation: 1.0,
            coordinates: None,
        }
    }
}

/// Which generalised forces a reserve produces.
#[derive(Clone, Debug, PartialEq)]
pub enum ReserveAction {
    /// OpenSim CoordinateActuator: F°·c on coordinate `index` only.
    Coordinate(usize),
    /// Point/torque actuators: a configuration-dependent column (generalised force per unit
    /// force), supplied every frame in [`Frame::reserve_columns`].
    PerFrame,
}

/// A reserve (or residual) actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct Reserve {
    /// Name (e.g. `hip_flexion_r_reserve`).
    pub name: String,
    /// Optimal force F° > 0 (N·m or N per unit control).
    pub optimal_force: f64,
    /// Lower control bound (may be −∞).
    pub min_control: f64,
    /// Upper control bound (may be +∞).
    pub max_control: f64,
    /// Cost weight wᵣ > 0 (OpenSim: 1).
    pub weight: f64,
    /// How it acts.
    pub action: ReserveAction,
}

impl Reserve {
    /// A coordinate reserve with unbounded control and weight 1.
    pub fn coordinate(name: &str, coordinate: usize, optimal_force: f64) -> Self {
        Self {
            name: name.to_string(),
            optimal_force,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            weight: 1.0,
            action: ReserveAction::Coordinate(coordinate),
        }
    }
}

/// One frame's numbers (borrowed; see [`trial::FrameData`] for an owned frame).
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Time (s), used in reports.
    pub time: f64,
    /// Moment arms, column-major `nc × nm`: `moment_arms[i*nc + j]` = R_ji (m); entries
    /// outside a muscle's declared [`SoMuscle::coordinates`] must be exactly 0.
    pub moment_arms: &'a [f64],
    /// Fᵃᵢ: force along the tendon at full activation (N), length nm.
    pub active_force: &'a [f64],
    /// Fᵖᵢ: passive force along the tendon (N), length nm.
    pub passive_force: &'a [f64],
    /// τ_j from inverse dynamics (N·m or N), length nc.
    pub tau: &'a [f64],
    /// Columns of the [`ReserveAction::PerFrame`] reserves, column-major `nc × nr` over
    /// *all* reserves (columns of coordinate reserves are ignored); `None` if there are none.
    pub reserve_columns: Option<&'a [f64]>,
    /// Per-frame activation bounds `(min, max)` per muscle, replacing
    /// [`SoMuscle::min_activation`]/[`SoMuscle::max_activation`] for this frame (e.g. CMC's
    /// reachable force range); `None` keeps the muscles' own bounds.
    pub muscle_bounds: Option<&'a [(f64, f64)]>,
}

/// The static-optimisation model: names, weights, bounds, reserves and the problem layout.
/// Immutable; per-frame state lives in [`StaticOptimizationData`].
#[derive(Clone, Debug)]
pub struct StaticOptimization {
    coordinates: Vec<String>,
    muscles: Vec<SoMuscle>,
    reserves: Vec<Reserve>,
    settings: StaticOptSettings,
    layout: build::Layout,
    template: ConicProblem,
}

impl StaticOptimization {
    /// Check the inputs and lay out the conic problem (structure only).
    pub fn new(
        coordinates: Vec<String>,
        muscles: Vec<SoMuscle>,
        reserves: Vec<Reserve>,
        settings: StaticOptSettings,
    ) -> Result<Self, StaticOptError> {
        settings.validate()?;
        build::validate(&coordinates, &muscles, &reserves)?;
        let (layout, template) = build::layout(coordinates.len(), &muscles, &reserves, &settings);
        Ok(Self {
            coordinates,
            muscles,
            reserves,
            settings,
            layout,
            template,
        })
    }

    /// Number of coordinates.
    pub fn nc(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of muscles.
    pub fn nm(&self) -> usize {
        self.muscles.len()
    }

    /// Number of reserves.
    pub fn nr(&self) -> usize {
        self.reserves.len()
    }

    /// Coordinate names.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }

    /// Muscles.
    pub fn muscles(&self) -> &[SoMuscle] {
        &self.muscles
    }

    /// Reserves.
    pub fn reserves(&self) -> &[Reserve] {
        &self.reserves
    }

    /// Settings.
    pub fn settings(&self) -> &StaticOptSettings {
        &self.settings
    }

    /// The cost exponent p.
    pub fn exponent(&self) -> f64 {
        self.settings.exponent
    }
}

/// `x^e` for `x ≥ 0`, by multiplication for the integer exponents the costs use (p = 2, 3:
/// e ∈ {0, 1, 2, 3}) and `powf` otherwise; bit-identical for those exponents' hot paths.
#[inline]
pub(crate) fn pow_nonneg(x: f64, e: f64) -> f64 {
    if e == 0.0 {
        1.0
    } else if e == 1.0 {
        x
    } else if e == 2.0 {
        x * x
    } else if e == 3.0 {
        x * x * x
    } else {
        x.powf(e)
    }
}

#[cfg(test)]
mod tests;
