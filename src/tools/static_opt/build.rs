//! Settings and the problem layout (structure built once).
//!
//! Variables `x = [a (nm) | c (nr) | t (nm + nr, LP/cone forms only)]`. Rows, in order:
//! `nc` equalities (zero cone), the finite activation/control bounds (nonnegative cone, plus
//! `±xₖ − tₖ ≤ 0` for p = 1), then for the cone form one K_pow(1/p) per actuator with
//! `s = (tₖ, σₖ, xₖ)`, i.e. `tₖ ≥ |xₖ|ᵖ / σₖ^(p−1)` with cost `wₖ σₖ^(p−1) tₖ`: the scale σₖ
//! (1 for muscles, ≈ the control a reserve would need alone, `|τ_j|/F°`, for reserves) is set
//! per frame in `b` and `q` so that tₖ stays of the order of |xₖ| (a reserve at c = 100 with
//! σ = 1 would need t = 10⁶ for p = 3, which stalls the interior-point method). A's triplets start with the muscle entries (each muscle's declared
//! coordinates, all `nc` if undeclared), then each reserve's equality entries; only those
//! change per frame.

use super::{Reserve, ReserveAction, SoMuscle, StaticOptError};
use crate::backends::clarabel::{ClarabelSettings, Cone, ConicProblem, Triplets};
use serde::{Deserialize, Serialize};

/// How the cost is posed to Clarabel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Formulation {
    /// p = 2 → QP, p = 1 → LP, otherwise power cones.
    #[default]
    Auto,
    /// Power cones for every p > 1 (for p = 2 too; used to cross-check the QP).
    PowerCone,
}

/// Static-optimisation settings (`[study.static_optimization]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StaticOptSettings {
    /// Cost exponent p ≥ 1 (OpenSim `activation_exponent`).
    pub exponent: f64,
    /// QP/LP/cone choice.
    pub formulation: Formulation,
    /// Clarabel settings. Defaults here: tolerances 1e-6 and no iterative refinement — the
    /// Newton polish then brings each frame to machine-precision KKT residuals, and a frame
    /// that does not reach `kkt_tolerance` is re-solved at `retry_tolerance`.
    pub clarabel: ClarabelSettings,
    /// Clarabel tolerance of the re-solve of a frame whose polished KKT residual exceeds
    /// `kkt_tolerance` (or whose solve failed).
    pub retry_tolerance: f64,
    /// Newton-polish each solution on the original problem (see `polish.rs`).
    pub polish: bool,
    /// Try each frame first by Newton from the previous frame's solution and active bounds,
    /// Clarabel only if that misses `kkt_tolerance` (needs `polish`; see `polish.rs`).
    pub warm_start: bool,
    /// Scaled KKT residual a frame must reach ([`super::kkt::KktResidual::max_scaled`]);
    /// above it the frame is re-solved at `retry_tolerance`, and a stalled Clarabel solve
    /// counts as solved ([`super::FrameStatus::Polished`]) only below it.
    pub kkt_tolerance: f64,
    /// Weight of the elastic torques used to diagnose an infeasible frame (per (N·m)²).
    pub elastic_weight: f64,
}

impl Default for StaticOptSettings {
    fn default() -> Self {
        Self {
            exponent: 2.0,
            formulation: Formulation::Auto,
            clarabel: ClarabelSettings {
                iterative_refinement: false,
                ..ClarabelSettings::default().with_tolerance(1e-6)
            },
            retry_tolerance: 1e-10,
            polish: true,
            warm_start: true,
            kkt_tolerance: 1e-9,
            elastic_weight: 1e4,
        }
    }
}

impl StaticOptSettings {
    /// Default settings with exponent `p`.
    pub fn with_exponent(p: f64) -> Self {
        Self {
            exponent: p,
            ..Self::default()
        }
    }

    /// Check every value; the error names the setting.
    pub fn validate(&self) -> Result<(), StaticOptError> {
        let p = self.exponent;
        if !(p >= 1.0 && p.is_finite()) {
            return Err(StaticOptError::Invalid(format!(
                "exponent must be finite and ≥ 1, got {p}"
            )));
        }
        if !(self.retry_tolerance > 0.0 && self.kkt_tolerance > 0.0) {
            return Err(StaticOptError::Invalid(
                "retry_tolerance and kkt_tolerance must be > 0".into(),
            ));
        }
        if !(self.elastic_weight > 0.0 && self.elastic_weight.is_finite()) {
            return Err(StaticOptError::Invalid(format!(
                "elastic_weight must be finite and > 0, got {}",
                self.elastic_weight
            )));
        }
        Ok(self.clarabel.validate()?)
    }

