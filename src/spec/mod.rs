//! Problem files (TOML): what to solve, on which model, with which solver settings.
//!
//! Every table rejects unknown keys; errors carry the file, line and column. The format
//! currently covers single-phase ODE optimal-control problems on built-in models, solved by
//! collocation (Ipopt) or iLQR/DDP from the same file:
//!
//! ```toml
//! name = "pendulum-swingup"
//! [study]
//! kind = "collocation"     # or "ilqr"
//! [model]
//! type = "pendulum"        # or "acrobot", "arm2", "arm2-6muscle" (models.rs); parameters follow
//! mass = 1.0
//! [cost]                   # ½ (x−goal)ᵀQ(x−goal) + ½ uᵀRu, terminal ½ (x−goal)ᵀQ_f(x−goal)
//! goal = [3.141592653589793, 0.0]      # default zeros
//! state_weights = [0.01, 0.01]         # default zeros
//! control_weights = [0.01]
//! terminal_weights = [1000.0, 100.0]
//! # terminal = "reach"     # two-link arms: ½ w_p ‖p(q) − target‖² + ½ w_v ‖q̇‖² instead,
//! # target = [0.25, 0.40]  # hand target (m), with
//! # reach_weights = [1e4, 10.0]   # [w_p, w_v]
//! [problem]
//! intervals = 100
//! duration = 1.0
//! initial_state = [0.0, 0.0]
//! control_bounds = [[-5.0, 5.0]]
//! [solver.ipopt]            # maps onto IpoptSettings ([solver.ilqr] onto IlqrSettings)
//! tol = 1e-8
//! ```

pub mod analysis;
pub mod cmc;
mod cost;
pub(crate) mod diagnostics;
pub mod model_edit;
mod models;
pub mod overrides;
pub mod walking;

pub use cost::{CostSpec, TerminalKind};
pub use models::{AcrobotParams, Arm2Params, MuscleArmParams};
pub use overrides::{load_with, parse_with, Override};

use crate::dynamics::{Dynamics, Pendulum};
use diagnostics::line_col;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A problem file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// TOML syntax, unknown key or wrong type (the message has line and column).
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// Values that parse but make no sense together.
    #[error("{path}: {message}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
    /// A `--set key=value` override that cannot be applied or makes the document invalid.
    #[error("--set {set}: {message}")]
    Override {
        /// The override as given (`problem.intervals=50`).
        set: String,
        /// What is wrong.
        message: String,
    },
}

/// A whole problem file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Short name, used for the run directory.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// How to solve.
    #[serde(default)]
    pub study: StudySpec,
    /// The model.
    pub model: ModelSpec,
    /// Quadratic cost.
    pub cost: CostSpec,
    /// Mesh, initial state, bounds.
    pub problem: OdeProblemSpec,
    /// Solver settings.
    #[serde(default)]
    pub solver: SolverSpec,
}

/// Built-in models, selected by `type`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum ModelSpec {
    /// Point-mass pendulum (PROBLEMS.md §1; `nx = 2`, `nu = 1`).
    Pendulum(Pendulum),
    /// Acrobot, elbow torque only (§2; `nx = 4`, `nu = 1`).
    Acrobot(AcrobotParams),
    /// Torque-driven horizontal planar arm (§3a; `nx = 4`, `nu = 2`).
    Arm2(Arm2Params),
    /// The same arm driven by six muscles (§3b; `nx = 10`, `nu = 6`).
    #[serde(rename = "arm2-6muscle")]
    Arm2Muscle(MuscleArmParams),
}

