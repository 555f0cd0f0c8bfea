//! Problem files of measured-motion analyses: `[study] kind = "inverse-dynamics"` (seed eq
//! 6.1) and `"static-optimization"` (seed eq 6.4), run by [`crate::tools::analysis`].
//! Paths are relative to the problem file.
//!
//! ```toml
//! name = "walk-so"
//! [study]
//! kind = "static-optimization"       # or "inverse-dynamics"
//! # setup = "ID/walk_Setup_ID.xml"   # OpenSim InverseDynamicsTool setup: supplies model,
//! #                                  # coordinates, external loads, time range and cutoff
//! #                                  # (any of them given below wins)
//! [model]
//! file = "subject01.osim"            # .osim or sinew .model.toml
//! [motion]
//! coordinates = "walk_q.sto"         # .mot/.sto; inDegrees=yes converts rotational columns
//! time_range = [0.6, 1.9]            # s; default: every row
//! lowpass_hz = 6                     # Butterworth low-pass of the coordinates; default none
//! grid_step = 0.001                  # keep only rows at multiples of this step (s), e.g. to
//!                                    # drop an integrator's extra rows from RRA/CMC output
//! [external_loads]
//! file = "walk_grf.xml"              # OpenSim ExternalLoads XML (names its GRF data file)
//! # data_file = "other_grf.mot"      # use this GRF table instead of the XML's <datafile>
//! [reserves]                         # static optimisation only
//! file = "Reserve_Actuators.xml"     # OpenSim ForceSet: Coordinate/Point/TorqueActuator
//! [[reserves.actuator]]              # and/or coordinate reserves listed here
//! coordinate = "lumbar_extension"
//! optimal_force = 100                # N·m (or N) per unit control
//! # name = "lumbar_reserve"          # default <coordinate>_reserve
//! # min_control = -inf               # bounds on the control (default unbounded)
//! # weight = 1                       # cost weight of |c|^p
//! [static_optimization]
//! exponents = [2, 3]                 # or exponent = 2 (any p ≥ 1); several → comparison report
//! force = "physiology"               # rigid-tendon f_L f_V F0 cos α + passive; "max-isometric": F = a F0
//! passive_force = true               # false: OpenSim 4.6 SO's convention (a·Fᵃ only)
//! activation_bounds = "model"        # the muscles' excitation bounds, or [lo, hi]
//! threads = 0                        # frames split over threads; 0 = every core
//! kkt_tolerance = 1e-9               # scaled KKT residual each frame must reach
//! warm_start = true                  # Newton from the previous frame first, Clarabel if it misses
//! [[static_optimization.muscle]]     # per-muscle weight/bounds (optional)
//! name = "soleus_r"
//! weight = 1
//! [static_optimization.clarabel]     # onto ClarabelSettings (tolerances, max_iter, …);
//! max_iter = 100                     # default: tolerances 1e-4, no iterative refinement
//!                                    # (every frame is then Newton-polished to kkt_tolerance)
//! [output]
//! plots = true                       # PNG + SVG figures into <run>/plots
//! # prefix = "walk"                  # SO table names <prefix>_StaticOptimization_*.sto
//! # id_file = "inverse_dynamics.sto" # generalised forces (default: setup's or this)
//! ```

use super::walking::ModelFileSpec;
use crate::backends::clarabel::ClarabelSettings;
use crate::tools::static_opt::forces::ForceModel;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A measured-motion analysis file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisFile {
    /// Short name (run directory, output prefix).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[study]`.
    pub study: AnalysisStudy,
    /// `[model]` (optional with `study.setup`).
    #[serde(default)]
    pub model: Option<ModelFileSpec>,
    /// `[motion]`.
    #[serde(default)]
    pub motion: MotionSpec,
    /// `[external_loads]`.
    #[serde(default)]
    pub external_loads: Option<LoadsSpec>,
    /// `[reserves]` (static optimisation).
    #[serde(default)]
    pub reserves: ReservesSpec,
    /// `[static_optimization]`.
    #[serde(default)]
    pub static_optimization: Option<SoSpec>,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSpec,
}

/// `[study]` of an analysis file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisStudy {
    /// What to compute.
    pub kind: AnalysisKind,
    /// OpenSim InverseDynamicsTool setup XML supplying the inputs not given in this file.
    #[serde(default)]
    pub setup: Option<PathBuf>,
}

/// Study kinds of an analysis file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnalysisKind {
    /// Generalised forces from measured motion and loads.
    InverseDynamics,
    /// Inverse dynamics, then muscle sharing frame by frame.
    StaticOptimization,
}

impl AnalysisKind {
    /// The TOML spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            AnalysisKind::InverseDynamics => "inverse-dynamics",
            AnalysisKind::StaticOptimization => "static-optimization",
        }
    }
}

