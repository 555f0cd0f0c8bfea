//! The exact Hessian of [`MuscleDriven`]'s weighted residual, assembled from its parts.
//!
//! Hyper-dual passes over every block pair of a point's ~70 inputs evaluate the whole model
//! (kinematics, contact, every path and muscle, RNEA) about 25 times with 81-wide numbers.
//! The weighted residual has far more structure than that. With weights λ on the
//! inverse-dynamics rows and μ on the tendon-equilibrium rows, and since a path's generalised
//! force is `−F_T ∂ℓ/∂q` (virtual work, see [`crate::model::loads`]) so that
//! `λᵀ(∂ℓ/∂q) F_T = F_T ℓ̇(q; λ)`:
//!
//! ```text
//! Λ = λᵀ[ID(q, v, w; contact(q, v)) − τ_limit(q, v)]                     skeleton part S(q, v, w)
//!   + Σ_i F_T,i(a_i, s_i, ṡ_i, ℓ_i, ℓ̇_i) ℓ̇_i(q; λ) + μ_i E_i(a_i, s_i, ṡ_i, ℓ_i, ℓ̇_i)   muscle parts
//!   − λᵀ τ_act(u_act)                                                       linear: no curvature
//! ```
//!
//! with `ℓ_i(q)` the path length, `ℓ̇_i(q, v)` its lengthening speed and `ℓ̇_i(q; λ)` that
//! speed at generalised velocity λ; `s_i, ṡ_i` exist for compliant tendons only. A path's
//! `y_i = (ℓ, ℓ̇, ℓ̇(·; λ))` depends only on the coordinates `C_i` of the joints between the
//! bodies it touches (the joints above their common ancestor move the whole path rigidly)
//! and on those driving its moving points. So:
//!
//! * the skeleton part takes hyper-dual passes over block pairs of `(q, v)` at fixed `w`,
//!   each over only the bodies whose chain to the ground holds coordinates of both blocks
//!   ([`skeleton_passes`]: one leg and the pelvis, never the two legs together);
//!   S is linear in `w` (`∂S/∂w = M(q) λ`) and `w` never meets `v`, so its `(w, q)` block is the
//!   Jacobian of `M(q) λ = ID(q, 0, λ) − ID(q, 0, 0)`, from first-order duals;
//! * the paths take one hyper-dual pass per *packed* set of at most three coordinates `q_c`
//!   (velocities and λ held constant: a path's geometry depends on `q` alone, so
//!   `ℓ̇ = ∇ℓ·v` and `ℓ̇(q; λ) = ∇ℓ·λ`, and the velocity entries follow from the `q` ones):
//!   every muscle whose `C_i` lies inside a pass reads the value, gradient and Hessian of
//!   its `y_i` there, and only those paths, and the bodies they touch, are evaluated;
//! * each muscle's `g_i(z)`, `z = (a, s, ṡ, y)`, takes one pass over at most six inputs;
//! * the chain rule joins them: `∇²Φ_i = Jᵀ ∇²g J + Σ_k (∂g/∂y_k) ∇²y_k`, `J = ∂z/∂ζ`.
//!
//! The contact outputs `y` (each group's summed sphere force, a function of `(q, v)`) have
//! the same structure as the skeleton part: a sphere's force depends on the coordinates of
//! its body's chain only. Output-tracking goals weight them with `c = ∂φ/∂y`, so the
//! skeleton passes evaluate `S + Σ_i c_i y_i`, which adds `Σ_i c_i ∇²y_i` for the price of a
//! few products per sphere; the transcription adds the Gauss–Newton part `Jᵀ(∇²_y φ)J` from
//! the outputs' Jacobian. That Jacobian comes from the same passes: the passes with `e1 = e2`
//! evaluate every body whose chain holds coordinates of their block, so every sphere whose
//! force depends on the block, and the ε₁ parts of its force are the block's columns.
//!
//! Every term is exact. `tests/gait2d.rs` compares the sum, entry by entry, with hyper-dual
//! passes over the whole point (rigid and compliant tendons), and checks the NLP's derivatives
//! against finite differences.

use super::{scratch, MuscleDriven, Work};
use crate::ad::{AdWorkspace, VectorFunction};
use crate::model::muscle::metabolics::Bhargava2004;
use crate::model::muscle::TendonModel;
use crate::model::Model;
use crate::ocp::{HessianOut, PhaseDynamics};
use crate::scalar::Real;
use nalgebra::{Const, SMatrix, SVector, Vector6, U1};
use num_dual::{Derivative, HyperDualSVec64};
use std::collections::BTreeSet;

/// Seeds per skeleton and muscle hyper-dual pass. Smaller numbers than
/// [`crate::ad::HESS_CHUNK`]'s 8 cost fewer bytes per operation (49 parts instead of 81), and
/// the passes here are arranged so that few more are needed: with 6, Moco's 2D model needs 7
/// skeleton passes (one over the whole body, four over one leg and the pelvis, two over the
/// torso and the pelvis, which take [`NARROW`] ε₂ seeds). Six is also the widest muscle input
/// `z = (a, s, ṡ, ℓ, ℓ̇, ℓ̇_λ)`.
const H: usize = 6;

/// Coordinates per path pass. A path pass seeds coordinates only (its velocities and λ are
/// constants, see [`MuscleDriven::path_pass`]), so three cover a leg of Moco's 2D model
/// (one pass per leg) with 16-part numbers; a path over more coordinates takes block pairs.
const P: usize = 3;
type HP = HyperDualSVec64<P, P>;

