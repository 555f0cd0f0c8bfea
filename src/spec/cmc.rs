//! Problem files of Computed Muscle Control studies (`[study] kind = "cmc"`): an OpenSim
//! CMCTool setup plus optional overrides of its main settings ([`crate::tools::cmc`]).
//!
//! ```toml
//! name = "walk-cmc"
//! [study]
//! kind = "cmc"
//! [cmc]
//! setup = "CMC/walk_Setup_CMC.xml"     # OpenSim CMCTool setup, relative to this file
//! # Optional overrides (default: the setup's value, or sinew's CmcSettings default):
//! initial_time = 0.6                   # s (the run records from initial_time + settle)
//! final_time = 0.9                     # s
//! time_window = 0.005                  # s, OpenSim cmc_time_window
//! kp = 100                             # position gain of every task (1/s²)
//! kv = 20                              # velocity gain of every task (1/s)
//! integrator_tolerance = 1e-5          # relative and absolute error tolerance
//! settle = 0.03                        # s, initial settling (OpenSim: 0.03)
//! initial_activation = 0.05
//! penalty_weight = 1e4                 # free torques when the accelerations are infeasible
//! force_target = "end"                 # or "mean"
//! dynamics_at = "interval-end"         # or "interval-start"
//! reserve_controls = "linear"          # or "constant"
//! muscle_weights = "active-force"      # or "max-isometric-force"
//! reference_controls = "ResultsCMC/walk_subject_controls.sto"  # overlaid on the plots
//! ```

use super::diagnostics::{line_col, unknown_key};
use super::SpecError;
use crate::tools::cmc::predictor::ForceTarget;
use crate::tools::cmc::{DynamicsAt, MuscleWeights, ReserveControls};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A CMC problem file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmcFile {
    /// Short name (run directory, output file prefix).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[study]`.
    pub study: CmcStudy,
    /// `[cmc]`.
    pub cmc: CmcSpec,
}

/// `[study]` of a CMC file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmcStudy {
    /// Always [`CmcKind::Cmc`].
    pub kind: CmcKind,
}

/// The study kind of a CMC file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CmcKind {
    /// Computed Muscle Control.
    Cmc,
}

/// `[cmc]`: the setup and the overrides (each `None` keeps the setup's or the default).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmcSpec {
    /// OpenSim CMCTool setup (XML), relative to the problem file.
    pub setup: PathBuf,
    /// Start of the run (s), before settling.
    pub initial_time: Option<f64>,
    /// End of the run (s).
    pub final_time: Option<f64>,
    /// Control interval Δt (s), OpenSim `cmc_time_window`.
    pub time_window: Option<f64>,
    /// Position gain of every tracking task (1/s²).
    pub kp: Option<f64>,
    /// Velocity gain of every tracking task (1/s).
    pub kv: Option<f64>,
    /// Relative and absolute tolerance of the forward integration.
    pub integrator_tolerance: Option<f64>,
    /// Settling time at the start (s).
    pub settle: Option<f64>,
    /// Activation before settling.
    pub initial_activation: Option<f64>,
    /// Weight of the free torques of the penalty form.
    pub penalty_weight: Option<f64>,
    /// End-of-interval or mean force.
    pub force_target: Option<ForceTarget>,
    /// Where the optimisation evaluates the dynamics.
    pub dynamics_at: Option<DynamicsAt>,
    /// Reserve controls inside an interval.
    pub reserve_controls: Option<ReserveControls>,
    /// Muscle weights of the cost.
    pub muscle_weights: Option<MuscleWeights>,
    /// Reference controls (`.sto`, OpenSim CMC naming) overlaid on the excitation plot and
    /// correlated per muscle in the summary; relative to the problem file.
    pub reference_controls: Option<PathBuf>,
}

