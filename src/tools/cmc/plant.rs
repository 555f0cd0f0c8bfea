//! The simulated system CMC integrates: skeleton + muscles (activation and fiber/tendon
//! states) + reserve actuators + external loads, as `ẋ = f(t, x, u, c)`.
//!
//! State layout (length `nq + nv + 2 nm`): `x = [q | v | a | s]` with `s` the muscles' fiber
//! states (f̃T for the De Groote–Fregly tendon-force state; ignored for a rigid tendon).
//! Controls held over an interval: excitations `u` (nm) and reserve controls `c` (nr).
//!
//! `ẋ = [v | M⁻¹(R F_T + τ_res + τ_lim + Σ Jᵀ f_ext − b) | ȧ(u, a) | ṡ(a, s, ℓMT, vMT)]`
//! with ℓMT and the moment arms R from the paths (exact, dual numbers), `vMT = −Rᵀ v`,
//! reserve controls acting as coordinate forces F°c or as wrenches (point/torque actuators,
//! see [`Actuator`]) and the external loads interpolated at `t` (the ID tool's convention).

use crate::model::muscle::set::{generalized_forces, MtKinematics, MuscleSetData};
use crate::model::skeleton::spatial::wrench_at_point;
use crate::model::{Model, ModelData};
use crate::tools::static_opt::reserves::{ActuatorDef, ActuatorKind};
use crate::trajectory::external_loads::ExternalLoads;
use nalgebra::{Vector3, Vector6};
use num_dual::Dual64;

/// A reserve/residual actuator resolved against the model (indices instead of names).
#[derive(Clone, Debug, PartialEq)]
pub enum Actuator {
    /// Generalised force F°c on velocity index `coordinate`.
    Coordinate {
        /// Velocity index.
        coordinate: usize,
    },
    /// Force F°c along `direction` at `point` of `body`.
    Point {
        /// Body index.
        body: usize,
        /// Point (body frame unless `point_is_global`).
        point: Vector3<f64>,
        /// Point given in ground.
        point_is_global: bool,
        /// Direction (body frame unless `force_is_global`).
        direction: Vector3<f64>,
        /// Direction given in ground.
        force_is_global: bool,
    },
    /// Torque F°c about `axis` on body `a`, minus on body `b`.
    Torque {
        /// Body A.
        a: usize,
        /// Body B.
        b: usize,
        /// Axis (A's frame unless `global`).
        axis: Vector3<f64>,
        /// Axis given in ground.
        global: bool,
    },
}

impl Actuator {
    /// Resolve an actuators-file entry; the error names the actuator and the missing item.
    pub fn resolve(model: &Model, def: &ActuatorDef) -> Result<Self, String> {
        let body = |b: &str| {
            model
                .body_index(b)
                .ok_or_else(|| format!("actuator '{}': body '{b}' is not in the model", def.name))
        };
        Ok(match &def.kind {
            ActuatorKind::Coordinate { coordinate } => Actuator::Coordinate {
                coordinate: model.coordinate_index(coordinate).ok_or_else(|| {
                    format!(
                        "actuator '{}': coordinate '{coordinate}' is not in the model",
                        def.name
                    )
                })?,
            },
            ActuatorKind::Point {
                body: b,
                point,
                point_is_global,
                direction,
                force_is_global,
            } => Actuator::Point {
                body: body(b)?,
                point: Vector3::from(*point),
                point_is_global: *point_is_global,
                direction: Vector3::from(*direction),
                force_is_global: *force_is_global,
            },
            ActuatorKind::Torque {
                body_a,
                body_b,
                axis,
                torque_is_global,
            } => Actuator::Torque {
                a: body(body_a)?,
                b: body(body_b)?,
                axis: Vector3::from(*axis),
                global: *torque_is_global,
            },
        })
    }

