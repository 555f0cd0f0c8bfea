//! [`Nlp`] for [`Collocation`]: bounds, values and the fill of the declared sparse
//! derivatives (the per-point work is in `eval.rs`).

use super::assemble::JacSrc;
use super::Collocation;
use crate::nlp::{EvalError, EvalResult, Nlp, NlpScaling, Sparsity};
use crate::ocp::{PhaseDynamics, PhaseTerms};

impl<D: PhaseDynamics, U: PhaseTerms> Nlp for Collocation<D, U> {
    fn num_variables(&self) -> usize {
        self.layout.n_vars
    }
    fn num_constraints(&self) -> usize {
        self.layout.n_rows
    }
    fn variable_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        for i in 0..self.layout.n_vars {
            let b = self.variable_bound(i);
            (lo[i], hi[i]) = (b.lo, b.hi);
        }
    }
    fn constraint_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        let l = &self.layout;
        lo[..l.n_rows].fill(0.0);
        hi[..l.n_rows].fill(0.0);
        for j in 0..l.n_points {
            for (k, (_, b)) in self.phase.path.iter().enumerate() {
                let r = l.point_row(j) + l.nr + k;
                (lo[r], hi[r]) = (b.lo, b.hi);
            }
        }
        for (k, row) in self.phase.rows.iter().enumerate() {
            let r = l.linear_row() + k;
            (lo[r], hi[r]) = (row.bounds.lo, row.bounds.hi);
        }
    }
    fn initial_guess(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.guess);
    }
    fn objective(&mut self, x: &[f64]) -> EvalResult<f64> {
        let mut ws = std::mem::take(&mut self.ws);
        let r = self.fill_goals(x, &mut ws);
        let j: f64 = ws.goals.iter().sum();
        self.ws = ws;
        r?;
        if j.is_finite() {
            Ok(j)
        } else {
            Err(EvalError::new("non-finite objective"))
        }
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> EvalResult {
        let mut ws = std::mem::take(&mut self.ws);
        let r = self.gradient_ws(x, grad, &mut ws);
        self.ws = ws;
        r
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        let mut ws = std::mem::take(&mut self.ws);
        let r = self.eval_points(x, false, &mut ws);
        self.ws = ws;
        r?;
        let (t0, tf) = self.times_of(x);
        let (l, m) = (&self.layout, self.dims.m_con);
        let fv = &self.ws.fv;
        for (bi, b) in self.stencil.blocks.iter().enumerate() {
            for i in 0..l.nx {
                let xs: f64 = b.x.iter().map(|&(j, a)| a * x[l.col(j, i)]).sum();
                let fs: f64 = b.f.iter().map(|&(j, c)| c * fv[j * m + i]).sum();
                g[bi * l.nx + i] = xs + (tf - t0) * fs;
            }
        }
        for j in 0..l.n_points {
            let r = l.point_row(j);
            g[r..r + m - l.nx].copy_from_slice(&fv[j * m + l.nx..(j + 1) * m]);
        }
        for (k, row) in self.phase.rows.iter().enumerate() {
            g[l.linear_row() + k] = self.expr(x, &row.expr);
        }
        let nx = l.nx;
        for (r, a, m, b, i) in l.midpoint_control_rows() {
            let u = |j: usize| x[l.col(j, nx + i)];
            g[r] = u(m) - 0.5 * (u(a) + u(b));
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Sparsity {
        self.jac.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> EvalResult {
        let mut ws = std::mem::take(&mut self.ws);
        let r = self.eval_points(x, true, &mut ws);
        self.ws = ws;
        r?;
        let (t0, tf) = self.times_of(x);
        let (m, nzeta) = (self.dims.m_con, self.layout.nzeta());
        let (fv, jv) = (&self.ws.fv, &self.ws.jv);
        for (v, src) in values.iter_mut().zip(&self.jac_src) {
            *v = match *src {
                JacSrc::Point {
                    point,
                    row,
                    a,
                    coeff,
                    times_t,
                    alpha,
                } => {
                    let (p, r, a) = (point as usize, row as usize, a as usize);
                    let s = if times_t { coeff * (tf - t0) } else { coeff };
                    s * jv[(p * m + r) * nzeta + a] + alpha
                }
                JacSrc::Const(c) => c,
                JacSrc::Time { block, i, sign } => {
                    let b = &self.stencil.blocks[block as usize];
                    let i = i as usize;
                    sign * b.f.iter().map(|&(j, c)| c * fv[j * m + i]).sum::<f64>()
                }
            };
        }
        Ok(())
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Sparsity {
        self.hess.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        v: &mut [f64],
    ) -> EvalResult {
        let mut ws = std::mem::take(&mut self.ws);
        let r = self.hessian_ws(x, sigma, lambda, v, &mut ws);
        self.ws = ws;
        r
    }
    fn scaling(&self) -> Option<NlpScaling> {
        if !self.settings.scale_variables {
            return None;
        }
        let variables = (0..self.layout.n_vars)
            .map(|i| {
                let b = self.variable_bound(i);
                let w = b.hi - b.lo;
                if w.is_finite() && w > 0.0 {
                    1.0 / w
                } else {
                    1.0
                }
            })
            .collect();
        Some(NlpScaling {
            objective: 1.0,
            variables,
            constraints: vec![1.0; self.layout.n_rows],
        })
    }
    fn variable_name(&self, i: usize) -> String {
        self.layout.variable_name(i)
    }
    fn constraint_name(&self, j: usize) -> String {
        self.layout.constraint_name(j)
    }
}
