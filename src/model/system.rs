//! The whole musculoskeletal model: skeleton + muscles (with paths) + coordinate actuators +
//! contact spheres + soft coordinate limits, with name lookup and allocation-free evaluation
//! generic over [`Real`]. This is what importers produce and what transcription consumes.
//!
//! Generalised forces add up as `τ_applied = R(q) F_T + Σ u_k F_opt,k e_{c_k} + τ_limit(q, q̇)`,
//! and contact enters the equations of motion as external wrenches
//! (`M v̇ + b = τ_applied + Σ Jᵀ f_contact`). Muscle lengths ℓMT(q) and lengthening speeds
//! `vMT = −Rᵀ q̇` come from the paths evaluated with the skeleton's kinematics; moment arms
//! `r = −∂ℓMT/∂q` are exact (one `Dual64` pass per coordinate).

use crate::model::contact::{ContactForce, ContactSphere};
use crate::model::muscle::path::{MusclePath, PathPoint};
use crate::model::muscle::set::MuscleSet;
use crate::model::skeleton::limits::CoordinateLimitForce;
use crate::model::skeleton::spatial::mat3_vec;
use crate::model::skeleton::{Skeleton, SkeletonData};
use crate::scalar::Real;
use nalgebra::{Vector3, Vector6};
use num_dual::Dual64;

/// Whether a coordinate is an angle (rad) or a length (m); decides `inDegrees` conversion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum MotionType {
    /// Angle (rad).
    Rotational,
    /// Displacement (m).
    Translational,
}

/// An ideal actuator on one coordinate: generalised force `optimal_force · u`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateActuator {
    /// Unique name.
    pub name: String,
    /// Velocity index of the coordinate.
    pub coordinate: usize,
    /// Force (N·m or N) per unit control.
    pub optimal_force: f64,
    /// Control bounds.
    pub control_bounds: (f64, f64),
}

/// Skeleton, muscles, actuators, contacts and limits together (immutable).
#[derive(Debug, Clone)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// Kinematic tree.
    pub skeleton: Skeleton,
    /// Motion type per coordinate (velocity order).
    pub motion_types: Vec<MotionType>,
    /// Muscles (state order).
    pub muscles: MuscleSet,
    /// One path per muscle.
    pub paths: Vec<MusclePath>,
    /// Coordinate actuators.
    pub actuators: Vec<CoordinateActuator>,
    /// Contact spheres against half-spaces.
    pub contacts: Vec<ContactSphere>,
    /// Soft coordinate limits.
    pub limits: Vec<CoordinateLimitForce>,
    /// Everything the importer could not represent exactly, one message per component.
    pub warnings: Vec<String>,
}

/// Workspace of a [`Model`] for scalar `T` (from [`Model::create_data`]).
#[derive(Debug, Clone)]
pub struct ModelData<T: Real> {
    /// Skeleton workspace.
    pub skeleton: SkeletonData<T>,
    /// ℓMT per muscle (m).
    pub lengths: Vec<T>,
    /// vMT per muscle (m/s, lengthening positive), from [`Model::muscle_lengths_and_speeds`].
    pub speeds: Vec<T>,
    /// Contact forces per sphere.
    pub contact_forces: Vec<ContactForce<T>>,
    /// External wrenches per body (ground frame).
    pub f_ext: Vec<Vector6<T>>,
    /// Generalised forces (length nv).
    pub tau: Vec<T>,
    /// Coordinates lifted to `T` (scratch).
    q_t: Vec<T>,
    /// Seed groups of [`Model::moment_arms`] (built at its first call).
    arm_passes: Vec<ArmPass>,
}

/// One dual pass of [`Model::moment_arms`]: the coordinates seeded together and the
/// `(muscle, coordinate)` moment arms it yields.
#[derive(Clone, Debug)]
struct ArmPass {
    seeds: Vec<usize>,
    reads: Vec<(usize, usize)>,
}

