//! Resolved (index-based) terms of a checked phase.

use super::{Bounds, Exponent};
use crate::trajectory::Trajectory;

/// A variable taken at an endpoint of the phase, or a phase time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndVar {
    /// State `i` at the initial point.
    InitialState(usize),
    /// State `i` at the final point.
    FinalState(usize),
    /// Control `i` at the initial point.
    InitialControl(usize),
    /// Control `i` at the final point.
    FinalControl(usize),
    /// Parameter `i`.
    Parameter(usize),
    /// Initial time.
    T0,
    /// Final time.
    Tf,
}

/// `Σ coeff · var` (+ constant).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearExpr {
    /// Terms.
    pub terms: Vec<(EndVar, f64)>,
}

/// A resolved effort integrand: `Σ c_j |u_j|^p` with the goal weight folded into `c_j`.
#[derive(Clone, Debug, PartialEq)]
pub struct EffortTerm {
    /// Index of the goal in the reported list.
    pub goal: usize,
    /// `p`.
    pub exponent: Exponent,
    /// `(control, weight·c_j)`.
    pub controls: Vec<(usize, f64)>,
    /// State whose displacement divides the integral.
    pub divide_by: Option<usize>,
}

/// A resolved tracking integrand: `Σ c_i (x_i − r_i(t))²` with the goal weight folded in.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingTerm {
    /// Index of the goal in the reported list.
    pub goal: usize,
    /// `(state, column of the reference, weight·c_i)`; output indices when `outputs`.
    pub states: Vec<(usize, usize, f64)>,
    /// The tracked quantities are model outputs ([`super::PhaseDynamics::outputs`]).
    pub outputs: bool,
    /// The reference table.
    pub reference: Trajectory,
}

/// A resolved output integrand `Σ_k c_k y_k` with the goal weight folded into `c_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralTerm {
    /// Index of the goal in the reported list.
    pub goal: usize,
    /// `(output index, weight·c_k)`.
    pub outputs: Vec<(usize, f64)>,
    /// The integral is divided by the duration (its quadrature weights lose the factor `T`).
    pub per_duration: bool,
    /// State whose displacement divides the integral.
    pub divide_by: Option<usize>,
}

/// A resolved endpoint goal: `weight · (linear + Σ square²)`.
#[derive(Clone, Debug, PartialEq)]
pub struct EndpointTerm {
    /// Index of the goal in the reported list.
    pub goal: usize,
    /// Goal weight.
    pub weight: f64,
    /// Linear part.
    pub linear: LinearExpr,
    /// Squared linear expressions.
    pub squares: Vec<LinearExpr>,
}

/// A linear boundary constraint `lo ≤ Σ coeff · var ≤ hi`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearRow {
    /// Row name, e.g. `"periodicity theta"`.
    pub name: String,
    /// The expression.
    pub expr: LinearExpr,
    /// Bounds.
    pub bounds: Bounds,
}