    pub(crate) fn kind(&self) -> Kind {
        if self.exponent == 1.0 {
            Kind::Linear
        } else if self.exponent == 2.0 && self.formulation == Formulation::Auto {
            Kind::Qp
        } else {
            Kind::Cone
        }
    }
}

/// The form of the cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Qp,
    Linear,
    Cone,
}

/// Indices into the problem that per-frame updates need.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub(crate) kind: Kind,
    /// (muscle, coordinate) of A's first triplets, in order.
    pub(crate) muscle_entries: Vec<(usize, usize)>,
    /// Indices `i*nc + j` of moment arms outside the declared pattern (must be zero).
    pub(crate) off_pattern: Vec<usize>,
    /// Row of the first power cone (cone k's scale σₖ sits at row `first_cone_row + 3k + 1`).
    pub(crate) first_cone_row: usize,
    /// First A-triplet index of each reserve's equality entries.
    pub(crate) reserve_start: Vec<usize>,
    /// Bound rows `sign·x_var ≤ rhs` as (var, sign, rhs), in row order after the equalities.
    pub(crate) bounds: Vec<(usize, f64, f64)>,
}

fn bad(msg: String) -> StaticOptError {
    StaticOptError::Invalid(msg)
}

/// Check names, weights, bounds and reserve targets.
pub(crate) fn validate(
    coordinates: &[String],
    muscles: &[SoMuscle],
    reserves: &[Reserve],
) -> Result<(), StaticOptError> {
    if coordinates.is_empty() {
        return Err(bad("no coordinates".into()));
    }
    if muscles.is_empty() && reserves.is_empty() {
        return Err(bad("no muscles and no reserves".into()));
    }
    for m in muscles {
        if !(m.weight > 0.0 && m.weight.is_finite()) {
            return Err(bad(format!("muscle '{}': weight must be > 0", m.name)));
        }
        if let Some(c) = &m.coordinates {
            let mut sorted = c.clone();
            sorted.sort_unstable();
            sorted.dedup();
            if sorted.len() != c.len() || c.iter().any(|&j| j >= coordinates.len()) {
                return Err(bad(format!(
                    "muscle '{}': coordinates {c:?} must be distinct indices < {}",
                    m.name,
                    coordinates.len()
                )));
            }
        }
        let (lo, hi) = (m.min_activation, m.max_activation);
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(format!(
                "muscle '{}': activation bounds [{lo}, {hi}] must be finite with min ≤ max",
                m.name
            )));
        }
    }
    reserves
        .iter()
        .try_for_each(|r| validate_reserve(r, coordinates.len()))
}

fn validate_reserve(r: &Reserve, nc: usize) -> Result<(), StaticOptError> {
    if !(r.optimal_force > 0.0 && r.optimal_force.is_finite()) {
        return Err(bad(format!(
            "reserve '{}': optimal_force must be > 0",
            r.name
        )));
    }
    let ordered = matches!(
        r.min_control.partial_cmp(&r.max_control),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    );
    if !(r.weight > 0.0 && r.weight.is_finite() && ordered) {
        return Err(bad(format!(
            "reserve '{}': weight must be > 0 and min_control ≤ max_control",
            r.name
        )));
    }
    match r.action {
        ReserveAction::Coordinate(j) if j >= nc => Err(bad(format!(
            "reserve '{}': coordinate index {j} ≥ {nc} coordinates",
            r.name
        ))),
        _ => Ok(()),
    }
}

/// Equality rows: each muscle's declared coordinates (all if undeclared), then the
/// reserves' entries. Returns the reserves' first entries and the muscle entries (i, j).
fn equality_rows(
    nc: usize,
    muscles: &[SoMuscle],
    reserves: &[Reserve],
    a: &mut Triplets,
) -> (Vec<usize>, Vec<(usize, usize)>) {
    let nm = muscles.len();
    let mut entries = Vec::new();
    for (i, m) in muscles.iter().enumerate() {
        let rows: Vec<usize> = match &m.coordinates {
            Some(c) => c.clone(),
            None => (0..nc).collect(),
        };
        for j in rows {
            a.push(j, i, 0.0);
            entries.push((i, j));
        }
    }
    let mut start = Vec::with_capacity(reserves.len());
    for (r, res) in reserves.iter().enumerate() {
        start.push(a.len());
        match res.action {
            ReserveAction::Coordinate(j) => {
                a.push(j, nm + r, res.optimal_force);
            }
            ReserveAction::PerFrame => (0..nc).for_each(|j| {
                a.push(j, nm + r, 0.0);
            }),
        }
    }
    (start, entries)
}

