//! A running node from continuous dynamics: `x_{k+1} = F(x_k, u_k)`, `ℓ_k = dt · l(x_k, u_k)`.
//!
//! Integrators (state `x = [q; q̇; a]`, see [`crate::dynamics`]):
//!
//! * [`Integrator::SemiImplicitEuler`] (crocoddyl's `IntegratedActionModelEuler`):
//!   `q̇' = q̇ + dt q̈(x, u)`, `q' = q + dt q̇'`, `a' = a + dt ȧ(x, u)`.
//! * [`Integrator::Rk4`]: classical 4-stage Runge–Kutta on `ẋ = (q̇, q̈, ȧ)` with `u` held
//!   constant over the step.
//!
//! Derivatives are exact: `F` and the cost residual are evaluated once with the forward-mode
//! dual `DualSVec64<NZ>` seeded on `z = (x, u)` (`NZ = nx + nu`, checked at construction), and
//! the contracted second derivative `Σ λ_i ∇²F_i` (full DDP) with `Dual2SVec64<NZ>`.
//! Everything lives on the stack; no heap allocation per call.

use super::{ActionData, ActionModel, ShootingError};
use crate::dynamics::cost::{Residual, MAX_NR};
use crate::dynamics::Dynamics;
use crate::scalar::Real;
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualSVec64};

/// Largest state dimension supported by the integrators' stack buffers.
pub const MAX_NX: usize = 32;

/// Time-stepping scheme of an [`IntegratedModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler, velocity first.
    #[default]
    SemiImplicitEuler,
    /// Classical Runge–Kutta 4, zero-order-hold control.
    Rk4,
}

/// How the cost Hessian is formed from the residual `r`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CostHessian {
    /// `Jᵀ W J` (crocoddyl's choice for residual costs; exact for linear residuals).
    #[default]
    GaussNewton,
    /// Exact Hessian via second-order duals.
    Exact,
}

/// Running node `(x, u) ↦ (F(x, u), dt · l(x, u))` with optional control box.
#[derive(Debug, Clone)]
pub struct IntegratedModel<D, C, const NZ: usize> {
    dynamics: D,
    cost: C,
    dt: f64,
    integrator: Integrator,
    hessian: CostHessian,
    bounds: Option<(Vec<f64>, Vec<f64>)>,
    nx: usize,
    nu: usize,
}