impl ModelSpec {
    /// Check the model parameters; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            ModelSpec::Pendulum(_) => Ok(()),
            ModelSpec::Acrobot(m) => m.validate(),
            ModelSpec::Arm2(m) => m.validate(),
            ModelSpec::Arm2Muscle(m) => m.validate(),
        }
    }

    /// `(nx, nu)`.
    pub fn dims(&self) -> (usize, usize) {
        match self {
            ModelSpec::Pendulum(m) => (m.nx(), m.nu()),
            ModelSpec::Acrobot(m) => (4, m.dynamics().nu()),
            ModelSpec::Arm2(m) => (4, m.dynamics().nu()),
            ModelSpec::Arm2Muscle(m) => (m.dynamics().nx(), 6),
        }
    }

    /// Link lengths of a two-link model (for the hand position of `cost.terminal = "reach"`).
    pub fn link_lengths(&self) -> Option<[f64; 2]> {
        match self {
            ModelSpec::Pendulum(_) => None,
            ModelSpec::Acrobot(m) => m.dynamics().l.into(),
            ModelSpec::Arm2(m) => m.dynamics().l.into(),
            ModelSpec::Arm2Muscle(m) => m.dynamics().arm.l.into(),
        }
    }
}

/// `[study]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Solution method.
    #[serde(default)]
    pub kind: StudyKind,
}

/// Solution method of a study.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyKind {
    /// Trapezoidal direct collocation solved by Ipopt (continuous-time cost).
    #[default]
    Collocation,
    /// iLQR/DDP on the semi-implicit-Euler discretisation (discrete-time cost Σ dt·l + l_N).
    Ilqr,
}

/// Mesh/horizon, initial state and control bounds of an ODE problem.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdeProblemSpec {
    /// Mesh intervals.
    pub intervals: usize,
    /// Duration (s).
    pub duration: f64,
    /// Fixed initial state.
    pub initial_state: Vec<f64>,
    /// `[lower, upper]` per control.
    pub control_bounds: Vec<[f64; 2]>,
    /// Collocation scheme (`"trapezoidal"` or `"hermite-simpson"`; collocation studies only).
    #[serde(default = "default_scheme")]
    pub transcription: crate::transcription::Scheme,
}

fn default_scheme() -> crate::transcription::Scheme {
    crate::transcription::Scheme::Trapezoidal
}

/// `[solver]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `[solver.ipopt]`.
    #[cfg(feature = "ipopt")]
    #[serde(default)]
    pub ipopt: crate::backends::ipopt::IpoptSettings,
    /// `[solver.ilqr]`.
    #[serde(default)]
    pub ilqr: crate::backends::ilqr::IlqrSettings,
}

/// Read, parse and validate a problem file.
pub fn load(path: &Path) -> Result<ProblemFile, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
        path: path.into(),
        source,
    })?;
    parse(&text, path)
}

/// Parse and validate problem text (`path` is used in messages only).
pub fn parse(text: &str, path: &Path) -> Result<ProblemFile, SpecError> {
    let p: ProblemFile = parse_as(text, path)?;
    p.validate().map_err(|message| SpecError::Invalid {
        path: path.into(),
        message,
    })?;
    Ok(p)
}

/// The `[study] kind` of problem text, if it has one (to choose the file type).
pub fn study_kind(text: &str) -> Option<String> {
    let v: toml::Table = toml::from_str(text).ok()?;
    v.get("study")?.get("kind")?.as_str().map(str::to_string)
}

/// Parse and validate a walking problem file's text ([`walking`]).
pub fn parse_walking(text: &str, path: &Path) -> Result<walking::WalkingFile, SpecError> {
    let w: walking::WalkingFile = parse_as(text, path)?;
    w.validate().map_err(|message| SpecError::Invalid {
        path: path.into(),
        message,
    })?;
    Ok(w)
}

/// Read a walking problem file, apply `--set` overrides, parse and validate it; also returns
/// the resolved document (see [`overrides::parse_with`]).
pub fn load_walking_with(
    path: &Path,
    set: &[overrides::Override],
) -> Result<(walking::WalkingFile, String), SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
        path: path.into(),
        source,
    })?;
    overrides::parse_with_by(&text, path, set, parse_walking)
}