/// One hyper-dual pass over path coordinates `q_c` (indices into `q`).
#[derive(Clone, Debug)]
struct PathPass {
    /// Coordinates seeded in ε₁ (at most [`P`]).
    e1: Vec<usize>,
    /// Coordinates seeded in ε₂.
    e2: Vec<usize>,
    /// Muscles read from this pass.
    muscles: Vec<usize>,
    /// The bodies their paths read ([`Model::path_bodies`]): the others are not moved.
    bodies: Vec<usize>,
}

/// One hyper-dual pass of the skeleton part.
#[derive(Clone, Debug)]
struct SkeletonPass {
    /// Inputs of `z = (q, v)` seeded in ε₁.
    e1: Vec<usize>,
    /// Inputs seeded in ε₂.
    e2: Vec<usize>,
    /// The bodies evaluated: those whose chain to the ground holds coordinates of both `e1`
    /// and `e2`, and their ancestors, parents first.
    bodies: Vec<usize>,
}

/// What the structured Hessian evaluates, fixed per model.
#[derive(Clone, Debug)]
pub(super) struct Plan {
    /// `C_i` per muscle (coordinate indices; `nq = nv`).
    coords: Vec<Vec<usize>>,
    /// Offset of muscle `i`'s gradient (`3 · 2|C_i|`) and Hessian (`3 · (2|C_i|)²`) storage.
    offsets: Vec<(usize, usize)>,
    passes: Vec<PathPass>,
    /// The skeleton part's passes.
    skeleton_passes: Vec<SkeletonPass>,
}

impl Plan {
    pub(super) fn new(model: &Model) -> Self {
        let coords: Vec<Vec<usize>> = (0..model.nm()).map(|i| model.path_coordinates(i)).collect();
        let mut offsets = Vec::with_capacity(coords.len());
        let (mut og, mut oh) = (0, 0);
        for c in &coords {
            offsets.push((og, oh));
            og += 3 * 2 * c.len();
            oh += 3 * 4 * c.len() * c.len();
        }
        // Pack the small sets into shared passes, largest first.
        let mut order: Vec<usize> = (0..coords.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(coords[i].len()));
        let mut packed: Vec<(BTreeSet<usize>, Vec<usize>)> = Vec::new();
        let mut passes = Vec::new();
        for i in order {
            let c = &coords[i];
            if c.len() <= P {
                let fits = packed
                    .iter_mut()
                    .find(|(set, _)| set.union(&c.iter().copied().collect()).count() <= P);
                match fits {
                    Some((set, ms)) => {
                        set.extend(c.iter().copied());
                        ms.push(i);
                    }
                    None => packed.push((c.iter().copied().collect(), vec![i])),
                }
            } else {
                // A path over more than P coordinates: its own block pairs.
                let chunks: Vec<&[usize]> = c.chunks(P).collect();
                for (bi, a) in chunks.iter().enumerate() {
                    for b in &chunks[bi..] {
                        passes.push(PathPass {
                            e1: a.to_vec(),
                            e2: b.to_vec(),
                            muscles: vec![i],
                            bodies: model.path_bodies(&[i]),
                        });
                    }
                }
            }
        }
        for (set, muscles) in packed {
            let e: Vec<usize> = set.into_iter().collect();
            passes.push(PathPass {
                e1: e.clone(),
                e2: e,
                bodies: model.path_bodies(&muscles),
                muscles,
            });
        }
        Self {
            coords,
            offsets,
            passes,
            skeleton_passes: skeleton_passes(&model.skeleton),
        }
    }
}

