//! Goals divided by a displacement: `G = I / D` with `I = T Σ_j q_j g(ζ_j)` and
//! `D = x_N[s] − x_0[s]`, for effort integrands `g = Σ_c w_c |u_c|^p` and output integrands
//! `g = Σ_k c_k y_k(ζ)`.
//!
//! ```text
//! ∂G/∂ζ_j = T q_j ∇g_j / D          ∂G/∂T = Σ_j q_j g_j / D        ∂G/∂D = −I / D²
//! ∂²G/∂ζ_j∂D = −T q_j ∇g_j / D²     ∂²G/∂T∂D = −Σ_j q_j g_j / D²   ∂²G/∂D² = 2 I / D³
//! ```
//!
//! The terms that stay within one point (`∂²/∂ζ²`, `∂²/∂ζ∂T`) go through the point Hessians
//! with the integrand weight scaled by `1/D`; this file adds the couplings with `D`. An
//! effort's `∇g_j` is analytic and touches its controls only. An output integrand's,
//! `Σ_k c_k ∇y_k`, may touch every input of the point: the structured point Hessians have the
//! outputs' Jacobian at hand and store it per point; otherwise a first-order pass over the
//! point's goals gives it.

use super::assemble::time_cols;
use super::collocation::{ThreadWorkspace, Workspace};
use super::layout::Layout;
use super::point::Outputs;
use super::Collocation;
use crate::ad::VectorFunction;
use crate::nlp::{EvalError, EvalResult, Sparsity};
use crate::ocp::{CheckedPhase, EffortTerm, Exponent, PhaseDynamics, PhaseTerms};

/// `g'_c(u) = w_c p |u|^{p−1} sign(u)`.
fn dg(e: &EffortTerm, w: f64, u: f64) -> f64 {
    match e.exponent {
        Exponent::Two => 2.0 * w * u,
        Exponent::Three => 3.0 * w * u * u.abs(),
    }
}

fn g(e: &EffortTerm, u: &[f64]) -> f64 {
    let p = match e.exponent {
        Exponent::Two => 2,
        Exponent::Three => 3,
    };
    e.controls
        .iter()
        .map(|&(c, w)| w * u[c].abs().powi(p))
        .sum()
}

/// `(x_N col, x_0 col)` of state `s`.
fn d_cols(l: &Layout, s: usize) -> (usize, usize) {
    (l.col(l.n_points - 1, s), l.col(0, s))
}

/// A divided goal: its integrand slot, its state and, for an effort, its term.
#[derive(Clone, Copy)]
struct Divided<'a> {
    slot: usize,
    state: usize,
    effort: Option<&'a EffortTerm>,
}

/// Every divided goal of `phase`, efforts first (slot order).
fn divided(phase: &CheckedPhase) -> impl Iterator<Item = Divided<'_>> {
    let efforts = phase.effort.iter().enumerate().filter_map(|(k, e)| {
        let state = e.divide_by?;
        Some(Divided {
            slot: k,
            state,
            effort: Some(e),
        })
    });
    let o0 = phase.effort.len() + phase.tracking.len();
    let outputs = phase
        .integrals
        .iter()
        .enumerate()
        .filter_map(move |(k, t)| {
            let state = t.divide_by?;
            Some(Divided {
                slot: o0 + k,
                state,
                effort: None,
            })
        });
    efforts.chain(outputs)
}

/// Hessian entries of the `D` couplings, appended in the order the values are written.
pub fn structure(l: &Layout, phase: &CheckedPhase, s: &mut Sparsity) {
    let mut push = |a: usize, b: usize| s.push(a.max(b), a.min(b));
    for d in divided(phase) {
        let (cn, c0) = d_cols(l, d.state);
        for j in 0..l.n_points {
            match d.effort {
                Some(e) => {
                    for &(c, _) in &e.controls {
                        push(l.col(j, l.nx + c), cn);
                        push(l.col(j, l.nx + c), c0);
                    }
                }
                None => {
                    for a in 0..l.nzeta() {
                        push(l.col(j, a), cn);
                        push(l.col(j, a), c0);
                    }
                }
            }
        }
        for (t, _) in time_cols(l) {
            push(t, cn);
            push(t, c0);
        }
        push(cn, cn);
        push(c0, c0);
        push(cn, c0);
    }
}

impl<D: PhaseDynamics, U: PhaseTerms> Collocation<D, U> {
    /// Entries per point of [`Workspace::div`]: `(g, ∇g)` per divided output integral.
    pub(super) fn divided_output_stride(&self) -> usize {
        let n = divided(&self.phase).filter(|d| d.effort.is_none()).count();
        n * (1 + self.layout.nzeta())
    }

    /// After the structured point Hessian of a point (leading size `n`, outputs in `t`):
    /// each divided output integral's `g = Σ c_i y_i` and `∇g = Σ c_i ∇y_i` into `out` (the
    /// point's [`Self::divided_output_stride`] entries of [`Workspace::div`]), so that
    /// [`Self::ratio_hessian`] needs no pass of its own over the points.
    pub(super) fn store_divided_outputs(&self, t: &ThreadWorkspace, out: &mut [f64], n: usize) {
        let nzeta = self.layout.nzeta();
        let o0 = self.phase.effort.len() + self.phase.tracking.len();
        let ds = divided(&self.phase).filter(|d| d.effort.is_none());
        for (d, o) in ds.zip(out.chunks_mut(1 + nzeta)) {
            o.fill(0.0);
            for &(i, c) in &self.phase.integrals[d.slot - o0].outputs {
                o[0] += c * t.y[i];
                for (a, v) in o[1..].iter_mut().enumerate() {
                    *v += c * t.yjac[i * n + a];
                }
            }
        }
    }

