//! Problem files of walking studies (`[study] kind = "track"` or `"predict"`): one step of
//! gait with left/right symmetry on a muscle-driven model ([`crate::tools::walking`]).
//!
//! ```toml
//! name = "gait2d-predict"
//! [study]
//! kind = "predict"                    # or "track"
//! [model]
//! file = "gait2d.model.toml"          # .osim or sinew model file, relative to this file
//! [[model.edit]]                      # optional, in order (spec::model_edit): remove-muscles,
//! kind = "weld"                       # add-reserves, weld, replace-muscles,
//! coordinate = "lumbar"               # scale-max-isometric-force
//! value = 0
//! [walking]
//! forward = "pelvis_tx"               # coordinate that advances (no value symmetry)
//! right_foot = ["heel_r", "toe_r"]    # contact spheres summed into the right GRF
//! left_foot = ["heel_l", "toe_l"]
//! [problem]
//! intervals = 25
//! transcription = "hermite-simpson"   # or "trapezoidal"
//! midpoint_controls = "interpolated"  # Hermite–Simpson: excitations at midpoints = mean of nodes
//!                                     # ("free": own variables)
//! final_time = [0.4, 0.6]             # s: [lo, hi] free, or one number; track: reference range
//! speed = 1.2                         # m/s, average forward speed (predict)
//! [[bounds]]                          # by coordinate name; unit "deg" (default "rad") or "m"
//! coordinate = "knee_angle_r"
//! range = [-50, 0]
//! unit = "deg"
//! [[goal]]
//! kind = "effort"                     # Σ|u|^p over excitations and actuator controls
//! weight = 10
//! exponent = 3
//! divide_by_displacement = true       # by the forward displacement
//! [[goal]]
//! kind = "acceleration"               # Σ q̈² over every coordinate (rad/s², m/s²)
//! weight = 1e-4
//! [[goal]]
//! kind = "metabolic"                  # whole-body metabolic rate, Bhargava et al. (2004) smoothed
//! weight = 0.1                        # (Moco's Bhargava2004SmoothedMuscleMetabolics)
//! per = "distance"                    # "distance": ∫Ė dt ÷ forward displacement (cost of
//!                                     # transport, Moco's divide-by-displacement); "time":
//!                                     # average rate; "total": ∫Ė dt (J)
//! per_kg = true                       # ÷ body mass (default true)
//! force_dependent_shortening = false  # Bhargava's shortening heat α(F) (default: 0.25 F)
//! slow_twitch = { soleus_r = 0.8 }    # fraction of slow-twitch fibres by muscle (default 0.5)
//! [[goal]]                            # track only:
//! kind = "state-tracking"             # coordinate values and speeds of the filtered reference
//! reference = "coordinates.sto"
//! lowpass_hz = 6
//! [[goal]]
//! kind = "contact-tracking"           # sagittal GRF per foot, divided by body weight
//! reference = "grf.sto"
//! [guess]
//! file = "previous/solution.sto"      # optional: any mesh (interpolated); default: the
//!                                     # tracking reference (track) or the bounds (predict)
//! [solver.ipopt]
//! tol = 1e-4
//! [output]
//! plots = false                       # skip the figures (default true), e.g. in sweeps
//! ```

use super::SolverSpec;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A walking problem file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkingFile {
    /// Short name (run directory).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[study]`.
    pub study: WalkingStudy,
    /// `[model]`.
    pub model: ModelFileSpec,
    /// `[walking]`.
    pub walking: WalkingSpec,
    /// `[problem]`.
    pub problem: WalkingProblem,
    /// `[[bounds]]`.
    #[serde(default)]
    pub bounds: Vec<CoordinateBounds>,
    /// `[[goal]]`.
    #[serde(default, rename = "goal")]
    pub goals: Vec<GoalSpec>,
    /// `[guess]`.
    #[serde(default)]
    pub guess: GuessSpec,
    /// `[solver]`.
    #[serde(default)]
    pub solver: SolverSpec,
    /// `[output]`.
    #[serde(default)]
    pub output: WalkingOutput,
}

