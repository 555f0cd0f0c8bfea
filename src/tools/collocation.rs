//! `study.kind = "collocation"`: direct collocation ([`crate::transcription::Collocation`],
//! trapezoidal or Hermite–Simpson) solved by Ipopt.

use super::{node_table, versions, RunOutcome};
use crate::backends::ipopt::IpoptSolver;
use crate::dynamics::cost::Residual;
use crate::dynamics::{Dynamics, OdeOcp};
use crate::nlp::Nlp;
use crate::observe::{Observe, StopFlag};
use crate::ocp::{Bounds, Explicit, LeastSquares, Ocp, Phase};
use crate::spec::{ProblemFile, SpecError};
use crate::trajectory::Trajectory;
use crate::transcription::{Collocation, CollocationSettings, MeshSpec};
use crate::Error;
use serde_json::Value;
use std::path::Path;

/// The single-phase OCP of an ODE problem file: fixed `[0, T]`, fixed initial state,
/// control boxes, least-squares running and terminal costs.
pub fn ode_phase<D: Dynamics, C: Residual, CT: Residual>(
    problem: &ProblemFile,
    ocp: OdeOcp<D, C, CT>,
) -> Result<Phase<Explicit<D>, LeastSquares<C, CT>>, SpecError> {
    let p = &problem.problem;
    let terms = LeastSquares {
        running: ocp.running,
        terminal: ocp.terminal,
    };
    let mut phase = Phase::new(&problem.name, Explicit(ocp.dynamics), terms)
        .time(Bounds::fixed(0.0), Bounds::fixed(p.duration))
        .initial_state(&p.initial_state);
    if p.control_bounds.len() != phase.controls.len() {
        return Err(SpecError::Invalid {
            path: "problem.control_bounds".into(),
            message: format!(
                "needs {} [lower, upper] pairs, got {}",
                phase.controls.len(),
                p.control_bounds.len()
            ),
        });
    }
    for (v, b) in phase.controls.iter_mut().zip(&p.control_bounds) {
        v.bounds = Bounds::new(b[0], b[1]);
    }
    // Muscle activations live in [0, 1] (exact for the continuous dynamics with e ∈ [0, 1];
    // imposed at the collocation points as the CasADi reference does).
    let nq = phase.dynamics.0.nq();
    for v in phase.states.iter_mut().skip(2 * nq) {
        v.bounds = Bounds::new(0.0, 1.0);
    }
    Ok(phase)
}

pub(super) fn solve<D: Dynamics, C: Residual, CT: Residual>(
    problem: &ProblemFile,
    ocp: OdeOcp<D, C, CT>,
    out_dir: &Path,
    observer: &mut dyn Observe,
    stop: StopFlag,
) -> Result<(RunOutcome, Trajectory, Value), Error> {
    let p = &problem.problem;
    let settings = CollocationSettings {
        scheme: p.transcription,
        mesh: MeshSpec::Uniform(p.intervals),
        ..CollocationSettings::default()
    };
    let phase = ode_phase(problem, ocp)?;
    let mut nlp = Collocation::new(Ocp::new(phase), settings)?;
    let mut ipopt = problem.solver.ipopt.clone();
    ipopt.log_file = Some(out_dir.join("solver.log"));
    let sol = IpoptSolver::new(ipopt)
        .with_stop_flag(stop)
        .solve(&mut nlp, observer)?;
    let out = nlp.solution(sol, 10);
    let t = &out.phases[0];
    let traj = node_table(
        &problem.name,
        t.time.clone(),
        t.labels.clone(),
        t.values.clone(),
    );
    let mut summary = out.summary(&nlp as &dyn Nlp);
    summary["problem"] = problem.name.clone().into();
    summary["study"] = "collocation".into();
    summary["transcription"] = serde_json::to_value(p.transcription).unwrap_or_default();
    summary["versions"] = versions();
    let outcome = RunOutcome::from_nlp(&out.nlp);
    Ok((outcome, traj, summary))
}