/// Parse and validate an analysis file's text (inverse dynamics, static optimisation;
/// [`analysis`]).
pub fn parse_analysis(text: &str, path: &Path) -> Result<analysis::AnalysisFile, SpecError> {
    let a: analysis::AnalysisFile = parse_as(text, path)?;
    a.validate().map_err(|message| SpecError::Invalid {
        path: path.into(),
        message,
    })?;
    Ok(a)
}

/// Read an analysis file, apply `--set` overrides, parse and validate it; also returns the
/// resolved document.
pub fn load_analysis_with(
    path: &Path,
    set: &[overrides::Override],
) -> Result<(analysis::AnalysisFile, String), SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
        path: path.into(),
        source,
    })?;
    overrides::parse_with_by(&text, path, set, parse_analysis)
}

/// Deserialize `text` as `T`, mapping errors to `file:line:col` messages.
fn parse_as<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, SpecError> {
    toml::from_str(text).map_err(|e| {
        if let Some((line, col, message)) = model_edit::locate_error(text) {
            return SpecError::Parse {
                path: path.into(),
                line,
                col,
                message,
            };
        }
        let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        let mut message = explain(e.message(), text, line);
        if message.starts_with("unknown key") {
            // already names the table and the key
        } else if let Some(key) = key_at(text, line) {
            if !message.contains(key.rsplit('.').next().unwrap_or(&key)) {
                message = format!("{key}: {message}");
            }
        }
        SpecError::Parse {
            path: path.into(),
            line,
            col,
            message,
        }
    })
}

/// Rewrite serde's "unknown field `x`, expected one of `a`, `b`" as "unknown key 'x' in
/// [table] (did you mean 'a'?)"; other messages pass through.
fn explain(message: &str, text: &str, line: usize) -> String {
    if !message.starts_with("unknown field `") {
        return message.to_string();
    }
    let header = |l: &str| {
        l.trim()
            .strip_prefix('[')
            .map(|h| {
                h.trim_end_matches(']')
                    .trim_end_matches(']')
                    .trim_start_matches('[')
            })
            .map(str::to_string)
    };
    let key = message["unknown field `".len()..]
        .split('`')
        .next()
        .unwrap_or("");
    let table = match text.lines().nth(line.saturating_sub(1)).and_then(header) {
        // The unknown key is this header's table (`[output]`, `[solver.ipoptt]`): it lives
        // in the header's parent.
        Some(h) if h.rsplit('.').next() == Some(key) => {
            h.rsplit_once('.').map(|(parent, _)| parent.to_string())
        }
        _ => text.lines().take(line).filter_map(header).last(),
    }
    .map_or("the top level".to_string(), |h| format!("[{h}]"));
    diagnostics::unknown_key(message, &table).unwrap_or_else(|| message.to_string())
}

/// Dotted key (`table.key`) whose value spans 1-based `line`: the nearest `key =` at or
/// above it, prefixed by the nearest `[table]` header above that.
fn key_at(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().take(line).collect();
    let (at, key) = lines.iter().enumerate().rev().find_map(|(i, l)| {
        let (k, _) = l.split_once('=')?;
        let k = k.trim();
        let plain = !k.is_empty() && k.chars().all(|c| c.is_alphanumeric() || "_-.".contains(c));
        plain.then(|| (i, k.to_string()))
    })?;
    let table = lines[..at].iter().rev().find_map(|l| {
        let l = l.trim();
        (l.starts_with('[') && !l.starts_with("[[")).then(|| l.trim_matches(['[', ']']).trim())
    });
    Some(table.map_or(key.clone(), |t| format!("{t}.{key}")))
}