/// Finite bounds as rows `±x ≤ ±bound`.
fn bound_rows(muscles: &[SoMuscle], reserves: &[Reserve]) -> Vec<(usize, f64, f64)> {
    let mut rows = Vec::new();
    for (i, m) in muscles.iter().enumerate() {
        rows.push((i, -1.0, -m.min_activation));
        rows.push((i, 1.0, m.max_activation));
    }
    let nm = muscles.len();
    for (r, res) in reserves.iter().enumerate() {
        if res.min_control.is_finite() {
            rows.push((nm + r, -1.0, -res.min_control));
        }
        if res.max_control.is_finite() {
            rows.push((nm + r, 1.0, res.max_control));
        }
    }
    rows
}

/// Cost terms (P for the QP, epigraph rows for the LP and cone forms) and the cones after
/// the `n_bounds` bound rows; returns the first power-cone row.
fn cost_rows(
    kind: Kind,
    weights: &[f64],
    nc: usize,
    n_bounds: usize,
    p: f64,
    pr: &mut ConicProblem,
) -> usize {
    let na = weights.len();
    let mut n_nonneg = n_bounds;
    match kind {
        Kind::Qp => weights.iter().enumerate().for_each(|(k, &w)| {
            pr.p.push(k, k, 2.0 * w);
        }),
        Kind::Linear => {
            for (k, &w) in weights.iter().enumerate() {
                for sign in [1.0, -1.0] {
                    let row = pr.b.len();
                    pr.a.push(row, k, sign);
                    pr.a.push(row, na + k, -1.0);
                    pr.b.push(0.0);
                }
                pr.q[na + k] = w;
            }
            n_nonneg += 2 * na;
        }
        Kind::Cone => {}
    }
    pr.cones.push(Cone::Zero(nc));
    if n_nonneg > 0 {
        pr.cones.push(Cone::Nonnegative(n_nonneg));
    }
    let first_cone_row = pr.b.len();
    if kind == Kind::Cone {
        for (k, &w) in weights.iter().enumerate() {
            let row = pr.b.len();
            pr.a.push(row, na + k, -1.0);
            pr.a.push(row + 2, k, -1.0);
            pr.b.extend_from_slice(&[0.0, 1.0, 0.0]);
            pr.q[na + k] = w;
            pr.cones.push(Cone::Power(1.0 / p));
        }
    }
    first_cone_row
}

/// The layout and a template problem (muscle entries and τ zero until the first frame).
pub(crate) fn layout(
    nc: usize,
    muscles: &[SoMuscle],
    reserves: &[Reserve],
    s: &StaticOptSettings,
) -> (Layout, ConicProblem) {
    let (nm, na) = (muscles.len(), muscles.len() + reserves.len());
    let weights: Vec<f64> = muscles
        .iter()
        .map(|m| m.weight)
        .chain(reserves.iter().map(|r| r.weight))
        .collect();
    let kind = s.kind();
    let n = if kind == Kind::Qp { na } else { 2 * na };
    let mut pr = ConicProblem {
        n,
        q: vec![0.0; n],
        b: vec![0.0; nc],
        ..ConicProblem::default()
    };
    let (reserve_start, muscle_entries) = equality_rows(nc, muscles, reserves, &mut pr.a);
    let mut off_pattern = vec![true; nc * nm];
    muscle_entries
        .iter()
        .for_each(|&(i, j)| off_pattern[i * nc + j] = false);
    let off_pattern = (0..nc * nm).filter(|&k| off_pattern[k]).collect();
    let bounds = bound_rows(muscles, reserves);
    for (k, &(var, sign, rhs)) in bounds.iter().enumerate() {
        pr.a.push(nc + k, var, sign);
        pr.b.push(rhs);
    }
    let first_cone_row = cost_rows(kind, &weights, nc, bounds.len(), s.exponent, &mut pr);
    let layout = Layout {
        kind,
        muscle_entries,
        off_pattern,
        first_cone_row,
        reserve_start,
        bounds,
    };
    (layout, pr)
}
