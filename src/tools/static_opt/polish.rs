//! Newton polish of a frame's interior-point solution on the original smooth problem.
//!
//! Why: in the power-cone form the epigraph variables `tₖ ≥ |xₖ|ᵖ` of weakly activated muscles
//! are tiny (a = 0.01, p = 3 → t = 1e-6), so Clarabel's final barrier parameter μ is large
//! relative to them and the activations carry relative errors ~μ/t (KKT residuals ~1e-4 at
//! 1e-9 tolerances). With the active bounds taken from Clarabel (a bound is active if its
//! multiplier exceeds its slack), the remaining KKT system
//!
//! ```text
//! p wₖ |xₖ|^(p−1) sign xₖ + (Mᵀλ)ₖ = 0   (k free),     M x = b_eq
//! ```
//!
//! is solved by Newton's method with the Schur complement `(M_F H_F⁻¹ M_Fᵀ) Δλ = …`,
//! `H = diag(p(p−1) wₖ |xₖ|^(p−2))` (an `nc × nc` SPD solve, Cholesky in place). The polished
//! point is accepted only if free variables stay within bounds, the implied bound multipliers
//! are ≥ 0 and the KKT residual decreased; otherwise Clarabel's point is kept. No allocation.
//!
//! Warm start: the same Newton/active-set iteration also runs *before* Clarabel, from the
//! previous frame's solution, multipliers and active bounds ([`Warm`]). Consecutive frames of
//! a trial differ little (1 ms apart), so it usually lands on the new frame's KKT point in
//! 1–4 Newton steps (p = 2: one step, the KKT system is linear). The problem is strictly
//! convex (p > 1, w > 0), so a point passing the KKT check is *the* optimum, the same one
//! Clarabel plus the polish would return; a frame that fails the check goes to Clarabel.
#![allow(clippy::needless_range_loop)] // index loops mirror the maths

use super::StaticOptimization;

/// Buffers of the polish (sized at setup).
#[derive(Clone, Debug)]
pub(crate) struct Polish {
    pub(crate) x: Vec<f64>,
    pub(crate) lam: Vec<f64>,
    pub(crate) zb: Vec<f64>,
    m: Vec<f64>,
    k: Vec<f64>,
    rhs: Vec<f64>,
    rd: Vec<f64>,
    h: Vec<f64>,
    fixed: Vec<bool>,
}

/// The last accepted solution of a workspace: the start of the next frame's warm solve.
#[derive(Clone, Debug)]
pub(crate) struct Warm {
    x: Vec<f64>,
    lam: Vec<f64>,
    /// Bound rows (order of `Layout::bounds`) active at the solution.
    active: Vec<bool>,
    valid: bool,
}

impl Warm {
    pub(crate) fn new(nc: usize, na: usize, nb: usize) -> Self {
        Self {
            x: vec![0.0; na],
            lam: vec![0.0; nc],
            active: vec![false; nb],
            valid: false,
        }
    }

    /// Keep `(x, λ, bound multipliers)` of a solved frame with bound right-hand sides `rhs`
    /// (`b[nc..]`); a bound is active if its multiplier exceeds its slack (as
    /// `guess_active`).
    pub(crate) fn store(
        &mut self,
        bounds: &[(usize, f64, f64)],
        (x, lam, zb): (&[f64], &[f64], &[f64]),
        rhs: &[f64],
    ) {
        let na = self.x.len();
        self.x.copy_from_slice(&x[..na]);
        self.lam.copy_from_slice(lam);
        for (l, &(v, sign, _)) in bounds.iter().enumerate() {
            self.active[l] = zb[l] > rhs[l] - sign * x[v];
        }
        self.valid = self.x.iter().chain(&self.lam).all(|v| v.is_finite());
    }
}

impl Polish {
    pub(crate) fn new(nc: usize, na: usize, nb: usize) -> Self {
        Self {
            x: vec![0.0; na],
            lam: vec![0.0; nc],
            zb: vec![0.0; nb],
            m: vec![0.0; nc * na],
            k: vec![0.0; nc * nc],
            rhs: vec![0.0; nc],
            rd: vec![0.0; na],
            h: vec![0.0; na],
            fixed: vec![false; na],
        }
    }
}

