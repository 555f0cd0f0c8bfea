//! One static-optimisation frame as a smooth NLP for Ipopt, the independent solver the
//! Clarabel (QP / power cone) frames are checked against:
//!
//! ```text
//! min Σₖ wₖ |xₖ|ᵖ   s.t.  M x = τ − R Fᵖ,   bounds on x = (a, c)
//! ```
//!
//! with `M = [R diag(Fᵃ) | B diag(F°)]` (B: a coordinate reserve's unit column or a per-frame
//! reserve column).
#![allow(clippy::needless_range_loop)] // index loops mirror the maths

use sinew::nlp::{EvalResult, Nlp, Sparsity};
use sinew::tools::static_opt::trial::FrameData;
use sinew::tools::static_opt::{Reserve, ReserveAction, SoMuscle};

/// One static-optimisation frame as a smooth NLP with exact derivatives.
pub struct FrameNlp {
    p: f64,
    nc: usize,
    w: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Dense M, column-major nc × na.
    m: Vec<f64>,
    b: Vec<f64>,
}

impl FrameNlp {
    /// The frame `f` of a problem with these muscles and reserves, cost exponent `p`.
    pub fn new(muscles: &[SoMuscle], reserves: &[Reserve], f: &FrameData, p: f64) -> Self {
        let (nc, nm) = (f.tau.len(), muscles.len());
        let na = nm + reserves.len();
        let mut m = vec![0.0; nc * na];
        for i in 0..nm {
            for j in 0..nc {
                m[i * nc + j] = f.moment_arms[i * nc + j] * f.active_force[i];
            }
        }
        for (r, res) in reserves.iter().enumerate() {
            let col = &mut m[(nm + r) * nc..(nm + r + 1) * nc];
            match res.action {
                ReserveAction::Coordinate(j) => col[j] = res.optimal_force,
                ReserveAction::PerFrame => {
                    let given = f
                        .reserve_columns
                        .as_ref()
                        .expect("per-frame reserve columns");
                    for (c, g) in col.iter_mut().zip(&given[r * nc..(r + 1) * nc]) {
                        *c = g * res.optimal_force;
                    }
                }
            }
        }
        let b = (0..nc)
            .map(|j| {
                let passive: f64 = (0..nm)
                    .map(|i| f.moment_arms[i * nc + j] * f.passive_force[i])
                    .sum();
                f.tau[j] - passive
            })
            .collect();
        let weights = muscles.iter().map(|m| m.weight);
        let lo = muscles.iter().map(|m| m.min_activation);
        let hi = muscles.iter().map(|m| m.max_activation);
        Self {
            p,
            nc,
            w: weights.chain(reserves.iter().map(|r| r.weight)).collect(),
            lo: lo.chain(reserves.iter().map(|r| r.min_control)).collect(),
            hi: hi.chain(reserves.iter().map(|r| r.max_control)).collect(),
            m,
            b,
        }
    }
}

impl Nlp for FrameNlp {
    fn num_variables(&self) -> usize {
        self.w.len()
    }
    fn num_constraints(&self) -> usize {
        self.nc
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for k in 0..self.w.len() {
            lower[k] = self.lo[k].max(-1e19);
            upper[k] = self.hi[k].min(1e19);
        }
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.b);
        upper.copy_from_slice(&self.b);
    }
    fn initial_guess(&self, x: &mut [f64]) {
        x.iter_mut().for_each(|v| *v = 0.1);
    }
    fn objective(&mut self, x: &[f64]) -> EvalResult<f64> {
        Ok(x.iter()
            .zip(&self.w)
            .map(|(v, w)| w * v.abs().powf(self.p))
            .sum())
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        for k in 0..x.len() {
            g[k] = (self.p * self.w[k] * x[k].abs().powf(self.p - 1.0)).copysign(x[k]);
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g.iter_mut().for_each(|v| *v = 0.0);
        for (k, xk) in x.iter().enumerate() {
            for j in 0..self.nc {
                g[j] += self.m[k * self.nc + j] * xk;
            }
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Sparsity {
        let mut s = Sparsity::new();
        for k in 0..self.w.len() {
            for j in 0..self.nc {
                s.push(j, k);
            }
        }
        s
    }
    fn jacobian_values(&mut self, _x: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&self.m);
        Ok(())
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Sparsity {
        let mut s = Sparsity::new();
        (0..self.w.len()).for_each(|k| s.push(k, k));
        s
    }
    fn hessian_values(&mut self, x: &[f64], sigma: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        let p = self.p;
        for k in 0..x.len() {
            v[k] = sigma * p * (p - 1.0) * self.w[k] * x[k].abs().powf(p - 2.0);
        }
        Ok(())
    }
}
