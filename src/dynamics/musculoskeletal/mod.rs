//! Muscle-driven multibody dynamics of a whole [`Model`] in implicit form, for collocation.
//!
//! Layout (`nq = nv` coordinates, `nm` muscles, `na` coordinate actuators, `nc` muscles with a
//! compliant tendon):
//!
//! ```text
//! x = [ q (nq) | v (nv) | a (nm) | f̃T (nc) ]
//! u = [ e (nm) | u_act (na) | w (nv) | df̃T/dt (nc) ]
//! ẋ = [ v | w | ȧ(e, a) | df̃T/dt ]
//! 0 = M(q) w + b(q, v) − Σ Jᵀ(f_contact + f_muscle) − τ_moving − τ_act − τ_limit   (nv rows, N·m or N)
//! 0 = fibre–tendon equilibrium of each compliant muscle (De Groote et al. 2016)  (nc rows)
//! ```
//!
//! Accelerations `w` are controls ("implicit multibody dynamics"): the inverse-dynamics
//! residual is cheap (one RNEA) and sparse. Muscle forces act along their paths as point
//! forces on the bodies ([`Model::apply_path_forces`]); contact spheres add their wrenches;
//! coordinate actuators add `u_act · F_opt`; soft limits add their forces. Tendon force
//! states use the normalised tendon force f̃T with its derivative a control (implicit tendon
//! dynamics); for the fibre-length form the state is ℓ̃M and the control its derivative.
//!
//! Names follow OpenSim/Moco: `/jointset/<joint>/<coord>/value|speed|accel`,
//! `/forceset/<muscle>/activation`, `/forceset/<muscle>/normalized_tendon_force`
//! (`…/implicitderiv_normalized_tendon_force` for its derivative control),
//! `/forceset/<muscle>` (excitation), `/forceset/<actuator>`.
//!
//! Outputs (for output goals): the summed contact force of each contact group,
//! `<group>/force_x|y|z` (N, ground frame, force of the ground on the model), then, when a
//! metabolics model is attached ([`MuscleDriven::with_metabolics`]), the whole-body
//! `metabolics/total_metabolic_rate` (W: Σ muscles + basal, Bhargava et al. 2004 as in
//! [`crate::model::muscle::metabolics`]; each muscle's rate from its excitation control and
//! its fibre state at the point).

mod hessian;
mod scratch;

use crate::model::muscle::metabolics::Bhargava2004;
use crate::model::muscle::set::{MtKinematics, MuscleSetData};
use crate::model::muscle::{ActivationKind, TendonModel};
use crate::model::{Model, ModelData};
use crate::ocp::{Bounds, PhaseDynamics};
use crate::scalar::Real;
use num_dual::Dual64;
use std::sync::Arc;

/// Why a model cannot be used as muscle-driven collocation dynamics.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MuscleDrivenError {
    /// Quaternion joints (`nq ≠ nv`) are not supported yet.
    #[error("model '{0}': joints with nq ≠ nv (ball/free with quaternions) are not supported by muscle-driven collocation yet")]
    Quaternions(String),
    /// A muscle without point-path geometry.
    #[error("muscle '{0}': collocation needs a point path (polynomial surrogate paths carry no geometry for path forces)")]
    PolynomialPath(String),
    /// A muscle without activation dynamics.
    #[error("muscle '{0}': ignore_activation_dynamics is not supported by muscle-driven collocation (activation is a state)")]
    NoActivation(String),
    /// A metabolics model that does not cover the model's muscles one to one.
    #[error("model '{model}': the metabolics model has {got} muscles, the model {want}")]
    MetabolicsMuscles {
        /// Model name.
        model: String,
        /// Muscles in the metabolics model.
        got: usize,
        /// Muscles in the model.
        want: usize,
    },
    /// An unknown name in a contact group.
    #[error("contact group '{group}': no contact sphere named '{sphere}'")]
    UnknownSphere {
        /// Group.
        group: String,
        /// Sphere.
        sphere: String,
    },
}

/// A named set of contact spheres whose forces are summed into one output.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactGroup {
    /// Output prefix.
    pub name: String,
    /// Sphere indices into `Model::contacts`.
    pub spheres: Vec<usize>,
}