/// `[motion]`: the measured coordinates.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Coordinates `.mot`/`.sto` (optional with `study.setup`).
    pub coordinates: Option<PathBuf>,
    /// `[t0, t1]` (s).
    pub time_range: Option<[f64; 2]>,
    /// Low-pass cutoff (Hz); a negative value means none (OpenSim's convention).
    pub lowpass_hz: Option<f64>,
    /// Keep only rows whose time is a multiple of this step (s).
    pub grid_step: Option<f64>,
}

/// `[external_loads]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadsSpec {
    /// ExternalLoads XML.
    pub file: PathBuf,
    /// GRF data table replacing the XML's `<datafile>`.
    #[serde(default)]
    pub data_file: Option<PathBuf>,
}

/// `[reserves]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReservesSpec {
    /// OpenSim actuators (ForceSet) XML.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// `[[reserves.actuator]]`: coordinate reserves.
    #[serde(default, rename = "actuator")]
    pub actuators: Vec<ReserveSpec>,
}

/// One `[[reserves.actuator]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReserveSpec {
    /// Coordinate it acts on.
    pub coordinate: String,
    /// Optimal force F° (N·m or N per unit control).
    pub optimal_force: f64,
    /// Name (default `<coordinate>_reserve`).
    #[serde(default)]
    pub name: Option<String>,
    /// Lower control bound.
    #[serde(default = "neg_inf")]
    pub min_control: f64,
    /// Upper control bound.
    #[serde(default = "pos_inf")]
    pub max_control: f64,
    /// Cost weight.
    #[serde(default = "one")]
    pub weight: f64,
}

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}
fn pos_inf() -> f64 {
    f64::INFINITY
}
fn one() -> f64 {
    1.0
}

/// Activation bounds of the muscles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ActivationBounds {
    /// `"model"`: each muscle's excitation bounds (OpenSim: its control bounds).
    Named(BoundsSource),
    /// `[lo, hi]` for every muscle.
    Range([f64; 2]),
}

/// Where bounds come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundsSource {
    /// The model's muscles.
    Model,
}

impl Default for ActivationBounds {
    fn default() -> Self {
        ActivationBounds::Named(BoundsSource::Model)
    }
}

/// `[static_optimization]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoSpec {
    /// One exponent p ≥ 1.
    pub exponent: Option<f64>,
    /// Several exponents (one run each, plus a comparison report).
    pub exponents: Option<Vec<f64>>,
    /// Muscle force form.
    pub force: ForceModel,
    /// Include the passive force Fᵖ in the moment balance.
    pub passive_force: bool,
    /// Activation bounds.
    pub activation_bounds: ActivationBounds,
    /// Worker threads over frames (0 = available parallelism).
    pub threads: usize,
    /// Scaled KKT residual each frame must reach.
    pub kkt_tolerance: f64,
    /// Solve each frame first by Newton from the previous frame's solution (Clarabel where
    /// that misses `kkt_tolerance`); false: Clarabel on every frame.
    pub warm_start: bool,
    /// `[[static_optimization.muscle]]`.
    #[serde(rename = "muscle")]
    pub muscles: Vec<MuscleSpec>,
    /// `[static_optimization.clarabel]` (default: tolerances 1e-4 without iterative
    /// refinement; the Newton polish then reaches `kkt_tolerance`).
    pub clarabel: Option<ClarabelSettings>,
}

impl Default for SoSpec {
    fn default() -> Self {
        Self {
            exponent: None,
            exponents: None,
            force: ForceModel::Physiology,
            passive_force: true,
            activation_bounds: ActivationBounds::default(),
            threads: 0,
            kkt_tolerance: 1e-9,
            warm_start: true,
            muscles: Vec::new(),
            clarabel: None,
        }
    }
}

impl SoSpec {
    /// The exponents to run (default `[2]`).
    pub fn exponent_list(&self) -> Vec<f64> {
        match (&self.exponents, self.exponent) {
            (Some(v), _) => v.clone(),
            (None, Some(p)) => vec![p],
            (None, None) => vec![2.0],
        }
    }
}

/// One `[[static_optimization.muscle]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Muscle name.
    pub name: String,
    /// Cost weight (default 1).
    #[serde(default)]
    pub weight: Option<f64>,
    /// Lower activation bound.
    #[serde(default)]
    pub min_activation: Option<f64>,
    /// Upper activation bound.
    #[serde(default)]
    pub max_activation: Option<f64>,
}

/// `[output]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputSpec {
    /// Write figures into `<run>/plots`.
    pub plots: bool,
    /// Prefix of the static-optimisation tables (default: `name`).
    pub prefix: Option<String>,
    /// File name of the generalised forces (default: the setup's, else `inverse_dynamics.sto`).
    pub id_file: Option<String>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            plots: true,
            prefix: None,
            id_file: None,
        }
    }
}

fn check_name(key: &str, s: &str) -> Result<(), String> {
    let ok = !s.is_empty() && !s.contains(['/', '\\']) && s != "." && s != "..";
    if ok {
        Ok(())
    } else {
        Err(format!("{key}: '{s}' is not a plain file name"))
    }
}

