//! Muscle path kinematics and the loads muscles apply to the skeleton, for any [`Real`].
//!
//! A point path of ordered active points `x_0 … x_k` (ground frame) has length
//! `ℓMT = Σ_s |x_{s+1} − x_s|` and lengthening speed `vMT = Σ_s e_s·(ẋ_{s+1} − ẋ_s)` with
//! `e_s = (x_{s+1} − x_s)/|x_{s+1} − x_s|`. A tendon force `F ≥ 0` pulls each segment's end
//! points together: `+F e_s` on the body of `x_s` at `x_s`, `−F e_s` on the body of `x_{s+1}`
//! at `x_{s+1}`. These point forces enter inverse dynamics as ground-frame body wrenches
//! (`[x × f; f]`), which is the same as the generalised force `τ = −F ∂ℓMT/∂q = R(q) F`
//! (virtual work) except for the part of a moving point's motion that its coordinate drives
//! directly (`x = p_B + R_B r(q_c)`): that adds `f·(R_B r'(q_c))` to `τ_c`, returned separately.
//! Nothing allocates.

use super::muscle::path::{MusclePath, PathPoint};
use super::skeleton::spatial::wrench_at_point;
use super::skeleton::SkeletonData;
use super::{Model, ModelData};
use crate::scalar::Real;
use nalgebra::Vector3;

impl Model {
    /// The coordinates (velocity indices) path `i`'s length depends on: the joints between
    /// each of its bodies and their deepest common ancestor, and the coordinates driving its
    /// moving points. Joints above that ancestor move the whole path rigidly. A path that is
    /// not a point path (a polynomial surrogate) is taken to depend on every coordinate.
    pub fn path_coordinates(&self, i: usize) -> Vec<usize> {
        let sk = &self.skeleton;
        let MusclePath::Points(pp) = &self.paths[i] else {
            return (0..self.nv()).collect();
        };
        let chain = |mut b: usize| {
            let mut out = vec![b];
            while b != 0 {
                b = sk.nodes[b].parent;
                out.push(b);
            }
            out
        };
        let chains: Vec<Vec<usize>> = pp.points.iter().map(|p| chain(p.body())).collect();
        let common = chains
            .first()
            .and_then(|c0| {
                c0.iter()
                    .find(|a| chains.iter().all(|c| c.contains(a)))
                    .copied()
            })
            .unwrap_or(0);
        let mut set = std::collections::BTreeSet::new();
        for c in &chains {
            for &b in c.iter().take_while(|&&b| b != common) {
                let (_, _, v0, nv) = sk.joint_range(b);
                set.extend(v0..v0 + nv);
            }
        }
        for p in &pp.points {
            if let PathPoint::Moving { location, .. } = p {
                set.extend(location.iter().map(|c| c.coordinate));
            }
        }
        set.into_iter().collect()
    }

    /// The bodies whose kinematics the point paths of `muscles` read: every body a point sits
    /// on and its ancestors, ground excluded, parents before children (for
    /// [`crate::model::skeleton::Skeleton::forward_velocities_of`]).
    pub fn path_bodies(&self, muscles: &[usize]) -> Vec<usize> {
        let sk = &self.skeleton;
        let mut on = Vec::new();
        for &i in muscles {
            match &self.paths[i] {
                MusclePath::Points(pp) => on.extend(pp.points.iter().map(|p| p.body())),
                // A surrogate path has no bodies of its own: assume it reads them all.
                MusclePath::Polynomial(_) => on.extend(1..sk.nodes.len()),
            }
        }
        sk.with_ancestors(on)
    }

    /// Lengths and lengthening speeds of every path into `d.lengths`, `d.speeds`, from the
    /// kinematics already in `d.skeleton` (after [`crate::model::skeleton::Skeleton::forward_velocities`]
    /// at `(q, v)`). Panics on polynomial-surrogate paths.
    pub fn path_lengths_and_speeds<T: Real>(&self, d: &mut ModelData<T>, q: &[T], v: &[T]) {
        for i in 0..self.paths.len() {
            (d.lengths[i], d.speeds[i]) = self.path_length_and_speed(&d.skeleton, i, q, v);
        }
    }

    /// Length and lengthening speed of path `i` from the kinematics in `sk` (after
    /// [`crate::model::skeleton::Skeleton::forward_velocities`] at `(q, v)`). Panics on a
    /// polynomial-surrogate path.
    pub fn path_length_and_speed<T: Real>(
        &self,
        sk: &SkeletonData<T>,
        i: usize,
        q: &[T],
        v: &[T],
    ) -> (T, T) {
        let MusclePath::Points(pp) = &self.paths[i] else {
            panic!("path_length_and_speed: muscle {i} has a polynomial path");
        };
        let (mut l, mut s) = (T::zero(), T::zero());
        let mut prev: Option<(Vector3<T>, Vector3<T>)> = None;
        for pt in pp.points.iter().filter(|p| p.is_active(q)) {
            let x = pt.position(sk, q);
            let xv = self.point_velocity(sk, pt, q, v);
            if let Some((y, yv)) = prev {
                let seg = x - y;
                let len = seg.norm();
                l += len;
                s += seg.dot(&(xv - yv)) / len;
            }
            prev = Some((x, xv));
        }
        (l, s)
    }

