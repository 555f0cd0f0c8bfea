//! Exact derivatives of functions of any (runtime) size by chunked forward-mode AD.
//!
//! A function is written once for `T: Real` (see [`VectorFunction`], [`ScalarFunction`]).
//! Jacobians are built from ⌈n / [`JAC_CHUNK`]⌉ evaluations with `DualSVec64<JAC_CHUNK>`
//! (each pass seeds a chunk of input directions); Hessians from evaluations with
//! `HyperDualSVec64<H, H>` (H = [`HESS_CHUNK`]) over the block pairs (I ≤ J) of the lower
//! triangle, ⌈n/H⌉(⌈n/H⌉+1)/2 passes. Fixed-size duals are `Copy`, so model code needs no
//! heap-allocated scalars. The results are exact to rounding, not approximations.

use crate::scalar::Real;
use nalgebra::{Const, SMatrix, SVector, U1};
use num_dual::{Derivative, DualSVec64, HyperDualSVec64};

/// Inputs seeded per Jacobian pass. With 10, the 49 inputs that a 2D gait point's
/// inverse-dynamics residual reads take 5 passes of 11-part numbers rather than 7 of 9 (the
/// first-order evaluation at 50 intervals took about 10 % less time).
pub const JAC_CHUNK: usize = 10;
/// Block size of Hessian passes.
pub const HESS_CHUNK: usize = 8;

/// `f: Rⁿ → Rᵐ`, generic over the scalar.
pub trait VectorFunction {
    /// n.
    fn n_in(&self) -> usize;
    /// m.
    fn n_out(&self) -> usize;
    /// Write `f(z)` into `out` (length m).
    fn eval<T: Real>(&self, z: &[T], out: &mut [T]);
}

/// `φ: Rⁿ → R`, generic over the scalar.
pub trait ScalarFunction {
    /// n.
    fn n_in(&self) -> usize;
    /// φ(z).
    fn eval<T: Real>(&self, z: &[T]) -> T;
}

/// Value and row-major Jacobian (`jac[i*n + j] = ∂f_i/∂z_j`) of `f` at `z`.
pub fn jacobian<F: VectorFunction>(f: &F, z: &[f64], value: &mut [f64], jac: &mut [f64]) {
    type D = DualSVec64<JAC_CHUNK>;
    let (n, m) = (f.n_in(), f.n_out());
    let mut zd: Vec<D> = z.iter().map(|&v| D::from_re(v)).collect();
    let mut out = vec![D::from_re(0.0); m];
    for start in (0..n.max(1)).step_by(JAC_CHUNK) {
        let end = (start + JAC_CHUNK).min(n);
        for (j, zj) in zd.iter_mut().enumerate() {
            zj.eps = if (start..end).contains(&j) {
                Derivative::derivative_generic(Const::<JAC_CHUNK>, U1, j - start)
            } else {
                Derivative::none()
            };
        }
        f.eval(&zd, &mut out);
        for (i, o) in out.iter().enumerate() {
            value[i] = o.re;
            let e: SVector<f64, JAC_CHUNK> = o.eps.unwrap_generic(Const::<JAC_CHUNK>, U1);
            for j in start..end {
                jac[i * n + j] = e[j - start];
            }
        }
    }
}

/// Value, gradient and full symmetric row-major Hessian of `φ` at `z`.
pub fn hessian<F: ScalarFunction>(f: &F, z: &[f64], grad: &mut [f64], hess: &mut [f64]) -> f64 {
    const H: usize = HESS_CHUNK;
    type HD = HyperDualSVec64<H, H>;
    let n = f.n_in();
    let nb = n.div_ceil(H);
    let mut zd: Vec<HD> = z.iter().map(|&v| HD::from_re(v)).collect();
    let mut value = 0.0;
    if n == 0 {
        return f.eval(&zd).re;
    }
    for bi in 0..nb {
        for bj in bi..nb {
            for (k, zk) in zd.iter_mut().enumerate() {
                let (b, off) = (k / H, k % H);
                zk.eps1 = if b == bi {
                    Derivative::derivative_generic(Const::<H>, U1, off)
                } else {
                    Derivative::none()
                };
                zk.eps2 = if b == bj {
                    Derivative::derivative_generic(U1, Const::<H>, off)
                } else {
                    Derivative::none()
                };
                zk.eps1eps2 = Derivative::none();
            }
            let r = f.eval(&zd);
            value = r.re;
            if bj == bi {
                let g: SVector<f64, H> = r.eps1.unwrap_generic(Const::<H>, U1);
                for a in 0..H.min(n - bi * H) {
                    grad[bi * H + a] = g[a];
                }
            }
            let h: SMatrix<f64, H, H> = r.eps1eps2.unwrap_generic(Const::<H>, Const::<H>);
            for a in 0..H.min(n - bi * H) {
                for b in 0..H.min(n - bj * H) {
                    let (i, j) = (bi * H + a, bj * H + b);
                    hess[i * n + j] = h[(a, b)];
                    hess[j * n + i] = h[(a, b)];
                }
            }
        }
    }
    value
}

