//! Goals (objective terms) and boundary constraints: small values in a list.
//!
//! Every goal has a name and a weight and reports its weighted value separately:
//!
//! * [`GoalKind::Effort`]: `w ∫ Σ_j c_j |u_j|^p dt`, `p ∈ {2, 3}`, over all or chosen
//!   controls (`c_j` per-control weights, default 1), optionally divided by the displacement
//!   `q(t_f) − q(t_0)` of a chosen state (cost of transport);
//! * [`GoalKind::StateTracking`]: `w ∫ Σ_i c_i (x_i(t) − r_i(t))² dt` for a reference table
//!   `r` (a [`Trajectory`], linearly interpolated at each collocation time; the phase's time
//!   range must be fixed);
//! * [`GoalKind::OutputTracking`]: `w ∫ Σ_k c_k (y_k − r_k(t))² dt` for model outputs `y`
//!   (contact-force tracking: GRF of a foot's spheres vs measured GRF columns);
//! * [`GoalKind::OutputIntegral`]: `w ∫ Σ_k c_k y_k dt` over model outputs (Moco's
//!   `MocoOutputGoal`, e.g. the whole-body metabolic rate), or its time average
//!   `w/(t_f − t_0) ∫ Σ_k c_k y_k dt`, or the integral divided by a displacement (per metre);
//! * [`GoalKind::FinalTime`]: `w t_f`;
//! * [`GoalKind::Periodicity`]: `w Σ (v_i(t_0) − s v_j(t_f))²` over pairs of states or
//!   controls (`i → j`, sign `s`; left/right symmetry maps `hip_r` to `hip_l`).
//!
//! Boundary [`Constraint`]s are linear in the endpoint values and times:
//! periodicity `v_i(t_0) − s v_j(t_f) = 0` and average speed
//! `q(t_f) − q(t_0) − v̄ (t_f − t_0) = 0` of a chosen coordinate.

use crate::trajectory::Trajectory;

/// Exponent of an effort goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exponent {
    /// `|u|²`.
    Two,
    /// `|u|³`.
    Three,
}

/// `initial[from] = sign · final[to]` for states or controls named `from`, `to`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    /// Variable at the initial point.
    pub from: String,
    /// Variable at the final point.
    pub to: String,
    /// `+1` (same value) or `−1` (mirrored).
    pub sign: f64,
}

impl Pair {
    /// `initial[name] = final[name]`.
    pub fn same(name: &str) -> Self {
        Self {
            from: name.into(),
            to: name.into(),
            sign: 1.0,
        }
    }
    /// `initial[from] = sign · final[to]`.
    pub fn new(from: &str, to: &str, sign: f64) -> Self {
        Self {
            from: from.into(),
            to: to.into(),
            sign,
        }
    }
}

/// What a goal measures.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalKind {
    /// `∫ Σ_j c_j |u_j|^p dt` over `controls` (all controls when empty; `(name, c_j)`).
    Effort {
        /// The exponent `p`.
        exponent: Exponent,
        /// Controls and their weights; empty = every control with weight 1.
        controls: Vec<(String, f64)>,
        /// Divide the integral by the displacement `q(t_f) − q(t_0)` of this state (which
        /// must stay positive, e.g. through an average-speed constraint).
        divide_by_displacement: Option<String>,
    },
    /// `∫ Σ_i c_i (x_i − r_i(t))² dt`, reference column found by state name (OpenSim path or
    /// short coordinate name, see [`Trajectory::column_index`]).
    StateTracking {
        /// Reference table (radians; SI units).
        reference: Trajectory,
        /// States and their weights; empty = every state found in the table, weight 1.
        states: Vec<(String, f64)>,
    },
    /// `∫ Σ_k c_k (y_k(x, u) − r_k(t))²` over named model outputs `y_k`
    /// ([`super::PhaseDynamics::outputs`], e.g. contact forces) against reference columns.
    OutputTracking {
        /// Reference table (SI units).
        reference: Trajectory,
        /// `(output name, reference column label, weight c_k)`.
        outputs: Vec<(String, String, f64)>,
    },
    /// `∫ Σ_k c_k y_k(x, u) dt` over named model outputs, or its average over the phase.
    OutputIntegral {
        /// `(output name, c_k)`.
        outputs: Vec<(String, f64)>,
        /// Divide by the duration `t_f − t_0` (the time average).
        divide_by_duration: bool,
        /// Divide by the displacement `q(t_f) − q(t_0)` of this state (Moco's
        /// `setDivideByDisplacement`; not together with the duration).
        divide_by_displacement: Option<String>,
    },
    /// `t_f`.
    FinalTime,
    /// `Σ (v_i(t_0) − s v_j(t_f))²`.
    Periodicity {
        /// The pairs.
        pairs: Vec<Pair>,
    },
}