/// The skeleton part's passes over `z = (q, v)` (`w` enters linearly: its block comes from
/// `∂(M λ)/∂q`).
///
/// `λᵀ ID` is a sum over bodies of the virtual power, at the generalised velocity λ, of each
/// body's inertial, gravity and contact wrench (a contact sphere sits on one body and touches
/// the fixed ground), and body `b`'s share depends only on the coordinates of the joints
/// between `b` and the ground; a soft limit depends on its own coordinate alone. So a pass
/// seeding input blocks `A` and `B` needs only the bodies whose chain to the ground holds
/// coordinates of both (plus their ancestors, for the kinematics): a pass within one leg
/// evaluates that leg and the pelvis, and a pass between the two legs needs no body and is
/// skipped. The inputs are grouped by subtree into blocks of at most [`H`] so that blocks
/// follow the branches. Anything that couples two branches (a body–body contact, a
/// constraint) would have to be added here.
fn skeleton_passes(sk: &crate::model::skeleton::Skeleton) -> Vec<SkeletonPass> {
    let (nb, nv) = (sk.nodes.len(), sk.nv);
    let mut children = vec![Vec::new(); nb];
    for i in 1..nb {
        children[sk.nodes[i].parent].push(i);
    }
    // Inputs (q_c, v_c) of node i's own coordinates.
    let own = |i: usize| -> Vec<usize> {
        let (_, _, v0, n) = sk.joint_range(i);
        (v0..v0 + n).flat_map(|c| [c, nv + c]).collect()
    };
    // Preorder, then subtree sizes from the leaves up.
    let mut pre = Vec::with_capacity(nb);
    let mut stack = vec![0];
    while let Some(i) = stack.pop() {
        pre.push(i);
        stack.extend(children[i].iter().rev());
    }
    let mut size = vec![0; nb];
    for &i in pre.iter().rev() {
        let below: usize = children[i].iter().map(|&c| size[c]).sum();
        size[i] = below + if i == 0 { 0 } else { own(i).len() };
    }
    // Units: whole subtrees that fit in a block, else a node's own inputs and its children's.
    fn units(
        i: usize,
        children: &[Vec<usize>],
        size: &[usize],
        own: &dyn Fn(usize) -> Vec<usize>,
        out: &mut Vec<Vec<usize>>,
    ) {
        if i != 0 && size[i] <= H {
            let mut all = Vec::new();
            let mut stack = vec![i];
            while let Some(j) = stack.pop() {
                all.extend(own(j));
                stack.extend(children[j].iter().rev());
            }
            if !all.is_empty() {
                out.push(all);
            }
            return;
        }
        if i != 0 {
            out.extend(own(i).chunks(H).map(<[usize]>::to_vec));
        }
        for &c in &children[i] {
            units(c, children, size, own, out);
        }
    }
    let mut us = Vec::new();
    units(0, &children, &size, &own, &mut us);
    // First fit, largest first (the tree order kept among equals).
    let blocks = crate::ad::pack_first_fit(us, H);
    // Per body, the coordinates of its chain to the ground.
    let mut chain = vec![vec![false; nv]; nb];
    for &i in pre.iter().skip(1) {
        let (p, (_, _, v0, n)) = (sk.nodes[i].parent, sk.joint_range(i));
        chain[i] = chain[p].clone();
        chain[i][v0..v0 + n].iter_mut().for_each(|c| *c = true);
    }
    let mut passes = Vec::new();
    for (i, a) in blocks.iter().enumerate() {
        for b in &blocks[i..] {
            let holds = |ch: &[bool], e: &[usize]| e.iter().any(|&k| ch[k % nv]);
            let both = (1..nb).filter(|&j| holds(&chain[j], a) && holds(&chain[j], b));
            let bodies = sk.with_ancestors(both);
            if bodies.is_empty() {
                continue;
            }
            passes.push(SkeletonPass {
                e1: a.clone(),
                e2: b.clone(),
                bodies,
            });
        }
    }
    passes
}

/// ε₂ seeds of the skeleton passes whose second block is small (Moco's 2D model: the lumbar
/// coordinate and its speed, whose two passes evaluate the torso and the pelvis): 21-part
/// numbers instead of 49.
const NARROW: usize = 2;

/// One skeleton pass's inputs `z = (q, v)` and outputs (the weighted sum, then each sphere's
/// force when the outputs' Jacobian is wanted), `M` seeds in ε₁ and `N` in ε₂.
struct PassBufs<const M: usize, const N: usize> {
    z: Vec<HyperDualSVec64<M, N>>,
    out: Vec<HyperDualSVec64<M, N>>,
}

impl<const M: usize, const N: usize> PassBufs<M, N> {
    fn new(nz: usize, nout: usize) -> Self {
        let zero = HyperDualSVec64::from_re(0.0);
        Self {
            z: vec![zero; nz],
            out: vec![zero; nout],
        }
    }
}

/// Reusable buffers of one thread.
pub(super) struct HessWork {
    ad: AdWorkspace,
    /// Skeleton-pass buffers at the two seed widths.
    wide: PassBufs<H, H>,
    narrow: PassBufs<H, NARROW>,
    hs: Vec<f64>,
    mv: Vec<f64>,
    mj: Vec<f64>,
    /// The path passes' kinematics and inputs.
    pdata: crate::model::skeleton::SkeletonData<HP>,
    qh: Vec<HP>,
    vh: Vec<HP>,
    lh: Vec<HP>,
    tmp: Vec<(HP, HP)>,
    yval: Vec<[f64; 3]>,
    ygrad: Vec<f64>,
    yhess: Vec<f64>,
    idx: Vec<usize>,
    jac: Vec<f64>,
    loc: Vec<f64>,
    /// Per contact sphere, the output weights of its group's force.
    sw: Vec<[f64; 3]>,
    /// The outputs' Jacobian over `(q, v)`.
    yj: Vec<f64>,
}

impl HessWork {
    fn new(md: &MuscleDriven) -> Self {
        let m = &*md.model;
        let (nq, nm) = (m.nq(), m.nm());
        let p = &md.plan;
        let (ng, nh) = p.coords.iter().fold((0, 0), |(g, h), c| {
            (g + 6 * c.len(), h + 12 * c.len() * c.len())
        });
        // Widest local input list: the metabolic part of a compliant muscle, (a, e, s, ṡ, q_C, v_C).
        let nl = 4 + 2 * p.coords.iter().map(Vec::len).max().unwrap_or(0);
        Self {
            ad: AdWorkspace::new(),
            wide: PassBufs::new(2 * nq, 1 + 3 * m.contacts.len()),
            narrow: PassBufs::new(2 * nq, 1 + 3 * m.contacts.len()),
            hs: vec![0.0; 4 * nq * nq],
            mv: vec![0.0; nq],
            mj: vec![0.0; nq * nq],
            pdata: m.skeleton.create_data(),
            qh: vec![HP::from_re(0.0); nq],
            vh: vec![HP::from_re(0.0); nq],
            lh: vec![HP::from_re(0.0); nq],
            tmp: vec![(HP::from_re(0.0), HP::from_re(0.0)); nm],
            yval: vec![[0.0; 3]; nm],
            ygrad: vec![0.0; ng],
            yhess: vec![0.0; nh],
            idx: vec![0; nl],
            jac: vec![0.0; 6 * nl],
            loc: vec![0.0; nl * nl],
            sw: vec![[0.0; 3]; m.contacts.len()],
            yj: vec![0.0; md.n_outputs() * 2 * nq],
        }
    }
}

