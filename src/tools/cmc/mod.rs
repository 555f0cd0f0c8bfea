//! Computed Muscle Control (seed §6.2.2, eq 6.5; Thelen, Anderson & Delp 2003; Thelen &
//! Anderson 2006; OpenSim's CMCTool): a muscle-driven forward simulation that tracks measured
//! kinematics.
//!
//! Every control interval `[t, t + Δt]` (`cmc_time_window`, default 0.01 s), as OpenSim's
//! `CMC::computeControls` (CMC.cpp, CMC_TaskSet.cpp, CMCActuatorSubsystem.cpp,
//! VectorFunctionForActuators.cpp, ActuatorForceTargetFast.cpp) does it:
//! 1. **Desired accelerations** per tracked coordinate (`CMC_Joint` task, gains kp, kv):
//!    `q̈_des = q̈_exp(t+Δt) + kv (q̇_exp(t) − q̇(t)) + kp (q_exp(t) − q(t))`: feedback on the
//!    error now, feed-forward at the interval end where the optimised forces are reached.
//! 2. **Predicted configuration** at the interval end: the errors now carried along the
//!    desired kinematics (OpenSim's "corrections"), `q̂ = q_exp(t+Δt) + (q − q_exp)(t)`,
//!    `q̂̇ = q̇_exp(t+Δt) + (q̇ − q̇_exp)(t)`.
//! 3. **Reachable forces**: each muscle's activation and fiber states are integrated over the
//!    interval with the excitation at its lower and upper bound, the musculotendon length
//!    moving from the simulated state to `q̂` ([`predictor`]); this gives the force range
//!    `[F_min, F_max]` at `t + Δt` ([`predictor::ForceTarget::End`], OpenSim's choice and the
//!    default) or of the interval's mean force (`Mean`, an option).
//! 4. **Fast target** (OpenSim's `use_fast_optimization_target`), a QP solved by Clarabel
//!    through [`crate::tools::static_opt`] (assembled once, data updated per interval):
//!    `min Σᵢ (Fᵢ/F̂ᵢ)² + Σᵣ cᵣ²` s.t. `R(q̂) F + Σᵣ B_r(q̂) F°ᵣ cᵣ = τ_req`,
//!    `F_min ≤ F ≤ F_max`, reserve control bounds, with the equations of motion at `t + Δt`
//!    in the predicted configuration ([`DynamicsAt::IntervalEnd`]):
//!    `τ_req = M(q̂) q̈_des + b(q̂, q̂̇) − τ_limits − Σ Jᵀ f_ext(t+Δt)` (the desired
//!    accelerations as equality constraints) and `F̂ᵢ = F0 f_L f_V cos α` at full activation
//!    with a rigid tendon at `q̂` ([`MuscleWeights::ActiveForce`]). If no forces within bounds
//!    meet them, the interval is re-solved with a heavily weighted free torque per
//!    coordinate (the penalty form; static optimisation's elastic fallback) and reported with
//!    the coordinate that lacked force.
//! 5. **Excitations**: per muscle, the excitation whose predicted end-of-interval force is
//!    the optimal one (root of force vs excitation, linear between the two bounds then
//!    refined, [`predictor::excitation_for_force`]).
//! 6. **Forward simulation** of the full state `[q, q̇, a, f̃T]` over the interval by an
//!    adaptive Dormand–Prince 5(4) ([`integrator`], tolerance = `integrator_error_tolerance`)
//!    with the external loads; excitations are held, reserve controls go linearly from the
//!    previous interval's value to the new one ([`ReserveControls::Linear`], OpenSim's
//!    `ControlLinear` nodes), as the muscle forces rise from their previous values.
//!
//! Why steps 2, 4 and 6 matter (measured on the shared walk, results/cmc): the muscle forces
//! reach the optimised values only at `t + Δt`; optimising them against the dynamics and
//! loads at `t` lags them by one interval (RMS errors up to 0.5°), and reserves held at the
//! new value lead the muscles by half an interval (0.2° at the pelvis, hips and lumbar).
//!
//! **Initial state** (OpenSim's CMCTool: the first 0.03 s settle the muscle states): q, q̇
//! from the desired kinematics at `t0`, activations 0.05 (clamped to the excitation bounds),
//! fiber states at equilibrium; CMC runs over `[t0, t0 + 0.03]`; then q, q̇ are reset to the
//! desired kinematics at `t0 + 0.03`, the muscle states kept, and the recorded run starts
//! there (OpenSim's outputs of the shared walk also start at 0.63 s for `initial_time` 0.6).
//!
//! Muscles are integrated with the model's own muscle law: for subject01.osim that is the
//! De Groote–Fregly model the importer substitutes for Millard2012 (OpenSim integrates
//! Millard), with its compliant tendon (tendon-force state).
//!
//! Units: SI, angles in radians (outputs in OpenSim's conventions, see [`output`]). Failures
//! during a run (NaN, integrator failure, an interval the penalty form cannot solve) stop the
//! run and are returned in [`CmcResult::failure`] with the time and cause; everything computed
//! before is kept.

pub mod compare;
pub mod desired;
pub mod integrator;
pub mod output;
pub mod plant;
#[cfg(feature = "plot")]
pub mod plots;
pub mod predictor;
mod run;
pub mod setup;
mod step;
#[cfg(feature = "osim")]
pub mod tool;
mod work;

pub use run::{Cmc, CmcFailure, CmcInputs, CmcResult, IntervalReport, IntervalStatus};