/// In-place Cholesky solve of the SPD `n × n` matrix `k` (row-major) with `rhs`; false if not
/// positive definite.
fn cholesky_solve(k: &mut [f64], rhs: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = k[j * n + j];
        for p in 0..j {
            d -= k[j * n + p] * k[j * n + p];
        }
        if !(d > 1e-300) {
            return false;
        }
        let d = d.sqrt();
        k[j * n + j] = d;
        for i in j + 1..n {
            let mut v = k[i * n + j];
            for p in 0..j {
                v -= k[i * n + p] * k[j * n + p];
            }
            k[i * n + j] = v / d;
        }
    }
    for i in 0..n {
        let s: f64 = (0..i).map(|p| k[i * n + p] * rhs[p]).sum();
        rhs[i] = (rhs[i] - s) / k[i * n + i];
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|p| k[p * n + i] * rhs[p]).sum();
        rhs[i] = (rhs[i] - s) / k[i * n + i];
    }
    true
}

impl StaticOptimization {
    /// Dense M (nc × na, column-major) from A's per-frame entries.
    fn dense_m(&self, a_vals: &[f64], m: &mut [f64]) {
        let (nc, nm) = (self.nc(), self.nm());
        m.iter_mut().for_each(|v| *v = 0.0);
        for (k, &(i, j)) in self.layout.muscle_entries.iter().enumerate() {
            m[i * nc + j] = a_vals[k];
        }
        for (r, res) in self.reserves.iter().enumerate() {
            let (st, col) = (self.layout.reserve_start[r], (nm + r) * nc);
            match res.action {
                super::ReserveAction::Coordinate(j) => m[col + j] = a_vals[st],
                super::ReserveAction::PerFrame => {
                    m[col..col + nc].copy_from_slice(&a_vals[st..st + nc]);
                }
            }
        }
    }

    fn weight(&self, k: usize) -> f64 {
        let nm = self.nm();
        if k < nm {
            self.muscles[k].weight
        } else {
            self.reserves[k - nm].weight
        }
    }

    /// Fix actuators whose bound multiplier exceeds its slack at that bound.
    fn guess_active(&self, pol: &mut Polish, z_bounds: &[f64], b: &[f64]) {
        pol.fixed.iter_mut().for_each(|f| *f = false);
        for (l, &(v, sign, _)) in self.layout.bounds.iter().enumerate() {
            let rhs = b[self.nc() + l];
            let slack = rhs - sign * pol.x[v];
            if z_bounds[l] > slack {
                pol.fixed[v] = true;
                pol.x[v] = sign * rhs;
            }
        }
    }

    /// One Newton step; `None` if the Schur complement is singular, else the largest |Δx|
    /// relative to max(1, |x|).
    fn newton_step(&self, pol: &mut Polish, b: &[f64]) -> Option<f64> {
        let (nc, p) = (self.nc(), self.exponent());
        let na = pol.x.len();
        for k in 0..na {
            let (x, w) = (pol.x[k], self.weight(k));
            let col = &pol.m[k * nc..(k + 1) * nc];
            let mtl: f64 = col.iter().zip(&pol.lam).map(|(a, l)| a * l).sum();
            pol.rd[k] = (p * w * super::pow_nonneg(x.abs(), p - 1.0)).copysign(x) + mtl;
            pol.h[k] = p * (p - 1.0) * w * super::pow_nonneg(x.abs(), p - 2.0);
        }
        for j in 0..nc {
            pol.rhs[j] = -b[j];
            for k in 0..na {
                pol.rhs[j] += pol.m[k * nc + j] * pol.x[k];
            }
        }
        pol.k.iter_mut().for_each(|v| *v = 0.0);
        for k in (0..na).filter(|&k| !pol.fixed[k]) {
            let (col, hk) = (&pol.m[k * nc..(k + 1) * nc], pol.h[k]);
            if !(hk > 0.0 && hk.is_finite()) {
                return None;
            }
            // Columns are sparse (a muscle spans one to three coordinates): skip zeros.
            for i in (0..nc).filter(|&i| col[i] != 0.0) {
                let ci = col[i] / hk;
                pol.rhs[i] -= ci * pol.rd[k];
                for j in (0..nc).filter(|&j| col[j] != 0.0) {
                    pol.k[i * nc + j] += ci * col[j];
                }
            }
        }
        if !cholesky_solve(&mut pol.k, &mut pol.rhs, nc) {
            return None;
        }
        let mut step = 0.0f64;
        for k in (0..na).filter(|&k| !pol.fixed[k]) {
            let col = &pol.m[k * nc..(k + 1) * nc];
            let mtd: f64 = col.iter().zip(&pol.rhs).map(|(a, l)| a * l).sum();
            let dx = (pol.rd[k] + mtd) / pol.h[k];
            step = step.max(dx.abs() / pol.x[k].abs().max(1.0));
            pol.x[k] -= dx;
        }
        pol.lam.iter_mut().zip(&pol.rhs).for_each(|(l, d)| *l += d);
        Some(step)
    }