/// The skeleton part `S(q, v, w)` plus the weighted contact outputs `Σ c_i y_i(q, v)` as a
/// function of `z = (q, v)` at fixed `w`, over `bodies` only (see [`skeleton_passes`]). With
/// more than one output slot, slots `1 + 3k ..` receive sphere `k`'s force (zero for the
/// spheres on bodies outside the pass).
struct SkeletonPart<'a> {
    md: &'a MuscleDriven,
    lambda: &'a [f64],
    w: &'a [f64],
    bodies: &'a [usize],
    /// Per contact sphere, the weights of its force components (empty: no outputs).
    spheres: &'a [[f64; 3]],
}

impl VectorFunction for SkeletonPart<'_> {
    fn n_in(&self) -> usize {
        2 * self.md.model.nv()
    }
    fn n_out(&self) -> usize {
        1
    }
    fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
        let m = &*self.md.model;
        out.iter_mut().for_each(|o| *o = T::zero());
        let nv = m.nv();
        let (q, v) = z.split_at(nv);
        scratch::with(
            self.md.owner,
            || self.md.work::<T>(),
            |wk: &mut Work<T>| {
                // The accelerations as constants, in the residual's own buffer.
                for (s, &wi) in wk.va.iter_mut().zip(self.w) {
                    *s = T::c(wi);
                }
                let w = &wk.va[..nv];
                let d = &mut wk.data;
                m.skeleton
                    .forward_velocities_of(&mut d.skeleton, q, v, self.bodies);
                d.f_ext.iter_mut().for_each(|f| *f = Vector6::zeros());
                let mut weighted = T::zero();
                for (k, s) in m.contacts.iter().enumerate() {
                    if !self.bodies.contains(&s.body) {
                        continue;
                    }
                    let cf = s.calc(&m.skeleton, &d.skeleton);
                    if let Some(o) = out.get_mut(1 + 3 * k..4 + 3 * k) {
                        o.copy_from_slice(&cf.force.as_slice()[..3]);
                    }
                    if let Some(c) = self.spheres.get(k) {
                        for (&ci, &fi) in c.iter().zip(cf.force.iter()) {
                            if ci != 0.0 {
                                weighted += fi * ci;
                            }
                        }
                    }
                    d.f_ext[s.body] += cf.wrench();
                }
                wk.tau.iter_mut().for_each(|t| *t = T::zero());
                for l in &m.limits {
                    l.apply(q, v, &mut wk.tau);
                }
                let tau_id =
                    m.skeleton
                        .inverse_dynamics_of(&mut d.skeleton, w, &d.f_ext, self.bodies);
                let mut s = weighted;
                for ((&t, &lim), &l) in tau_id.iter().zip(&wk.tau).zip(self.lambda) {
                    s += (t - lim) * l;
                }
                out[0] = s;
            },
        )
    }
}

/// `M(q) λ` ([`crate::model::skeleton::Skeleton::mass_times`]) as a function of `q`: its
/// Jacobian is the `(w, q)` block of the skeleton part's Hessian, `∂²S/∂w∂q = ∂(M λ)/∂q`.
struct MassTimes<'a> {
    md: &'a MuscleDriven,
    lambda: &'a [f64],
}

impl VectorFunction for MassTimes<'_> {
    fn n_in(&self) -> usize {
        self.md.model.nv()
    }
    fn n_out(&self) -> usize {
        self.md.model.nv()
    }
    fn eval<T: Real>(&self, q: &[T], out: &mut [T]) {
        let sk = &self.md.model.skeleton;
        scratch::with(
            self.md.owner,
            || self.md.work::<T>(),
            |wk: &mut Work<T>| {
                for (s, &l) in wk.va.iter_mut().zip(self.lambda) {
                    *s = T::c(l);
                }
                out.copy_from_slice(sk.mass_times(&mut wk.data.skeleton, q, &wk.va[..]));
            },
        )
    }
}

