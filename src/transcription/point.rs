//! The function evaluated at each collocation point, generic over the scalar so that
//! [`crate::ad`] differentiates it: inputs `ζ = (x, u, p)`, outputs (by [`Outputs`])
//!
//! ```text
//! [ f(x,u,p) (nx) | F(x, f, u, p) (nr) | c(x,u,p) (npath) | integrands g (ng) ]
//! ```
//!
//! Integrands: one per effort goal `Σ c_j |u_j|^p`, one per tracking goal
//! `Σ c_i (x_i − r_i(t_j))²` (reference values sampled once at the point's time), one per
//! output integral `Σ c_k y_k`, then the user's [`PhaseTerms::integrands`]. The point
//! function allocates nothing.

use crate::ad::VectorFunction;
use crate::ocp::{CheckedPhase, Exponent, PhaseDynamics, PhaseTerms};
use crate::scalar::Real;

/// Most model outputs a goal may use.
pub const MAX_OUTPUTS: usize = 32;

/// Which outputs a point function produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outputs {
    /// Dynamics, residuals, path constraints and integrands.
    All,
    /// Dynamics, residuals and path constraints.
    Constraints,
    /// Integrands only.
    Goals,
}

/// Output counts of a phase's point function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PointDims {
    /// States.
    pub nx: usize,
    /// Controls.
    pub nu: usize,
    /// Parameters.
    pub np: usize,
    /// Constraint outputs `nx + nr + npath`.
    pub m_con: usize,
    /// Integrands.
    pub ng: usize,
}

impl PointDims {
    /// Dimensions of `phase`.
    pub fn new(phase: &CheckedPhase, n_user: usize) -> Self {
        let nx = phase.states.len();
        Self {
            nx,
            nu: phase.controls.len(),
            np: phase.parameters.len(),
            m_con: nx + phase.residual_names.len() + phase.path.len(),
            ng: phase.effort.len() + phase.tracking.len() + phase.integrals.len() + n_user,
        }
    }
}

/// The point function of one point.
pub struct PointFn<'a, D, U> {
    /// Dynamics.
    pub dynamics: &'a D,
    /// User terms.
    pub terms: &'a U,
    /// The checked phase.
    pub phase: &'a CheckedPhase,
    /// Dimensions.
    pub dims: PointDims,
    /// Tracking reference values at this point (all tracking goals, concatenated).
    pub refs: &'a [f64],
    /// Outputs wanted.
    pub outputs: Outputs,
    /// Whether to evaluate the dynamics residual (zeros otherwise: for Hessian passes over
    /// inputs where its second derivatives vanish).
    pub residual: bool,
    /// Model outputs to use as constants instead of evaluating them (for Hessian passes over
    /// inputs where the output-tracking terms have no second derivatives).
    pub fixed_outputs: Option<&'a [f64]>,
}

impl<D: PhaseDynamics, U: PhaseTerms> PointFn<'_, D, U> {
    fn goals<T: Real>(&self, x: &[T], u: &[T], p: &[T], g: &mut [T]) {
        let mut k = 0;
        for e in &self.phase.effort {
            let mut s = T::zero();
            for &(j, c) in &e.controls {
                let uj = u[j];
                let m = match e.exponent {
                    Exponent::Two => uj * uj,
                    Exponent::Three => uj * uj * if uj.re() < 0.0 { -uj } else { uj },
                };
                s += m * T::c(c);
            }
            g[k] = s;
            k += 1;
        }
        let mut y = [T::zero(); MAX_OUTPUTS];
        let ny = self.dynamics.n_outputs();
        if self.phase.uses_outputs() {
            assert!(ny <= MAX_OUTPUTS, "at most {MAX_OUTPUTS} model outputs");
            match self.fixed_outputs {
                Some(v) => y.iter_mut().zip(v).for_each(|(y, &v)| *y = T::c(v)),
                None => self.dynamics.outputs(x, u, p, &mut y[..ny]),
            }
        }
        let mut r = 0;
        for t in &self.phase.tracking {
            let mut s = T::zero();
            let src = if t.outputs { &y[..ny] } else { x };
            for &(i, _, c) in &t.states {
                let d = src[i] - T::c(self.refs[r]);
                s += d * d * T::c(c);
                r += 1;
            }
            g[k] = s;
            k += 1;
        }
        for t in &self.phase.integrals {
            let mut s = T::zero();
            for &(i, c) in &t.outputs {
                s += y[i] * T::c(c);
            }
            g[k] = s;
            k += 1;
        }
        self.terms.integrands(x, u, p, &mut g[k..]);
    }
}

impl<D: PhaseDynamics, U: PhaseTerms> VectorFunction for PointFn<'_, D, U> {
    fn n_in(&self) -> usize {
        self.dims.nx + self.dims.nu + self.dims.np
    }
    fn n_out(&self) -> usize {
        match self.outputs {
            Outputs::All => self.dims.m_con + self.dims.ng,
            Outputs::Constraints => self.dims.m_con,
            Outputs::Goals => self.dims.ng,
        }
    }
    fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
        let PointDims { nx, nu, m_con, .. } = self.dims;
        let (x, rest) = z.split_at(nx);
        let (u, p) = rest.split_at(nu);
        if self.outputs == Outputs::Goals {
            return self.goals(x, u, p, out);
        }
        let (f, rest) = out.split_at_mut(nx);
        self.dynamics.xdot(x, u, p, f);
        let nr = self.phase.residual_names.len();
        let (r, rest) = rest.split_at_mut(nr);
        if self.residual {
            self.dynamics.residual(x, f, u, p, r);
        } else {
            r.iter_mut().for_each(|v| *v = T::zero());
        }
        let (c, g) = rest.split_at_mut(m_con - nx - nr);
        self.terms.path(x, u, p, c);
        if self.outputs == Outputs::All {
            self.goals(x, u, p, g);
        }
    }
}