/// A weighted objective term.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// Name reported with its value.
    pub name: String,
    /// Weight `w ≥ 0`.
    pub weight: f64,
    /// What it measures.
    pub kind: GoalKind,
}

impl Goal {
    /// `w ∫ Σ |u_j|^p dt` over every control.
    pub fn effort(weight: f64, exponent: Exponent) -> Self {
        Self {
            name: "effort".into(),
            weight,
            kind: GoalKind::Effort {
                exponent,
                controls: Vec::new(),
                divide_by_displacement: None,
            },
        }
    }
    /// `w ∫ Σ_i (x_i − r_i(t))² dt` over every state found in `reference`.
    pub fn state_tracking(weight: f64, reference: Trajectory) -> Self {
        Self {
            name: "state_tracking".into(),
            weight,
            kind: GoalKind::StateTracking {
                reference,
                states: Vec::new(),
            },
        }
    }
    /// `w ∫ Σ_k c_k (y_k − r_k(t))² dt` over `(output, column, c_k)` triples.
    pub fn output_tracking(
        weight: f64,
        reference: Trajectory,
        outputs: Vec<(String, String, f64)>,
    ) -> Self {
        Self {
            name: "output_tracking".into(),
            weight,
            kind: GoalKind::OutputTracking { reference, outputs },
        }
    }
    /// `w ∫ Σ_k c_k y_k dt` over `(output, c_k)` pairs.
    pub fn output_integral(weight: f64, outputs: Vec<(String, f64)>) -> Self {
        Self {
            name: "output".into(),
            weight,
            kind: GoalKind::OutputIntegral {
                outputs,
                divide_by_duration: false,
                divide_by_displacement: None,
            },
        }
    }
    /// An output integral divided by the phase duration (no effect on other goals).
    pub fn divided_by_duration(mut self) -> Self {
        if let GoalKind::OutputIntegral {
            divide_by_duration, ..
        } = &mut self.kind
        {
            *divide_by_duration = true;
        }
        self
    }
    /// `w t_f`.
    pub fn final_time(weight: f64) -> Self {
        Self {
            name: "final_time".into(),
            weight,
            kind: GoalKind::FinalTime,
        }
    }
    /// `w Σ (v_i(t_0) − s v_j(t_f))²`.
    pub fn periodicity(weight: f64, pairs: Vec<Pair>) -> Self {
        Self {
            name: "periodicity".into(),
            weight,
            kind: GoalKind::Periodicity { pairs },
        }
    }
    /// An effort or output goal divided by the displacement of `state` (no effect on other
    /// goals).
    pub fn divided_by_displacement(mut self, state: &str) -> Self {
        match &mut self.kind {
            GoalKind::Effort {
                divide_by_displacement,
                ..
            }
            | GoalKind::OutputIntegral {
                divide_by_displacement,
                ..
            } => *divide_by_displacement = Some(state.into()),
            _ => {}
        }
        self
    }
    /// The same goal under another name.
    pub fn named(mut self, name: &str) -> Self {
        self.name = name.into();
        self
    }
}

/// A boundary constraint of a phase.
#[derive(Clone, Debug, PartialEq)]
pub enum Constraint {
    /// `v_i(t_0) − s v_j(t_f) = 0` for each pair.
    Periodicity {
        /// The pairs.
        pairs: Vec<Pair>,
    },
    /// `(q(t_f) − q(t_0)) / (t_f − t_0) = speed`, written `q(t_f) − q(t_0) − speed (t_f − t_0) = 0`.
    AverageSpeed {
        /// State whose displacement is measured.
        state: String,
        /// Required average speed (state units per second).
        speed: f64,
    },
}