impl CmcFile {
    /// Check values; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.cmc;
        if c.setup.as_os_str().is_empty() {
            return Err("cmc.setup must name the CMCTool setup file".into());
        }
        let positive = [
            ("time_window", c.time_window),
            ("integrator_tolerance", c.integrator_tolerance),
            ("penalty_weight", c.penalty_weight),
        ];
        for (k, v) in positive {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(format!("cmc.{k} must be a positive number, got {v}"));
            }
        }
        let non_negative = [("kp", c.kp), ("kv", c.kv), ("settle", c.settle)];
        for (k, v) in non_negative {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("cmc.{k} must be ≥ 0, got {v}"));
            }
        }
        if let Some(a) = c.initial_activation.filter(|a| !(0.0..=1.0).contains(a)) {
            return Err(format!("cmc.initial_activation must be in [0, 1], got {a}"));
        }
        for (k, v) in [
            ("initial_time", c.initial_time),
            ("final_time", c.final_time),
        ] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return Err(format!("cmc.{k} must be a finite time, got {v}"));
            }
        }
        if let (Some(t0), Some(t1)) = (c.initial_time, c.final_time) {
            if t1 <= t0 {
                return Err(format!(
                    "cmc.final_time {t1} must exceed cmc.initial_time {t0}"
                ));
            }
        }
        Ok(())
    }

    /// `[cmc]` with its paths resolved against the folder of the problem file `file`.
    pub fn resolved(&self, file: &Path) -> CmcSpec {
        let dir = file.parent().unwrap_or(Path::new("."));
        CmcSpec {
            setup: dir.join(&self.cmc.setup),
            reference_controls: self.cmc.reference_controls.as_ref().map(|p| dir.join(p)),
            ..self.cmc.clone()
        }
    }
}

/// Parse and validate CMC problem text (`path` is used in messages only). Errors carry
/// `file:line:col`; unknown keys name their table and the closest known key.
pub fn parse(text: &str, path: &Path) -> Result<CmcFile, SpecError> {
    let f: CmcFile = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        let table = text
            .lines()
            .take(line)
            .filter_map(|l| l.trim().strip_prefix('[').map(|h| h.trim_end_matches(']')))
            .last()
            .map_or("the top level".to_string(), |h| format!("[{h}]"));
        let message = unknown_key(e.message(), &table).unwrap_or_else(|| e.message().into());
        SpecError::Parse {
            path: path.into(),
            line,
            col,
            message,
        }
    })?;
    f.validate().map_err(|message| SpecError::Invalid {
        path: path.into(),
        message,
    })?;
    Ok(f)
}

/// Read a CMC problem file, apply `--set` overrides, parse and validate it; also returns
/// the resolved document (see [`super::overrides::parse_with`]).
pub fn load_with(
    path: &Path,
    set: &[super::overrides::Override],
) -> Result<(CmcFile, String), SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
        path: path.into(),
        source,
    })?;
    super::overrides::parse_with_by(&text, path, set, parse)
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "name = \"x\"\n[study]\nkind = \"cmc\"\n[cmc]\nsetup = \"s.xml\"\nkp = 50\n";

    #[test]
    fn parses_and_defaults_the_overrides() {
        let f = parse(OK, Path::new("a.toml")).unwrap();
        assert_eq!(f.cmc.kp, Some(50.0));
        assert_eq!(f.cmc.kv, None);
        assert_eq!(
            f.resolved(Path::new("dir/a.toml")).setup,
            PathBuf::from("dir/s.xml")
        );
    }

    #[test]
    fn unknown_keys_and_bad_values_are_located_and_named() {
        let bad = OK.replace("kp = 50", "kpp = 50");
        let e = parse(&bad, Path::new("a.toml")).unwrap_err().to_string();
        assert!(
            e.starts_with("a.toml:6:1: unknown key 'kpp' in [cmc] (did you mean 'kp'?)"),
            "{e}"
        );
        let bad = OK.replace("kp = 50", "time_window = -1");
        let e = parse(&bad, Path::new("a.toml")).unwrap_err().to_string();
        assert!(
            e.contains("cmc.time_window must be a positive number"),
            "{e}"
        );
        let bad = OK.replace("kp = 50", "initial_time = 1\nfinal_time = 0.5");
        let e = parse(&bad, Path::new("a.toml")).unwrap_err().to_string();
        assert!(e.contains("cmc.final_time 0.5 must exceed"), "{e}");
        let bad = OK.replace("kp = 50", "dynamics_at = \"middle\"");
        let e = parse(&bad, Path::new("a.toml")).unwrap_err().to_string();
        assert!(e.starts_with("a.toml:6:"), "{e}");
    }
}