/// Inputs seeded together in one pass of [`AdWorkspace::jacobian_seeded`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SeedGroup {
    /// At most [`JAC_CHUNK`] input indices.
    pub inputs: Vec<usize>,
    /// Evaluate the light function in this pass.
    pub light: bool,
}

impl SeedGroup {
    /// `inputs` in order, [`JAC_CHUNK`] per group.
    pub fn pack(inputs: &[usize], light: bool) -> Vec<SeedGroup> {
        inputs
            .chunks(JAC_CHUNK)
            .map(|c| SeedGroup {
                inputs: c.to_vec(),
                light,
            })
            .collect()
    }
}

/// Members per component in a compressed Hessian pass ([`HessianGroups::small`]).
pub const SMALL: usize = 2;
/// Inputs per compressed Hessian pass.
pub const SMALL_WIDTH: usize = 16;

/// Input groups for the Hessian passes of a function whose Hessian pattern is known
/// (`crate::transcription::pattern::group_inputs` builds them from the pattern's entries).
///
/// Inputs joined by an entry form components. A component of at most [`SMALL`] inputs goes
/// to a *compressed* group of [`SMALL_WIDTH`] inputs: the pass seeds ε₂ with each input and
/// ε₁ with the sum over the group's components of their `k`-th members, so that
/// `∂²φ/∂ε₁ₖ∂ε₂ᵣ = Σ_c ∂²φ/∂c_k∂z_r` holds one term only (`z_r` couples with its own
/// component alone): a pair of excitations and activations per component costs 2 + 16
/// parts instead of 8 + 8 per pass, and twice the inputs. Larger components take the full
/// passes over pairs of `groups`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HessianGroups {
    /// Groups of at most [`HESS_CHUNK`] inputs.
    pub groups: Vec<Vec<usize>>,
    /// Pairs `(I, J)`, `I ≤ J`, of `groups` holding an entry.
    pub pairs: Vec<(usize, usize)>,
    /// Compressed groups: components of at most [`SMALL`] inputs, [`SMALL_WIDTH`] inputs
    /// in all per group.
    pub small: Vec<Vec<Vec<usize>>>,
}

/// First-fit packing of input lists into groups of at most `width` inputs, largest first (a
/// stable sort: equal sizes keep their order); no list is split.
pub fn pack_first_fit(mut pieces: Vec<Vec<usize>>, width: usize) -> Vec<Vec<usize>> {
    pieces.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for p in pieces {
        match groups.iter_mut().find(|g| g.len() + p.len() <= width) {
            Some(g) => g.extend(p),
            None => groups.push(p),
        }
    }
    groups
}

/// Reusable buffers for [`AdWorkspace::jacobian`] and [`AdWorkspace::weighted_hessian`]:
/// after the first call at a given size, evaluations allocate nothing.
#[derive(Default)]
pub struct AdWorkspace {
    jz: Vec<DualSVec64<JAC_CHUNK>>,
    jout: Vec<DualSVec64<JAC_CHUNK>>,
    hz: Vec<HyperDualSVec64<HESS_CHUNK, HESS_CHUNK>>,
    hout: Vec<HyperDualSVec64<HESS_CHUNK, HESS_CHUNK>>,
    /// Inputs and outputs of the compressed passes ([`HessianGroups::small`]).
    cz: Vec<HyperDualSVec64<SMALL, SMALL_WIDTH>>,
    cout: Vec<HyperDualSVec64<SMALL, SMALL_WIDTH>>,
    /// Weights at the duration ([`AdWorkspace::weighted_hessian_timed`]).
    wt: Vec<f64>,
    /// `0, 1, 2, …`: the blocks of [`AdWorkspace::weighted_hessian_blocks`] as input lists.
    seq: Vec<usize>,
}