/// The chain rule for a muscle-local function `g(z)`, `z = (inputs (ns), y_0 … y_{nk−1})`
/// with the path quantities `y_k(q_C, v_C)` from the path passes (gradients and Hessians at
/// `offsets` in `hw.ygrad`, `hw.yhess`): writes `J = ∂z/∂(local ζ)` (`nz × nl`, local ζ =
/// inputs then `(q_C, v_C)`, `np = 2|C|` of them) into `hw.jac` and, unless `c` is 0, adds
/// `c (Jᵀ ∇²g J + Σ_k (∂g/∂y_k) ∇²y_k)` to `h` at the columns `hw.idx`.
fn chain_rule(
    hw: &mut HessWork,
    (ns, np, nk): (usize, usize, usize),
    (og, oh): (usize, usize),
    (gz, gzz): (&SVector<f64, H>, &SMatrix<f64, H, H>),
    c: f64,
    (h, ld): (&mut [f64], usize),
) {
    let (nz, nl) = (ns + nk, ns + np);
    let jac = &mut hw.jac[..nz * nl];
    jac.iter_mut().for_each(|v| *v = 0.0);
    for k in 0..ns {
        jac[k * nl + k] = 1.0;
    }
    for k in 0..nk {
        for t in 0..np {
            jac[(ns + k) * nl + ns + t] = hw.ygrad[og + k * np + t];
        }
    }
    if c == 0.0 {
        return;
    }
    let loc = &mut hw.loc[..nl * nl];
    for a in 0..nl {
        for b in 0..nl {
            let mut s = 0.0;
            for p in 0..nz {
                let jp = jac[p * nl + a];
                if jp == 0.0 {
                    continue;
                }
                for r in 0..nz {
                    s += jp * gzz[(p, r)] * jac[r * nl + b];
                }
            }
            loc[a * nl + b] = c * s;
        }
    }
    for k in 0..nk {
        let gk = c * gz[ns + k];
        for a in 0..np {
            for b in 0..np {
                loc[(ns + a) * nl + ns + b] += gk * hw.yhess[oh + k * np * np + a * np + b];
            }
        }
    }
    for a in 0..nl {
        for b in 0..nl {
            h[hw.idx[a] * ld + hw.idx[b]] += loc[a * nl + b];
        }
    }
}

/// Inputs of a rigid-tendon muscle's local functions (`(a, ℓ, ℓ̇, ℓ̇_λ)` for the muscle
/// part, `(a, e, ℓ, ℓ̇)` for the metabolic rate): their passes take 25-part numbers.
const NARROW_MUSCLE: usize = 4;

/// Gradient and Hessian of `f` at `z` (at most `N` inputs), padded with zeros to [`H`], from
/// one hyper-dual pass with `N` seeds.
fn local_derivatives<const N: usize>(
    z: &[f64],
    f: impl FnOnce(&[HyperDualSVec64<N, N>]) -> HyperDualSVec64<N, N>,
) -> (SVector<f64, H>, SMatrix<f64, H, H>) {
    let mut zh = [HyperDualSVec64::<N, N>::from_re(0.0); N];
    for (k, (h, &v)) in zh.iter_mut().zip(z).enumerate() {
        *h = seed(v, Some(k), Some(k));
    }
    let g = f(&zh[..z.len()]);
    let gz: SVector<f64, N> = g.eps1.unwrap_generic(Const::<N>, U1);
    let gzz: SMatrix<f64, N, N> = g.eps1eps2.unwrap_generic(Const::<N>, Const::<N>);
    let mut out: (SVector<f64, H>, SMatrix<f64, H, H>) = (SVector::zeros(), SMatrix::zeros());
    out.0.fixed_rows_mut::<N>(0).copy_from(&gz);
    out.1.fixed_view_mut::<N, N>(0, 0).copy_from(&gzz);
    out
}

/// A hyper-dual number of value `v`, seeded in the given ε₁ / ε₂ slots.
fn seed<const M: usize, const N: usize>(
    v: f64,
    slot1: Option<usize>,
    slot2: Option<usize>,
) -> HyperDualSVec64<M, N> {
    let mut x = HyperDualSVec64::from_re(v);
    if let Some(k) = slot1 {
        x.eps1 = Derivative::derivative_generic(Const::<M>, U1, k);
    }
    if let Some(k) = slot2 {
        x.eps2 = Derivative::derivative_generic(U1, Const::<N>, k);
    }
    x
}

impl MuscleDriven {
    /// See the module docs. `w = [λ (nv) | μ (compliant muscles)]`, `c` the output weights
    /// (empty: none).
    pub(super) fn add_structured_hessian(
        &self,
        x: &[f64],
        u: &[f64],
        w: &[f64],
        c: &[f64],
        out: HessianOut<'_>,
    ) {
        scratch::with(
            self.owner,
            || HessWork::new(self),
            |hw| self.structured_hessian(hw, x, u, (w, c), out),
        )
    }

    /// One skeleton pass with `M` seeds in ε₁ and `N` in ε₂: its block of the skeleton part's
    /// Hessian into `hs` (`2nq × 2nq`) and, for a diagonal pass when the outputs are wanted
    /// (the part has sphere weights), its columns of the outputs' Jacobian added to `yj`.
    fn skeleton_pass<const M: usize, const N: usize>(
        &self,
        part: &SkeletonPart<'_>,
        pass: &SkeletonPass,
        x: &[f64],
        b: &mut PassBufs<M, N>,
        hs: &mut [f64],
        yj: &mut [f64],
    ) {
        let (e1, e2) = (&pass.e1, &pass.e2);
        let n2 = 2 * self.model.nq();
        let slot = |e: &[usize], k: usize| e.iter().position(|&i| i == k);
        for (k, zk) in b.z.iter_mut().enumerate() {
            *zk = seed(x[k], slot(e1, k), slot(e2, k));
        }
        let ns = if part.spheres.is_empty() {
            1
        } else {
            b.out.len()
        };
        let s = &mut b.out[..ns];
        part.eval(&b.z, s);
        let h: SMatrix<f64, M, N> = s[0].eps1eps2.unwrap_generic(Const::<M>, Const::<N>);
        if ns > 1 && e1 == e2 {
            // The block's columns of the outputs' Jacobian (see the module docs).
            for (g, grp) in self.groups.iter().enumerate() {
                for &sp in &grp.spheres {
                    for k in 0..3 {
                        let d: SVector<f64, M> =
                            s[1 + 3 * sp + k].eps1.unwrap_generic(Const::<M>, U1);
                        let row = &mut yj[(3 * g + k) * n2..(3 * g + k + 1) * n2];
                        for (p, &a) in e1.iter().enumerate() {
                            row[a] += d[p];
                        }
                    }
                }
            }
        }
        for (p, &a) in e1.iter().enumerate() {
            for (r, &b) in e2.iter().enumerate() {
                hs[a * n2 + b] = h[(p, r)];
                hs[b * n2 + a] = h[(p, r)];
            }
        }
    }