    /// Add the wrench of output `force` (N or N·m) to `f_ext` (needs forward kinematics in
    /// `d`); coordinate actuators add nothing here.
    pub fn add_wrench(&self, d: &ModelData<f64>, force: f64, f_ext: &mut [Vector6<f64>]) {
        match self {
            Actuator::Coordinate { .. } => {}
            Actuator::Point {
                body,
                point,
                point_is_global,
                direction,
                force_is_global,
            } => {
                let pose = d.skeleton.body_pose(*body);
                let p = if *point_is_global {
                    *point
                } else {
                    pose.apply(point)
                };
                let dir = if *force_is_global {
                    *direction
                } else {
                    pose.r * direction
                };
                f_ext[*body] += wrench_at_point(&(dir * force), &p);
            }
            Actuator::Torque { a, b, axis, global } => {
                let m = if *global {
                    *axis
                } else {
                    d.skeleton.body_pose(*a).r * axis
                } * force;
                let w = Vector6::new(m.x, m.y, m.z, 0.0, 0.0, 0.0);
                f_ext[*a] += w;
                f_ext[*b] -= w;
            }
        }
    }
}

/// The plant: model, resolved reserves with their optimal forces, loads.
#[derive(Clone, Debug)]
pub struct Plant<'m> {
    /// The model.
    pub model: &'m Model,
    /// Reserves (order of the actuators file) and their optimal forces F°.
    pub reserves: Vec<(Actuator, f64)>,
    /// External loads and the body index of each force.
    pub loads: Option<(ExternalLoads, Vec<usize>)>,
    /// Coordinates some muscle crosses (moment arms are computed for these only; the others'
    /// are zero); empty = all. See [`Plant::crossed_coordinates`].
    pub crossed: Vec<usize>,
}

/// Workspace of a [`Plant`] (allocated once).
#[derive(Clone, Debug)]
pub struct PlantWork {
    /// f64 model workspace.
    pub d: ModelData<f64>,
    dd: ModelData<Dual64>,
    qd: Vec<Dual64>,
    /// ℓMT per muscle (m).
    pub lengths: Vec<f64>,
    /// vMT per muscle (m/s).
    pub speeds: Vec<f64>,
    /// Moment arms `r[i * nq + j]` (m).
    pub r: Vec<f64>,
    /// Muscle outputs of the last evaluation.
    pub muscles: MuscleSetData<f64>,
    /// Applied generalised forces.
    pub tau: Vec<f64>,
    /// External wrenches per body.
    pub f_ext: Vec<Vector6<f64>>,
    row: Vec<f64>,
    zeros: Vec<f64>,
    base: Vec<f64>,
}

impl<'m> Plant<'m> {
    /// Number of states `nq + nv + 2 nm`.
    pub fn nx(&self) -> usize {
        self.model.nq() + self.model.nv() + 2 * self.model.nm()
    }

    /// A workspace.
    pub fn create_work(&self) -> PlantWork {
        let m = self.model;
        PlantWork {
            d: m.create_data(),
            dd: m.create_data(),
            qd: vec![Dual64::from(0.0); m.nq()],
            lengths: vec![0.0; m.nm()],
            speeds: vec![0.0; m.nm()],
            r: vec![0.0; m.nq() * m.nm()],
            muscles: m.muscles.create_data(),
            tau: vec![0.0; m.nv()],
            f_ext: vec![Vector6::zeros(); m.skeleton.n_bodies()],
            zeros: vec![0.0; m.nv()],
            base: vec![0.0; m.nv()],
            row: vec![0.0; self.loads.as_ref().map_or(0, |(l, _)| l.data.labels.len())],
        }
    }