/// `[output]` of a walking file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkingOutput {
    /// Draw the figures into `<run>/plots` (the command line reads this).
    pub plots: bool,
}

impl Default for WalkingOutput {
    fn default() -> Self {
        Self { plots: true }
    }
}

/// `[study]` of a walking file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkingStudy {
    /// Tracking or prediction.
    pub kind: WalkingKind,
}

/// What a walking study solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WalkingKind {
    /// Track measured coordinates (and GRF) over their time range.
    Track,
    /// Predict a step at a given average speed, free duration.
    Predict,
}

/// `[model]`: a file and optional edits ([`super::model_edit`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFileSpec {
    /// `.osim` or sinew `.toml` model, relative to the problem file.
    pub file: PathBuf,
    /// `[[model.edit]]`, applied in order after loading.
    #[serde(default, rename = "edit", skip_serializing_if = "Vec::is_empty")]
    pub edits: Vec<super::model_edit::ModelEditSpec>,
}

/// `[walking]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkingSpec {
    /// The coordinate that advances.
    #[serde(default = "default_forward")]
    pub forward: String,
    /// Right-foot contact spheres.
    pub right_foot: Vec<String>,
    /// Left-foot contact spheres.
    pub left_foot: Vec<String>,
}

fn default_forward() -> String {
    "pelvis_tx".into()
}

/// A number or `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TimeSpec {
    /// Fixed.
    Fixed(f64),
    /// Free within bounds.
    Range([f64; 2]),
}

/// `[problem]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkingProblem {
    /// Mesh intervals.
    pub intervals: usize,
    /// Scheme.
    #[serde(default = "default_hs")]
    pub transcription: crate::transcription::Scheme,
    /// Final time (s); tracking uses the reference's range when absent.
    #[serde(default)]
    pub final_time: Option<TimeSpec>,
    /// Average forward speed (m/s; prediction).
    #[serde(default)]
    pub speed: Option<f64>,
    /// Hermite–Simpson midpoint controls: `"free"` or `"interpolated"` (the mean of the
    /// interval's nodes, Moco's choice; accelerations and tendon-force derivatives stay free).
    #[serde(default)]
    pub midpoint_controls: crate::transcription::MidpointControls,
}

fn default_hs() -> crate::transcription::Scheme {
    crate::transcription::Scheme::HermiteSimpson
}

/// Unit of a bound.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Unit {
    /// Radians (or metres for translations).
    #[default]
    Rad,
    /// Degrees (rotational coordinates only).
    Deg,
    /// Metres (translational coordinates).
    M,
}

/// `[[bounds]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinateBounds {
    /// Coordinate name.
    pub coordinate: String,
    /// `[lo, hi]` in `unit`.
    pub range: [f64; 2],
    /// Unit of `range`.
    #[serde(default)]
    pub unit: Unit,
}

/// `[[goal]]`, selected by `kind`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum GoalSpec {
    /// `w ∫ Σ |u|^p dt` (÷ forward displacement).
    Effort {
        /// Weight.
        weight: f64,
        /// 2 or 3.
        #[serde(default = "two")]
        exponent: u8,
        /// Divide by the forward displacement.
        #[serde(default)]
        divide_by_displacement: bool,
    },
    /// `w ∫ Σ_i q̈_i² dt` over every coordinate's acceleration (the implicit-dynamics
    /// acceleration controls; SI units, rad/s² and m/s²), the joint-acceleration term of
    /// Falisse et al. (2019, J R Soc Interface 16:20190402) that keeps predicted motions smooth.
    Acceleration {
        /// Weight.
        weight: f64,
    },
    /// The whole-body metabolic rate (Bhargava et al. 2004, smoothed; basal rate included),
    /// integrated, averaged over time or per distance.
    Metabolic {
        /// Weight.
        weight: f64,
        /// What the integral is divided by.
        #[serde(default)]
        per: MetabolicPer,
        /// Divide by the body mass.
        #[serde(default = "yes")]
        per_kg: bool,
        /// Bhargava's force-dependent shortening heat (OpenSim's
        /// `use_force_dependent_shortening_prop_constant`).
        #[serde(default)]
        force_dependent_shortening: bool,
        /// Fraction of slow-twitch fibres by muscle name (others 0.5).
        #[serde(default)]
        slow_twitch: std::collections::BTreeMap<String, f64>,
    },
    /// Coordinate values and speeds of a reference table.
    StateTracking {
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
        /// `.sto`/`.mot` file, relative to the problem file.
        reference: PathBuf,
        /// Low-pass cut-off (Hz).
        #[serde(default = "six")]
        lowpass_hz: f64,
    },
    /// Sagittal GRF per foot against `ground_force_<r|l>_vx|vy` columns, ÷ body weight.
    ContactTracking {
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
        /// GRF `.sto`/`.mot`, relative to the problem file.
        reference: PathBuf,
    },
}