    fn structured_hessian(
        &self,
        hw: &mut HessWork,
        x: &[f64],
        u: &[f64],
        (w, c): (&[f64], &[f64]),
        out: HessianOut<'_>,
    ) {
        let HessianOut {
            h,
            ld,
            output_jacobian,
        } = out;
        let m = &*self.model;
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        // Output weights per sphere, and the outputs' Jacobian over (q, v).
        hw.sw.iter_mut().for_each(|s| *s = [0.0; 3]);
        let nc = 3 * self.groups.len();
        // Weight of the metabolic rate output (when attached and weighted).
        let c_met = match (&self.metabolics, c.get(nc)) {
            (Some(_), Some(&w)) => Some(w),
            _ => None,
        };
        if !c.is_empty() {
            for (g, cg) in self.groups.iter().zip(c[..nc].chunks(3)) {
                for &s in &g.spheres {
                    for (a, &b) in hw.sw[s].iter_mut().zip(cg) {
                        *a += b;
                    }
                }
            }
            hw.yj[..nc * 2 * nq].iter_mut().for_each(|v| *v = 0.0);
        }
        let spheres = if c.is_empty() { &[][..] } else { &hw.sw[..] };
        let nx = self.nx();
        let (lambda, mu) = w.split_at(nq);
        let col_w = nx + nm + na;
        // Skeleton part.
        let n2 = 2 * nq;
        let w_acc = &u[nm + na..nm + na + nq];
        hw.hs.iter_mut().for_each(|v| *v = 0.0);
        let hs = &mut hw.hs[..n2 * n2];
        let yj = &mut hw.yj[..];
        for pass in &self.plan.skeleton_passes {
            let part = SkeletonPart {
                md: self,
                lambda,
                w: w_acc,
                bodies: &pass.bodies,
                spheres,
            };
            if pass.e2.len() <= NARROW {
                self.skeleton_pass(&part, pass, x, &mut hw.narrow, hs, yj);
            } else {
                self.skeleton_pass(&part, pass, x, &mut hw.wide, hs, yj);
            }
        }
        for a in 0..n2 {
            for b in 0..n2 {
                h[a * ld + b] += hs[a * n2 + b];
            }
        }
        if !c.is_empty() {
            let ny = self.n_outputs();
            output_jacobian[..ny * ld].iter_mut().for_each(|v| *v = 0.0);
            for (row, src) in output_jacobian[..nc * ld]
                .chunks_mut(ld)
                .zip(hw.yj.chunks(n2))
            {
                row[..n2].copy_from_slice(src);
            }
        }
        // (w, q) block: ∂(M(q) λ)/∂q.
        let mt = MassTimes { md: self, lambda };
        let (mv, jac) = (&mut hw.mv[..nq], &mut hw.mj[..nq * nq]);
        hw.ad.jacobian(&mt, &x[..nq], mv, jac);
        for k in 0..nq {
            for j in 0..nq {
                let v = jac[k * nq + j];
                h[(col_w + k) * ld + j] += v;
                h[j * ld + col_w + k] += v;
            }
        }
        // Paths.
        for pass in &self.plan.passes {
            self.path_pass(hw, pass, x, lambda);
        }
        // Muscles and the chain rule.
        let mut k_compliant = 0;
        for i in 0..nm {
            let compliant = m.muscles.muscles[i].params.tendon != TendonModel::Rigid;
            let ns = if compliant { 3 } else { 1 };
            let c = &self.plan.coords[i];
            let np = 2 * c.len();
            let nz = ns + 3;
            // Local ζ columns: muscle inputs, then q_C, v_C.
            hw.idx[0] = 2 * nq + i;
            if compliant {
                hw.idx[1] = 2 * nq + nm + k_compliant;
                hw.idx[2] = col_w + nq + k_compliant;
            }
            for (t, &cc) in c.iter().enumerate() {
                hw.idx[ns + t] = cc;
                hw.idx[ns + c.len() + t] = nq + cc;
            }
            // g over z = (a, [s, ṡ], ℓ, ℓ̇, ℓ̇_λ).
            let mut z = [0.0; H];
            z[0] = x[2 * nq + i];
            if compliant {
                z[1] = x[2 * nq + nm + k_compliant];
                z[2] = u[nq + nm + na + k_compliant];
            }
            z[ns..ns + 3].copy_from_slice(&hw.yval[i]);
            let mu_i = if compliant { mu[k_compliant] } else { 0.0 };
            let (gz, gzz) = if nz <= NARROW_MUSCLE {
                local_derivatives::<NARROW_MUSCLE>(&z[..nz], |z| self.muscle_part(i, z, mu_i))
            } else {
                local_derivatives::<H>(&z[..nz], |z| self.muscle_part(i, z, mu_i))
            };
            let offsets = self.plan.offsets[i];
            chain_rule(hw, (ns, np, 3), offsets, (&gz, &gzz), 1.0, (&mut *h, ld));
            if let Some(cm) = c_met {
                let row = &mut output_jacobian[nc * ld..(nc + 1) * ld];
                self.metabolic_part(hw, i, k_compliant, x, u, cm, (h, ld), row);
            }
            if compliant {
                k_compliant += 1;
            }
        }
    }