impl Model {
    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        self.skeleton.nq()
    }

    /// Number of generalised speeds.
    pub fn nv(&self) -> usize {
        self.skeleton.nv()
    }

    /// Number of muscles.
    pub fn nm(&self) -> usize {
        self.muscles.nm()
    }

    /// Coordinate (velocity) index by name.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.skeleton.coordinate_index(name)
    }

    /// Muscle index by name.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.index(name)
    }

    /// Body index by name (0 = ground).
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.skeleton.body_index(name)
    }

    /// A workspace for scalar `T`.
    pub fn create_data<T: Real>(&self) -> ModelData<T> {
        let zero_force = ContactForce {
            force: Vector3::zeros(),
            point: Vector3::zeros(),
            penetration: T::zero(),
        };
        ModelData {
            skeleton: self.skeleton.create_data(),
            lengths: vec![T::zero(); self.nm()],
            speeds: vec![T::zero(); self.nm()],
            contact_forces: vec![zero_force; self.contacts.len()],
            f_ext: vec![Vector6::zeros(); self.skeleton.n_bodies()],
            tau: vec![T::zero(); self.nv()],
            q_t: vec![T::zero(); self.nq()],
            arm_passes: Vec::new(),
        }
    }

    /// Group the coordinates so that no muscle depends on two of one group
    /// ([`Model::path_coordinates`]; a greedy colouring of the conflict graph, Curtis–Powell–
    /// Reid compression of the sparse Jacobian ∂ℓ/∂q). Seeding a whole group with one dual
    /// direction then gives each muscle's derivative along its one coordinate of the group.
    fn arm_passes(&self) -> Vec<ArmPass> {
        let nq = self.nq();
        let sets: Vec<Vec<usize>> = (0..self.nm())
            .map(|i| {
                if nq == self.nv() {
                    self.path_coordinates(i)
                } else {
                    (0..nq).collect()
                }
            })
            .collect();
        let mut passes: Vec<ArmPass> = Vec::new();
        for j in 0..nq {
            let users: Vec<usize> = (0..sets.len()).filter(|&i| sets[i].contains(&j)).collect();
            let fits = |p: &ArmPass| {
                !users
                    .iter()
                    .any(|&i| sets[i].iter().any(|k| p.seeds.contains(k)))
            };
            let k = match passes.iter().position(fits) {
                Some(k) => k,
                None => {
                    passes.push(ArmPass {
                        seeds: Vec::new(),
                        reads: Vec::new(),
                    });
                    passes.len() - 1
                }
            };
            passes[k].seeds.push(j);
            passes[k].reads.extend(users.iter().map(|&i| (i, j)));
        }
        passes
    }

    /// Musculotendon lengths at `q` into `d.lengths` (runs forward kinematics).
    pub fn muscle_lengths<T: Real>(&self, d: &mut ModelData<T>, q: &[T]) {
        self.skeleton.forward_kinematics(&mut d.skeleton, q);
        for (l, p) in d.lengths.iter_mut().zip(&self.paths) {
            *l = p.length(&d.skeleton, q);
        }
    }

    /// Lengths and lengthening speeds at `(q, v)` into `d.lengths`, `d.speeds` (runs forward
    /// velocities). Speeds are exact for any `T`: each segment contributes `e·(v_b − v_a)` with
    /// `e` its unit vector and `v` the ground velocities of its end points (a moving point adds
    /// `R_body f'(q_c) v_c` per component). Panics on polynomial-surrogate paths (their speed is
    /// `−rᵀv`; use [`Model::moment_arms`]).
    pub fn muscle_lengths_and_speeds<T: Real>(&self, d: &mut ModelData<T>, q: &[T], v: &[T]) {
        self.skeleton.forward_velocities(&mut d.skeleton, q, v);
        self.path_lengths_and_speeds(d, q, v);
    }

    pub(crate) fn point_velocity<T: Real>(
        &self,
        d: &SkeletonData<T>,
        pt: &PathPoint,
        q: &[T],
        v: &[T],
    ) -> Vector3<T> {
        match pt {
            PathPoint::Fixed { body, location } | PathPoint::Conditional { body, location, .. } => {
                self.skeleton.point_velocity_f64(d, *body, location)
            }
            PathPoint::Moving { body, location } => {
                let mut p = Vector3::zeros();
                let mut rate = Vector3::zeros();
                for k in 0..3 {
                    let c = &location[k];
                    let (f, df, _) = c.function.eval_d2(q[c.coordinate]);
                    p[k] = f;
                    rate[k] = df * v[c.coordinate];
                }
                self.skeleton.point_velocity(d, *body, &p) + mat3_vec(&d.body_pose(*body).r, &rate)
            }
        }
    }

    /// Lengths and moment arms at `q`: `r[i * nq + j] = −∂ℓMT_i/∂q_j` (m or dimensionless),
    /// exact, by one dual pass per group of coordinates no muscle spans two of (gait models: 2–3
    /// passes instead of nq). Moment arms about coordinates a path cannot depend on
    /// ([`Model::path_coordinates`]) are exactly 0. `d` is a `Dual64` workspace; nothing
    /// allocates after the first call.
    pub fn moment_arms(
        &self,
        d: &mut ModelData<Dual64>,
        q: &[f64],
        lengths: &mut [f64],
        r: &mut [f64],
    ) {
        let nq = self.nq();
        assert_eq!(r.len(), nq * self.nm(), "moment arms need nq * nm entries");
        if d.arm_passes.is_empty() {
            d.arm_passes = self.arm_passes();
        }
        r.iter_mut().for_each(|x| *x = 0.0);
        let passes = std::mem::take(&mut d.arm_passes);
        for pass in &passes {
            for (k, x) in d.q_t.iter_mut().enumerate() {
                *x = Dual64::new(q[k], 0.0);
            }
            for &j in &pass.seeds {
                d.q_t[j].eps = 1.0;
            }
            let qt = std::mem::take(&mut d.q_t);
            self.muscle_lengths(d, &qt);
            d.q_t = qt;
            for &(i, j) in &pass.reads {
                r[i * nq + j] = -d.lengths[i].eps;
            }
        }
        d.arm_passes = passes;
        for (l, x) in lengths.iter_mut().zip(&d.lengths) {
            *l = x.re;
        }
    }

    /// Inverse dynamics with gravity only (no muscles, contacts, actuators or limits):
    /// `τ = M(q) v̇ + b(q, v)`, into `d.tau`.
    pub fn inverse_dynamics<T: Real>(&self, d: &mut ModelData<T>, q: &[T], v: &[T], vdot: &[T]) {
        let tau = self
            .skeleton
            .inverse_dynamics(&mut d.skeleton, q, v, vdot, &[]);
        d.tau.copy_from_slice(tau);
    }

    /// Inverse dynamics with gravity and the external wrenches in `d.f_ext` (one per body incl.
    /// ground, in ground as `[moment about the ground origin; force]`, see
    /// [`wrench_at_point`](crate::model::skeleton::spatial::wrench_at_point)):
    /// `τ = M(q) v̇ + b(q, v) − Σ Jᵢᵀ fᵢ`, into `d.tau`. No muscles, actuators or limits.
    pub fn inverse_dynamics_with_loads<T: Real>(
        &self,
        d: &mut ModelData<T>,
        q: &[T],
        v: &[T],
        vdot: &[T],
    ) {
        let tau = self
            .skeleton
            .inverse_dynamics(&mut d.skeleton, q, v, vdot, &d.f_ext);
        d.tau.copy_from_slice(tau);
    }

    /// Contact forces at `(q, v)` into `d.contact_forces`, and their wrenches into `d.f_ext`
    /// (reset first). Runs forward velocities.
    pub fn contact_forces<T: Real>(&self, d: &mut ModelData<T>, q: &[T], v: &[T]) {
        self.skeleton.forward_velocities(&mut d.skeleton, q, v);
        d.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
        crate::model::contact::apply_contacts(
            &self.contacts,
            &self.skeleton,
            &d.skeleton,
            &mut d.f_ext,
            &mut d.contact_forces,
        );
    }

    /// Add coordinate-actuator forces for `controls` (one per actuator) and soft-limit forces
    /// at `(q, v)` to `tau` (length nv).
    pub fn add_actuator_and_limit_forces<T: Real>(
        &self,
        q: &[T],
        v: &[T],
        controls: &[T],
        tau: &mut [T],
    ) {
        for (a, u) in self.actuators.iter().zip(controls) {
            tau[a.coordinate] += *u * a.optimal_force;
        }
        for l in &self.limits {
            l.apply(q, v, tau);
        }
    }
}
