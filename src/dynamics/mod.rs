//! Continuous-time dynamics `ẋ = f(x, u)` and costs, written once for any [`Real`] scalar.
//!
//! State layout `x = [q; q̇; a]`: `nq` coordinates, as many velocities, and `na` first-order
//! states (muscle activations; zero for torque-driven systems). A [`Dynamics`] gives the
//! accelerations `q̈(x, u)` and activation rates `ȧ(x, u)`; [`Dynamics::xdot`] assembles
//! `ẋ = (q̇, q̈, ȧ)`. Costs are weighted least squares ([`cost::Residual`]).
//!
//! Both solver families use the same values: shooting methods integrate them
//! ([`crate::shooting`]), collocation transcribes them as a single-phase [`crate::ocp::Ocp`]
//! ([`crate::ocp::Explicit`] dynamics, [`crate::ocp::LeastSquares`] costs; see
//! [`crate::transcription`]). Exact derivatives come from evaluating them with dual numbers.

pub mod cost;
mod muscle_arm;
pub mod musculoskeletal;
mod systems;

pub use muscle_arm::MuscleArm;
pub use systems::{Pendulum, TwoLink, TwoLinkActuation};

use crate::scalar::Real;
use cost::Residual;

/// Continuous dynamics of a system with `nq` coordinates, `nq` velocities and `na` activations.
pub trait Dynamics: Send + Sync {
    /// Number of generalised coordinates (= velocities).
    fn nq(&self) -> usize;
    /// Number of first-order (activation) states; 0 for torque-driven systems.
    fn na(&self) -> usize {
        0
    }
    /// Number of controls.
    fn nu(&self) -> usize;
    /// State dimension `2 nq + na`.
    fn nx(&self) -> usize {
        2 * self.nq() + self.na()
    }
    /// Accelerations `qdd = q̈(x, u)` (len `nq`) and activation rates `adot = ȧ(x, u)` (len `na`).
    fn accelerations<T: Real>(&self, x: &[T], u: &[T], qdd: &mut [T], adot: &mut [T]);

    /// `ẋ = (q̇, q̈, ȧ)` written into `xdot` (len `nx`).
    fn xdot<T: Real>(&self, x: &[T], u: &[T], xdot: &mut [T]) {
        let (nq, na) = (self.nq(), self.na());
        xdot[..nq].copy_from_slice(&x[nq..2 * nq]);
        let (qdd, adot) = xdot[nq..].split_at_mut(nq);
        self.accelerations(x, u, qdd, &mut adot[..na]);
    }
    /// Name of state `i` (for layouts and output columns).
    fn state_name(&self, i: usize) -> String {
        let nq = self.nq();
        match i {
            i if i < nq => format!("q{i}"),
            i if i < 2 * nq => format!("qdot{}", i - nq),
            i => format!("a{}", i - 2 * nq),
        }
    }
    /// Name of control `i`.
    fn control_name(&self, i: usize) -> String {
        format!("u{i}")
    }
}

/// A single-phase continuous-time optimal-control problem:
/// `min ∫ l(x, u) dt + l_N(x(T))` subject to `ẋ = f(x, u)`.
#[derive(Clone, Debug)]
pub struct OdeOcp<D, C, CT> {
    /// `f`.
    pub dynamics: D,
    /// Running cost `l(x, u)`.
    pub running: C,
    /// Terminal cost `l_N(x)` (its residual sees an empty `u`).
    pub terminal: CT,
}

impl<D: Dynamics, C: Residual, CT: Residual> OdeOcp<D, C, CT> {
    /// Number of states.
    pub fn nx(&self) -> usize {
        self.dynamics.nx()
    }
    /// Number of controls.
    pub fn nu(&self) -> usize {
        self.dynamics.nu()
    }
    /// `ẋ = f(x, u)`.
    pub fn dynamics<T: Real>(&self, x: &[T], u: &[T], xdot: &mut [T]) {
        self.dynamics.xdot(x, u, xdot)
    }
    /// Name of state `i`.
    pub fn state_name(&self, i: usize) -> String {
        self.dynamics.state_name(i)
    }
    /// Name of control `i`.
    pub fn control_name(&self, i: usize) -> String {
        self.dynamics.control_name(i)
    }
    /// Running cost.
    pub fn running_cost<T: Real>(&self, x: &[T], u: &[T]) -> T {
        self.running.value(x, u)
    }
    /// Terminal cost.
    pub fn terminal_cost<T: Real>(&self, x: &[T]) -> T {
        self.terminal.value(x, &[])
    }
}