    /// Muscle `i`'s metabolic rate `Ė_i(z)`, `z = (a, e, [s, ṡ], ℓ, ℓ̇)`: adds
    /// `c ∇²Ė_i` (chain rule through the path's `ℓ, ℓ̇` from the path passes, as for the
    /// muscle part) to `h` and `∂Ė_i/∂ζ` to `row` (the metabolic output's Jacobian row).
    #[allow(clippy::too_many_arguments)]
    fn metabolic_part(
        &self,
        hw: &mut HessWork,
        i: usize,
        k_compliant: usize,
        x: &[f64],
        u: &[f64],
        c: f64,
        (h, ld): (&mut [f64], usize),
        row: &mut [f64],
    ) {
        let m = &*self.model;
        let met = self.metabolics.as_ref().expect("metabolics attached");
        let (nq, nm, na) = (m.nq(), m.nm(), m.actuators.len());
        let mus = &m.muscles.muscles[i];
        let compliant = mus.params.tendon != TendonModel::Rigid;
        let ns = if compliant { 4 } else { 2 };
        let cc = &self.plan.coords[i];
        let np = 2 * cc.len();
        let (nl, nz) = (ns + np, ns + 2);
        let nx = self.nx();
        hw.idx[0] = 2 * nq + i;
        hw.idx[1] = nx + i;
        if compliant {
            hw.idx[2] = 2 * nq + nm + k_compliant;
            hw.idx[3] = nx + nm + na + nq + k_compliant;
        }
        for (t, &k) in cc.iter().enumerate() {
            hw.idx[ns + t] = k;
            hw.idx[ns + cc.len() + t] = nq + k;
        }
        let mut z = [0.0; H];
        z[0] = x[2 * nq + i];
        z[1] = u[i];
        if compliant {
            z[2] = x[2 * nq + nm + k_compliant];
            z[3] = u[nm + na + nq + k_compliant];
        }
        z[ns..ns + 2].copy_from_slice(&hw.yval[i][..2]);
        let (gz, gzz) = if nz <= NARROW_MUSCLE {
            local_derivatives::<NARROW_MUSCLE>(&z[..nz], |z| self.metabolic_local(met, i, z))
        } else {
            local_derivatives::<H>(&z[..nz], |z| self.metabolic_local(met, i, z))
        };
        let offsets = self.plan.offsets[i];
        chain_rule(hw, (ns, np, 2), offsets, (&gz, &gzz), c, (h, ld));
        let jac = &hw.jac[..nz * nl];
        for a in 0..nl {
            let d: f64 = (0..nz).map(|p| gz[p] * jac[p * nl + a]).sum();
            row[hw.idx[a]] += d;
        }
    }

    /// Muscle `i`'s metabolic rate `Ė_i` at `z = (a, e, [s, ṡ], ℓ, ℓ̇)`.
    fn metabolic_local<T: Real>(&self, met: &Bhargava2004, i: usize, z: &[T]) -> T {
        let mus = &self.model.muscles.muscles[i];
        let n = z.len();
        let (l, ld) = (z[n - 2], z[n - 1]);
        let o = match mus.params.tendon {
            TendonModel::Rigid => mus.rigid(z[0], l, ld),
            TendonModel::CompliantTendonForce => {
                mus.tendon_force_implicit(z[0], z[2], z[3], l, ld).0
            }
            TendonModel::CompliantFiberLength => {
                mus.fiber_length_implicit(z[0], z[2], z[3], l, ld).0
            }
        };
        met.rates(i, z[1], &o, mus.params.max_isometric_force).total
    }

    /// `g_i(z) = F_T ℓ̇_λ + μ E` for `z = (a, [s, ṡ], ℓ, ℓ̇, ℓ̇_λ)`.
    fn muscle_part<T: Real>(&self, i: usize, z: &[T], mu: f64) -> T {
        let mus = &self.model.muscles.muscles[i];
        let n = z.len();
        let (l, ld, ll) = (z[n - 3], z[n - 2], z[n - 1]);
        match mus.params.tendon {
            TendonModel::Rigid => mus.rigid(z[0], l, ld).tendon_force * ll,
            TendonModel::CompliantTendonForce => {
                let (o, e) = mus.tendon_force_implicit(z[0], z[1], z[2], l, ld);
                o.tendon_force * ll + e * mu
            }
            TendonModel::CompliantFiberLength => {
                let (o, e) = mus.fiber_length_implicit(z[0], z[1], z[2], l, ld);
                o.tendon_force * ll + e * mu
            }
        }
    }

