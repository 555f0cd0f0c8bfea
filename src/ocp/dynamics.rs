//! The dynamics of a phase and the user's own terms, written once for any [`Real`] scalar.
//!
//! [`PhaseDynamics`] covers both forms:
//!
//! * explicit: `ẋ = f(x, u, p)`;
//! * implicit: `ẋ = f(x, u, p)` for the part that is explicit (e.g. `q̇ = v`, `v̇ = w` with the
//!   accelerations `w` extra controls) together with residuals `0 = F(x, ẋ, u, p)` enforced at
//!   every collocation point (e.g. inverse dynamics `M(q) w + c(q, v) − τ(u) = 0`; implicit
//!   tendon dynamics `ẋ_F = u_dF` with the fibre–tendon equilibrium as the residual).
//!
//! The transcription evaluates `f` then `F` with the `ẋ` it just computed, so an implicit
//! system is an explicit one plus `n_residual` equality rows per point. Time does not enter
//! (autonomous systems).
//!
//! [`PhaseTerms`] adds problem-specific integrands (Lagrange terms), path constraints and a
//! final-state (Mayer) term for things the built-in [`super::Goal`]s do not express, such as
//! the least-squares costs of the anchor problems ([`LeastSquares`]).

use super::Bounds;
use crate::dynamics::cost::Residual;
use crate::dynamics::Dynamics;
use crate::scalar::Real;

/// Continuous dynamics of one phase, generic over the scalar.
pub trait PhaseDynamics: Send + Sync {
    /// Number of states.
    fn nx(&self) -> usize;
    /// Number of controls.
    fn nu(&self) -> usize;
    /// Number of static parameters.
    fn np(&self) -> usize {
        0
    }
    /// Number of implicit residual rows `F` (0 for an explicit system).
    fn n_residual(&self) -> usize {
        0
    }
    /// Name of state `i`.
    fn state_name(&self, i: usize) -> String {
        format!("x{i}")
    }
    /// Name of control `i`.
    fn control_name(&self, i: usize) -> String {
        format!("u{i}")
    }
    /// Name of parameter `i`.
    fn parameter_name(&self, i: usize) -> String {
        format!("p{i}")
    }
    /// Name of residual row `i`.
    fn residual_name(&self, i: usize) -> String {
        format!("residual{i}")
    }
    /// Number of named model outputs available to output-tracking goals.
    fn n_outputs(&self) -> usize {
        0
    }
    /// Name of output `i`.
    fn output_name(&self, i: usize) -> String {
        format!("output{i}")
    }
    /// Outputs `y(x, u, p)` into `out` (len `n_outputs`).
    fn outputs<T: Real>(&self, _x: &[T], _u: &[T], _p: &[T], _out: &mut [T]) {}
    /// Declare the structure of output `k`'s Hessian over `ζ = (x, u, p)`: push every pair
    /// `(a, b)` of local inputs that may be nonzero and return true, or return false to leave
    /// it to probing. For outputs built from piecewise or saturating functions, whose second
    /// derivatives vanish at some points, probing can miss entries.
    fn output_hessian_pairs(&self, _k: usize, _pairs: &mut Vec<(usize, usize)>) -> bool {
        false
    }
    /// `ẋ = f(x, u, p)` into `xdot` (len `nx`).
    fn xdot<T: Real>(&self, x: &[T], u: &[T], p: &[T], xdot: &mut [T]);
    /// Implicit residuals `F(x, ẋ, u, p)` into `r` (len `n_residual`).
    fn residual<T: Real>(&self, _x: &[T], _xdot: &[T], _u: &[T], _p: &[T], _r: &mut [T]) {}
    /// Whether control `i` is the time derivative of a state in implicit form (e.g. the
    /// accelerations `w` of implicit multibody dynamics) rather than an input the user sets
    /// (an excitation). Hermite–Simpson with interpolated midpoint controls leaves such
    /// controls free at midpoints, as Moco does with its "derivative" variables.
    fn control_is_derivative(&self, _i: usize) -> bool {
        false
    }
    /// Inputs (indices into a point's `ζ = (x, u, p)`: states, then `nx +` control index)
    /// whose columns of the residual's Jacobian the dynamics computes itself, cheaper than a
    /// dual pass through the residual: inputs the residual is affine in (the accelerations of
    /// implicit multibody dynamics, `∂ID/∂w = M(q)`), or that reach it through one simple
    /// factor (a rigid-tendon activation, through its muscle's force). They come from
    /// [`Self::residual_direct_jacobian`]; the Jacobian's other passes skip the residual for
    /// them.
    fn residual_direct_inputs(&self) -> &[usize] {
        &[]
    }
    /// `∂F/∂ζ_k` at `(x, u, p)` for the inputs `k` of [`Self::residual_direct_inputs`], in
    /// that order, into `out` (row-major `n_residual × len`, every entry), exactly. Must not
    /// allocate after its first call on a thread.
    fn residual_direct_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    /// Whether [`Self::add_residual_hessian`] is implemented. The transcription then takes
    /// the residual's curvature, and the outputs' curvature, from it instead of from
    /// hyper-dual passes over the whole point function.
    fn has_residual_hessian(&self) -> bool {
        false
    }
    /// Add `Σ_k w_k ∇²_ζ F_k(x, f(x, u, p), u, p)` over `ζ = (x, u, p)` to the dense
    /// row-major matrix `out.h` (leading dimension `out.ld`, both triangles), exactly.
    ///
    /// When `c` is not empty (one weight per output, from output-tracking goals), also add
    /// `Σ_i c_i ∇²_ζ y_i` and write the outputs' Jacobian `∂y/∂ζ` into
    /// `out.output_jacobian` (row-major `n_outputs × ld`, every entry). Called only when
    /// [`Self::has_residual_hessian`] holds; must not allocate after its first call on a
    /// thread.
    fn add_residual_hessian(
        &self,
        _x: &[f64],
        _u: &[f64],
        _p: &[f64],
        _w: &[f64],
        _c: &[f64],
        _out: HessianOut<'_>,
    ) {
    }
}