    /// Implied bound multipliers of the fixed actuators. Frees a fixed actuator whose
    /// multiplier is negative and fixes a free one that left its bounds; true if nothing
    /// changed (the active set is consistent).
    fn update_active_set(&self, pol: &mut Polish, b: &[f64]) -> bool {
        let (nc, p) = (self.nc(), self.exponent());
        let mut consistent = true;
        for (l, &(v, sign, _)) in self.layout.bounds.iter().enumerate() {
            let rhs = b[nc + l];
            pol.zb[l] = 0.0;
            let at_bound = (sign * pol.x[v] - rhs).abs() <= 1e-15 * rhs.abs().max(1.0);
            if !pol.fixed[v] {
                if sign * pol.x[v] > rhs + 1e-12 {
                    pol.fixed[v] = true;
                    pol.x[v] = sign * rhs;
                    consistent = false;
                }
                continue;
            }
            if !at_bound {
                continue; // the other bound of the same actuator
            }
            let x = pol.x[v];
            let col = &pol.m[v * nc..(v + 1) * nc];
            let mtl: f64 = col.iter().zip(&pol.lam).map(|(a, l)| a * l).sum();
            let g = (p * self.weight(v) * super::pow_nonneg(x.abs(), p - 1.0)).copysign(x);
            pol.zb[l] = -sign * (g + mtl);
            if pol.zb[l] < -1e-10 {
                pol.fixed[v] = false;
                consistent = false;
            }
        }
        consistent
    }

    /// Polish from Clarabel's `(x, z_eq, z_bounds)`; true if `pol` holds an accepted point
    /// (at most 6 active-set rounds of up to 30 Newton steps, stopping at |Δx| < 1e-14).
    pub(crate) fn polish(
        &self,
        pol: &mut Polish,
        a_vals: &[f64],
        b: &[f64],
        (x, z_eq, z_bounds): (&[f64], &[f64], &[f64]),
    ) -> bool {
        if self.exponent() == 1.0 {
            return false;
        }
        let na = pol.x.len();
        pol.x.copy_from_slice(&x[..na]);
        self.dense_m(a_vals, &mut pol.m);
        self.guess_active(pol, z_bounds, b);
        self.newton_active_set(pol, b, &x[..na], z_eq)
    }

    /// The same iteration started from the previous frame's solution and active bounds
    /// (placed on this frame's bounds); true if `pol` holds a consistent point, which the
    /// caller must still check against `kkt_tolerance`.
    pub(crate) fn polish_warm(
        &self,
        pol: &mut Polish,
        a_vals: &[f64],
        b: &[f64],
        w: &Warm,
    ) -> bool {
        if self.exponent() == 1.0 || !w.valid {
            return false;
        }
        let nc = self.nc();
        pol.x.copy_from_slice(&w.x);
        self.dense_m(a_vals, &mut pol.m);
        pol.fixed.iter_mut().for_each(|f| *f = false);
        for (l, &(v, sign, _)) in self.layout.bounds.iter().enumerate() {
            if w.active[l] {
                pol.fixed[v] = true;
                pol.x[v] = sign * b[nc + l];
            }
        }
        self.newton_active_set(pol, b, &w.x, &w.lam)
    }

    /// Newton steps with the active set of `pol.fixed`, free variables restarted from `x0`
    /// and multipliers from `lam0` after each active-set change.
    fn newton_active_set(&self, pol: &mut Polish, b: &[f64], x0: &[f64], lam0: &[f64]) -> bool {
        let na = pol.x.len();
        for _ in 0..6 {
            pol.lam.copy_from_slice(lam0);
            for k in (0..na).filter(|&k| !pol.fixed[k]) {
                pol.x[k] = x0[k];
            }
            for _ in 0..30 {
                match self.newton_step(pol, b) {
                    None => return false,
                    Some(step) if step < 1e-14 => break,
                    Some(_) => {}
                }
            }
            if self.update_active_set(pol, b) {
                return pol.x.iter().all(|v| v.is_finite());
            }
        }
        false
    }
}
