//! Inverse dynamics (RNEA), mass matrix (CRBA) and forward dynamics (CRBA + Cholesky).
//!
//! Equations of motion `M(q) v̇ + b(q, v) = τ + Σ Jᵢᵀ fᵢ`. RNEA in body frames (Featherstone
//! 2008, ch. 5): `aᵢ = X_λi⁻¹ a_λ + Sᵢ v̇ᵢ + Ṡᵢ q̇ᵢ + vᵢ × (Sᵢ q̇ᵢ)` with `a₀ = [0; −g]`,
//! `fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ − fᵢᵉˣᵗ`, `τᵢ = Sᵢᵀ fᵢ`, `f_λ += X_λi* fᵢ`.
//! External wrenches are given per body in ground as `[moment about ground origin; force]`
//! (see [`wrench_at_point`](super::spatial::wrench_at_point)); pass `&[]` for none.

use super::data::SkeletonData;
use super::spatial::{cross_force_into, cross_motion_into, dot6, join};
use super::{Skeleton, SkeletonError};
use crate::scalar::{Real, RefArith, Sum};
use nalgebra::{DMatrix, Vector3, Vector6};

impl Skeleton {
    /// Generalized forces `τ = M v̇ + b − Σ Jᵀ f_ext` (N·m or N per coordinate).
    pub fn inverse_dynamics<'a, T: Real>(
        &self,
        d: &'a mut SkeletonData<T>,
        q: &[T],
        v: &[T],
        vdot: &[T],
        f_ext: &[Vector6<T>],
    ) -> &'a [T] {
        self.forward_velocities(d, q, v);
        self.rnea_pass(d, vdot, f_ext);
        d.tau.as_slice()
    }

    /// RNEA on kinematics already computed by `forward_velocities`.
    /// [`Self::inverse_dynamics`] reusing the kinematics already in `d` (after
    /// [`Self::forward_velocities`] at the same `q`, `v`).
    pub fn inverse_dynamics_prepared<'a, T: Real>(
        &self,
        d: &'a mut SkeletonData<T>,
        vdot: &[T],
        f_ext: &[Vector6<T>],
    ) -> &'a [T] {
        self.rnea_pass(d, vdot, f_ext);
        d.tau.as_slice()
    }

    /// [`Self::inverse_dynamics_prepared`] over `bodies` alone, listed as for
    /// [`Self::forward_velocities_of`] (which must have moved them): the other bodies count as
    /// massless and unloaded, their kinematics are not read and their coordinates get τ = 0.
    /// A body's own share of `λᵀτ` depends only on the coordinates above it, so leaving bodies
    /// out changes no second derivative in the coordinates of the bodies that remain.
    pub fn inverse_dynamics_of<'a, T: Real>(
        &self,
        d: &'a mut SkeletonData<T>,
        vdot: &[T],
        f_ext: &[Vector6<T>],
        bodies: &[usize],
    ) -> &'a [T] {
        d.tau.iter_mut().for_each(|t| *t = T::zero());
        self.rnea_root(d);
        for &i in bodies {
            self.rnea_forward_body(d, i, vdot, f_ext);
        }
        for &i in bodies.iter().rev() {
            self.rnea_backward_body(d, i);
        }
        d.tau.as_slice()
    }

    /// `M(q) x` from one RNEA pass at zero velocity and zero gravity (no external loads);
    /// also leaves the poses at `q` in `d`.
    pub fn mass_times<'a, T: Real>(&self, d: &'a mut SkeletonData<T>, q: &[T], x: &[T]) -> &'a [T] {
        assert_eq!(x.len(), self.nv, "x length must be nv = {}", self.nv);
        let zeros = std::mem::take(&mut d.zeros);
        self.forward_velocities(d, q, &zeros);
        d.zeros = zeros;
        d.a[0] = Vector6::zeros();
        d.f[0] = Vector6::zeros();
        for i in 1..self.nodes.len() {
            self.rnea_forward_body(d, i, x, &[]);
        }
        self.rnea_backward(d);
        d.tau.as_slice()
    }

    fn rnea_pass<T: Real>(&self, d: &mut SkeletonData<T>, vdot: &[T], f_ext: &[Vector6<T>]) {
        assert_eq!(vdot.len(), self.nv, "vdot length must be nv = {}", self.nv);
        assert!(
            f_ext.is_empty() || f_ext.len() == self.nodes.len(),
            "f_ext must be empty or one wrench per body (incl. ground)"
        );
        self.rnea_root(d);
        for i in 1..self.nodes.len() {
            self.rnea_forward_body(d, i, vdot, f_ext);
        }
        self.rnea_backward(d);
    }

    /// Root acceleration `a₀ = [0; −g]` (gravity as a fictitious base acceleration).
    pub(crate) fn rnea_root<T: Real>(&self, d: &mut SkeletonData<T>) {
        d.a[0] = join(&Vector3::zeros(), &(-self.gravity.map(T::c)));
        d.f[0] = Vector6::zeros();
    }

    /// Acceleration and own wrench (before adding children) of body `i`: each entry of
    /// `aᵢ = X_λi⁻¹ a_λ + c_J + vᵢ × v_J + Sᵢ v̇ᵢ` and of `fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ − fᵢᵉˣᵗ` is
    /// one [`Sum`], written in place.
    pub(crate) fn rnea_forward_body<T: Real>(
        &self,
        d: &mut SkeletonData<T>,
        i: usize,
        vdot: &[T],
        f_ext: &[Vector6<T>],
    ) {
        let n = &self.nodes[i];
        let range = n.v_start..n.v_start + n.joint.nv();
        let (done, rest) = d.a.split_at_mut(i);
        let (ap, a) = (&done[n.parent], &mut rest[0]);
        let x = &d.x_parent[i];
        let pw = x.p_cross(ap, 0);
        let (v, vj, cj) = (&d.v[i], &d.v_j[i], &d.c_j[i]);
        for c in 0..6 {
            let mut s = Sum::new();
            x.motion_to_child_into(ap, &pw, c, &mut s);
            s.add(&cj[c]);
            cross_motion_into(v, vj, c, &mut s);
            for (sk, ak) in d.s[range.clone()].iter().zip(&vdot[range.clone()]) {
                s.mul(&sk[c], ak);
            }
            a[c] = s.finish();
        }
        let inertia = &d.inertia_f[i];
        let iv = inertia.mul_of(v);
        // Bodies without a load (constant zeros) skip the load terms.
        let ext = f_ext
            .get(i)
            .filter(|fe| !fe.iter().all(RefArith::is_zero_const))
            .map(|fe| (&d.x_world[i], fe, d.x_world[i].p_cross(fe, 3)));
        let f = &mut d.f[i];
        for c in 0..6 {
            let mut s = Sum::new();
            inertia.mul_into_of(a, c, &mut s);
            cross_force_into(v, &iv, c, &mut s);
            if let Some((xw, fe, pf)) = &ext {
                xw.force_to_child_sub(fe, pf, c, &mut s);
            }
            f[c] = s.finish();
        }
    }

    /// Backward pass: `τ = Sᵀf`, accumulating each body's wrench into its parent.
    pub(crate) fn rnea_backward<T: Real>(&self, d: &mut SkeletonData<T>) {
        for i in (1..self.nodes.len()).rev() {
            self.rnea_backward_body(d, i);
        }
    }

    fn rnea_backward_body<T: Real>(&self, d: &mut SkeletonData<T>, i: usize) {
        let n = &self.nodes[i];
        for k in n.v_start..n.v_start + n.joint.nv() {
            d.tau[k] = dot6(&d.s[k], &d.f[i]);
        }
        let (done, rest) = d.f.split_at_mut(i);
        let (fp, fi) = (&mut done[n.parent], &rest[0]);
        let x = &d.x_parent[i];
        let fl = x.rot_lin(fi);
        for c in 0..6 {
            let mut s = Sum::new();
            s.add(&fp[c]);
            x.force_to_parent_into(fi, &fl, c, &mut s);
            fp[c] = s.finish();
        }
    }

    /// `out += Jᵀ w`: the generalised force of wrench `w` (ground frame, `[moment about the
    /// ground origin; force]`) acting on `body`, at the configuration of the last forward
    /// kinematics in `d`. The wrench is carried from the body to the root, and each joint on
    /// the way takes `Sᵀ f` — the external-load part of RNEA alone, without the inertial
    /// terms. A wrench on ground (body 0) moves no coordinate.
    pub fn add_wrench_generalized_force<T: Real>(
        &self,
        d: &SkeletonData<T>,
        body: usize,
        w: &Vector6<T>,
        out: &mut [T],
    ) {
        if body == 0 {
            return;
        }
        let mut f = d.x_world[body].force_to_child(w);
        let mut i = body;
        while i != 0 {
            let n = &self.nodes[i];
            let range = n.v_start..n.v_start + n.joint.nv();
            for (o, s) in out[range.clone()].iter_mut().zip(&d.s[range]) {
                *o += s.dot(&f);
            }
            f = d.x_parent[i].force_to_parent(&f);
            i = n.parent;
        }
    }

    /// Joint-space mass matrix `M(q)` (CRBA), stored in the workspace and returned.
    pub fn mass_matrix<'a, T: Real>(&self, d: &'a mut SkeletonData<T>, q: &[T]) -> &'a DMatrix<T> {
        self.forward_kinematics(d, q);
        self.crba_pass(d);
        &d.mass
    }

    fn crba_pass<T: Real>(&self, d: &mut SkeletonData<T>) {
        for i in 0..self.nodes.len() {
            d.ic[i] = d.inertia[i];
        }
        for i in (1..self.nodes.len()).rev() {
            let n = &self.nodes[i];
            for k in n.v_start..n.v_start + n.joint.nv() {
                let mut f = d.ic[i].mul(&d.s[k]);
                for m in n.v_start..n.v_start + n.joint.nv() {
                    d.mass[(m, k)] = d.s[m].dot(&f);
                }
                let mut j = i;
                while self.nodes[j].parent != 0 {
                    f = d.x_parent[j].force_to_parent(&f);
                    j = self.nodes[j].parent;
                    let nj = &self.nodes[j];
                    for m in nj.v_start..nj.v_start + nj.joint.nv() {
                        let val = d.s[m].dot(&f);
                        d.mass[(m, k)] = val;
                        d.mass[(k, m)] = val;
                    }
                }
            }
            if n.parent != 0 {
                let add = d.ic[i].to_parent(&d.x_parent[i]);
                d.ic[n.parent] = d.ic[n.parent].add(&add);
            }
        }
    }

    /// Forward dynamics `v̇ = M⁻¹(τ + Σ Jᵀ f_ext − b)`. Errors if `M` is not positive definite.
    pub fn forward_dynamics<'a, T: Real>(
        &self,
        d: &'a mut SkeletonData<T>,
        q: &[T],
        v: &[T],
        tau: &[T],
        f_ext: &[Vector6<T>],
    ) -> Result<&'a [T], SkeletonError> {
        assert_eq!(tau.len(), self.nv, "tau length must be nv = {}", self.nv);
        self.forward_velocities(d, q, v);
        let zeros = std::mem::take(&mut d.zeros);
        self.rnea_pass(d, &zeros, f_ext);
        d.zeros = zeros;
        self.crba_pass(d);
        for (k, t) in tau.iter().enumerate() {
            d.qdd[k] = *t - d.tau[k];
        }
        cholesky_in_place(&d.mass, &mut d.chol).map_err(|dof| {
            SkeletonError::SingularMassMatrix {
                dof,
                coordinate: self.coordinates[dof].name.clone(),
            }
        })?;
        cholesky_solve(&d.chol, d.qdd.as_mut_slice());
        Ok(d.qdd.as_slice())
    }
}

/// Lower Cholesky factor `L` of `a` into `l`; returns the failing pivot on error.
fn cholesky_in_place<T: Real>(a: &DMatrix<T>, l: &mut DMatrix<T>) -> Result<(), usize> {
    let n = a.nrows();
    for j in 0..n {
        let mut s = a[(j, j)];
        for k in 0..j {
            s -= l[(j, k)] * l[(j, k)];
        }
        if s.re().is_nan() || s.re() <= 0.0 {
            return Err(j);
        }
        let ljj = s.sqrt();
        l[(j, j)] = ljj;
        for i in j + 1..n {
            let mut t = a[(i, j)];
            for k in 0..j {
                t -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = t / ljj;
        }
    }
    Ok(())
}

/// Solve `L Lᵀ x = b` in place.
pub(super) fn cholesky_solve<T: Real>(l: &DMatrix<T>, b: &mut [T]) {
    let n = b.len();
    for i in 0..n {
        let mut t = b[i];
        for k in 0..i {
            t -= l[(i, k)] * b[k];
        }
        b[i] = t / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut t = b[i];
        for k in i + 1..n {
            t -= l[(k, i)] * b[k];
        }
        b[i] = t / l[(i, i)];
    }
}
