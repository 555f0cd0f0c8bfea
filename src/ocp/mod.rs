//! The continuous-time optimal-control problem, checked and ready for a transcription.
//!
//! ```text
//! minimise    Σ_goals w_g J_g  +  ∫_{t0}^{tf} Σ_i l_i(x, u, p) dt  +  φ(x(tf), p)
//! subject to  ẋ = f(x, u, p),   0 = F(x, ẋ, u, p)            (dynamics, [`PhaseDynamics`])
//!             c_L ≤ c(x, u, p) ≤ c_U                          (path, [`PhaseTerms`])
//!             x ∈ X, u ∈ U at every point; X0, U0 at t0; Xf, Uf at tf; p ∈ P
//!             t0 ∈ T0, tf ∈ Tf                                (free final time if not fixed)
//!             linear boundary constraints                     ([`Constraint`])
//! ```
//!
//! An [`Ocp`] is a list of [`Phase`]s (the golf swing needs two; linkage constraints between
//! phases will join them). [`Ocp::check`] resolves every name and returns one
//! [`CheckedPhase`] per phase: the only input of [`crate::transcription`], which today
//! transcribes single-phase problems. Units are SI, angles in radians, time in seconds.

mod bounds;
mod check;
mod dynamics;
mod goal;
mod phase;
mod terms;

pub use bounds::{Bounds, Variable};
pub use check::{check_phase, CheckedPhase};
pub use dynamics::{Explicit, HessianOut, LeastSquares, NoTerms, PhaseDynamics, PhaseTerms};
pub use goal::{Constraint, Exponent, Goal, GoalKind, Pair};
pub use phase::Phase;
pub use terms::{
    EffortTerm, EndVar, EndpointTerm, IntegralTerm, LinearExpr, LinearRow, TrackingTerm,
};

/// Why a problem is not well posed. Messages name the phase and the offending item.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OcpError {
    /// The problem has no phase.
    #[error("the problem has no phase")]
    NoPhases,
    /// A name that matches nothing.
    #[error("phase '{phase}': unknown {kind} '{name}'")]
    UnknownName {
        /// Phase.
        phase: String,
        /// What was looked for.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A length that does not match the dynamics.
    #[error("phase '{phase}': {what} needs {expected} values, got {got}")]
    Dimension {
        /// Phase.
        phase: String,
        /// Which list.
        what: String,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// Unusable bounds.
    #[error("phase '{phase}': '{name}': {reason}")]
    BadBounds {
        /// Phase.
        phase: String,
        /// Variable or time.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// An ill-formed goal.
    #[error("phase '{phase}': goal '{goal}': {reason}")]
    BadGoal {
        /// Phase.
        phase: String,
        /// Goal name.
        goal: String,
        /// What is wrong.
        reason: String,
    },
}

/// An optimal-control problem: one or more phases.
#[derive(Clone, Debug)]
pub struct Ocp<D, U> {
    /// Phases in time order.
    pub phases: Vec<Phase<D, U>>,
}

impl<D: PhaseDynamics, U: PhaseTerms> Ocp<D, U> {
    /// A single-phase problem.
    pub fn new(phase: Phase<D, U>) -> Self {
        Self {
            phases: vec![phase],
        }
    }
    /// Append a phase.
    pub fn add_phase(mut self, phase: Phase<D, U>) -> Self {
        self.phases.push(phase);
        self
    }
    /// Resolve and check every phase.
    pub fn check(&self) -> Result<Vec<CheckedPhase>, OcpError> {
        if self.phases.is_empty() {
            return Err(OcpError::NoPhases);
        }
        self.phases.iter().map(check_phase).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Pendulum;

    fn phase() -> Phase<Explicit<Pendulum>, NoTerms> {
        Phase::new("swing", Explicit(Pendulum::default()), NoTerms)
    }

    #[test]
    fn unknown_names_are_reported() {
        let p = phase().bounds("torq", Bounds::new(-1.0, 1.0));
        let e = Ocp::new(p).check().unwrap_err();
        assert_eq!(
            e.to_string(),
            "phase 'swing': unknown state, control or parameter 'torq'"
        );
        let p = phase().constraint(Constraint::AverageSpeed {
            state: "x".into(),
            speed: 1.0,
        });
        assert!(Ocp::new(p)
            .check()
            .unwrap_err()
            .to_string()
            .contains("state 'x'"));
    }

    #[test]
    fn bad_bounds_and_goals() {
        let p = phase().bounds("theta", Bounds::new(1.0, 0.0));
        let e = Ocp::new(p).check().unwrap_err().to_string();
        assert!(e.contains("'theta'") && e.contains("> upper"), "{e}");
        let p = phase()
            .time(Bounds::fixed(0.0), Bounds::new(0.5, 1.0))
            .goal(Goal::state_tracking(1.0, Default::default()));
        let e = Ocp::new(p).check().unwrap_err().to_string();
        assert!(e.contains("fixed time range"), "{e}");
        let p = phase().time(Bounds::new(0.0, 0.5), Bounds::new(0.4, 2.0));
        let e = Ocp::new(p).check().unwrap_err().to_string();
        assert!(e.contains("'final time'") && e.contains("0.5"), "{e}");
        let p = phase().goal(Goal::effort(-1.0, Exponent::Two));
        assert!(Ocp::new(p).check().is_err());
    }

    #[test]
    fn goals_resolve_in_order() {
        let p = phase()
            .goal(Goal::effort(2.0, Exponent::Three))
            .goal(Goal::periodicity(
                1.0,
                vec![Pair::same("theta_dot"), Pair::same("torque")],
            ))
            .constraint(Constraint::Periodicity {
                pairs: vec![Pair::new("theta", "theta", -1.0)],
            });
        let c = &Ocp::new(p).check().unwrap()[0];
        assert_eq!(c.goal_names, ["effort", "periodicity"]);
        assert_eq!(c.effort[0].controls, vec![(0, 2.0)]);
        let sq = &c.endpoint[0].squares;
        assert_eq!(sq[1].terms[0].0, EndVar::InitialControl(0));
        assert_eq!(c.rows[0].expr.terms[1], (EndVar::FinalState(0), 1.0));
    }
}