impl AdWorkspace {
    /// An empty workspace (buffers grow on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// Like [`jacobian`], reusing this workspace's buffers.
    pub fn jacobian<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        value: &mut [f64],
        jac: &mut [f64],
    ) {
        type D = DualSVec64<JAC_CHUNK>;
        let (n, m) = (f.n_in(), f.n_out());
        self.jz.resize(n, D::from_re(0.0));
        self.jout.resize(m, D::from_re(0.0));
        for (zd, &v) in self.jz.iter_mut().zip(z) {
            *zd = D::from_re(v);
        }
        if n == 0 {
            f.eval(&self.jz, &mut self.jout);
            for (v, o) in value.iter_mut().zip(&self.jout) {
                *v = o.re;
            }
        }
        for start in (0..n).step_by(JAC_CHUNK) {
            let end = (start + JAC_CHUNK).min(n);
            for (j, zj) in self.jz.iter_mut().enumerate() {
                zj.eps = if (start..end).contains(&j) {
                    Derivative::derivative_generic(Const::<JAC_CHUNK>, U1, j - start)
                } else {
                    Derivative::none()
                };
            }
            f.eval(&self.jz, &mut self.jout);
            for (i, o) in self.jout.iter().enumerate() {
                value[i] = o.re;
                let e: SVector<f64, JAC_CHUNK> = o.eps.unwrap_generic(Const::<JAC_CHUNK>, U1);
                for j in start..end {
                    jac[i * n + j] = e[j - start];
                }
            }
        }
    }

    /// Jacobian of `f` from one first-order pass per group of `groups`, for callers that
    /// know `f`'s pattern: columns of inputs in no group are written as zeros (`f` must not
    /// depend on them), and a *light* group evaluates `light` instead of `f`. `light` must
    /// equal `f` on every row outside `skip`; the entries of rows in `skip` at a light
    /// group's inputs are written as zeros (for the caller to fill when those rows do depend
    /// on them), and their values are taken from the other passes. Values come from an `f64`
    /// evaluation of `f` when no pass evaluates `f` and `skip` is not empty, or when there
    /// are no groups at all.
    ///
    /// With a muscle-driven point, the excitations reach only the activation dynamics: their
    /// passes skip the inverse-dynamics residual, the costly part of each evaluation.
    #[allow(clippy::too_many_arguments)]
    pub fn jacobian_seeded<F: VectorFunction, G: VectorFunction>(
        &mut self,
        f: &F,
        light: &G,
        z: &[f64],
        groups: &[SeedGroup],
        skip: std::ops::Range<usize>,
        value: &mut [f64],
        jac: &mut [f64],
    ) {
        type D = DualSVec64<JAC_CHUNK>;
        let (n, m) = (f.n_in(), f.n_out());
        debug_assert_eq!(light.n_out(), m);
        self.jz.resize(n, D::from_re(0.0));
        self.jout.resize(m, D::from_re(0.0));
        for (zd, &v) in self.jz.iter_mut().zip(z) {
            *zd = D::from_re(v);
        }
        jac[..m * n].fill(0.0);
        let mut exact = skip.is_empty() && !groups.is_empty();
        for g in groups {
            debug_assert!(g.inputs.len() <= JAC_CHUNK);
            for (k, &j) in g.inputs.iter().enumerate() {
                self.jz[j].eps = Derivative::derivative_generic(Const::<JAC_CHUNK>, U1, k);
            }
            if g.light {
                light.eval(&self.jz, &mut self.jout);
            } else {
                f.eval(&self.jz, &mut self.jout);
                exact = true;
            }
            for (i, o) in self.jout.iter().enumerate() {
                if g.light && skip.contains(&i) {
                    continue;
                }
                value[i] = o.re;
                let e: SVector<f64, JAC_CHUNK> = o.eps.unwrap_generic(Const::<JAC_CHUNK>, U1);
                for (k, &j) in g.inputs.iter().enumerate() {
                    jac[i * n + j] = e[k];
                }
            }
            for &j in &g.inputs {
                self.jz[j].eps = Derivative::none();
            }
        }
        if !exact {
            f.eval(z, &mut value[..m]);
        }
    }

    /// Hessian (full symmetric, row-major `n × n`) of `φ(z) = Σ_i w_i(z) f_i(z)` where the
    /// weights are affine in the *last* input when `affine_last` holds:
    /// `w_i = a_i + b_i z_{n−1}` (used for a phase duration multiplying the dynamics), and
    /// constant `w_i = a_i` otherwise. Returns φ; `b` is ignored unless `affine_last`.
    pub fn weighted_hessian<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        a: &[f64],
        b: &[f64],
        affine_last: bool,
        hess: &mut [f64],
    ) -> f64 {
        self.weighted_hessian_blocks(f, z, (a, b), affine_last, None, hess)
    }

    /// [`Self::weighted_hessian`] restricted to the block pairs `(I, J)`, `I ≤ J`, of
    /// [`HESS_CHUNK`]-wide input blocks listed in `blocks` (all pairs when `None`); entries
    /// of the other blocks are left untouched. `weights = (a, b)`.
    pub fn weighted_hessian_blocks<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        weights: (&[f64], &[f64]),
        affine_last: bool,
        blocks: Option<&[(usize, usize)]>,
        hess: &mut [f64],
    ) -> f64 {
        type HD = HyperDualSVec64<HESS_CHUNK, HESS_CHUNK>;
        let (n, m) = (f.n_in(), f.n_out());
        let nt = n + usize::from(affine_last);
        self.hz.resize(nt, HD::from_re(0.0));
        self.hout.resize(m, HD::from_re(0.0));
        let nb = nt.div_ceil(HESS_CHUNK);
        let seq = std::mem::take(&mut self.seq);
        let seq = if seq.len() >= nt {
            seq
        } else {
            (0..nt).collect()
        };
        let block = |b: usize| &seq[b * HESS_CHUNK..((b + 1) * HESS_CHUNK).min(nt)];
        let mut value = 0.0;
        let mut pass = |bi, bj| {
            let e = (block(bi), block(bj));
            value = self.hessian_pass(f, z, weights, affine_last, e, (&mut *hess, nt))
        };
        match blocks {
            Some(p) => p.iter().for_each(|&(bi, bj)| pass(bi, bj)),
            None => (0..nb).for_each(|bi| (bi..nb).for_each(|bj| pass(bi, bj))),
        }
        self.seq = seq;
        value
    }

    /// The Hessian entries of `φ(z) = Σ_i w_i f_i(z)` (constant weights) that `g` covers, into
    /// the row-major `hess` of row stride `ld` (both triangles): one hyper-dual pass per pair
    /// `(I, J)` of `g.pairs` seeding `g.groups[I]` and `g.groups[J]`, and one compressed pass
    /// per group of `g.small` ([`HessianGroups`]). Grouping inputs that couple (an activation
    /// with its excitation) makes the passes few where fixed-width blocks would straddle them.
    pub fn weighted_hessian_groups<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        w: &[f64],
        g: &HessianGroups,
        (hess, ld): (&mut [f64], usize),
    ) {
        type HD = HyperDualSVec64<HESS_CHUNK, HESS_CHUNK>;
        let (n, m) = (f.n_in(), f.n_out());
        self.hz.resize(n, HD::from_re(0.0));
        self.hout.resize(m, HD::from_re(0.0));
        for &(gi, gj) in &g.pairs {
            let e = (&g.groups[gi][..], &g.groups[gj][..]);
            self.hessian_pass(f, &z[..n], (w, &[]), false, e, (&mut *hess, ld));
        }
        for comps in &g.small {
            self.compressed_pass(f, &z[..n], w, comps, (&mut *hess, ld));
        }
    }

    /// One compressed pass over `comps` (see [`HessianGroups`]).
    fn compressed_pass<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        w: &[f64],
        comps: &[Vec<usize>],
        (hess, ld): (&mut [f64], usize),
    ) {
        type HC = HyperDualSVec64<SMALL, SMALL_WIDTH>;
        let (n, m) = (f.n_in(), f.n_out());
        self.cz.resize(n, HC::from_re(0.0));
        self.cout.resize(m, HC::from_re(0.0));
        for (zk, &v) in self.cz.iter_mut().zip(z) {
            *zk = HC::from_re(v);
        }
        let mut r = 0;
        for c in comps {
            debug_assert!(c.len() <= SMALL);
            for (k, &i) in c.iter().enumerate() {
                self.cz[i].eps1 = Derivative::derivative_generic(Const::<SMALL>, U1, k);
                self.cz[i].eps2 = Derivative::derivative_generic(U1, Const::<SMALL_WIDTH>, r);
                r += 1;
            }
        }
        debug_assert!(r <= SMALL_WIDTH);
        f.eval(&self.cz[..n], &mut self.cout);
        let mut phi = HC::from_re(0.0);
        for (o, &wi) in self.cout.iter().zip(w) {
            if wi != 0.0 {
                phi += *o * wi;
            }
        }
        let h: SMatrix<f64, SMALL, SMALL_WIDTH> = phi
            .eps1eps2
            .unwrap_generic(Const::<SMALL>, Const::<SMALL_WIDTH>);
        let mut r = 0;
        for c in comps {
            for &j in c {
                for (k, &i) in c.iter().enumerate() {
                    hess[i * ld + j] = h[(k, r)];
                    hess[j * ld + i] = h[(k, r)];
                }
                r += 1;
            }
        }
    }

    /// [`Self::weighted_hessian_blocks`] with `affine_last`, from cheaper passes: since `f`
    /// does not read the duration `T = z[n]` (the last of `z`'s `n + 1` entries) and
    /// `φ = Σ_i (a_i + b_i T) f_i(z)` is affine in it,
    ///
    /// ```text
    /// ∂²φ/∂z∂z = Σ_i (a_i + b_i T) ∇²f_i,    ∂²φ/∂T∂z = Σ_i b_i ∇f_i,    ∂²φ/∂T² = 0,
    /// ```
    ///
    /// so the `(z, z)` entries come from [`Self::weighted_hessian_groups`] over `groups` of
    /// `z` alone (`T` unseeded, the weights taken at `T`) and the `T` row, at the inputs
    /// `time`, from first-order passes ([`JAC_CHUNK`] inputs each). A pair that held an entry
    /// only because its block also held `T` costs nothing. Writes those entries of the
    /// `(n + 1) × (n + 1)` row-major `hess` and leaves the others untouched.
    pub fn weighted_hessian_timed<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        (a, b): (&[f64], &[f64]),
        groups: &HessianGroups,
        time: &[usize],
        hess: &mut [f64],
    ) {
        type D = DualSVec64<JAC_CHUNK>;
        let (n, m) = (f.n_in(), f.n_out());
        debug_assert_eq!(z.len(), n + 1);
        let dur = z[n];
        let mut w = std::mem::take(&mut self.wt);
        w.clear();
        w.extend(a.iter().zip(b).map(|(&a, &b)| a + b * dur));
        self.weighted_hessian_groups(f, z, &w, groups, (&mut *hess, n + 1));
        self.wt = w;
        self.jz.resize(n, D::from_re(0.0));
        self.jout.resize(m, D::from_re(0.0));
        for (zd, &v) in self.jz.iter_mut().zip(z) {
            *zd = D::from_re(v);
        }
        for chunk in time.chunks(JAC_CHUNK) {
            for (k, &j) in chunk.iter().enumerate() {
                self.jz[j].eps = Derivative::derivative_generic(Const::<JAC_CHUNK>, U1, k);
            }
            f.eval(&self.jz, &mut self.jout);
            let mut psi = SVector::<f64, JAC_CHUNK>::zeros();
            for (o, &bi) in self.jout.iter().zip(b) {
                if bi != 0.0 {
                    psi += o.eps.unwrap_generic(Const::<JAC_CHUNK>, U1) * bi;
                }
            }
            for (k, &j) in chunk.iter().enumerate() {
                hess[n * (n + 1) + j] = psi[k];
                hess[j * (n + 1) + n] = psi[k];
                self.jz[j].eps = Derivative::none();
            }
        }
    }

    /// One hyper-dual pass seeding inputs `e1` (ε₁) and `e2` (ε₂), at most [`HESS_CHUNK`]
    /// each, into `hess` (row stride `ld`); `self.hz` holds `n + affine_last` entries.
    fn hessian_pass<F: VectorFunction>(
        &mut self,
        f: &F,
        z: &[f64],
        (a, b): (&[f64], &[f64]),
        affine_last: bool,
        (e1, e2): (&[usize], &[usize]),
        (hess, ld): (&mut [f64], usize),
    ) -> f64 {
        const H: usize = HESS_CHUNK;
        type HD = HyperDualSVec64<H, H>;
        let n = f.n_in();
        debug_assert!(e1.len() <= H && e2.len() <= H);
        for (zk, &v) in self.hz.iter_mut().zip(z) {
            *zk = HD::from_re(v);
        }
        for (off, &k) in e1.iter().enumerate() {
            self.hz[k].eps1 = Derivative::derivative_generic(Const::<H>, U1, off);
        }
        for (off, &k) in e2.iter().enumerate() {
            self.hz[k].eps2 = Derivative::derivative_generic(U1, Const::<H>, off);
        }
        f.eval(&self.hz[..n], &mut self.hout);
        let mut phi = HD::from_re(0.0);
        for (i, o) in self.hout.iter().enumerate() {
            let w = if affine_last {
                HD::from_re(a[i]) + self.hz[n] * b[i]
            } else {
                HD::from_re(a[i])
            };
            phi += w * *o;
        }
        let h: SMatrix<f64, H, H> = phi.eps1eps2.unwrap_generic(Const::<H>, Const::<H>);
        for (r, &i) in e1.iter().enumerate() {
            for (c, &j) in e2.iter().enumerate() {
                hess[i * ld + j] = h[(r, c)];
                hess[j * ld + i] = h[(r, c)];
            }
        }
        phi.re
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numdiff;

    /// A coupled nonlinear map R¹¹ → R³ (11 > JAC_CHUNK and not a multiple of HESS_CHUNK).
    struct Test;
    impl VectorFunction for Test {
        fn n_in(&self) -> usize {
            11
        }
        fn n_out(&self) -> usize {
            3
        }
        fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
            let s: T = z.iter().fold(T::zero(), |a, &b| a + b);
            out[0] = z[0] * z[10] + s.sin();
            out[1] = (z[3] * z[7]).exp() - z[9] * z[9];
            out[2] = z
                .iter()
                .enumerate()
                .fold(T::zero(), |a, (i, &v)| a + v * v * T::c(i as f64));
        }
    }
    impl ScalarFunction for Test {
        fn n_in(&self) -> usize {
            11
        }
        fn eval<T: Real>(&self, z: &[T]) -> T {
            let mut o = [T::zero(); 3];
            VectorFunction::eval(self, z, &mut o);
            o[0] * o[1] + o[2].sqrt()
        }
    }

    fn point() -> Vec<f64> {
        (0..11).map(|i| 0.1 * i as f64 - 0.4).collect()
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let z = point();
        let (mut v, mut j) = (vec![0.0; 3], vec![0.0; 33]);
        jacobian(&Test, &z, &mut v, &mut j);
        let fd = numdiff::jacobian(|z, o| VectorFunction::eval(&Test, z, o), &z, 3);
        let (e, k) = numdiff::worst_mismatch(&j, &fd);
        assert!(e < 1e-8, "entry {k}: {e}");
    }

    /// [`Test`] with its row 1 (which reads only z3, z7, z9) replaced by zero.
    struct TestLight;
    impl VectorFunction for TestLight {
        fn n_in(&self) -> usize {
            11
        }
        fn n_out(&self) -> usize {
            3
        }
        fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
            VectorFunction::eval(&Test, z, out);
            out[1] = T::zero();
        }
    }

    #[test]
    fn seeded_jacobian_matches_the_plain_one() {
        let z = point();
        let (mut v0, mut j0) = (vec![0.0; 3], vec![0.0; 33]);
        jacobian(&Test, &z, &mut v0, &mut j0);
        let heavy = [3, 7, 9];
        let rest: Vec<usize> = (0..11).filter(|i| !heavy.contains(i)).collect();
        let mut ws = AdWorkspace::new();
        let cases = [
            // Heavy inputs first, then last, then light passes only (values from an f64 pass).
            [SeedGroup::pack(&heavy, false), SeedGroup::pack(&rest, true)].concat(),
            [SeedGroup::pack(&rest, true), SeedGroup::pack(&heavy, false)].concat(),
        ];
        for groups in &cases {
            let (mut v, mut j) = (vec![f64::NAN; 3], vec![f64::NAN; 33]);
            ws.jacobian_seeded(&Test, &TestLight, &z, groups, 1..2, &mut v, &mut j);
            assert_eq!(v, v0);
            assert_eq!(j, j0);
        }
        // Light passes alone cannot give row 1's derivatives, but the values stay exact and
        // the other rows' entries are the same.
        let (mut v, mut j) = (vec![f64::NAN; 3], vec![f64::NAN; 33]);
        let light = SeedGroup::pack(&(0..11).collect::<Vec<_>>(), true);
        ws.jacobian_seeded(&Test, &TestLight, &z, &light, 1..2, &mut v, &mut j);
        assert_eq!(v, v0);
        assert_eq!((&j[..11], &j[22..]), (&j0[..11], &j0[22..]));
        assert!(j[11..22].iter().all(|&e| e == 0.0));
        // Inputs in no group get zero columns; no groups at all still gives the values.
        let (mut v, mut j) = (vec![f64::NAN; 3], vec![f64::NAN; 33]);
        ws.jacobian_seeded(
            &Test,
            &Test,
            &z,
            &SeedGroup::pack(&heavy, false),
            0..0,
            &mut v,
            &mut j,
        );
        assert_eq!(v, v0);
        for (k, (&a, &b)) in j.iter().zip(&j0).enumerate() {
            assert_eq!(
                a,
                if heavy.contains(&(k % 11)) { b } else { 0.0 },
                "entry {k}"
            );
        }
        ws.jacobian_seeded(&Test, &Test, &z, &[], 0..0, &mut v, &mut j);
        assert_eq!(v, v0);
        assert!(j.iter().all(|&e| e == 0.0));
    }

    #[test]
    fn hessian_matches_finite_differences() {
        let z = point();
        let (mut g, mut h) = (vec![0.0; 11], vec![0.0; 121]);
        let f = hessian(&Test, &z, &mut g, &mut h);
        assert!((f - ScalarFunction::eval(&Test, &z[..])).abs() < 1e-14);
        let fdg = numdiff::gradient(|z| ScalarFunction::eval(&Test, z), &z);
        assert!(numdiff::worst_mismatch(&g, &fdg).0 < 1e-8);
        let grad = |z: &[f64], o: &mut [f64]| {
            let mut hh = vec![0.0; 121];
            hessian(&Test, z, o, &mut hh);
        };
        let fdh = numdiff::jacobian(grad, &z, 11);
        let (e, k) = numdiff::worst_mismatch(&h, &fdh);
        assert!(e < 1e-7, "entry {k}: {e}");
    }

    #[test]
    fn workspace_jacobian_and_weighted_hessian_match_finite_differences() {
        let z = point();
        let mut ws = AdWorkspace::new();
        let (mut v, mut j) = (vec![0.0; 3], vec![0.0; 33]);
        ws.jacobian(&Test, &z, &mut v, &mut j);
        let fd = numdiff::jacobian(|z, o| VectorFunction::eval(&Test, z, o), &z, 3);
        assert!(numdiff::worst_mismatch(&j, &fd).0 < 1e-8);
        // φ(z, T) = Σ (a_i + b_i T) f_i(z), T appended as the 12th input.
        let (a, b) = ([1.0, -2.0, 0.5], [0.3, 0.7, -1.1]);
        let phi = |zt: &[f64]| {
            let mut o = [0.0; 3];
            VectorFunction::eval(&Test, &zt[..11], &mut o);
            (0..3).map(|i| (a[i] + b[i] * zt[11]) * o[i]).sum::<f64>()
        };
        let mut zt = z.clone();
        zt.push(0.8);
        let mut h = vec![0.0; 144];
        let val = ws.weighted_hessian(&Test, &zt, &a, &b, true, &mut h);
        assert!((val - phi(&zt)).abs() < 1e-14);
        // Exact ∇φ from the (checked) Jacobian: ∂φ/∂z = Σ (a_i + b_i T) ∇f_i, ∂φ/∂T = Σ b_i f_i.
        let grad = |x: &[f64], o: &mut [f64]| {
            let (mut f, mut jj) = (vec![0.0; 3], vec![0.0; 33]);
            jacobian(&Test, &x[..11], &mut f, &mut jj);
            for c in 0..11 {
                o[c] = (0..3).map(|i| (a[i] + b[i] * x[11]) * jj[i * 11 + c]).sum();
            }
            o[11] = (0..3).map(|i| b[i] * f[i]).sum();
        };
        let fdh = numdiff::jacobian(grad, &zt, 12);
        let (e, k) = numdiff::worst_mismatch(&h, &fdh);
        assert!(e < 1e-7, "entry {k}: {e}");
        // Restricting to some block pairs computes exactly those entries.
        let mut hb = vec![f64::NAN; 144];
        // Entry (0, 11) lies in block pair (0, 11 / HESS_CHUNK).
        let last = 11 / HESS_CHUNK;
        ws.weighted_hessian_blocks(&Test, &zt, (&a, &b), true, Some(&[(0, last)]), &mut hb);
        assert_eq!(hb[11], h[11]);
        assert!(hb[0].is_nan());
        // The split form: groups that ignore block boundaries, every pair of them and every
        // input on the T row give the same matrix (T² entry left as it was); one pair and
        // inputs 3, 10 give just those entries.
        let groups = vec![vec![0, 10, 3], vec![7, 9, 1, 2, 6], vec![4, 5, 8]];
        let pairs: Vec<_> = (0..3).flat_map(|i| (i..3).map(move |j| (i, j))).collect();
        let mut ht = vec![0.0; 144];
        let all: Vec<usize> = (0..11).collect();
        let g = HessianGroups {
            groups: groups.clone(),
            pairs,
            small: Vec::new(),
        };
        ws.weighted_hessian_timed(&Test, &zt, (&a, &b), &g, &all, &mut ht);
        for (k, (&x, &y)) in ht.iter().zip(&h).enumerate() {
            assert!(
                (x - y).abs() <= 1e-13 * (1.0 + y.abs()),
                "entry {k}: {x} vs {y}"
            );
        }
        let mut hs = vec![f64::NAN; 144];
        let one = HessianGroups {
            groups: groups.clone(),
            pairs: vec![(0, 1)],
            small: Vec::new(),
        };
        ws.weighted_hessian_timed(&Test, &zt, (&a, &b), &one, &[3, 10], &mut hs);
        for (k, &x) in hs.iter().enumerate() {
            let (r, c) = (k / 12, k % 12);
            let pair = |r, c| groups[0].contains(&r) && groups[1].contains(&c);
            let set = pair(r, c)
                || pair(c, r)
                || (r == 11 && [3, 10].contains(&c))
                || (c == 11 && [3, 10].contains(&r));
            assert_eq!(x.is_nan(), !set, "entry ({r}, {c})");
            if set {
                assert!(
                    (x - h[k]).abs() <= 1e-13 * (1.0 + h[k].abs()),
                    "entry ({r}, {c})"
                );
            }
        }
    }

    /// Pairs `(2k, 2k + 1)` couple, nothing else does: the compressed passes give the same
    /// entries as full hyper-dual passes, and leave the others untouched.
    #[test]
    fn compressed_passes_equal_full_passes() {
        struct Pairs;
        impl VectorFunction for Pairs {
            fn n_in(&self) -> usize {
                21
            }
            fn n_out(&self) -> usize {
                2
            }
            fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
                out[0] = (0..10).fold(T::zero(), |a, k| a + z[2 * k].sin() * z[2 * k + 1]);
                out[1] = z.iter().fold(T::zero(), |a, &v| a + v * v * v) + z[20].exp();
            }
        }
        let z: Vec<f64> = (0..21).map(|i| 0.1 * i as f64 - 0.7).collect();
        let (w, zero) = ([0.7, -1.3], [0.0; 2]);
        let mut ws = AdWorkspace::new();
        let mut full = vec![0.0; 21 * 21];
        ws.weighted_hessian(&Pairs, &z, &w, &zero, false, &mut full);
        // Ten pairs and one singleton: 21 inputs, two compressed groups.
        let mut comps: Vec<Vec<usize>> = (0..10).map(|k| vec![2 * k, 2 * k + 1]).collect();
        comps.push(vec![20]);
        let second = comps.split_off(8);
        let g = HessianGroups {
            small: vec![comps, second],
            ..HessianGroups::default()
        };
        let mut h = vec![f64::NAN; 21 * 21];
        ws.weighted_hessian_groups(&Pairs, &z, &w, &g, (&mut h, 21));
        for i in 0..21 {
            for j in 0..21 {
                let (x, y) = (h[i * 21 + j], full[i * 21 + j]);
                if i / 2 == j / 2 {
                    assert!(
                        (x - y).abs() <= 1e-14 * (1.0 + y.abs()),
                        "({i}, {j}): {x} vs {y}"
                    );
                } else {
                    assert!(x.is_nan(), "({i}, {j}) written");
                    assert_eq!(y, 0.0);
                }
            }
        }
    }
}
