//! Workflows: a parsed problem file in, solved results in a run directory out.
//!
//! A run directory holds `problem.toml` (the exact input), `solution.csv` and `solution.sto`
//! (states and controls over time), `summary.json` (status, objective, constraint violation
//! with the worst rows by name, iterations, timing split, versions), `iterations.csv` (one row
//! per solver iteration, see [`crate::observe::History`]) and, for Ipopt, `solver.log`
//! (Ipopt's own log). A failed or stopped solve still writes all of them from its best
//! iterate; `iterations.csv` is written even when the solve ends in an error.

pub mod analysis;
pub mod cmc;
#[cfg(feature = "ipopt")]
mod collocation;
mod ilqr;
pub mod inverse_dynamics;
pub mod model_report;
pub mod static_opt;
pub mod walking;
pub mod walking_guess;
#[cfg(feature = "ipopt")]
pub mod walking_study;

use crate::dynamics::cost::{QuadraticCost, ReachCost, Residual};
use crate::dynamics::{Dynamics, OdeOcp};
use crate::observe::{History, Observe, StopFlag};
use crate::scalar::Real;
use crate::spec::{ModelSpec, ProblemFile, StudyKind, TerminalKind};
use crate::trajectory::{write_atomic, Trajectory};
use crate::Error;
use serde_json::Value;
use std::path::Path;

/// What a run produced, whatever the solver.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Whether the solver converged.
    pub converged: bool,
    /// Solver status as text.
    pub status: String,
    /// Extra detail.
    pub message: Option<String>,
    /// Objective (collocation: continuous-time cost; iLQR: discrete cost).
    pub objective: f64,
    /// Max constraint violation (collocation) or largest gap (iLQR).
    pub violation: f64,
    /// Iterations.
    pub iterations: usize,
    /// Whole solve (s).
    pub total_s: f64,
    /// Part spent evaluating functions and derivatives (s).
    pub evaluation_s: f64,
}

impl RunOutcome {
    /// The outcome of an NLP solve.
    pub fn from_nlp(s: &crate::nlp::NlpSolution) -> Self {
        Self {
            converged: s.converged(),
            status: s.status.to_string(),
            message: s.message.clone(),
            objective: s.objective,
            violation: s.constraint_violation,
            iterations: s.iterations,
            total_s: s.timing.total,
            evaluation_s: s.timing.evaluation,
        }
    }
}

/// Solve `problem` as its `[study]` says and write everything into `out_dir` (created if
/// missing). `source_text` is copied verbatim as `problem.toml` (pass the resolved document of
/// [`crate::spec::load_with`] so the run can be repeated from that file alone).
pub fn run(
    problem: &ProblemFile,
    source_text: &str,
    out_dir: &Path,
    observer: &mut dyn Observe,
    stop: StopFlag,
) -> Result<RunOutcome, Error> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    write_file(&out_dir.join("problem.toml"), source_text.as_bytes())?;
    let mut history = History::new(observer);
    let result = solve_and_write(problem, out_dir, &mut history, stop);
    let written = write_file(&out_dir.join("iterations.csv"), history.to_csv().as_bytes());
    let outcome = result?;
    written?;
    Ok(outcome)
}

fn solve_and_write(
    problem: &ProblemFile,
    out_dir: &Path,
    observer: &mut dyn Observe,
    stop: StopFlag,
) -> Result<RunOutcome, Error> {
    // iLQR needs NZ = nx + nu and NX = nx at compile time: one instance per model type.
    let (outcome, traj, summary) = match &problem.model {
        ModelSpec::Pendulum(m) => solve_as::<_, 3, 2>(problem, m.clone(), out_dir, observer, stop)?,
        ModelSpec::Acrobot(m) => {
            solve_as::<_, 5, 4>(problem, m.dynamics(), out_dir, observer, stop)?
        }
        ModelSpec::Arm2(m) => solve_as::<_, 6, 4>(problem, m.dynamics(), out_dir, observer, stop)?,
        ModelSpec::Arm2Muscle(m) => {
            solve_as::<_, 16, 10>(problem, m.dynamics(), out_dir, observer, stop)?
        }
    };
    write_file(&out_dir.join("solution.csv"), traj.to_csv().as_bytes())?;
    write_file(
        &out_dir.join("solution.sto"),
        traj.to_sto(&problem.name).as_bytes(),
    )?;
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    write_file(&out_dir.join("summary.json"), text.as_bytes())?;
    Ok(outcome)
}

