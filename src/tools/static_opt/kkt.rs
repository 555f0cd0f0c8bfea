//! First-order optimality (KKT) residuals of a frame, in the *original* variables — an
//! independent check of the QP/LP/power-cone reformulation.
//!
//! With `f(x) = Σₖ wₖ |xₖ|ᵖ` over the actuators `x = (a, c)`, equality rows `M x = b_eq`
//! (M = [R·diag(Fᵃ) | B·diag(F°)], b_eq = τ − R Fᵖ) and bound rows `σ_l x_{v_l} ≤ β_l`,
//! Clarabel's multipliers `z_eq` (free) and `z_l ≥ 0` must satisfy
//!
//! ```text
//! ∇f(x) + Mᵀ z_eq + Σ_l σ_l z_l e_{v_l} = 0          (stationarity, cost units)
//! M x = b_eq,  σ_l x_{v_l} ≤ β_l                      (primal feasibility)
//! z_l (β_l − σ_l x_{v_l}) = 0,  z_l ≥ 0               (complementarity, dual sign)
//! ```
//!
//! Stationarity, complementarity and dual sign are in cost units and are divided by the
//! gradient scale `g = max(‖∇f(x)‖∞, 1e-300)` for the scaled measure: with p = 20 and
//! a ≈ 0.2 the whole gradient is ~1e-12, so an absolute threshold would accept anything.
//!
//! The power-cone duals are not used: the gradient `p wₖ |xₖ|^(p−1) sign xₖ` replaces them,
//! so a small residual shows the cone solution is a KKT point of the original problem.
#![allow(clippy::needless_range_loop)] // index loops mirror the maths

use super::{ReserveAction, StaticOptimization};

/// Residuals of each optimality condition (0 at an exact optimum).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct KktResidual {
    /// ‖∇f + Mᵀz_eq + bound terms‖∞ (cost units).
    pub stationarity: f64,
    /// ‖∇f‖∞, the scale of the dual residuals.
    pub gradient_scale: f64,
    /// ‖M x − b_eq‖∞ (N·m or N).
    pub primal: f64,
    /// `primal / max(1, ‖b_eq‖∞)`.
    pub primal_scaled: f64,
    /// Largest bound violation.
    pub bounds: f64,
    /// max_l |z_l (β_l − σ_l x)|.
    pub complementarity: f64,
    /// max_l max(−z_l, 0).
    pub dual_sign: f64,
}

impl KktResidual {
    /// The largest residual with the primal one scaled: the number compared with 1e-7.
    pub fn max_scaled(&self) -> f64 {
        let g = self.gradient_scale.max(1e-300);
        (self.stationarity / g)
            .max(self.primal_scaled)
            .max(self.bounds)
            .max(self.complementarity / g)
            .max(self.dual_sign / g)
    }
}

/// The conic solution and the frame's data.
pub(crate) struct Solution<'a> {
    pub(crate) x: &'a [f64],
    /// Multipliers of the equality rows.
    pub(crate) z: &'a [f64],
    /// Multipliers of the bound rows (order of `Layout::bounds`).
    pub(crate) z_bounds: &'a [f64],
    pub(crate) a_vals: &'a [f64],
    pub(crate) b: &'a [f64],
}

/// `work[..na] = Mᵀ z_eq` (`work[na..na + nc]` is scratch); returns ‖M x − b_eq‖∞ and
/// ‖b_eq‖∞.
fn equality_terms(so: &StaticOptimization, s: &Solution, work: &mut [f64]) -> (f64, f64) {
    let (nc, nm, na) = (so.nc(), so.nm(), so.nm() + so.nr());
    let lay = &so.layout;
    let (mtz, row) = work.split_at_mut(na);
    let row = &mut row[..nc];
    mtz.iter_mut().for_each(|w| *w = 0.0);
    for (j, r) in row.iter_mut().enumerate() {
        *r = -s.b[j];
    }
    for (k, &(i, j)) in lay.muscle_entries.iter().enumerate() {
        mtz[i] += s.a_vals[k] * s.z[j];
        row[j] += s.a_vals[k] * s.x[i];
    }
    for (k, res) in so.reserves.iter().enumerate() {
        let (st, x) = (lay.reserve_start[k], s.x[nm + k]);
        match res.action {
            ReserveAction::Coordinate(c) => {
                mtz[nm + k] = s.a_vals[st] * s.z[c];
                row[c] += s.a_vals[st] * x;
            }
            ReserveAction::PerFrame => {
                for j in 0..nc {
                    mtz[nm + k] += s.a_vals[st + j] * s.z[j];
                    row[j] += s.a_vals[st + j] * x;
                }
            }
        }
    }
    let worst = row.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let bmax = s.b[..nc].iter().fold(0.0f64, |m, b| m.max(b.abs()));
    (worst, bmax)
}

/// KKT residuals of the frame held in `s`; `work` has at least nm + nr + nc entries.
pub(crate) fn residual(so: &StaticOptimization, s: &Solution, work: &mut [f64]) -> KktResidual {
    let (primal, bmax) = equality_terms(so, s, work);
    let mut out = KktResidual {
        primal,
        primal_scaled: primal / bmax.max(1.0),
        ..KktResidual::default()
    };
    for (l, &(v, sign, _)) in so.layout.bounds.iter().enumerate() {
        let (z, rhs) = (s.z_bounds[l], s.b[so.nc() + l]);
        work[v] += sign * z;
        let slack = rhs - sign * s.x[v];
        out.bounds = out.bounds.max(-slack);
        out.complementarity = out.complementarity.max((z * slack).abs());
        out.dual_sign = out.dual_sign.max(-z);
    }
    let p = so.exponent();
    let weights = so.muscles.iter().map(|m| m.weight);
    let weights = weights.chain(so.reserves.iter().map(|r| r.weight));
    for (k, w) in weights.enumerate() {
        let x = s.x[k];
        let grad = (p * w * super::pow_nonneg(x.abs(), p - 1.0)).copysign(x);
        out.gradient_scale = out.gradient_scale.max(grad.abs());
        let r = if p == 1.0 && x.abs() < 1e-9 {
            // Subdifferential of w|x| at 0 is [−w, w].
            (work[k].abs() - w).max(0.0)
        } else {
            grad + work[k]
        };
        out.stationarity = out.stationarity.max(r.abs());
    }
    out
}