/// What a metabolic goal's integral is divided by.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MetabolicPer {
    /// `∫ Ė dt / Δx`: per metre of forward displacement.
    #[default]
    Distance,
    /// `∫ Ė dt / (t_f − t_0)`: the average rate.
    Time,
    /// `∫ Ė dt`.
    Total,
}

fn two() -> u8 {
    2
}
fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}
fn six() -> f64 {
    6.0
}

/// `[guess]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuessSpec {
    /// A solution table to start from (relative to the problem file).
    #[serde(default)]
    pub file: Option<PathBuf>,
}

impl WalkingFile {
    /// Check values that parse but make no sense together; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        super::model_edit::validate_edits(&self.model.edits)?;
        if self.problem.intervals < 2 {
            return Err("problem.intervals: at least 2".into());
        }
        for (k, b) in self.bounds.iter().enumerate() {
            if !(b.range[0] <= b.range[1]) {
                return Err(format!(
                    "bounds #{} ({}): range [{}, {}] has lower > upper",
                    k + 1,
                    b.coordinate,
                    b.range[0],
                    b.range[1]
                ));
            }
        }
        for (k, g) in self.goals.iter().enumerate() {
            let bad = |m: &str| Err(format!("goal #{}: {m}", k + 1));
            match g {
                GoalSpec::Effort {
                    weight, exponent, ..
                } => {
                    if *exponent != 2 && *exponent != 3 {
                        return bad("exponent must be 2 or 3");
                    }
                    if !(*weight >= 0.0) {
                        return bad("weight must be ≥ 0");
                    }
                }
                GoalSpec::Acceleration { weight } if !(*weight >= 0.0) => {
                    return bad("weight must be ≥ 0");
                }
                GoalSpec::Metabolic {
                    weight,
                    slow_twitch,
                    ..
                } => {
                    if !(*weight >= 0.0) {
                        return bad("weight must be ≥ 0");
                    }
                    if let Some((m, r)) =
                        slow_twitch.iter().find(|(_, r)| !(0.0..=1.0).contains(*r))
                    {
                        return bad(&format!("slow_twitch.{m} = {r}: a fraction in [0, 1]"));
                    }
                    let n = self
                        .goals
                        .iter()
                        .filter(|g| matches!(g, GoalSpec::Metabolic { .. }))
                        .count();
                    if n > 1 {
                        return bad("one metabolic goal per problem");
                    }
                }
                GoalSpec::StateTracking { .. } | GoalSpec::ContactTracking { .. }
                    if self.study.kind == WalkingKind::Predict =>
                {
                    return bad("tracking goals need study.kind = \"track\"");
                }
                _ => {}
            }
        }
        match self.study.kind {
            WalkingKind::Predict if self.problem.speed.is_none() => {
                Err("problem.speed: a prediction needs an average speed (m/s)".into())
            }
            WalkingKind::Predict if self.problem.final_time.is_none() => {
                Err("problem.final_time: a prediction needs a final time or [lo, hi]".into())
            }
            WalkingKind::Track
                if !self
                    .goals
                    .iter()
                    .any(|g| matches!(g, GoalSpec::StateTracking { .. })) =>
            {
                Err("goal: a tracking study needs a kind = \"state-tracking\" goal".into())
            }
            _ => Ok(()),
        }
    }
}