/// Solve by the study kind of `problem`, the model being `dynamics` with `NZ = nx + nu`
/// and `NX = nx`.
fn solve_as<D: Dynamics + Clone + 'static, const NZ: usize, const NX: usize>(
    problem: &ProblemFile,
    dynamics: D,
    out_dir: &Path,
    observer: &mut dyn Observe,
    stop: StopFlag,
) -> Result<(RunOutcome, Trajectory, Value), Error> {
    let ocp = spec_ocp(dynamics, problem);
    #[cfg(not(feature = "ipopt"))]
    let _ = (stop, out_dir); // only the Ipopt path can be interrupted between iterations
    match problem.study.kind {
        #[cfg(feature = "ipopt")]
        StudyKind::Collocation => collocation::solve(problem, ocp, out_dir, observer, stop),
        #[cfg(not(feature = "ipopt"))]
        StudyKind::Collocation => Err(crate::spec::SpecError::Invalid {
            path: "problem".into(),
            message: "study.kind = 'collocation' needs the Ipopt backend (cargo feature `ipopt`)"
                .into(),
        }
        .into()),
        StudyKind::Ilqr => ilqr::solve::<D, NZ, NX>(problem, ocp, observer),
    }
}

/// Terminal cost selected by `cost.terminal`.
#[derive(Clone, Debug, PartialEq)]
pub enum TerminalCost {
    /// `½ (x−goal)ᵀ Q_f (x−goal)`.
    Quadratic(QuadraticCost),
    /// Hand reach of a two-link model.
    Reach(ReachCost),
}

impl Residual for TerminalCost {
    fn nr(&self) -> usize {
        match self {
            TerminalCost::Quadratic(c) => c.nr(),
            TerminalCost::Reach(c) => c.nr(),
        }
    }
    fn weights(&self) -> &[f64] {
        match self {
            TerminalCost::Quadratic(c) => c.weights(),
            TerminalCost::Reach(c) => c.weights(),
        }
    }
    fn residual<T: Real>(&self, x: &[T], u: &[T], r: &mut [T]) {
        match self {
            TerminalCost::Quadratic(c) => c.residual(x, u, r),
            TerminalCost::Reach(c) => c.residual(x, u, r),
        }
    }
}

/// The problem's dynamics with its `[cost]` table (validated by [`ProblemFile::validate`]).
pub fn spec_ocp<D: Dynamics>(
    dynamics: D,
    p: &ProblemFile,
) -> OdeOcp<D, QuadraticCost, TerminalCost> {
    let c = &p.cost;
    let nx = dynamics.nx();
    let goal = c.goal_or_zero(nx);
    let running = QuadraticCost::new(&goal, &c.state_weights_or_zero(nx), &c.control_weights);
    let terminal = match c.terminal {
        TerminalKind::Quadratic => {
            TerminalCost::Quadratic(QuadraticCost::new(&goal, &c.terminal_weights, &[]))
        }
        TerminalKind::Reach => {
            let [wp, wv] = c.reach_weights.unwrap_or_default();
            TerminalCost::Reach(ReachCost {
                lengths: p.model.link_lengths().unwrap_or_default(),
                target: c.target.unwrap_or_default(),
                w: [wp, wp, wv, wv],
            })
        }
    };
    OdeOcp {
        dynamics,
        running,
        terminal,
    }
}

/// A table with one row per node: states then controls.
fn node_table(name: &str, time: Vec<f64>, labels: Vec<String>, rows: Vec<Vec<f64>>) -> Trajectory {
    Trajectory {
        name: name.to_string(),
        in_degrees: false,
        time,
        labels,
        values: rows,
    }
}

pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, bytes).map_err(|e| Error::io(path, e))
}

pub(crate) fn versions() -> serde_json::Value {
    #[cfg(feature = "ipopt")]
    let (ipopt, blas) = (
        crate::backends::ipopt::ipopt_version(),
        crate::backends::ipopt::loaded_blas(),
    );
    #[cfg(not(feature = "ipopt"))]
    let (ipopt, blas) = ("none", None::<String>);
    serde_json::json!({ "sinew": env!("CARGO_PKG_VERSION"), "ipopt": ipopt, "blas": blas })
}