impl<D: Dynamics, C: Residual, const NZ: usize> IntegratedModel<D, C, NZ> {
    /// A node with step `dt` (s). Fails if `NZ ≠ nx + nu`, `dt ≤ 0` or sizes exceed the buffers.
    pub fn new(
        dynamics: D,
        cost: C,
        dt: f64,
        integrator: Integrator,
    ) -> Result<Self, ShootingError> {
        let (nx, nu) = (dynamics.nx(), dynamics.nu());
        if NZ != nx + nu {
            return Err(ShootingError::Dimension {
                what: "IntegratedModel NZ (= nx + nu)".into(),
                expected: nx + nu,
                got: NZ,
            });
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ShootingError::Invalid {
                what: "IntegratedModel dt".into(),
                why: format!("must be > 0, got {dt}"),
            });
        }
        if nx > MAX_NX || cost.nr() > MAX_NR || cost.weights().len() != cost.nr() {
            return Err(ShootingError::Invalid {
                what: "IntegratedModel sizes".into(),
                why: format!(
                    "nx {nx} ≤ {MAX_NX}, nr {} ≤ {MAX_NR}, weights = nr",
                    cost.nr()
                ),
            });
        }
        Ok(Self {
            dynamics,
            cost,
            dt,
            integrator,
            hessian: CostHessian::default(),
            bounds: None,
            nx,
            nu,
        })
    }

    /// Add the control box `lower ≤ u ≤ upper`.
    pub fn with_bounds(mut self, lower: &[f64], upper: &[f64]) -> Result<Self, ShootingError> {
        for (what, v) in [("lower", lower), ("upper", upper)] {
            if v.len() != self.nu {
                return Err(ShootingError::Dimension {
                    what: format!("control bound '{what}'"),
                    expected: self.nu,
                    got: v.len(),
                });
            }
        }
        if let Some(i) =
            (0..self.nu).find(|&i| lower[i].partial_cmp(&upper[i]).is_none_or(|o| o.is_gt()))
        {
            return Err(ShootingError::Invalid {
                what: format!("control bound {i}"),
                why: format!("lower {} > upper {}", lower[i], upper[i]),
            });
        }
        self.bounds = Some((lower.to_vec(), upper.to_vec()));
        Ok(self)
    }

    /// Choose Gauss–Newton or exact cost Hessians.
    pub fn with_cost_hessian(mut self, h: CostHessian) -> Self {
        self.hessian = h;
        self
    }

    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// `ẋ = (q̇, q̈, ȧ)` at `(x, u)`.
    fn xdot<T: Real>(&self, x: &[T], u: &[T], out: &mut [T]) {
        let nq = self.dynamics.nq();
        out[..nq].copy_from_slice(&x[nq..2 * nq]);
        let (qdd, adot) = out[nq..self.nx].split_at_mut(nq);
        self.dynamics.accelerations(x, u, qdd, adot);
    }

    /// One step `out = F(x, u)`, generic over the scalar.
    pub fn step<T: Real>(&self, x: &[T], u: &[T], out: &mut [T]) {
        let (nx, nq, h) = (self.nx, self.dynamics.nq(), T::c(self.dt));
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                let mut xd = [T::zero(); MAX_NX];
                self.xdot(x, u, &mut xd[..nx]);
                for i in 0..nq {
                    let v = x[nq + i] + h * xd[nq + i];
                    out[nq + i] = v;
                    out[i] = x[i] + h * v;
                }
                for i in 2 * nq..nx {
                    out[i] = x[i] + h * xd[i];
                }
            }
            Integrator::Rk4 => self.rk4(x, u, out),
        }
    }

    fn rk4<T: Real>(&self, x: &[T], u: &[T], out: &mut [T]) {
        let nx = self.nx;
        let h = T::c(self.dt);
        let mut k = [[T::zero(); MAX_NX]; 4];
        let mut xt = [T::zero(); MAX_NX];
        self.xdot(x, u, &mut k[0][..nx]);
        for s in 1..4 {
            let c = if s == 3 { h } else { h * T::c(0.5) };
            for i in 0..nx {
                xt[i] = x[i] + c * k[s - 1][i];
            }
            let (done, rest) = k.split_at_mut(s);
            let _ = done;
            self.xdot(&xt[..nx], u, &mut rest[0][..nx]);
        }
        for i in 0..nx {
            out[i] = x[i] + h / T::c(6.0) * (k[0][i] + T::c(2.0) * (k[1][i] + k[2][i]) + k[3][i]);
        }
    }

    fn seeded(&self, x: &[f64], u: &[f64]) -> [DualSVec64<NZ>; NZ] {
        std::array::from_fn(|i| {
            let v = if i < self.nx { x[i] } else { u[i - self.nx] };
            DualSVec64::<NZ>::from_re(v).derivative(i)
        })
    }

    fn cost_diff_gauss_newton(&self, d: &mut ActionData, z: &[DualSVec64<NZ>; NZ]) {
        let (nx, nr) = (self.nx, self.cost.nr());
        let mut r = [DualSVec64::<NZ>::from_re(0.0); MAX_NR];
        self.cost.residual(&z[..nx], &z[nx..], &mut r[..nr]);
        let mut g = [0.0; NZ];
        let mut hz = [[0.0; NZ]; NZ];
        for (ri, &w) in r[..nr].iter().zip(self.cost.weights()) {
            if w == 0.0 {
                continue;
            }
            let j = ri.eps.unwrap_generic(Const::<NZ>, U1);
            let wd = w * self.dt;
            for a in 0..NZ {
                g[a] += wd * ri.re * j[a];
                if j[a] != 0.0 {
                    for b in 0..NZ {
                        hz[a][b] += wd * j[a] * j[b];
                    }
                }
            }
        }
        self.scatter(d, &g, |a, b| hz[a][b]);
    }

    fn cost_diff_exact(&self, d: &mut ActionData, x: &[f64], u: &[f64]) {
        let nx = self.nx;
        let z: [Dual2SVec64<NZ>; NZ] = std::array::from_fn(|i| {
            let v = if i < nx { x[i] } else { u[i - nx] };
            Dual2SVec64::<NZ>::from_re(v).derivative(i)
        });
        let l = self.cost.value(&z[..nx], &z[nx..]);
        let g1 = l.v1.unwrap_generic(U1, Const::<NZ>);
        let h2 = l.v2.unwrap_generic(Const::<NZ>, Const::<NZ>);
        let g: [f64; NZ] = std::array::from_fn(|a| self.dt * g1[a]);
        self.scatter(d, &g, |a, b| self.dt * h2[(a, b)]);
    }

    /// Write a z-gradient and z-Hessian into the x/u blocks of `d`.
    #[allow(clippy::needless_range_loop)]
    fn scatter(&self, d: &mut ActionData, g: &[f64; NZ], h: impl Fn(usize, usize) -> f64) {
        let nx = self.nx;
        for a in 0..NZ {
            if a < nx {
                d.lx[a] = g[a];
            } else {
                d.lu[a - nx] = g[a];
            }
            for b in 0..NZ {
                match (a < nx, b < nx) {
                    (true, true) => d.lxx[(a, b)] = h(a, b),
                    (true, false) => d.lxu[(a, b - nx)] = h(a, b),
                    (false, false) => d.luu[(a - nx, b - nx)] = h(a, b),
                    (false, true) => {}
                }
            }
        }
    }
}