impl ProblemFile {
    /// Check values; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        let p = &self.problem;
        if p.intervals == 0 {
            return Err("problem.intervals must be ≥ 1".into());
        }
        if !(p.duration.is_finite() && p.duration > 0.0) {
            return Err(format!(
                "problem.duration must be a positive number of seconds, got {}",
                p.duration
            ));
        }
        self.model.validate()?;
        let (nx, nu) = self.model.dims();
        self.validate_cost(nx, nu)?;
        if p.initial_state.len() != nx || p.initial_state.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "problem.initial_state needs {nx} finite values, got {:?}",
                p.initial_state
            ));
        }
        if p.control_bounds.len() != nu {
            return Err(format!(
                "problem.control_bounds needs {nu} [lower, upper] pairs"
            ));
        }
        for (i, [lo, hi]) in p.control_bounds.iter().enumerate() {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(format!(
                    "problem.control_bounds[{i}]: lower {lo} > upper {hi}"
                ));
            }
        }
        #[cfg(feature = "ipopt")]
        self.solver
            .ipopt
            .validate()
            .map_err(|e| format!("solver.ipopt: {e}"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "name = 'p'\n[model]\ntype = 'pendulum'\nmass = 1.0\nlength = 0.5\ngravity = 9.81\n[cost]\n\
        goal = [3.14, 0.0]\nstate_weights = [0.01, 0.01]\ncontrol_weights = [0.01]\nterminal_weights = [1000.0, 100.0]\n\
        [problem]\nintervals = 10\nduration = 1.0\ninitial_state = [0.0, 0.0]\ncontrol_bounds = [[-5.0, 5.0]]\n";

    #[test]
    fn good_file_parses() {
        let p = parse(GOOD, Path::new("p.toml")).unwrap();
        assert_eq!(p.problem.intervals, 10);
    }

    #[test]
    fn unknown_key_names_file_line_and_key() {
        let bad = GOOD.replace("duration = 1.0", "duratoin = 1.0");
        let e = parse(&bad, Path::new("p.toml")).unwrap_err().to_string();
        assert!(e.starts_with("p.toml:14:"), "{e}");
        assert!(
            e.ends_with("unknown key 'duratoin' in [problem] (did you mean 'duration'?)"),
            "{e}"
        );
        let far = GOOD.replace("mass = 1.0", "colour = 1.0");
        let e = parse(&far, Path::new("p.toml")).unwrap_err().to_string();
        assert!(
            e.contains("unknown key 'colour' in [model]") && e.contains("expected one of"),
            "{e}"
        );
        // An unknown table is a key of the table above its header.
        let e = parse(
            &format!("{GOOD}[outptu]\nplots = false\n"),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("p.toml:17:") && e.contains("unknown key 'outptu' in the top level"),
            "{e}"
        );
        let e = parse(
            &format!("{GOOD}[solver.ipoptt]\ntol = 1e-6\n"),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown key 'ipoptt' in [solver]"), "{e}");
    }

    #[test]
    fn fixed_length_errors_name_the_key() {
        let bad = "name = 'a'\n[model]\ntype = 'arm2'\nmasses = [1.0]\n[cost]\ncontrol_weights = [1.0, 1.0]\n\
            terminal = 'reach'\ntarget = [0.2, 0.3]\nreach_weights = [1.0, 1.0]\n[problem]\nintervals = 5\n\
            duration = 1.0\ninitial_state = [0.0, 0.0, 0.0, 0.0]\ncontrol_bounds = [[-1.0, 1.0], [-1.0, 1.0]]\n";
        let e = parse(bad, Path::new("a.toml")).unwrap_err().to_string();
        assert!(e.contains("model.masses needs 2"), "{e}");
        let bad2 = bad.replace("reach_weights = [1.0, 1.0]", "reach_weights = [1.0]");
        let e = parse(&bad2, Path::new("a.toml")).unwrap_err().to_string();
        assert!(
            e.starts_with("a.toml:9:") && e.contains("cost.reach_weights"),
            "{e}"
        );
        parse(&bad.replace("[1.0]", "[1.0, 2.0]"), Path::new("a.toml")).unwrap();
    }

    #[test]
    fn inconsistent_bounds_are_rejected() {
        let bad = GOOD.replace("[[-5.0, 5.0]]", "[[5.0, -5.0]]");
        let e = parse(&bad, Path::new("p.toml")).unwrap_err().to_string();
        assert!(e.contains("control_bounds[0]"), "{e}");
    }
}