/// Where [`PhaseDynamics::add_residual_hessian`] writes.
pub struct HessianOut<'a> {
    /// Dense row-major Hessian over `ζ` (and a trailing duration, if any), added to.
    pub h: &'a mut [f64],
    /// Leading dimension of `h`.
    pub ld: usize,
    /// `∂y/∂ζ`, row-major `n_outputs × ld`, overwritten when output weights are given.
    pub output_jacobian: &'a mut [f64],
}

/// An explicit system `ẋ = f(x, u)` from [`crate::dynamics::Dynamics`] (no parameters).
#[derive(Clone, Debug, PartialEq)]
pub struct Explicit<D>(pub D);

impl<D: Dynamics> PhaseDynamics for Explicit<D> {
    fn nx(&self) -> usize {
        self.0.nx()
    }
    fn nu(&self) -> usize {
        self.0.nu()
    }
    fn state_name(&self, i: usize) -> String {
        self.0.state_name(i)
    }
    fn control_name(&self, i: usize) -> String {
        self.0.control_name(i)
    }
    fn xdot<T: Real>(&self, x: &[T], u: &[T], _p: &[T], xdot: &mut [T]) {
        self.0.xdot(x, u, xdot)
    }
}

/// Problem-specific terms of a phase. Every method has an empty default.
///
/// The objective receives `∫ Σ_i integrand_i dt + mayer(x(t_f), p)`; each integrand and the
/// Mayer term are reported as separate goal values.
pub trait PhaseTerms: Send + Sync {
    /// Number of integrands.
    fn n_integrands(&self) -> usize {
        0
    }
    /// Name of integrand `i` (its goal name in the solution).
    fn integrand_name(&self, i: usize) -> String {
        format!("integrand{i}")
    }
    /// Integrands `l_i(x, u, p)` into `out` (len `n_integrands`).
    fn integrands<T: Real>(&self, _x: &[T], _u: &[T], _p: &[T], _out: &mut [T]) {}
    /// Whether there is a Mayer term.
    fn has_mayer(&self) -> bool {
        false
    }
    /// Name of the Mayer term.
    fn mayer_name(&self) -> String {
        "mayer".into()
    }
    /// Mayer term `φ(x(t_f), p)`.
    fn mayer<T: Real>(&self, _x_final: &[T], _p: &[T]) -> T {
        T::zero()
    }
    /// Number of path constraints.
    fn n_path(&self) -> usize {
        0
    }
    /// Name of path constraint `i`.
    fn path_name(&self, i: usize) -> String {
        format!("path{i}")
    }
    /// Bounds of path constraint `i`.
    fn path_bounds(&self, _i: usize) -> Bounds {
        Bounds::fixed(0.0)
    }
    /// Path constraint values `c(x, u, p)` into `out` (len `n_path`), bounded at every point.
    fn path<T: Real>(&self, _x: &[T], _u: &[T], _p: &[T], _out: &mut [T]) {}
}

/// No problem-specific terms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoTerms;

impl PhaseTerms for NoTerms {}

/// A running least-squares integrand `½ Σ w r(x, u)²` and a terminal one `½ Σ w r(x_N)²`
/// ([`crate::dynamics::cost::Residual`]), as in the anchor problems.
#[derive(Clone, Debug, PartialEq)]
pub struct LeastSquares<C, CT> {
    /// Running cost.
    pub running: C,
    /// Terminal cost (its residual sees an empty `u`).
    pub terminal: CT,
}

impl<C: Residual, CT: Residual> PhaseTerms for LeastSquares<C, CT> {
    fn n_integrands(&self) -> usize {
        1
    }
    fn integrand_name(&self, _i: usize) -> String {
        "running cost".into()
    }
    fn integrands<T: Real>(&self, x: &[T], u: &[T], _p: &[T], out: &mut [T]) {
        out[0] = self.running.value(x, u);
    }
    fn has_mayer(&self) -> bool {
        true
    }
    fn mayer_name(&self) -> String {
        "terminal cost".into()
    }
    fn mayer<T: Real>(&self, x_final: &[T], _p: &[T]) -> T {
        self.terminal.value(x_final, &[])
    }
}