impl<D: Dynamics, C: Residual, const NZ: usize> ActionModel for IntegratedModel<D, C, NZ> {
    fn nx(&self) -> usize {
        self.nx
    }
    fn nu(&self) -> usize {
        self.nu
    }
    fn calc(&self, d: &mut ActionData, x: &[f64], u: &[f64]) {
        let mut out = [0.0; MAX_NX];
        self.step(x, u, &mut out[..self.nx]);
        d.xnext.as_mut_slice().copy_from_slice(&out[..self.nx]);
        d.cost = self.dt * self.cost.value(x, u);
    }
    fn calc_diff(&self, d: &mut ActionData, x: &[f64], u: &[f64]) {
        let nx = self.nx;
        let z = self.seeded(x, u);
        let mut out = [DualSVec64::<NZ>::from_re(0.0); MAX_NX];
        self.step(&z[..nx], &z[nx..], &mut out[..nx]);
        for (i, oi) in out[..nx].iter().enumerate() {
            let e = oi.eps.unwrap_generic(Const::<NZ>, U1);
            for j in 0..nx {
                d.fx[(i, j)] = e[j];
            }
            for j in 0..self.nu {
                d.fu[(i, j)] = e[nx + j];
            }
        }
        match self.hessian {
            CostHessian::GaussNewton => self.cost_diff_gauss_newton(d, &z),
            CostHessian::Exact => self.cost_diff_exact(d, x, u),
        }
    }
    fn dynamics_curvature(&self, d: &mut ActionData, x: &[f64], u: &[f64], lambda: &[f64]) -> bool {
        let nx = self.nx;
        let z: [Dual2SVec64<NZ>; NZ] = std::array::from_fn(|i| {
            let v = if i < nx { x[i] } else { u[i - nx] };
            Dual2SVec64::<NZ>::from_re(v).derivative(i)
        });
        let mut out = [Dual2SVec64::<NZ>::from_re(0.0); MAX_NX];
        self.step(&z[..nx], &z[nx..], &mut out[..nx]);
        let mut s = Dual2SVec64::<NZ>::from_re(0.0);
        for (oi, &li) in out[..nx].iter().zip(lambda) {
            s += *oi * li;
        }
        let h = s.v2.unwrap_generic(Const::<NZ>, Const::<NZ>);
        for a in 0..NZ {
            for b in 0..NZ {
                d.fzz[(a, b)] = h[(a, b)];
            }
        }
        true
    }
    fn control_bounds(&self) -> Option<(&[f64], &[f64])> {
        self.bounds
            .as_ref()
            .map(|(l, u)| (l.as_slice(), u.as_slice()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::cost::QuadraticCost;
    use crate::dynamics::Pendulum;

    /// Simulate the free pendulum for 1 s from θ = 1 rad with step `dt`; final state.
    fn simulate(integ: Integrator, dt: f64) -> [f64; 2] {
        let c = QuadraticCost::new(&[0.0, 0.0], &[0.0, 0.0], &[0.0]);
        let m = IntegratedModel::<_, _, 3>::new(Pendulum::default(), c, dt, integ).unwrap();
        let mut x = [1.0, 0.0];
        for _ in 0..(1.0 / dt).round() as usize {
            let mut out = [0.0; 2];
            m.step(&x, &[0.0], &mut out);
            x = out;
        }
        x
    }

    #[test]
    fn convergence_orders() {
        // Global error ratios for halving dt: ≈ 2 for semi-implicit Euler, ≈ 16 for RK4.
        let exact = simulate(Integrator::Rk4, 1e-4);
        let err = |integ, dt| {
            let x = simulate(integ, dt);
            ((x[0] - exact[0]).powi(2) + (x[1] - exact[1]).powi(2)).sqrt()
        };
        let r_euler =
            err(Integrator::SemiImplicitEuler, 0.01) / err(Integrator::SemiImplicitEuler, 0.005);
        let r_rk4 = err(Integrator::Rk4, 0.02) / err(Integrator::Rk4, 0.01);
        assert!((r_euler - 2.0).abs() < 0.3, "Euler ratio {r_euler}");
        assert!((r_rk4 - 16.0).abs() < 2.0, "RK4 ratio {r_rk4}");
    }

    #[test]
    fn construction_errors_name_the_item() {
        let c = QuadraticCost::new(&[0.0, 0.0], &[1.0, 1.0], &[1.0]);
        let e =
            IntegratedModel::<_, _, 4>::new(Pendulum::default(), c.clone(), 0.01, Integrator::Rk4)
                .unwrap_err();
        assert!(e.to_string().contains("NZ"), "{e}");
        let e =
            IntegratedModel::<_, _, 3>::new(Pendulum::default(), c.clone(), -1.0, Integrator::Rk4)
                .unwrap_err();
        assert!(e.to_string().contains("dt"), "{e}");
        let m =
            IntegratedModel::<_, _, 3>::new(Pendulum::default(), c, 0.01, Integrator::Rk4).unwrap();
        let e = m.with_bounds(&[1.0], &[-1.0]).unwrap_err();
        assert!(e.to_string().contains("control bound 0"), "{e}");
    }
}