/// Implicit muscle-driven dynamics of a model (see the module docs).
#[derive(Debug)]
pub struct MuscleDriven {
    model: Arc<Model>,
    compliant: Vec<usize>,
    groups: Vec<ContactGroup>,
    metabolics: Option<Bhargava2004>,
    coordinate_paths: Vec<String>,
    plan: hessian::Plan,
    /// The inputs whose residual columns [`PhaseDynamics::residual_direct_jacobian`] gives
    /// (indices into `ζ = (x, u)`): rigid-tendon activations, actuator controls,
    /// accelerations, in that order.
    direct: Vec<usize>,
    /// The rigid-tendon muscles.
    rigid: Vec<usize>,
    owner: u64,
}

impl Clone for MuscleDriven {
    fn clone(&self) -> Self {
        Self {
            model: self.model.clone(),
            compliant: self.compliant.clone(),
            groups: self.groups.clone(),
            metabolics: self.metabolics.clone(),
            coordinate_paths: self.coordinate_paths.clone(),
            plan: self.plan.clone(),
            direct: self.direct.clone(),
            rigid: self.rigid.clone(),
            owner: scratch::new_owner(),
        }
    }
}

impl Drop for MuscleDriven {
    fn drop(&mut self) {
        scratch::release(self.owner);
    }
}

/// Workspace for one scalar type.
struct Work<T: Real> {
    data: ModelData<T>,
    muscles: MuscleSetData<T>,
    s: Vec<T>,
    ds: Vec<T>,
    tau: Vec<T>,
    /// A scratch vector of length nv (constants lifted to `T`).
    va: Vec<T>,
    /// Moment arms `nm × nq` ([`Model::moment_arms_by_virtual_work`]).
    arms: Vec<f64>,
}

impl MuscleDriven {
    /// Check `model` and build the dynamics.
    pub fn new(model: Arc<Model>) -> Result<Self, MuscleDrivenError> {
        if model.nq() != model.nv() {
            return Err(MuscleDrivenError::Quaternions(model.name.clone()));
        }
        for (m, p) in model.muscles.muscles.iter().zip(&model.paths) {
            if !matches!(p, crate::model::muscle::path::MusclePath::Points(_)) {
                return Err(MuscleDrivenError::PolynomialPath(m.name().into()));
            }
            if m.params.activation.kind == ActivationKind::None {
                return Err(MuscleDrivenError::NoActivation(m.name().into()));
            }
        }
        let (compliant, rigid): (Vec<usize>, Vec<usize>) = (0..model.nm())
            .partition(|&i| model.muscles.muscles[i].params.tendon != TendonModel::Rigid);
        let coordinate_paths = coordinate_paths(&model);
        let plan = hessian::Plan::new(&model);
        // ζ = (q, v, a, f̃T | e, u_act, w, df̃T/dt).
        let (nq, nm) = (model.nq(), model.nm());
        let nx = 2 * nq + nm + compliant.len();
        let c0 = nx + nm;
        let direct = rigid
            .iter()
            .map(|&i| 2 * nq + i)
            .chain(c0..c0 + model.actuators.len() + model.nv())
            .collect();
        Ok(Self {
            model,
            compliant,
            groups: Vec::new(),
            metabolics: None,
            coordinate_paths,
            plan,
            direct,
            rigid,
            owner: scratch::new_owner(),
        })
    }

    /// Add a contact group (sphere names) whose summed force becomes outputs
    /// `<name>/force_x|y|z`.
    pub fn with_contact_group(
        mut self,
        name: &str,
        spheres: &[&str],
    ) -> Result<Self, MuscleDrivenError> {
        let idx: Result<Vec<usize>, _> = spheres
            .iter()
            .map(|s| {
                let k = self.model.contacts.iter().position(|c| c.name == *s);
                k.ok_or_else(|| MuscleDrivenError::UnknownSphere {
                    group: name.into(),
                    sphere: (*s).into(),
                })
            })
            .collect();
        self.groups.push(ContactGroup {
            name: name.into(),
            spheres: idx?,
        });
        Ok(self)
    }