    /// Apply tendon forces `forces` (N, one per muscle) along the paths: body wrenches are
    /// added to `d.f_ext`, the moving-point generalised forces to `tau` (length nv). Uses the
    /// kinematics in `d.skeleton` (forward kinematics at `q`).
    pub fn apply_path_forces<T: Real>(
        &self,
        d: &mut ModelData<T>,
        q: &[T],
        forces: &[T],
        tau: &mut [T],
    ) {
        for (i, &f) in forces.iter().enumerate() {
            self.apply_path_force(i, d, q, f, tau);
        }
    }

    /// [`Self::apply_path_forces`] for path `i` alone, with tendon force `f`.
    pub fn apply_path_force<T: Real>(
        &self,
        i: usize,
        d: &mut ModelData<T>,
        q: &[T],
        f: T,
        tau: &mut [T],
    ) {
        let MusclePath::Points(pp) = &self.paths[i] else {
            panic!("apply_path_forces: polynomial paths carry no geometry");
        };
        let mut prev: Option<(&PathPoint, Vector3<T>)> = None;
        for pt in pp.points.iter().filter(|p| p.is_active(q)) {
            let x = pt.position(&d.skeleton, q);
            if let Some((a, y)) = prev {
                let seg = x - y;
                let e = seg / seg.norm();
                let fa = e * f;
                let fb = -fa;
                d.f_ext[a.body()] += wrench_at_point(&fa, &y);
                d.f_ext[pt.body()] += wrench_at_point(&fb, &x);
                self.moving_point_force(d, a, q, &fa, tau);
                self.moving_point_force(d, pt, q, &fb, tau);
            }
            prev = Some((pt, x));
        }
    }

    /// Moment arms `r[i * nq + j] = −∂ℓ_i/∂q_j` by virtual work, at the configuration of the
    /// last forward kinematics in `d`: a unit tension along path `i` gives the generalised
    /// force `−∂ℓ_i/∂q`, i.e. the wrenches of [`Self::apply_path_force`] carried to the
    /// coordinates by [`Skeleton::add_wrench_generalized_force`] plus the moving-point terms.
    /// Exact, with no dual pass; `None` (and `r` untouched) if a path is not a point path or
    /// `nq ≠ nv`. `d.f_ext` is left zero.
    ///
    /// [`Skeleton::add_wrench_generalized_force`]: crate::model::skeleton::Skeleton::add_wrench_generalized_force
    pub fn moment_arms_by_virtual_work(
        &self,
        d: &mut ModelData<f64>,
        q: &[f64],
        r: &mut [f64],
    ) -> Option<()> {
        let (nq, nm) = (self.nq(), self.nm());
        let points = |p: &MusclePath| matches!(p, MusclePath::Points(_));
        if nq != self.nv() || !self.paths.iter().all(points) {
            return None;
        }
        assert_eq!(r.len(), nq * nm, "moment arms need nq * nm entries");
        r.iter_mut().for_each(|x| *x = 0.0);
        d.f_ext
            .iter_mut()
            .for_each(|w| *w = nalgebra::Vector6::zeros());
        for i in 0..nm {
            let col = &mut r[i * nq..(i + 1) * nq];
            self.apply_path_force(i, d, q, 1.0, col);
            for b in 0..d.f_ext.len() {
                let w = std::mem::replace(&mut d.f_ext[b], nalgebra::Vector6::zeros());
                if w != nalgebra::Vector6::zeros() {
                    self.skeleton
                        .add_wrench_generalized_force(&d.skeleton, b, &w, col);
                }
            }
        }
        Some(())
    }

    /// `τ_c += f·(R_B r_k'(q_c) ê_k)` for each location component `k` of a moving point.
    fn moving_point_force<T: Real>(
        &self,
        d: &ModelData<T>,
        pt: &PathPoint,
        q: &[T],
        f: &Vector3<T>,
        tau: &mut [T],
    ) {
        let PathPoint::Moving { body, location } = pt else {
            return;
        };
        let r = d.skeleton.body_pose(*body).r;
        for (k, c) in location.iter().enumerate() {
            let (_, df, _) = c.function.eval_d2(q[c.coordinate]);
            let axis = r.column(k).into_owned();
            tau[c.coordinate] += f.dot(&axis) * df;
        }
    }
}
