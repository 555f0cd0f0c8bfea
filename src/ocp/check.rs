//! Resolution of a [`Phase`] into its checked form: names → indices, weights folded in,
//! dimensions and bounds verified. Transcriptions read only [`CheckedPhase`].

use super::terms::{
    EffortTerm, EndVar, EndpointTerm, IntegralTerm, LinearExpr, LinearRow, TrackingTerm,
};
use super::{Bounds, Constraint, Exponent, GoalKind, OcpError, Pair, Phase, PhaseDynamics};
use super::{PhaseTerms, Variable};
use crate::trajectory::Trajectory;

/// The checked form of a phase: what a transcription consumes.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedPhase {
    /// Phase name.
    pub name: String,
    /// States.
    pub states: Vec<Variable>,
    /// Controls.
    pub controls: Vec<Variable>,
    /// Parameters.
    pub parameters: Vec<Variable>,
    /// Initial-time bounds.
    pub initial_time: Bounds,
    /// Final-time bounds.
    pub final_time: Bounds,
    /// Implicit residual names.
    pub residual_names: Vec<String>,
    /// Path constraint names and bounds.
    pub path: Vec<(String, Bounds)>,
    /// Reported goal names: built-in goals in order, then user integrands, then Mayer.
    pub goal_names: Vec<String>,
    /// Effort integrands.
    pub effort: Vec<EffortTerm>,
    /// Tracking integrands.
    pub tracking: Vec<TrackingTerm>,
    /// Output integrands.
    pub integrals: Vec<IntegralTerm>,
    /// Endpoint goals.
    pub endpoint: Vec<EndpointTerm>,
    /// Goal index of each user integrand.
    pub user_integrand_goals: Vec<usize>,
    /// Goal index of the user Mayer term.
    pub mayer_goal: Option<usize>,
    /// Linear boundary constraints.
    pub rows: Vec<LinearRow>,
}

impl CheckedPhase {
    /// Whether either phase time is a decision variable.
    pub fn free_time(&self) -> bool {
        !self.initial_time.is_fixed() || !self.final_time.is_fixed()
    }
    /// Whether any goal reads the model outputs ([`super::PhaseDynamics::outputs`]).
    pub fn uses_outputs(&self) -> bool {
        self.tracking.iter().any(|t| t.outputs) || !self.integrals.is_empty()
    }
}

struct Ctx<'a> {
    phase: &'a str,
    states: &'a [Variable],
    controls: &'a [Variable],
    outputs: Vec<String>,
}

impl Ctx<'_> {
    fn unknown(&self, kind: &'static str, name: &str) -> OcpError {
        OcpError::UnknownName {
            phase: self.phase.into(),
            kind,
            name: name.into(),
        }
    }
    fn state(&self, name: &str) -> Result<usize, OcpError> {
        let i = self.states.iter().position(|v| v.name == name);
        i.ok_or_else(|| self.unknown("state", name))
    }
    fn control(&self, name: &str) -> Result<usize, OcpError> {
        let i = self.controls.iter().position(|v| v.name == name);
        i.ok_or_else(|| self.unknown("control", name))
    }
    /// `v_from(t0) − s v_to(tf)` for a pair of states or of controls.
    fn pair(&self, p: &Pair) -> Result<LinearExpr, OcpError> {
        let (a, b) = match (self.state(&p.from), self.state(&p.to)) {
            (Ok(i), Ok(j)) => (EndVar::InitialState(i), EndVar::FinalState(j)),
            _ => (
                EndVar::InitialControl(self.control(&p.from).map_err(|_| self.pair_err(p))?),
                EndVar::FinalControl(self.control(&p.to).map_err(|_| self.pair_err(p))?),
            ),
        };
        Ok(LinearExpr {
            terms: vec![(a, 1.0), (b, -p.sign)],
        })
    }
    fn pair_err(&self, p: &Pair) -> OcpError {
        self.unknown(
            "pair of states or pair of controls",
            &format!("{} → {}", p.from, p.to),
        )
    }
}