/// Setup failures of CMC; every message names the offending file, element, muscle or
/// coordinate.
#[derive(Debug, thiserror::Error)]
pub enum CmcError {
    /// A setup, tasks or constraints file is unreadable or wrong.
    #[error("CMC setup {file}: {message}")]
    Setup {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// Inconsistent inputs (names, time range, bounds).
    #[error("CMC: {0}")]
    Invalid(String),
    /// Desired kinematics or inverse-dynamics preparation failed.
    #[error(transparent)]
    Id(#[from] crate::tools::inverse_dynamics::IdError),
    /// A storage or loads file could not be read.
    #[error(transparent)]
    Storage(#[from] crate::trajectory::storage::StorageError),
    /// The per-interval optimisation could not be set up.
    #[error(transparent)]
    StaticOpt(#[from] crate::tools::static_opt::StaticOptError),
    /// The model could not be imported.
    #[cfg(feature = "osim")]
    #[error(transparent)]
    Osim(#[from] crate::model::import::osim::OsimError),
    /// Initial fiber equilibrium failed.
    #[error(transparent)]
    Muscle(#[from] crate::model::muscle::MuscleError),
    /// Writing results failed.
    #[error("CMC output {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// CMC settings (defaults: OpenSim CMCTool's).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmcSettings {
    /// Control interval Δt (s), OpenSim `cmc_time_window`.
    pub time_window: f64,
    /// Settling time at the start (s), OpenSim's 0.03.
    pub settle: f64,
    /// Initial activation before settling.
    pub initial_activation: f64,
    /// Forward-integration tolerances.
    pub integrator: integrator::IntegratorSettings,
    /// Weight of the penalty torques when the acceleration constraints are infeasible.
    pub penalty_weight: f64,
    /// Whether the optimisation constrains the end-of-interval or the mean force.
    pub force_target: predictor::ForceTarget,
    /// Configuration and time at which the optimisation evaluates the dynamics.
    pub dynamics_at: DynamicsAt,
    /// How reserve controls vary inside an interval.
    pub reserve_controls: ReserveControls,
    /// How muscle forces are weighted in the optimisation's cost.
    pub muscle_weights: MuscleWeights,
}

/// The cost of the fast target is `Σᵢ (Fᵢ/F̂ᵢ)² + Σᵣ cᵣ²`; this chooses `F̂ᵢ`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MuscleWeights {
    /// The active fiber force along the tendon at full activation, rigid tendon, at the
    /// interval end's ℓMT and vMT, `F0 f_L f_V cos α` (OpenSim's `ActuatorForceTargetFast`
    /// with its inextensible-tendon active fiber force).
    #[default]
    ActiveForce,
    /// The maximum isometric force F0 (stress-like, static optimisation's).
    MaxIsometricForce,
}

/// Reserve (coordinate/point/torque actuator) controls inside a control interval. Muscle
/// excitations are always held (OpenSim's CMC steps them: its root solve assumes it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReserveControls {
    /// Linear from the previous interval's value to the new one, as OpenSim's
    /// `ControlLinear` nodes at the interval ends: like the muscle forces, which rise from
    /// their previous values to the optimised ones.
    #[default]
    Linear,
    /// Held at the new value over the interval.
    Constant,
}

/// Where the per-interval optimisation evaluates the equations of motion (mass matrix,
/// velocity and gravity terms, external loads, moment arms).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DynamicsAt {
    /// At `t + Δt` in the predicted configuration `q_exp(t+Δt) + (q − q_exp)(t)`,
    /// `q̇_exp(t+Δt) + (q̇ − q̇_exp)(t)`: where the optimised forces are reached (OpenSim's
    /// CMC, `CMC::computeControls` optimises at the actuator subsystem's end state).
    #[default]
    IntervalEnd,
    /// At `t` in the simulated state, the muscles' length paths ending on the desired
    /// kinematics at `t + Δt` (sinew's first procedure, kept for comparison: it lags the
    /// loads and the forces by one interval, see results/cmc).
    IntervalStart,
}

impl Default for CmcSettings {
    fn default() -> Self {
        Self {
            time_window: 0.01,
            settle: 0.03,
            initial_activation: 0.05,
            integrator: integrator::IntegratorSettings::default(),
            penalty_weight: 1e4,
            force_target: predictor::ForceTarget::End,
            dynamics_at: DynamicsAt::IntervalEnd,
            reserve_controls: ReserveControls::Linear,
            muscle_weights: MuscleWeights::ActiveForce,
        }
    }
}

impl CmcSettings {
    /// Check every value; the error names the setting.
    pub fn validate(&self) -> Result<(), CmcError> {
        let i = &self.integrator;
        let checks = [
            (
                "time_window",
                self.time_window > 0.0 && self.time_window.is_finite(),
            ),
            ("settle", self.settle >= 0.0 && self.settle.is_finite()),
            (
                "initial_activation",
                (0.0..=1.0).contains(&self.initial_activation),
            ),
            ("integrator tolerances", i.rtol > 0.0 && i.atol > 0.0),
            (
                "integrator step sizes",
                i.min_step > 0.0 && i.max_step >= i.min_step,
            ),
            (
                "penalty_weight",
                self.penalty_weight > 0.0 && self.penalty_weight.is_finite(),
            ),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some((name, _)) => Err(CmcError::Invalid(format!("setting {name} is out of range"))),
            None => Ok(()),
        }
    }
}