impl AnalysisFile {
    /// Check values that parse but make no sense together; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        let setup = self.study.setup.is_some();
        if self.model.is_none() && !setup {
            return Err("[model] file is needed (or study.setup)".into());
        }
        if self.motion.coordinates.is_none() && !setup {
            return Err("motion.coordinates is needed (or study.setup)".into());
        }
        if let Some([t0, t1]) = self.motion.time_range {
            if !(t0 <= t1) {
                return Err(format!("motion.time_range: [{t0}, {t1}] has start > end"));
            }
        }
        if let Some(fc) = self.motion.lowpass_hz {
            if fc.is_nan() || fc == 0.0 {
                return Err(format!(
                    "motion.lowpass_hz: {fc} (use > 0, or < 0 for none)"
                ));
            }
        }
        if let Some(h) = self.motion.grid_step {
            if !(h > 0.0 && h.is_finite()) {
                return Err(format!("motion.grid_step: {h} must be > 0"));
            }
        }
        if let Some(p) = &self.output.prefix {
            check_name("output.prefix", p)?;
        }
        if let Some(p) = &self.output.id_file {
            check_name("output.id_file", p)?;
        }
        match self.study.kind {
            AnalysisKind::InverseDynamics => {
                if self.static_optimization.is_some() {
                    return Err("[static_optimization] needs study.kind = \
                                \"static-optimization\""
                        .into());
                }
                if self.reserves.file.is_some() || !self.reserves.actuators.is_empty() {
                    return Err("[reserves] needs study.kind = \"static-optimization\"".into());
                }
                Ok(())
            }
            AnalysisKind::StaticOptimization => {
                self.validate_reserves()?;
                self.static_optimization
                    .clone()
                    .unwrap_or_default()
                    .validate()
            }
        }
    }

    fn validate_reserves(&self) -> Result<(), String> {
        for (k, r) in self.reserves.actuators.iter().enumerate() {
            let key = format!("reserves.actuator #{} ({})", k + 1, r.coordinate);
            if !(r.optimal_force > 0.0 && r.optimal_force.is_finite()) {
                return Err(format!("{key}: optimal_force must be finite and > 0"));
            }
            if !(r.min_control <= r.max_control) {
                return Err(format!("{key}: min_control > max_control"));
            }
            if !(r.weight > 0.0 && r.weight.is_finite()) {
                return Err(format!("{key}: weight must be finite and > 0"));
            }
        }
        Ok(())
    }

    /// Output prefix of the static-optimisation tables.
    pub fn prefix(&self) -> &str {
        self.output.prefix.as_deref().unwrap_or(&self.name)
    }
}

impl SoSpec {
    /// Check exponents, bounds, weights and solver settings.
    pub fn validate(&self) -> Result<(), String> {
        if self.exponent.is_some() && self.exponents.is_some() {
            return Err("static_optimization: give exponent or exponents, not both".into());
        }
        let list = self.exponent_list();
        if list.is_empty() {
            return Err("static_optimization.exponents: at least one exponent".into());
        }
        for (k, p) in list.iter().enumerate() {
            if !(*p >= 1.0 && p.is_finite()) {
                return Err(format!(
                    "static_optimization.exponent{}: {p} must be finite and ≥ 1",
                    if self.exponents.is_some() {
                        format!("s[{k}]")
                    } else {
                        String::new()
                    }
                ));
            }
            if list[..k].contains(p) {
                return Err(format!("static_optimization.exponents: {p} given twice"));
            }
        }
        if let ActivationBounds::Range([lo, hi]) = self.activation_bounds {
            if !(0.0 <= lo && lo <= hi && hi <= 1.0) {
                return Err(format!(
                    "static_optimization.activation_bounds: [{lo}, {hi}] must satisfy 0 ≤ lo ≤ hi ≤ 1"
                ));
            }
        }
        if !(self.kkt_tolerance > 0.0) {
            return Err("static_optimization.kkt_tolerance must be > 0".into());
        }
        for (k, m) in self.muscles.iter().enumerate() {
            let key = format!("static_optimization.muscle #{} ({})", k + 1, m.name);
            if m.weight.is_some_and(|w| !(w > 0.0 && w.is_finite())) {
                return Err(format!("{key}: weight must be finite and > 0"));
            }
            let (lo, hi) = (
                m.min_activation.unwrap_or(0.0),
                m.max_activation.unwrap_or(1.0),
            );
            if !(0.0 <= lo && lo <= hi && hi <= 1.0) {
                return Err(format!(
                    "{key}: activation bounds [{lo}, {hi}] out of order"
                ));
            }
        }
        if let Some(c) = &self.clarabel {
            c.validate()
                .map_err(|e| format!("static_optimization.clarabel: {e}"))?;
        }
        Ok(())
    }
}

#[cfg(test)]
#[path = "analysis_tests.rs"]
mod tests;