    /// Attach a metabolics model (one entry per muscle, model order): adds the output
    /// `metabolics/total_metabolic_rate` after the contact outputs.
    pub fn with_metabolics(mut self, met: Bhargava2004) -> Result<Self, MuscleDrivenError> {
        if met.muscles.len() != self.model.nm() {
            return Err(MuscleDrivenError::MetabolicsMuscles {
                model: self.model.name.clone(),
                got: met.muscles.len(),
                want: self.model.nm(),
            });
        }
        self.metabolics = Some(met);
        Ok(self)
    }

    /// Name of the whole-body metabolic rate output.
    pub const METABOLIC_RATE: &'static str = "metabolics/total_metabolic_rate";

    /// The attached metabolics model.
    pub fn metabolics(&self) -> Option<&Bhargava2004> {
        self.metabolics.as_ref()
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Indices of the muscles with a compliant tendon (their fibre state order).
    pub fn compliant_muscles(&self) -> &[usize] {
        &self.compliant
    }

    /// OpenSim path of coordinate `i`: `/jointset/<joint>/<coordinate>`.
    pub fn coordinate_path(&self, i: usize) -> &str {
        &self.coordinate_paths[i]
    }

    /// Names of the controls an effort goal should cover: excitations and actuator controls.
    pub fn effort_controls(&self) -> Vec<String> {
        let n = self.model.nm() + self.model.actuators.len();
        (0..n).map(|i| self.control_name(i)).collect()
    }

    /// Names of the coordinate-acceleration controls (implicit multibody dynamics), in
    /// coordinate order.
    pub fn acceleration_controls(&self) -> Vec<String> {
        let n = self.model.nm() + self.model.actuators.len();
        (0..self.model.nq())
            .map(|i| self.control_name(n + i))
            .collect()
    }

    /// Default bounds of every variable, Moco-style: coordinates within their model range,
    /// speeds ±50, activations and excitations within the muscle's excitation bounds, actuator
    /// controls within their control bounds, accelerations ±1000, f̃T ∈ [0, 5], its derivative ±100.
    pub fn default_bounds(&self) -> Vec<(String, Bounds)> {
        let m = &self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        let mut out = Vec::new();
        for (i, c) in m.skeleton.coordinates().iter().enumerate() {
            out.push((self.state_name(i), Bounds::new(c.range.0, c.range.1)));
            out.push((self.state_name(nq + i), Bounds::new(-50.0, 50.0)));
            let w = self.control_name(nm + na + i);
            out.push((w, Bounds::new(-1000.0, 1000.0)));
        }
        for (i, mu) in m.muscles.muscles.iter().enumerate() {
            let act = &mu.params.activation;
            let b = Bounds::new(act.min_excitation, act.max_excitation);
            out.push((self.state_name(2 * nq + i), b));
            out.push((self.control_name(i), b));
        }
        for (k, a) in m.actuators.iter().enumerate() {
            let b = Bounds::new(a.control_bounds.0, a.control_bounds.1);
            out.push((self.control_name(nm + k), b));
        }
        for k in 0..self.compliant.len() {
            out.push((self.state_name(2 * nq + nm + k), Bounds::new(0.0, 5.0)));
            out.push((
                self.control_name(nm + na + nq + k),
                Bounds::new(-100.0, 100.0),
            ));
        }
        out
    }

    fn work<T: Real>(&self) -> Work<T> {
        let (nm, nv) = (self.model.nm(), self.model.nv());
        Work {
            data: self.model.create_data(),
            muscles: self.model.muscles.create_data(),
            s: vec![T::zero(); nm],
            ds: vec![T::zero(); nm],
            tau: vec![T::zero(); nv],
            va: vec![T::zero(); nv],
            arms: vec![0.0; nm * nv],
        }
    }

    /// Kinematics, muscle forces and contact forces at `(x, u)` into `w`; then the
    /// inverse-dynamics residual into `r` (len nv).
    fn id_residual<T: Real>(&self, w: &mut Work<T>, x: &[T], u: &[T], r: &mut [T]) {
        let m = &*self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        let (q, v, a) = (&x[..nq], &x[nq..2 * nq], &x[2 * nq..2 * nq + nm]);
        let acc = &u[nm + na..nm + na + nq];
        for (k, &i) in self.compliant.iter().enumerate() {
            w.s[i] = x[2 * nq + nm + k];
            w.ds[i] = u[nm + na + nq + k];
        }
        m.contact_forces(&mut w.data, q, v);
        m.path_lengths_and_speeds(&mut w.data, q, v);
        let mt = MtKinematics {
            length: &w.data.lengths,
            speed: &w.data.speeds,
        };
        m.muscles.calc_implicit(&mut w.muscles, a, &w.s, &w.ds, mt);
        w.tau.iter_mut().for_each(|t| *t = T::zero());
        m.apply_path_forces(&mut w.data, q, &w.muscles.tendon_force, &mut w.tau);
        m.add_actuator_and_limit_forces(q, v, &u[nm..nm + na], &mut w.tau);
        let d = &mut w.data;
        let tau_id = m
            .skeleton
            .inverse_dynamics_prepared(&mut d.skeleton, acc, &d.f_ext);
        for ((ri, &t), &applied) in r.iter_mut().zip(tau_id).zip(&w.tau) {
            *ri = t - applied;
        }
    }
}

fn coordinate_paths(model: &Model) -> Vec<String> {
    let sk = &model.skeleton;
    let mut out = vec![String::new(); sk.nv()];
    for b in 1..sk.n_bodies() {
        let (_, _, v0, nv) = sk.joint_range(b);
        for (k, slot) in out.iter_mut().enumerate().skip(v0).take(nv) {
            let c = &sk.coordinates()[k];
            *slot = format!("/jointset/{}/{}", sk.joint_name(b), c.name);
        }
    }
    out
}

impl PhaseDynamics for MuscleDriven {
    fn nx(&self) -> usize {
        2 * self.model.nq() + self.model.nm() + self.compliant.len()
    }
    fn nu(&self) -> usize {
        let m = &self.model;
        m.nm() + m.actuators.len() + m.nv() + self.compliant.len()
    }
    fn n_residual(&self) -> usize {
        self.model.nv() + self.compliant.len()
    }
    fn state_name(&self, i: usize) -> String {
        let (nq, nm) = (self.model.nq(), self.model.nm());
        let mus = |k: usize| self.model.muscles.muscles[k].name();
        match i {
            i if i < nq => format!("{}/value", self.coordinate_paths[i]),
            i if i < 2 * nq => format!("{}/speed", self.coordinate_paths[i - nq]),
            i if i < 2 * nq + nm => format!("/forceset/{}/activation", mus(i - 2 * nq)),
            i => {
                let k = self.compliant[i - 2 * nq - nm];
                format!("/forceset/{}/normalized_tendon_force", mus(k))
            }
        }
    }
    fn control_is_derivative(&self, i: usize) -> bool {
        i >= self.model.nm() + self.model.actuators.len()
    }
    fn control_name(&self, i: usize) -> String {
        let m = &self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        let mus = |k: usize| m.muscles.muscles[k].name();
        match i {
            i if i < nm => format!("/forceset/{}", mus(i)),
            i if i < nm + na => format!("/forceset/{}", m.actuators[i - nm].name),
            i if i < nm + na + nq => format!("{}/accel", self.coordinate_paths[i - nm - na]),
            i => {
                let k = self.compliant[i - nm - na - nq];
                format!("/forceset/{}/implicitderiv_normalized_tendon_force", mus(k))
            }
        }
    }
    fn residual_name(&self, i: usize) -> String {
        let nv = self.model.nv();
        if i < nv {
            format!(
                "inverse dynamics {}",
                self.model.skeleton.coordinates()[i].name
            )
        } else {
            let k = self.compliant[i - nv];
            format!(
                "tendon equilibrium {}",
                self.model.muscles.muscles[k].name()
            )
        }
    }
    fn xdot<T: Real>(&self, x: &[T], u: &[T], _p: &[T], xdot: &mut [T]) {
        let m = &self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        xdot[..nq].copy_from_slice(&x[nq..2 * nq]);
        xdot[nq..2 * nq].copy_from_slice(&u[nm + na..nm + na + nq]);
        for (i, mu) in m.muscles.muscles.iter().enumerate() {
            xdot[2 * nq + i] = mu.params.activation.derivative(u[i], x[2 * nq + i]);
        }
        let nc = self.compliant.len();
        xdot[2 * nq + nm..].copy_from_slice(&u[nm + na + nq..nm + na + nq + nc]);
    }
    fn residual<T: Real>(&self, x: &[T], _xdot: &[T], u: &[T], _p: &[T], r: &mut [T]) {
        let nv = self.model.nv();
        scratch::with(
            self.owner,
            || self.work::<T>(),
            |w| {
                let (rid, rt) = r.split_at_mut(nv);
                self.id_residual(w, x, u, rid);
                for (k, &i) in self.compliant.iter().enumerate() {
                    rt[k] = w.muscles.fiber[i];
                }
            },
        )
    }
    fn residual_direct_inputs(&self) -> &[usize] {
        &self.direct
    }
    /// Columns of the inverse-dynamics rows `ID(q, v, w) − τ_path − τ_act − τ_limit`:
    /// - a rigid-tendon activation `a_i` reaches them only through its tendon force `F_T,i`,
    ///   and `τ_path = Σ_i F_T,i r_i` (moment arms `r_i = −∂ℓ_i/∂q`, by virtual work): column
    ///   `−(∂F_T,i/∂a_i) r_i`, with `∂F_T,i/∂a_i` from one `Dual64` evaluation of the muscle;
    /// - an actuator control `u_k`: `−F_opt,k` on its coordinate's row;
    /// - the accelerations `w`: the mass matrix `M(q)` (RNEA is linear in them).
    ///
    /// The tendon rows read none of these.
    fn residual_direct_jacobian(&self, x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        let m = &*self.model;
        let (nq, nv, nl) = (m.nq(), m.nv(), self.direct.len());
        out.iter_mut().for_each(|v| *v = 0.0);
        scratch::with(
            self.owner,
            || self.work::<f64>(),
            |w| {
                let (q, v) = (&x[..nq], &x[nq..2 * nq]);
                let mut col = 0;
                if !self.rigid.is_empty() {
                    m.skeleton.forward_velocities(&mut w.data.skeleton, q, v);
                    m.path_lengths_and_speeds(&mut w.data, q, v);
                    m.moment_arms_by_virtual_work(&mut w.data, q, &mut w.arms)
                        .expect("point paths and nq = nv (checked in MuscleDriven::new)");
                    for &i in &self.rigid {
                        let (l, s) = (w.data.lengths[i], w.data.speeds[i]);
                        let a = Dual64::new(x[2 * nq + i], 1.0);
                        let mus = &m.muscles.muscles[i];
                        let dfda = mus
                            .rigid(a, Dual64::from(l), Dual64::from(s))
                            .tendon_force
                            .eps;
                        for r in 0..nv {
                            out[r * nl + col] = -dfda * w.arms[i * nq + r];
                        }
                        col += 1;
                    }
                }
                for a in &m.actuators {
                    out[a.coordinate * nl + col] = -a.optimal_force;
                    col += 1;
                }
                let mm = m.skeleton.mass_matrix(&mut w.data.skeleton, q);
                for r in 0..nv {
                    for k in 0..nv {
                        out[r * nl + col + k] = mm[(r, k)];
                    }
                }
            },
        )
    }
    fn has_residual_hessian(&self) -> bool {
        true
    }
    fn add_residual_hessian(
        &self,
        x: &[f64],
        u: &[f64],
        _p: &[f64],
        w: &[f64],
        c: &[f64],
        out: crate::ocp::HessianOut<'_>,
    ) {
        self.add_structured_hessian(x, u, w, c, out);
    }
    fn n_outputs(&self) -> usize {
        3 * self.groups.len() + usize::from(self.metabolics.is_some())
    }
    fn output_name(&self, i: usize) -> String {
        match self.groups.get(i / 3) {
            Some(g) => format!("{}/force_{}", g.name, ["x", "y", "z"][i % 3]),
            None => Self::METABOLIC_RATE.into(),
        }
    }
    /// The metabolic rate is a sum over muscles of functions of
    /// `(a_i, e_i, [f̃T_i, df̃T_i/dt], q_C, v_C)` (`C` the coordinates its path depends on).
    fn output_hessian_pairs(&self, k: usize, pairs: &mut Vec<(usize, usize)>) -> bool {
        if k < 3 * self.groups.len() || self.metabolics.is_none() {
            return false;
        }
        let m = &*self.model;
        let (nq, nm, na, nx) = (m.nq(), m.nm(), m.actuators.len(), self.nx());
        for i in 0..nm {
            let mut local = vec![2 * nq + i, nx + i];
            if let Some(kc) = self.compliant.iter().position(|&c| c == i) {
                local.push(2 * nq + nm + kc);
                local.push(nx + nm + na + nq + kc);
            }
            for c in m.path_coordinates(i) {
                local.push(c);
                local.push(nq + c);
            }
            for &a in &local {
                for &b in &local {
                    pairs.push((a, b));
                }
            }
        }
        true
    }
    fn outputs<T: Real>(&self, x: &[T], u: &[T], _p: &[T], out: &mut [T]) {
        let nc = 3 * self.groups.len();
        let (contact, rest) = out.split_at_mut(nc);
        self.contact_outputs(x, contact);
        if let Some(met) = &self.metabolics {
            rest[0] = self.metabolic_rate(met, x, u);
        }
    }
}

impl MuscleDriven {
    /// The contact outputs (the first `3 · groups` outputs), functions of `(q, v)` only.
    fn contact_outputs<T: Real>(&self, x: &[T], out: &mut [T]) {
        let nq = self.model.nq();
        scratch::with(
            self.owner,
            || self.work::<T>(),
            |w| {
                self.model
                    .contact_forces(&mut w.data, &x[..nq], &x[nq..2 * nq]);
                for (g, o) in self.groups.iter().zip(out.chunks_mut(3)) {
                    o.iter_mut().for_each(|v| *v = T::zero());
                    for &s in &g.spheres {
                        let c = &w.data.contact_forces[s].force;
                        for (k, v) in o.iter_mut().enumerate() {
                            *v += c[k];
                        }
                    }
                }
            },
        )
    }