    /// `(g_j, ∇g_j)` of the `m`-th divided output integral at point `j`, as stored by the last
    /// Hessian's point pass (only when `ws.div_stored`).
    fn stored_output<'w>(&self, ws: &'w Workspace, m: usize, j: usize) -> &'w [f64] {
        let (stride, w) = (self.divided_output_stride(), 1 + self.layout.nzeta());
        let base = j * stride + m * w;
        &ws.div[base..base + w]
    }

    /// Multiplier of each integrand slot: `1/D` for divided goals, else 1.
    pub(super) fn slot_scales(&self, x: &[f64], scale: &mut [f64]) -> EvalResult {
        scale.fill(1.0);
        for d in divided(&self.phase) {
            let disp = self.displacement(x, d.state);
            if !(disp.abs() > 1e-12) {
                let name = self.layout.state_name(d.state);
                return Err(EvalError::new(format!(
                    "goal '{}': displacement of '{name}' is {disp}; it must stay positive",
                    self.phase.goal_names[self.slots[d.slot]]
                )));
            }
            scale[d.slot] = 1.0 / disp;
        }
        Ok(())
    }

    fn displacement(&self, x: &[f64], s: usize) -> f64 {
        let (cn, c0) = d_cols(&self.layout, s);
        x[cn] - x[c0]
    }

    /// `g_j` of a divided goal at point `j` (output integrands: the point's goals into `ws.gv`).
    fn integrand(&self, x: &[f64], d: Divided<'_>, j: usize, ws: &mut Workspace) -> f64 {
        let (l, nz) = (&self.layout, self.layout.nz());
        match d.effort {
            Some(e) => g(e, &x[j * nz + l.nx..(j + 1) * nz]),
            None => {
                let (ng, nzeta) = (self.dims.ng, l.nzeta());
                self.gather_point(x, j, &mut ws.zeta);
                self.point_fn(j, Outputs::Goals)
                    .eval(&ws.zeta[..nzeta], &mut ws.gv[..ng]);
                ws.gv[d.slot]
            }
        }
    }

    /// `(I, Σ_j q_j g_j)` of a divided goal at `x`.
    fn integral(&self, x: &[f64], d: Divided<'_>, ws: &mut Workspace) -> (f64, f64) {
        let (t0, tf) = self.times_of(x);
        let s: f64 = (0..self.layout.n_points)
            .map(|j| self.stencil.points[j].quad * self.integrand(x, d, j, ws))
            .sum();
        ((tf - t0) * s, s)
    }

    /// Add `∂G/∂D` of the divided goals to `grad`.
    pub(super) fn ratio_gradient(&self, x: &[f64], grad: &mut [f64], ws: &mut Workspace) {
        for d in divided(&self.phase) {
            let disp = self.displacement(x, d.state);
            let (i, _) = self.integral(x, d, ws);
            let (cn, c0) = d_cols(&self.layout, d.state);
            grad[cn] -= i / (disp * disp);
            grad[c0] += i / (disp * disp);
        }
    }

    /// Write the `D`-coupling Hessian values (times σ) from entry `e` on.
    pub(super) fn ratio_hessian(
        &self,
        x: &[f64],
        sigma: f64,
        v: &mut [f64],
        e: &mut usize,
        ws: &mut Workspace,
    ) {
        let (t0, tf) = self.times_of(x);
        let (l, nz) = (&self.layout, self.layout.nz());
        let (ng, nzeta) = (self.dims.ng, l.nzeta());
        let mut m = 0;
        for d in divided(&self.phase) {
            let disp = self.displacement(x, d.state);
            let stored = d.effort.is_none() && ws.div_stored;
            let (i, qs) = if stored {
                let qs: f64 = (0..l.n_points)
                    .map(|j| {
                        let g = self.stored_output(ws, m, j)[0];
                        self.stencil.points[j].quad * g
                    })
                    .sum();
                ((tf - t0) * qs, qs)
            } else {
                self.integral(x, d, ws)
            };
            let k = -sigma * (tf - t0) / (disp * disp);
            for j in 0..l.n_points {
                let q = self.stencil.points[j].quad;
                match d.effort {
                    Some(term) => {
                        for &(c, w) in &term.controls {
                            let h = k * q * dg(term, w, x[j * nz + l.nx + c]);
                            v[*e] = h;
                            v[*e + 1] = -h;
                            *e += 2;
                        }
                    }
                    None if stored => {
                        let gj = self.stored_output(ws, m, j);
                        for &ga in &gj[1..] {
                            let h = k * q * ga;
                            v[*e] = h;
                            v[*e + 1] = -h;
                            *e += 2;
                        }
                    }
                    None => {
                        self.gather_point(x, j, &mut ws.zeta);
                        let f = self.point_fn(j, Outputs::Goals);
                        let (gv, gj) = (&mut ws.gv[..ng], &mut ws.gj[..ng * nzeta]);
                        ws.ad.jacobian(&f, &ws.zeta[..nzeta], gv, gj);
                        for a in 0..nzeta {
                            let h = k * q * ws.gj[d.slot * nzeta + a];
                            v[*e] = h;
                            v[*e + 1] = -h;
                            *e += 2;
                        }
                    }
                }
            }
            for (_, sign) in time_cols(l) {
                let h = -sigma * sign * qs / (disp * disp);
                v[*e] = h;
                v[*e + 1] = -h;
                *e += 2;
            }
            let h = 2.0 * sigma * i / (disp * disp * disp);
            v[*e..*e + 3].copy_from_slice(&[h, h, -h]);
            *e += 3;
            m += usize::from(d.effort.is_none());
        }
    }
}