    /// The coordinates whose moment arm exceeds 1e-9 m for some muscle in some of the
    /// configurations `qs` (e.g. samples of the desired kinematics): the others (a floating
    /// base, joints no muscle crosses) move every muscle's path rigidly.
    pub fn crossed_coordinates(model: &Model, qs: &[Vec<f64>]) -> Vec<usize> {
        let (nq, nm) = (model.nq(), model.nm());
        let mut d = model.create_data::<Dual64>();
        let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nq * nm]);
        let mut crossed = vec![false; nq];
        for q in qs {
            model.moment_arms(&mut d, q, &mut len, &mut r);
            for (j, c) in crossed.iter_mut().enumerate() {
                *c |= (0..nm).any(|i| r[i * nq + j].abs() > 1e-9);
            }
        }
        (0..nq).filter(|&j| crossed[j]).collect()
    }

    /// Musculotendon lengths, moment arms and lengthening speeds at `(q, v)` into `w`: one
    /// dual-number pass per crossed coordinate.
    pub fn muscle_geometry(&self, w: &mut PlantWork, q: &[f64], v: &[f64]) {
        let nq = self.model.nq();
        if self.crossed.is_empty() {
            self.model
                .moment_arms(&mut w.dd, q, &mut w.lengths, &mut w.r);
        } else {
            w.r.iter_mut().for_each(|x| *x = 0.0);
            for &j in &self.crossed {
                for (k, x) in w.qd.iter_mut().enumerate() {
                    *x = Dual64::new(q[k], if k == j { 1.0 } else { 0.0 });
                }
                self.model.muscle_lengths(&mut w.dd, &w.qd);
                for (i, l) in w.dd.lengths.iter().enumerate() {
                    w.r[i * nq + j] = -l.eps;
                    w.lengths[i] = l.re;
                }
            }
        }
        for (i, s) in w.speeds.iter_mut().enumerate() {
            *s = -(0..nq).map(|j| w.r[i * nq + j] * v[j]).sum::<f64>();
        }
    }

    /// External loads at `t` plus the wrench-type reserves at outputs `c·F°`, into
    /// `w.f_ext` (needs forward kinematics at the current q in `w.d`).
    pub fn external_wrenches(&self, w: &mut PlantWork, t: f64, c: &[f64]) {
        self.load_wrenches(w, t);
        for ((a, fopt), ck) in self.reserves.iter().zip(c) {
            a.add_wrench(&w.d, ck * fopt, &mut w.f_ext);
        }
    }

    /// The external loads at `t` (linear interpolation of the table) into `w.f_ext`.
    pub fn load_wrenches(&self, w: &mut PlantWork, t: f64) {
        w.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
        if let Some((loads, bodies)) = &self.loads {
            loads.data.interpolate(t, &mut w.row);
            let row = &w.row;
            let pick = |c: Option<[usize; 3]>| {
                c.map_or(Vector3::zeros(), |c| {
                    Vector3::new(row[c[0]], row[c[1]], row[c[2]])
                })
            };
            for (f, &b) in loads.forces.iter().zip(bodies) {
                let mut wr = wrench_at_point(&pick(Some(f.force_columns)), &pick(f.point_columns));
                let tq = pick(f.torque_columns);
                wr[0] += tq.x;
                wr[1] += tq.y;
                wr[2] += tq.z;
                w.f_ext[b] += wr;
            }
        }
    }

    /// `ẋ` at `(t, x)` with excitations `u` and reserve controls `c`. Errors name the muscle
    /// or coordinate whose value is not finite.
    pub fn rhs(
        &self,
        w: &mut PlantWork,
        t: f64,
        x: &[f64],
        u: &[f64],
        c: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), String> {
        let m = self.model;
        let (nq, nv, nm) = (m.nq(), m.nv(), m.nm());
        let (q, rest) = x.split_at(nq);
        let (v, rest) = rest.split_at(nv);
        let (a, s) = rest.split_at(nm);
        self.muscle_geometry(w, q, v);
        let mt = MtKinematics {
            length: &w.lengths,
            speed: &w.speeds,
        };
        m.muscles.calc_explicit(&mut w.muscles, a, s, mt);
        m.muscles.calc_activation(&mut w.muscles, u, a);
        if let Some(i) = (0..nm)
            .find(|&i| !(w.muscles.tendon_force[i].is_finite() && w.muscles.fiber[i].is_finite()))
        {
            return Err(format!(
                "muscle '{}': tendon force not finite (a = {:.4}, fiber state = {:.4}, ℓMT = {:.4} m)",
                m.muscles.muscles[i].name(),
                a[i],
                s[i],
                w.lengths[i]
            ));
        }
        generalized_forces(&w.r, &w.muscles.tendon_force, &mut w.tau);
        for ((act, fopt), ck) in self.reserves.iter().zip(c) {
            if let Actuator::Coordinate { coordinate } = act {
                w.tau[*coordinate] += ck * fopt;
            }
        }
        m.limits.iter().for_each(|l| l.apply(q, v, &mut w.tau));
        m.skeleton.forward_kinematics(&mut w.d.skeleton, q);
        self.external_wrenches(w, t, c);
        let qdd = m
            .skeleton
            .forward_dynamics(&mut w.d.skeleton, q, v, &w.tau, &w.f_ext)
            .map_err(|e| e.to_string())?;
        if let Some(j) = qdd.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "coordinate '{}': acceleration not finite",
                m.skeleton.coordinates()[j].name
            ));
        }
        xdot[..nq].copy_from_slice(v);
        xdot[nq..nq + nv].copy_from_slice(qdd);
        xdot[nq + nv..nq + nv + nm].copy_from_slice(&w.muscles.activation_rate);
        xdot[nq + nv + nm..].copy_from_slice(&w.muscles.fiber);
        Ok(())
    }

    /// Inverse dynamics `M v̇ + b − τ_lim − Σ Jᵀ f_ext` at `(q, v, v̇)` with the loads at `t`
    /// (no muscles, no reserves) into `w.d.tau`: the generalised force the actuators must
    /// supply.
    pub fn required_forces(&self, w: &mut PlantWork, t: f64, q: &[f64], v: &[f64], vdot: &[f64]) {
        self.model.skeleton.forward_kinematics(&mut w.d.skeleton, q);
        self.load_wrenches(w, t);
        w.d.f_ext.copy_from_slice(&w.f_ext);
        self.model.inverse_dynamics_with_loads(&mut w.d, q, v, vdot);
        w.tau.iter_mut().for_each(|x| *x = 0.0);
        self.model
            .limits
            .iter()
            .for_each(|l| l.apply(q, v, &mut w.tau));
        w.d.tau.iter_mut().zip(&w.tau).for_each(|(t, x)| *t -= x);
    }

    /// Generalised force per unit actuator force of every reserve at `q` (column-major
    /// `nv × nr`; a coordinate reserve's column is its unit vector): `Jᵀ w` for the unit
    /// wrench `w`, as `τ_ID(0) − τ_ID(w)` (inverse dynamics is affine in the wrenches).
    pub fn reserve_columns(&self, w: &mut PlantWork, q: &[f64], out: &mut [f64]) {
        let nv = self.model.nv();
        self.model.skeleton.forward_kinematics(&mut w.d.skeleton, q);
        let zeros = std::mem::take(&mut w.zeros);
        w.d.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
        self.model
            .inverse_dynamics_with_loads(&mut w.d, q, &zeros, &zeros);
        w.base.copy_from_slice(&w.d.tau);
        for (r, (act, _)) in self.reserves.iter().enumerate() {
            let col = &mut out[r * nv..(r + 1) * nv];
            col.iter_mut().for_each(|x| *x = 0.0);
            if let Actuator::Coordinate { coordinate } = act {
                col[*coordinate] = 1.0;
                continue;
            }
            w.d.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
            let mut fe = std::mem::take(&mut w.d.f_ext);
            act.add_wrench(&w.d, 1.0, &mut fe);
            w.d.f_ext = fe;
            self.model
                .inverse_dynamics_with_loads(&mut w.d, q, &zeros, &zeros);
            for ((c, b), t) in col.iter_mut().zip(&w.base).zip(&w.d.tau) {
                *c = b - t;
            }
        }
        w.zeros = zeros;
    }
}
