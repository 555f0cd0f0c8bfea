//! Forward kinematics: body poses, twists, point positions, velocities and Jacobians.
//!
//! Body `i` with parent `λ` has pose `X_λi = P · J(q) · C⁻¹` (parent offset, joint, inverse child
//! offset); for a revolute joint it is a constant combination of `sin θ` and `cos θ − 1`
//! ([`RevoluteFrames`]). Body twists recurse as `vᵢ = X_λi⁻¹ v_λ + Sᵢ q̇ᵢ` (body frames). A
//! body-fixed point `p` has ground position `Rᵢp + oᵢ` and velocity `Rᵢ(v_o + ω × p)`.

use super::data::SkeletonData;
use super::spatial::{ang, compose_into, crossf, lin, mat3_vec, sandwich_into};
use super::Skeleton;
use crate::model::PointKinematics;
use crate::scalar::{Real, Sum};
use nalgebra::{Vector3, Vector6};

impl Skeleton {
    /// Body poses and motion subspaces at `q` (joint biases assume zero velocity).
    pub fn forward_kinematics<T: Real>(&self, d: &mut SkeletonData<T>, q: &[T]) {
        let zeros = std::mem::take(&mut d.zeros);
        self.joints_pass(d, q, &zeros, false);
        d.zeros = zeros;
    }

    /// Poses, motion subspaces, joint biases and body twists at `(q, v)`.
    pub fn forward_velocities<T: Real>(&self, d: &mut SkeletonData<T>, q: &[T], v: &[T]) {
        self.joints_pass(d, q, v, true);
    }

    /// `bodies` and all their ancestors, ground excluded, each after its parent: the list
    /// [`Self::forward_velocities_of`] takes.
    pub fn with_ancestors(&self, bodies: impl IntoIterator<Item = usize>) -> Vec<usize> {
        let mut set = std::collections::BTreeSet::new();
        for mut b in bodies {
            while b != 0 && set.insert(b) {
                b = self.nodes[b].parent;
            }
        }
        let depth = |mut b: usize| {
            let mut k = 0;
            while b != 0 {
                b = self.nodes[b].parent;
                k += 1;
            }
            k
        };
        let mut out: Vec<usize> = set.into_iter().collect();
        out.sort_by_key(|&b| depth(b));
        out
    }

    /// [`Self::forward_velocities`] for `bodies` only, each listed after its parent and with
    /// all its ancestors listed ([`Self::with_ancestors`]); the other bodies keep what they had.
    pub fn forward_velocities_of<T: Real>(
        &self,
        d: &mut SkeletonData<T>,
        q: &[T],
        v: &[T],
        bodies: &[usize],
    ) {
        for &i in bodies {
            self.joint_local(d, i, q, v);
            self.propagate_body(d, i, true);
        }
    }

    /// Body twists at generalised velocity `v` for `bodies` (listed as for
    /// [`Self::forward_velocities_of`]), reusing the poses and motion subspaces already in `d`
    /// from a pass at the same `q`. Joint biases keep the values of that pass.
    pub fn velocities_of<T: Real>(&self, d: &mut SkeletonData<T>, v: &[T], bodies: &[usize]) {
        for &i in bodies {
            self.joint_twist(d, i, v);
            self.body_twist(d, i);
        }
    }

    fn joints_pass<T: Real>(&self, d: &mut SkeletonData<T>, q: &[T], v: &[T], with_v: bool) {
        assert!(
            q.len() == self.nq && v.len() == self.nv,
            "q/v length mismatch: expected nq={}, nv={}",
            self.nq,
            self.nv
        );
        for i in 1..self.nodes.len() {
            self.joint_local(d, i, q, v);
            self.propagate_body(d, i, with_v);
        }
    }

    /// Joint quantities of body `i`: `x_parent`, motion subspace, bias `Ṡq̇`, joint twist.
    pub(crate) fn joint_local<T: Real>(&self, d: &mut SkeletonData<T>, i: usize, q: &[T], v: &[T]) {
        let n = &self.nodes[i];
        if let Some(rf) = &d.revolute[i] {
            rf.pose_into(&mut d.x_parent[i], q[n.q_start]);
            for (e, &c) in d.s[n.v_start].iter_mut().zip(rf.s.iter()) {
                *e = T::c(c);
            }
            d.c_j[i].iter_mut().for_each(|e| *e = T::zero());
            self.joint_twist(d, i, v);
            return;
        }
        let (qs, vs, nv) = (n.q_start, n.v_start, n.joint.nv());
        let vj = &v[vs..vs + nv];
        let s = &mut d.s[vs..vs + nv];
        let (xj, c) = n.joint.calc(&q[qs..qs + n.joint.nq()], vj, s);
        let co = &d.co[i];
        for sk in s.iter_mut() {
            *sk = co.motion_to_parent_of(sk);
        }
        d.c_j[i] = co.motion_to_parent_of(&c);
        sandwich_into(&mut d.x_parent[i], &d.po[i], &xj, &d.co_inv[i]);
        self.joint_twist(d, i, v);
    }