    /// Each muscle's metabolic rate (W) at `(x, u)` into `out` (model order); the whole-body
    /// rate is their sum plus the basal rate. Empty when no metabolics model is attached.
    pub fn muscle_metabolic_rates(&self, x: &[f64], u: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let Some(met) = &self.metabolics else { return };
        self.metabolic_rate_with(met, x, u, Some(out));
    }

    /// Whole-body metabolic rate (W) at `(x, u)`.
    fn metabolic_rate<T: Real>(&self, met: &Bhargava2004, x: &[T], u: &[T]) -> T {
        self.metabolic_rate_with(met, x, u, None)
    }

    /// [`Self::metabolic_rate`], also pushing each muscle's rate (as `f64`) into `each`.
    fn metabolic_rate_with<T: Real>(
        &self,
        met: &Bhargava2004,
        x: &[T],
        u: &[T],
        mut each: Option<&mut Vec<f64>>,
    ) -> T {
        let m = &*self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        scratch::with(
            self.owner,
            || self.work::<T>(),
            |w| {
                for (k, &i) in self.compliant.iter().enumerate() {
                    w.s[i] = x[2 * nq + nm + k];
                    w.ds[i] = u[nm + na + nq + k];
                }
                let (q, v) = (&x[..nq], &x[nq..2 * nq]);
                m.skeleton.forward_velocities(&mut w.data.skeleton, q, v);
                m.path_lengths_and_speeds(&mut w.data, q, v);
                let mt = MtKinematics {
                    length: &w.data.lengths,
                    speed: &w.data.speeds,
                };
                let a = &x[2 * nq..2 * nq + nm];
                m.muscles.calc_implicit(&mut w.muscles, a, &w.s, &w.ds, mt);
                let mut total = T::c(met.basal_rate(m.skeleton.total_mass()));
                for (i, mu) in m.muscles.muscles.iter().enumerate() {
                    let o = &w.muscles.outputs[i];
                    let r = met.rates(i, u[i], o, mu.params.max_isometric_force).total;
                    if let Some(e) = each.as_deref_mut() {
                        e.push(r.re());
                    }
                    total += r;
                }
                total
            },
        )
    }
}
