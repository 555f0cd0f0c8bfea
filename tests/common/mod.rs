//! Small NLPs with known optima shared by the integration tests.
#![allow(dead_code)]

pub mod cli;
pub mod shared;
pub mod so_nlp;

use sinew::nlp::{EvalResult, Nlp, Sparsity};

/// Hock–Schittkowski problem 71: min x1 x4 (x1+x2+x3) + x3 subject to x1x2x3x4 ≥ 25,
/// Σ xi² = 40, 1 ≤ x ≤ 5, from x0 = (1, 5, 5, 1). Optimum f* = 17.0140173 at
/// x* ≈ (1, 4.743, 3.821, 1.379) (Hock & Schittkowski 1981).
#[derive(Default)]
pub struct Hs071 {
    /// Add this to Jacobian entry (row 0, col 2) to test the derivative checker.
    pub jacobian_error: f64,
    /// Return NaN from the objective.
    pub nan_objective: bool,
}

impl Nlp for Hs071 {
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(1.0);
        hi.fill(5.0);
    }
    fn constraint_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo.copy_from_slice(&[25.0, 40.0]);
        hi.copy_from_slice(&[f64::INFINITY, 40.0]);
    }
    fn initial_guess(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 5.0, 5.0, 1.0]);
    }
    fn objective(&mut self, x: &[f64]) -> EvalResult<f64> {
        if self.nan_objective {
            return Ok(f64::NAN);
        }
        Ok(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
        Ok(())
    }
    fn jacobian_structure(&self) -> Sparsity {
        Sparsity::dense(2, 4)
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> EvalResult {
        v[0] = x[1] * x[2] * x[3];
        v[1] = x[0] * x[2] * x[3];
        v[2] = x[0] * x[1] * x[3] + self.jacobian_error;
        v[3] = x[0] * x[1] * x[2];
        for j in 0..4 {
            v[4 + j] = 2.0 * x[j];
        }
        Ok(())
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Sparsity {
        Sparsity::dense_lower(4)
    }
    fn hessian_values(&mut self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> EvalResult {
        // Lower triangle row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        v[0] = s * 2.0 * x[3] + 2.0 * l[1];
        v[1] = s * x[3] + l[0] * x[2] * x[3];
        v[2] = 2.0 * l[1];
        v[3] = s * x[3] + l[0] * x[1] * x[3];
        v[4] = l[0] * x[0] * x[3];
        v[5] = 2.0 * l[1];
        v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
        v[7] = s * x[0] + l[0] * x[0] * x[2];
        v[8] = s * x[0] + l[0] * x[0] * x[1];
        v[9] = 2.0 * l[1];
        Ok(())
    }
    fn variable_name(&self, i: usize) -> String {
        format!("x{}", i + 1)
    }
    fn constraint_name(&self, j: usize) -> String {
        ["product >= 25", "sum of squares = 40"][j].to_string()
    }
}

/// Extended Rosenbrock in n variables, unconstrained, minimum 0 at x = 1, from x = -1.2, 1, ...
pub struct Rosenbrock {
    pub n: usize,
    /// Panic inside the gradient (tests that panics never cross the FFI boundary).
    pub panic_in_gradient: bool,
}

impl Nlp for Rosenbrock {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, _lo: &mut [f64], _hi: &mut [f64]) {}
    fn constraint_bounds(&self, _lo: &mut [f64], _hi: &mut [f64]) {}
    fn initial_guess(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = if i % 2 == 0 { -1.2 } else { 1.0 };
        }
    }
    fn objective(&mut self, x: &[f64]) -> EvalResult<f64> {
        Ok((0..self.n - 1)
            .map(|i| 100.0 * (x[i + 1] - x[i] * x[i]).powi(2) + (1.0 - x[i]).powi(2))
            .sum())
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        if self.panic_in_gradient {
            panic!("deliberate panic in gradient");
        }
        g.fill(0.0);
        for i in 0..self.n - 1 {
            let r = x[i + 1] - x[i] * x[i];
            g[i] += -400.0 * r * x[i] - 2.0 * (1.0 - x[i]);
            g[i + 1] += 200.0 * r;
        }
        Ok(())
    }
    fn constraints(&mut self, _x: &[f64], _g: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn jacobian_structure(&self) -> Sparsity {
        Sparsity::new()
    }
    fn jacobian_values(&mut self, _x: &[f64], _v: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Sparsity {
        let mut s = Sparsity::new();
        for i in 0..self.n {
            s.push(i, i);
            if i > 0 {
                s.push(i, i - 1);
            }
        }
        s
    }
    fn hessian_values(&mut self, x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        let mut k = 0;
        for i in 0..self.n {
            let mut d = 0.0;
            if i + 1 < self.n {
                d += 1200.0 * x[i] * x[i] - 400.0 * x[i + 1] + 2.0;
            }
            if i > 0 {
                d += 200.0;
            }
            v[k] = s * d;
            k += 1;
            if i > 0 {
                v[k] = s * -400.0 * x[i - 1];
                k += 1;
            }
        }
        Ok(())
    }
}

/// x² + y² ≤ 1 and x + y ≥ 3: no feasible point.
pub struct Infeasible;

impl Nlp for Infeasible {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, _lo: &mut [f64], _hi: &mut [f64]) {}
    fn constraint_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo.copy_from_slice(&[f64::NEG_INFINITY, 3.0]);
        hi.copy_from_slice(&[1.0, f64::INFINITY]);
    }
    fn initial_guess(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.5, 0.5]);
    }
    fn objective(&mut self, x: &[f64]) -> EvalResult<f64> {
        Ok(x[0] + 2.0 * x[1])
    }
    fn gradient(&mut self, _x: &[f64], g: &mut [f64]) -> EvalResult {
        g.copy_from_slice(&[1.0, 2.0]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = x[0] * x[0] + x[1] * x[1];
        g[1] = x[0] + x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Sparsity {
        Sparsity::dense(2, 2)
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1], 1.0, 1.0]);
        Ok(())
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> Sparsity {
        let mut s = Sparsity::new();
        s.push(0, 0);
        s.push(1, 1);
        s
    }
    fn hessian_values(&mut self, _x: &[f64], _s: f64, l: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&[2.0 * l[0], 2.0 * l[0]]);
        Ok(())
    }
}