    /// Pose in ground and (optionally) twist of body `i` from its parent's.
    pub(crate) fn propagate_body<T: Real>(&self, d: &mut SkeletonData<T>, i: usize, with_v: bool) {
        let p = self.nodes[i].parent;
        // Parents are added before their children, so `p < i`.
        let (done, rest) = d.x_world.split_at_mut(i);
        compose_into(&mut rest[0], &done[p], &d.x_parent[i]);
        if with_v {
            self.body_twist(d, i);
        }
    }

    /// Joint twist `v_J = Σₖ Sₖ vₖ` of body `i` (motion subspace already in `d`).
    fn joint_twist<T: Real>(&self, d: &mut SkeletonData<T>, i: usize, v: &[T]) {
        let n = &self.nodes[i];
        let range = n.v_start..n.v_start + n.joint.nv();
        let (s, vj) = (&d.s[range.clone()], &v[range]);
        for (c, e) in d.v_j[i].iter_mut().enumerate() {
            let mut acc = Sum::new();
            for (sk, vk) in s.iter().zip(vj) {
                acc.mul(&sk[c], vk);
            }
            *e = acc.finish();
        }
    }

    /// Body twist `vᵢ = X_λi⁻¹ v_λ + v_J` from the parent's (each entry one sum).
    fn body_twist<T: Real>(&self, d: &mut SkeletonData<T>, i: usize) {
        let p = self.nodes[i].parent;
        let (done, rest) = d.v.split_at_mut(i);
        let (vp, x, vj) = (&done[p], &d.x_parent[i], &d.v_j[i]);
        let pw = x.p_cross(vp, 0);
        for (c, e) in rest[0].iter_mut().enumerate() {
            let mut s = Sum::new();
            x.motion_to_child_into(vp, &pw, c, &mut s);
            s.add(&vj[c]);
            *e = s.finish();
        }
    }

    /// Ground position of point `p` (body frame) on body `body` (after forward kinematics).
    pub fn point_position<T: Real>(
        &self,
        d: &SkeletonData<T>,
        body: usize,
        p: &Vector3<T>,
    ) -> Vector3<T> {
        d.x_world[body].apply(p)
    }

    /// Ground velocity of body-fixed point `p` (after [`Skeleton::forward_velocities`]).
    pub fn point_velocity<T: Real>(
        &self,
        d: &SkeletonData<T>,
        body: usize,
        p: &Vector3<T>,
    ) -> Vector3<T> {
        let tw = &d.v[body];
        mat3_vec(&d.x_world[body].r, &(lin(tw) + ang(tw).cross(p)))
    }

    /// [`Self::point_velocity`] of a constant point (cheaper for wide dual numbers).
    pub fn point_velocity_f64<T: Real>(
        &self,
        d: &SkeletonData<T>,
        body: usize,
        p: &Vector3<f64>,
    ) -> Vector3<T> {
        let tw = &d.v[body];
        // v + ω × p = v − p × ω with p constant.
        let pw = crossf(p, &ang(tw));
        let vp = Vector3::from_fn(|i, _| tw[3 + i].sub_r(&pw[i]));
        mat3_vec(&d.x_world[body].r, &vp)
    }

    /// Twist of body `body` expressed in ground at the ground origin, `[ω; v_O]`.
    pub fn body_twist_in_ground<T: Real>(&self, d: &SkeletonData<T>, body: usize) -> Vector6<T> {
        d.x_world[body].motion_to_parent(&d.v[body])
    }

    /// Translational Jacobian of body-fixed point `p` (after forward kinematics): `out` is
    /// 3×nv row-major, `ṗ_ground = J v`.
    pub fn point_jacobian<T: Real>(
        &self,
        d: &SkeletonData<T>,
        body: usize,
        p: &Vector3<T>,
        out: &mut [T],
    ) {
        let nv = self.nv;
        assert_eq!(
            out.len(),
            3 * nv,
            "point_jacobian: out must have 3*nv entries"
        );
        out.iter_mut().for_each(|x| *x = T::zero());
        let pg = d.x_world[body].apply(p);
        let mut j = body;
        while j != 0 {
            let n = &self.nodes[j];
            for k in n.v_start..n.v_start + n.joint.nv() {
                let sg = d.x_world[j].motion_to_parent(&d.s[k]);
                let col = lin(&sg) + ang(&sg).cross(&pg);
                for r in 0..3 {
                    out[r * nv + k] = col[r];
                }
            }
            j = n.parent;
        }
    }

    /// Spatial Jacobian of body `body` in ground (after forward kinematics): `out` is 6×nv
    /// row-major with `[ω; v_O] = J v`, `v_O` the velocity of the body-fixed point at the ground
    /// origin. Its transpose maps a ground wrench `[n_O; f]` on the body to generalized forces:
    /// `∂τ/∂w = −Jᵀ` for [`Skeleton::inverse_dynamics`]'s external wrenches.
    pub fn body_jacobian<T: Real>(&self, d: &SkeletonData<T>, body: usize, out: &mut [T]) {
        let nv = self.nv;
        assert_eq!(
            out.len(),
            6 * nv,
            "body_jacobian: out must have 6*nv entries"
        );
        out.iter_mut().for_each(|x| *x = T::zero());
        let mut j = body;
        while j != 0 {
            let n = &self.nodes[j];
            for k in n.v_start..n.v_start + n.joint.nv() {
                let sg = d.x_world[j].motion_to_parent(&d.s[k]);
                for r in 0..6 {
                    out[r * nv + k] = sg[r];
                }
            }
            j = n.parent;
        }
    }