    /// One hyper-dual pass over path coordinates; stores `y_i` of the pass's muscles.
    ///
    /// A path's geometry depends on `q` alone, so `ℓ̇(q, v) = ∇ℓ(q)·v` and
    /// `ℓ̇(q; λ) = ∇ℓ(q)·λ`. The pass seeds only `q_C` (v and λ constants) and reads
    /// `∂/∂q` and `∂²/∂q²` of all three; the velocity entries follow:
    /// `∂ℓ̇/∂v = ∇ℓ`, `∂²ℓ̇/∂q∂v = ∇²ℓ`, and every other `v` entry is zero.
    fn path_pass(&self, hw: &mut HessWork, pass: &PathPass, x: &[f64], lambda: &[f64]) {
        let m = &*self.model;
        let nq = m.nq();
        let slot = |e: &[usize], id: usize| e.iter().position(|&k| k == id);
        for c in 0..nq {
            hw.qh[c] = seed(x[c], slot(&pass.e1, c), slot(&pass.e2, c));
            hw.vh[c] = HP::from_re(x[nq + c]);
            hw.lh[c] = HP::from_re(lambda[c]);
        }
        let sk = &mut hw.pdata;
        m.skeleton
            .forward_velocities_of(sk, &hw.qh, &hw.vh, &pass.bodies);
        for &i in &pass.muscles {
            hw.tmp[i] = m.path_length_and_speed(sk, i, &hw.qh, &hw.vh);
        }
        m.skeleton.velocities_of(sk, &hw.lh, &pass.bodies);
        let diagonal = pass.e1 == pass.e2;
        for &i in &pass.muscles {
            let (_, sl) = m.path_length_and_speed(sk, i, &hw.qh, &hw.lh);
            let (l, sv) = hw.tmp[i];
            let c = &self.plan.coords[i];
            let (nc, np) = (c.len(), 2 * c.len());
            let (og, oh) = self.plan.offsets[i];
            let local = |id: usize| c.iter().position(|&k| k == id);
            let e1l: SVector<f64, P> = l.eps1.unwrap_generic(Const::<P>, U1);
            let hl: SMatrix<f64, P, P> = l.eps1eps2.unwrap_generic(Const::<P>, Const::<P>);
            for (k, yk) in [l, sv, sl].iter().enumerate() {
                hw.yval[i][k] = yk.re;
                let e1: SVector<f64, P> = yk.eps1.unwrap_generic(Const::<P>, U1);
                let e12: SMatrix<f64, P, P> = yk.eps1eps2.unwrap_generic(Const::<P>, Const::<P>);
                let (g, h) = (
                    &mut hw.ygrad[og + k * np..og + (k + 1) * np],
                    &mut hw.yhess[oh + k * np * np..oh + (k + 1) * np * np],
                );
                for (p, &id1) in pass.e1.iter().enumerate() {
                    let Some(a) = local(id1) else { continue };
                    if diagonal {
                        g[a] = e1[p];
                        g[nc + a] = if k == 1 { e1l[p] } else { 0.0 };
                    }
                    for (r, &id2) in pass.e2.iter().enumerate() {
                        let Some(b) = local(id2) else { continue };
                        let v = e12[(p, r)];
                        h[a * np + b] = v;
                        h[b * np + a] = v;
                        // (q, v) entries: ∇²ℓ for ℓ̇, zero otherwise; (v, v) entries: zero.
                        let qv = if k == 1 { hl[(p, r)] } else { 0.0 };
                        for (s, t) in [(a, b), (b, a)] {
                            h[s * np + nc + t] = qv;
                            h[(nc + t) * np + s] = qv;
                            h[(nc + s) * np + nc + t] = 0.0;
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::{examples, Skeleton};

    /// Whether the joints of coordinates `a` and `b` lie on one chain to the ground.
    fn related(sk: &Skeleton, a: usize, b: usize) -> bool {
        let owner = |c: usize| {
            (1..sk.nodes.len())
                .find(|&i| {
                    let (_, _, v0, n) = sk.joint_range(i);
                    (v0..v0 + n).contains(&c)
                })
                .unwrap()
        };
        let above = |mut i: usize, a: usize| loop {
            if i == a {
                break true;
            }
            if i == 0 {
                break false;
            }
            i = sk.nodes[i].parent;
        };
        let (na, nb) = (owner(a), owner(b));
        above(na, nb) || above(nb, na)
    }

    /// The passes cover every structurally nonzero input pair, skip only unrelated ones, seed
    /// at most `H` inputs per side, and list each pass's bodies parents first with their
    /// ancestors; on the planar and the 3D (6-dof pelvis: wider than a block) skeletons.
    #[test]
    fn skeleton_passes_cover_every_related_pair() {
        for (sk, expect) in [
            (examples::planar_gait_10dof(), Some(7)),
            (examples::full_body_23dof(), None),
        ] {
            let nv = sk.nv;
            let passes = skeleton_passes(&sk);
            if let Some(n) = expect {
                assert_eq!(passes.len(), n);
            }
            let mut covered = vec![false; 4 * nv * nv];
            for p in &passes {
                assert!(p.e1.len() <= H && p.e2.len() <= H);
                for (k, &b) in p.bodies.iter().enumerate() {
                    let parent = sk.nodes[b].parent;
                    assert!(parent == 0 || p.bodies[..k].contains(&parent));
                }
                for &a in &p.e1 {
                    for &b in &p.e2 {
                        covered[a * 2 * nv + b] = true;
                        covered[b * 2 * nv + a] = true;
                    }
                }
            }
            let mut skipped = 0;
            for a in 0..2 * nv {
                for b in 0..2 * nv {
                    if related(&sk, a % nv, b % nv) {
                        assert!(covered[a * 2 * nv + b], "pair ({a}, {b}) has no pass");
                    } else if !covered[a * 2 * nv + b] {
                        skipped += 1;
                    }
                }
            }
            assert!(skipped > 0, "the two legs never share a pass");
        }
    }
}