/// Check `phase` and resolve it.
pub fn check_phase<D: PhaseDynamics, U: PhaseTerms>(
    phase: &Phase<D, U>,
) -> Result<CheckedPhase, OcpError> {
    if let Some(e) = phase.unresolved.first() {
        return Err(e.clone());
    }
    check_dimensions(phase)?;
    check_bounds(phase)?;
    let ctx = Ctx {
        phase: &phase.name,
        states: &phase.states,
        controls: &phase.controls,
        outputs: (0..phase.dynamics.n_outputs())
            .map(|i| phase.dynamics.output_name(i))
            .collect(),
    };
    let mut c = CheckedPhase {
        name: phase.name.clone(),
        states: phase.states.clone(),
        controls: phase.controls.clone(),
        parameters: phase.parameters.clone(),
        initial_time: phase.initial_time,
        final_time: phase.final_time,
        residual_names: (0..phase.dynamics.n_residual())
            .map(|i| phase.dynamics.residual_name(i))
            .collect(),
        path: (0..phase.terms.n_path())
            .map(|i| (phase.terms.path_name(i), phase.terms.path_bounds(i)))
            .collect(),
        goal_names: Vec::new(),
        effort: Vec::new(),
        tracking: Vec::new(),
        integrals: Vec::new(),
        endpoint: Vec::new(),
        user_integrand_goals: Vec::new(),
        mayer_goal: None,
        rows: Vec::new(),
    };
    for g in &phase.goals {
        resolve_goal(&ctx, &mut c, g)?;
    }
    for i in 0..phase.terms.n_integrands() {
        c.user_integrand_goals.push(c.goal_names.len());
        c.goal_names.push(phase.terms.integrand_name(i));
    }
    if phase.terms.has_mayer() {
        c.mayer_goal = Some(c.goal_names.len());
        c.goal_names.push(phase.terms.mayer_name());
    }
    for k in &phase.constraints {
        resolve_constraint(&ctx, &mut c, k)?;
    }
    Ok(c)
}

fn check_dimensions<D: PhaseDynamics, U: PhaseTerms>(p: &Phase<D, U>) -> Result<(), OcpError> {
    let d = &p.dynamics;
    for (what, expected, got) in [
        ("states", d.nx(), p.states.len()),
        ("controls", d.nu(), p.controls.len()),
        ("parameters", d.np(), p.parameters.len()),
    ] {
        if expected != got {
            return Err(OcpError::Dimension {
                phase: p.name.clone(),
                what: what.into(),
                expected,
                got,
            });
        }
    }
    Ok(())
}

fn check_bounds<D: PhaseDynamics, U: PhaseTerms>(p: &Phase<D, U>) -> Result<(), OcpError> {
    let bad = |name: &str, reason: String| OcpError::BadBounds {
        phase: p.name.clone(),
        name: name.into(),
        reason,
    };
    for v in p.states.iter().chain(&p.controls).chain(&p.parameters) {
        for b in [v.bounds, v.initial_bounds(), v.final_bounds()] {
            if let Some(r) = b.problem() {
                return Err(bad(&v.name, r));
            }
        }
    }
    for (name, b) in [
        ("initial time", p.initial_time),
        ("final time", p.final_time),
    ] {
        if let Some(r) = b.problem() {
            return Err(bad(name, r));
        }
        if !b.is_finite() {
            return Err(bad(name, "time bounds must be finite".into()));
        }
    }
    if p.final_time.lo <= p.initial_time.hi {
        let r = format!(
            "lower bound {} must exceed the initial time's upper bound {}",
            p.final_time.lo, p.initial_time.hi
        );
        return Err(bad("final time", r));
    }
    Ok(())
}

fn resolve_goal(ctx: &Ctx, c: &mut CheckedPhase, g: &super::Goal) -> Result<(), OcpError> {
    let bad = |reason: String| OcpError::BadGoal {
        phase: ctx.phase.into(),
        goal: g.name.clone(),
        reason,
    };
    if !(g.weight >= 0.0) || !g.weight.is_finite() {
        return Err(bad(format!(
            "weight must be finite and ≥ 0, got {}",
            g.weight
        )));
    }
    let goal = c.goal_names.len();
    let w = g.weight;
    match &g.kind {
        GoalKind::Effort {
            exponent,
            controls,
            divide_by_displacement,
        } => c.effort.push(effort(
            ctx,
            goal,
            w,
            *exponent,
            controls,
            divide_by_displacement,
        )?),
        GoalKind::StateTracking { reference, states } => {
            if c.free_time() {
                return Err(bad("state tracking needs a fixed time range".into()));
            }
            c.tracking
                .push(tracking(ctx, goal, w, reference, states).map_err(bad)?);
        }
        GoalKind::OutputTracking { reference, outputs } => {
            if c.free_time() {
                return Err(bad("output tracking needs a fixed time range".into()));
            }
            c.tracking
                .push(output_tracking(ctx, goal, w, reference, outputs).map_err(bad)?);
        }
        GoalKind::OutputIntegral {
            outputs,
            divide_by_duration,
            divide_by_displacement,
        } => {
            if *divide_by_duration && divide_by_displacement.is_some() {
                return Err(bad(
                    "divide by the duration or by a displacement, not both".into()
                ));
            }
            let divide_by = match divide_by_displacement {
                Some(n) => Some(ctx.state(n)?),
                None => None,
            };
            let mut out = Vec::new();
            for (name, ck) in outputs {
                let k = ctx.outputs.iter().position(|o| o == name).ok_or_else(|| {
                    bad(format!(
                        "unknown model output '{name}' (outputs: {})",
                        ctx.outputs.join(", ")
                    ))
                })?;
                out.push((k, w * ck));
            }
            if out.is_empty() {
                return Err(bad("no outputs given".into()));
            }
            c.integrals.push(IntegralTerm {
                goal,
                outputs: out,
                per_duration: *divide_by_duration,
                divide_by,
            });
        }
        GoalKind::FinalTime => c.endpoint.push(EndpointTerm {
            goal,
            weight: w,
            linear: LinearExpr {
                terms: vec![(EndVar::Tf, 1.0)],
            },
            squares: Vec::new(),
        }),
        GoalKind::Periodicity { pairs } => {
            let squares: Result<Vec<_>, _> = pairs.iter().map(|p| ctx.pair(p)).collect();
            c.endpoint.push(EndpointTerm {
                goal,
                weight: w,
                linear: LinearExpr::default(),
                squares: squares?,
            });
        }
    }
    c.goal_names.push(g.name.clone());
    Ok(())
}