    /// Whole-body centre of mass in ground (after forward kinematics).
    pub fn center_of_mass<T: Real>(&self, d: &SkeletonData<T>) -> Vector3<T> {
        let mut c = Vector3::zeros();
        let mut m = 0.0;
        for (i, n) in self.nodes.iter().enumerate().skip(1) {
            c += d.x_world[i].apply(&n.body.com.map(T::c)) * T::c(n.body.mass);
            m += n.body.mass;
        }
        c / T::c(m)
    }

    /// Kinetic energy `½ Σ vᵢᵀ Iᵢ vᵢ` (after [`Skeleton::forward_velocities`]).
    pub fn kinetic_energy<T: Real>(&self, d: &SkeletonData<T>) -> T {
        let mut e = T::zero();
        for i in 1..self.nodes.len() {
            e += d.v[i].dot(&d.inertia[i].mul(&d.v[i]));
        }
        e * 0.5
    }

    /// Gravitational potential energy `−Σ mᵢ g·cᵢ` (after forward kinematics).
    pub fn potential_energy<T: Real>(&self, d: &SkeletonData<T>) -> T {
        let g = self.gravity.map(T::c);
        let mut e = T::zero();
        for (i, n) in self.nodes.iter().enumerate().skip(1) {
            e -= g.dot(&d.x_world[i].apply(&n.body.com.map(T::c))) * n.body.mass;
        }
        e
    }
}

/// The constants of a revolute joint's pose in the parent body.
///
/// With the joint frames `P` (in the parent) and `C` (in the child) constant and the joint
/// rotation `R(θ) = 1 + sin θ·K + (cos θ − 1)·(1 − a aᵀ)` about the unit axis `a`
/// (`K = [a]×`, as [`axis_rotation`](super::spatial::axis_rotation)), the pose
/// `X_λi = P·R(θ)·C⁻¹` is, entry by entry, `c₀ + sin θ·c₁ + (cos θ − 1)·c₂`: rotation
/// `R_P R(θ) R_C⁻¹`, translation `R_P R(θ) p_C⁻¹ + p_P`. The motion subspace `C·[a; 0]` and
/// the bias (zero) are constant.
#[derive(Debug, Clone)]
pub(crate) struct RevoluteFrames {
    /// `c₀, c₁, c₂` of the rotation.
    r: [nalgebra::Matrix3<f64>; 3],
    /// `c₀, c₁, c₂` of the translation.
    p: [Vector3<f64>; 3],
    /// The motion subspace column in the body frame.
    pub(crate) s: Vector6<f64>,
}

impl RevoluteFrames {
    pub(crate) fn new(
        a: &Vector3<f64>,
        po: &super::spatial::Pose<f64>,
        co: &super::spatial::Pose<f64>,
        co_inv: &super::spatial::Pose<f64>,
    ) -> Self {
        let k = a.cross_matrix();
        let p = nalgebra::Matrix3::identity() - a * a.transpose();
        let m = [nalgebra::Matrix3::identity(), k, p];
        Self {
            r: m.map(|m| po.r * m * co_inv.r),
            p: std::array::from_fn(|j| {
                po.r * m[j] * co_inv.p + if j == 0 { po.p } else { Vector3::zeros() }
            }),
            s: co.motion_to_parent_of(&super::spatial::join(a, &Vector3::zeros())),
        }
    }

    /// `out = X_λi(θ)`.
    #[inline]
    pub(crate) fn pose_into<T: Real>(&self, out: &mut super::spatial::Pose<T>, theta: T) {
        let (sn, cm1) = (theta.sin(), theta.cos() - T::one());
        let entry = |c: [f64; 3]| {
            let mut s = Sum::new();
            s.constant(c[0]);
            s.scaled(&sn, c[1]);
            s.scaled(&cm1, c[2]);
            s.finish()
        };
        for i in 0..3 {
            for j in 0..3 {
                out.r[(i, j)] = entry([self.r[0][(i, j)], self.r[1][(i, j)], self.r[2][(i, j)]]);
            }
            out.p[i] = entry([self.p[0][i], self.p[1][i], self.p[2][i]]);
        }
    }
}

impl<T: Real> PointKinematics<T> for SkeletonData<T> {
    fn point_in_ground(&self, body: usize, p: &Vector3<T>) -> Vector3<T> {
        self.x_world[body].apply(p)
    }
    fn point_in_ground_f64(&self, body: usize, p: &Vector3<f64>) -> Vector3<T> {
        self.x_world[body].apply_f64(p)
    }
}