fn effort(
    ctx: &Ctx,
    goal: usize,
    w: f64,
    exponent: Exponent,
    controls: &[(String, f64)],
    divide_by: &Option<String>,
) -> Result<EffortTerm, OcpError> {
    let controls = if controls.is_empty() {
        (0..ctx.controls.len()).map(|j| (j, w)).collect()
    } else {
        let r: Result<Vec<_>, _> = controls
            .iter()
            .map(|(n, cj)| Ok((ctx.control(n)?, w * cj)))
            .collect();
        r?
    };
    let divide_by = match divide_by {
        Some(n) => Some(ctx.state(n)?),
        None => None,
    };
    Ok(EffortTerm {
        goal,
        exponent,
        controls,
        divide_by,
    })
}

fn tracking(
    ctx: &Ctx,
    goal: usize,
    w: f64,
    reference: &Trajectory,
    states: &[(String, f64)],
) -> Result<TrackingTerm, String> {
    let mut out = Vec::new();
    if reference.time.is_empty() {
        return Err("the reference table has no rows".into());
    }
    if states.is_empty() {
        for (i, v) in ctx.states.iter().enumerate() {
            if let Some(col) = reference.column_index(&v.name) {
                out.push((i, col, w));
            }
        }
        if out.is_empty() {
            return Err("no state has a column in the reference table".into());
        }
    }
    for (name, ci) in states {
        let i = ctx.state(name).map_err(|e| e.to_string())?;
        let col = reference
            .column_index(name)
            .ok_or_else(|| format!("the reference table has no column for state '{name}'"))?;
        out.push((i, col, w * ci));
    }
    Ok(TrackingTerm {
        goal,
        states: out,
        outputs: false,
        reference: reference.clone(),
    })
}

fn output_tracking(
    ctx: &Ctx,
    goal: usize,
    w: f64,
    reference: &Trajectory,
    outputs: &[(String, String, f64)],
) -> Result<TrackingTerm, String> {
    if reference.time.is_empty() {
        return Err("the reference table has no rows".into());
    }
    let mut out = Vec::new();
    for (name, column, ci) in outputs {
        let k = ctx.outputs.iter().position(|o| o == name).ok_or_else(|| {
            format!(
                "unknown model output '{name}' (outputs: {})",
                ctx.outputs.join(", ")
            )
        })?;
        let col = reference
            .labels
            .iter()
            .position(|l| l == column)
            .ok_or_else(|| format!("the reference table has no column '{column}'"))?;
        out.push((k, col, w * ci));
    }
    Ok(TrackingTerm {
        goal,
        states: out,
        outputs: true,
        reference: reference.clone(),
    })
}

fn resolve_constraint(ctx: &Ctx, c: &mut CheckedPhase, k: &Constraint) -> Result<(), OcpError> {
    match k {
        Constraint::Periodicity { pairs } => {
            for p in pairs {
                c.rows.push(LinearRow {
                    name: format!("periodicity {} → {}", p.from, p.to),
                    expr: ctx.pair(p)?,
                    bounds: Bounds::fixed(0.0),
                });
            }
        }
        Constraint::AverageSpeed { state, speed } => {
            let i = ctx.state(state)?;
            c.rows.push(LinearRow {
                name: format!("average speed {state}"),
                expr: LinearExpr {
                    terms: vec![
                        (EndVar::FinalState(i), 1.0),
                        (EndVar::InitialState(i), -1.0),
                        (EndVar::Tf, -speed),
                        (EndVar::T0, *speed),
                    ],
                },
                bounds: Bounds::fixed(0.0),
            });
        }
    }
    Ok(())
}
