//! The nonzero pattern inside one point's blocks, found once per problem.
//!
//! A point function's Jacobian `∂(f, F, c)/∂ζ` and Lagrangian Hessian are mostly sparse
//! (`q̇ = v` has one nonzero; controls often enter linearly). With
//! [`SparsityDetection::Probed`] the pattern is the union of the exact-AD nonzeros at four
//! probe points (random values inside finite bounds, around the guess otherwise, random
//! multipliers), so the NLP declares only those entries. An entry whose derivative is exactly
//! zero at all four probes but not elsewhere would be lost: model code whose derivative
//! vanishes on whole regions (hard switches, underflowing exponentials) should use
//! [`SparsityDetection::Dense`].

use super::point::{Outputs, PointDims, PointFn};
use super::Collocation;
use crate::ad::{SeedGroup, VectorFunction};
use crate::ocp::{PhaseDynamics, PhaseTerms};
use crate::scalar::Real;

/// How the per-point pattern is determined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SparsityDetection {
    /// Every entry of each point block is declared.
    Dense,
    /// Nonzeros of exact derivatives at four probe points.
    #[default]
    Probed,
}

/// Local nonzeros of a point block.
#[derive(Clone, Debug, PartialEq)]
pub struct PointPattern {
    /// `m_con × nζ` Jacobian mask (row-major).
    pub jac: Vec<bool>,
    /// The inputs some goal integrand reads: the objective gradient's seeds (probed, plus
    /// the inputs of the output curvature the dynamics declares).
    pub goals: Vec<usize>,
    /// Per input of `ζ`: some model output reads it (probed, plus the inputs of the output
    /// curvature the dynamics declares). The objective gradient's passes over the other goal
    /// inputs take the outputs as constants.
    pub outputs: Vec<bool>,
    /// Lower-triangle Hessian entries `(a, b)`, `a ≥ b`, over `ζ`.
    pub hess: Vec<(usize, usize)>,
    /// Inputs `b` coupled to the duration in the Hessian (free time only).
    pub time: Vec<usize>,
    /// Pairs `(I, J)`, `I ≤ J`, of [`crate::ad::HESS_CHUNK`]-wide input blocks (duration last
    /// when free) holding an entry of `hess` or `time` and of the residual's Hessian: the
    /// Hessian passes that evaluate the whole point function.
    pub blocks: Vec<(usize, usize)>,
    /// The other pairs holding an entry: their passes skip the dynamics residual (the
    /// expensive part of a muscle-driven point), whose Hessian is zero there.
    pub light: Vec<(usize, usize)>,
    /// Input groups of `ζ` for the Hessian of everything but the residual, the model outputs
    /// taken as constants: the passes when the dynamics adds the curvature of the residual
    /// and of the outputs itself ([`crate::ocp::PhaseDynamics::add_residual_hessian`]).
    /// Inputs that couple share a group where they fit (`group_inputs`).
    pub rest: crate::ad::HessianGroups,
    /// The inputs coupled to the duration in that Hessian (free time only): its `T` row,
    /// from first-order passes ([`crate::ad::AdWorkspace::weighted_hessian_timed`]).
    pub rest_time: Vec<usize>,
}

impl PointPattern {
    /// Every entry.
    pub fn dense(m_con: usize, nzeta: usize, free_time: bool) -> Self {
        let hess = (0..nzeta)
            .flat_map(|a| (0..=a).map(move |b| (a, b)))
            .collect();
        let time = if free_time {
            (0..nzeta).collect()
        } else {
            Vec::new()
        };
        let goals = (0..nzeta).collect();
        Self::with_blocks(
            vec![true; m_con * nzeta],
            goals,
            hess,
            time,
            nzeta,
            [None; 2],
        )
    }

    /// `residual = (mask, nt)`: `mask[a * nt + b]` tells whether the residual's Hessian has
    /// entry `(a, b)` (`None`: assume everywhere); `rest` the same for everything else at
    /// constant model outputs.
    fn with_blocks(
        jac: Vec<bool>,
        goals: Vec<usize>,
        hess: Vec<(usize, usize)>,
        time: Vec<usize>,
        nzeta: usize,
        [residual, rest]: [Option<(&[bool], usize)>; 2],
    ) -> Self {
        let h = crate::ad::HESS_CHUNK;
        let mut blocks: Vec<(usize, usize)> = hess
            .iter()
            .map(|&(a, b)| (b / h, a / h))
            .chain(time.iter().map(|&b| (b / h, nzeta / h)))
            .collect();
        blocks.sort_unstable();
        blocks.dedup();
        let holds = |m: Option<(&[bool], usize)>, (bi, bj): (usize, usize)| match m {
            None => true,
            Some((mask, nt)) => (bi * h..((bi + 1) * h).min(nt)).any(|a| {
                (bj * h..((bj + 1) * h).min(nt)).any(|b| mask[a * nt + b] || mask[b * nt + a])
            }),
        };
        // Over `ζ` only: the duration's own row is `rest_time`.
        let entries: Vec<(usize, usize)> = hess
            .iter()
            .copied()
            .filter(|&(a, b)| match rest {
                None => true,
                Some((mask, nt)) => mask[a * nt + b] || mask[b * nt + a],
            })
            .collect();
        let rest_groups = group_inputs(nzeta, &entries, h);
        let rest_time = time
            .iter()
            .copied()
            .filter(|&b| match rest {
                None => true,
                Some((mask, nt)) => mask[nzeta * nt + b] || mask[b * nt + nzeta],
            })
            .collect();
        let (blocks, light) = blocks.into_iter().partition(|&p| holds(residual, p));
        Self {
            jac,
            goals,
            outputs: vec![true; nzeta],
            hess,
            time,
            blocks,
            light,
            rest: rest_groups,
            rest_time,
        }
    }
}

impl PointPattern {
    /// Seed groups of the constraint Jacobian of a point with `nx` dynamics rows followed by
    /// `nr` residual rows: the inputs some residual row reads, then (light: their passes may
    /// skip the residual) the inputs only the other rows read and the inputs in `direct`,
    /// whose residual columns the dynamics supplies
    /// ([`crate::ocp::PhaseDynamics::residual_direct_jacobian`]). Inputs no row reads are
    /// left out.
    pub fn jacobian_groups(
        &self,
        nx: usize,
        nr: usize,
        nzeta: usize,
        direct: &[usize],
    ) -> Vec<SeedGroup> {
        let m = self.jac.len() / nzeta.max(1);
        let reads = |a: usize, rows: std::ops::Range<usize>| {
            rows.into_iter().any(|r| self.jac[r * nzeta + a])
        };
        let (heavy, light): (Vec<usize>, Vec<usize>) = (0..nzeta)
            .filter(|&a| reads(a, 0..m))
            .partition(|&a| reads(a, nx..nx + nr) && !direct.contains(&a));
        [
            SeedGroup::pack(&heavy, false),
            SeedGroup::pack(&light, true),
        ]
        .concat()
    }
}

/// Hessian pass groups ([`crate::ad::HessianGroups`]) over the symmetric entries `(a, b)`.
/// Inputs joined by an entry (the connected components) of at most
/// [`crate::ad::SMALL`] inputs go to compressed groups, packed first-fit, largest first, up
/// to [`crate::ad::SMALL_WIDTH`] inputs. A larger component goes to one group of at most
/// `width` inputs when it fits, split in index order otherwise; the pieces are packed
/// first-fit, largest first, and the group pairs `(I, J)`, `I ≤ J`, that hold entries
/// listed. Inputs in no entry are left out.
pub(crate) fn group_inputs(
    n: usize,
    entries: &[(usize, usize)],
    width: usize,
) -> crate::ad::HessianGroups {
    use crate::ad::{pack_first_fit, HessianGroups, SMALL, SMALL_WIDTH};
    fn root(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    let mut parent: Vec<usize> = (0..n).collect();
    let mut used = vec![false; n];
    for &(a, b) in entries {
        (used[a], used[b]) = (true, true);
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        parent[ra.max(rb)] = ra.min(rb);
    }
    let mut comps: Vec<Vec<usize>> = vec![Vec::new(); n];
    for a in (0..n).filter(|&a| used[a]) {
        let r = root(&mut parent, a);
        comps[r].push(a);
    }
    let (small, large): (Vec<Vec<usize>>, Vec<Vec<usize>>) = comps
        .into_iter()
        .filter(|c| !c.is_empty())
        .partition(|c| c.len() <= SMALL);
    // First fit of whole components into compressed groups, largest first.
    let mut order = small;
    order.sort_by_key(|c| std::cmp::Reverse(c.len()));
    let mut packed: Vec<(usize, Vec<Vec<usize>>)> = Vec::new();
    for c in order {
        match packed.iter_mut().find(|(k, _)| k + c.len() <= SMALL_WIDTH) {
            Some((k, g)) => {
                *k += c.len();
                g.push(c);
            }
            None => packed.push((c.len(), vec![c])),
        }
    }
    let pieces = large
        .iter()
        .flat_map(|c| c.chunks(width.max(1)).map(<[usize]>::to_vec))
        .collect();
    let groups = pack_first_fit(pieces, width);
    let mut of = vec![usize::MAX; n];
    for (k, g) in groups.iter().enumerate() {
        g.iter().for_each(|&a| of[a] = k);
    }
    let mut pairs: Vec<(usize, usize)> = entries
        .iter()
        .filter(|&&(a, _)| of[a] != usize::MAX)
        .map(|&(a, b)| (of[a].min(of[b]), of[a].max(of[b])))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    HessianGroups {
        groups,
        pairs,
        small: packed.into_iter().map(|(_, g)| g).collect(),
    }
}

/// A small deterministic generator for probe values in `[0, 1)`.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl<D: PhaseDynamics, U: PhaseTerms> Collocation<D, U> {
    /// The pattern of the point blocks under `detection`.
    pub(super) fn point_pattern(&mut self, detection: SparsityDetection) -> PointPattern {
        let (l, d) = (&self.layout, self.dims);
        let free = l.t0.is_some() || l.tf.is_some();
        let (nzeta, m) = (l.nzeta(), d.m_con + d.ng);
        if detection == SparsityDetection::Dense {
            return PointPattern::dense(d.m_con, nzeta, free);
        }
        let nt = nzeta + usize::from(free);
        let (mut jmask, mut hmask) = (vec![false; d.m_con * nzeta], vec![false; nt * nt]);
        let (mut rmask, mut omask) = (vec![false; nt * nt], vec![false; nt * nt]);
        let (mut gmask, mut ymask) = (vec![false; nzeta], vec![false; nzeta]);
        let tracks_outputs = self.phase.uses_outputs();
        let ny = self.dynamics.n_outputs();
        let (mut y, mut yj) = (vec![0.0; ny], vec![0.0; ny * nzeta]);
        let nr = self.phase.residual_names.len();
        let mut ws = std::mem::take(&mut self.ws);
        let mut rng = Lcg(0x5eed);
        let last = l.n_points - 1;
        for j in [0, last / 2, last, 1.min(last)] {
            for a in 0..nzeta {
                ws.zeta[a] = self.probe_value(self.layout.col(j, a), a, &mut rng);
            }
            let tf = self.phase.final_time;
            ws.zeta[nzeta] = tf.lo + rng.next() * (tf.hi - tf.lo) - self.phase.initial_time.lo;
            let f = self.point_fn(j, Outputs::Constraints);
            let out = &mut ws.fv[..d.m_con];
            ws.ad
                .jacobian(&f, &ws.zeta[..nzeta], out, &mut ws.jv[..d.m_con * nzeta]);
            for (k, v) in ws.jv[..d.m_con * nzeta].iter().enumerate() {
                jmask[k] |= *v != 0.0;
            }
            let g = self.point_fn(j, Outputs::Goals);
            let (gv, gj) = (&mut ws.gv[..d.ng], &mut ws.gj[..d.ng * nzeta]);
            ws.ad.jacobian(&g, &ws.zeta[..nzeta], gv, gj);
            for (k, v) in gj.iter().enumerate() {
                gmask[k % nzeta] |= *v != 0.0;
            }
            if tracks_outputs {
                let outputs = OutputsFn(&self.dynamics, d);
                ws.ad.jacobian(&outputs, &ws.zeta[..nzeta], &mut y, &mut yj);
                for (k, v) in yj.iter().enumerate() {
                    ymask[k % nzeta] |= *v != 0.0;
                }
            }
            // OR into `mask` the Hessian nonzeros of Σ w_k f_k, random weights on the
            // outputs `sel` picks (also affine in the duration when `affine`), zero elsewhere.
            let mut probe = |f: &PointFn<'_, D, U>,
                             sel: &dyn Fn(usize) -> bool,
                             affine: bool,
                             mask: &mut [bool]| {
                for k in 0..m {
                    let on = sel(k);
                    ws.wa[k] = if on { 0.5 + rng.next() } else { 0.0 };
                    ws.wb[k] = if on && affine { 0.5 + rng.next() } else { 0.0 };
                }
                let (z, wa, wb) = (&ws.zeta[..nt], &ws.wa[..m], &ws.wb[..m]);
                ws.ad
                    .weighted_hessian(f, z, wa, wb, free, &mut ws.hess[..nt * nt]);
                for (k, v) in ws.hess[..nt * nt].iter().enumerate() {
                    mask[k] |= *v != 0.0;
                }
            };
            let residual = |k: usize| (d.nx..d.nx + nr).contains(&k);
            let f = self.point_fn(j, Outputs::All);
            probe(&f, &|_| true, true, &mut hmask);
            // The residual rows alone (their weights do not depend on the duration).
            probe(&f, &residual, false, &mut rmask);
            // Everything else, the residual skipped and the outputs constant.
            if tracks_outputs {
                let (x, up) = ws.zeta[..nzeta].split_at(d.nx);
                let (u, p) = up.split_at(d.nu);
                self.dynamics.outputs(x, u, p, &mut y);
            }
            let rest = PointFn {
                residual: false,
                fixed_outputs: tracks_outputs.then_some(&y[..]),
                ..f
            };
            probe(&rest, &|k| !residual(k), true, &mut omask);
        }
        self.ws = ws;
        // Output curvature the dynamics declares (probing misses what saturates or is
        // piecewise linear at the probe points); an integral with the duration couples `T`
        // to everything its outputs read.
        if tracks_outputs {
            let timed = |k: usize| {
                let direct = self.phase.integrals.iter().filter(|t| !t.per_duration);
                direct.flat_map(|t| &t.outputs).any(|&(i, _)| i == k)
            };
            let mut pairs = Vec::new();
            for k in 0..ny {
                pairs.clear();
                if !self.dynamics.output_hessian_pairs(k, &mut pairs) {
                    continue;
                }
                for &(a, b) in &pairs {
                    // The gradient too: a first derivative that vanished at every probe
                    // varies elsewhere, so its input is in a declared pair.
                    for c in [a, b].into_iter().filter(|&c| c < nzeta) {
                        gmask[c] = true;
                        ymask[c] = true;
                    }
                    hmask[a * nt + b] = true;
                    if free && timed(k) {
                        hmask[nzeta * nt + a] = true;
                        hmask[a * nt + nzeta] = true;
                    }
                }
            }
        }
        let hess = (0..nzeta)
            .flat_map(|a| (0..=a).map(move |b| (a, b)))
            .filter(|&(a, b)| hmask[a * nt + b])
            .collect();
        let time = if free {
            (0..nzeta).filter(|&b| hmask[nzeta * nt + b]).collect()
        } else {
            Vec::new()
        };
        let masks = [&rmask, &omask].map(|m| Some((&m[..], nt)));
        let goals = (0..nzeta).filter(|&a| gmask[a]).collect();
        PointPattern {
            outputs: ymask,
            ..PointPattern::with_blocks(jmask, goals, hess, time, nzeta, masks)
        }
    }

    /// A probe value for column `col` (local input `a`): inside finite interior bounds, or
    /// around the guess.
    fn probe_value(&self, col: usize, a: usize, rng: &mut Lcg) -> f64 {
        let (nx, nz) = (self.layout.nx, self.layout.nz());
        let b = if a < nx {
            self.phase.states[a].bounds
        } else if a < nz {
            self.phase.controls[a - nx].bounds
        } else {
            self.phase.parameters[a - nz].bounds
        };
        let r = rng.next();
        if b.is_finite() && b.hi > b.lo {
            b.lo + r * (b.hi - b.lo)
        } else {
            let g = self.guess[col];
            g + (2.0 * r - 1.0) * (1.0 + g.abs())
        }
    }
}

/// A point's model outputs `y(ζ)`, for the inputs they read.
struct OutputsFn<'a, D>(&'a D, PointDims);

impl<D: PhaseDynamics> VectorFunction for OutputsFn<'_, D> {
    fn n_in(&self) -> usize {
        self.1.nx + self.1.nu + self.1.np
    }
    fn n_out(&self) -> usize {
        self.0.n_outputs()
    }
    fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
        let (x, up) = z.split_at(self.1.nx);
        let (u, p) = up.split_at(self.1.nu);
        self.0.outputs(x, u, p, out);
    }
}

#[cfg(test)]
mod tests {
    use super::group_inputs;

    #[test]
    fn coupled_inputs_share_a_group_and_every_entry_has_its_pair() {
        use crate::ad::{SMALL, SMALL_WIDTH};
        // Activation i (inputs 0..12) couples with excitation i (inputs 20..32), which
        // fixed-width blocks would straddle; 40 stands alone and 12..20 are unused.
        let mut entries: Vec<(usize, usize)> =
            (0..12).flat_map(|i| [(i, i), (20 + i, i)]).collect();
        entries.push((40, 40));
        let g = group_inputs(41, &entries, 4);
        // Components of at most SMALL inputs all go to compressed groups.
        assert!(g.groups.is_empty() && g.pairs.is_empty(), "{g:?}");
        assert!(g.small.iter().all(|c| c.concat().len() <= SMALL_WIDTH));
        assert!(g.small.iter().flatten().all(|c| c.len() <= SMALL));
        let mut all: Vec<usize> = g.small.concat().concat();
        all.sort_unstable();
        let mut want: Vec<usize> = (0..12).chain(20..32).chain([40]).collect();
        want.sort_unstable();
        assert_eq!(all, want, "each used input in exactly one group");
        for i in 0..12 {
            let together = g
                .small
                .iter()
                .flatten()
                .any(|c| c.contains(&i) && c.contains(&(20 + i)));
            assert!(
                together,
                "activation {i} and its excitation in one component"
            );
        }
        // 25 inputs in pairs and a singleton: two compressed passes instead of 25 / 8.
        assert_eq!(g.small.len(), 2);
        // A component wider than SMALL takes full groups; one wider than a group is split
        // and its cross pairs are kept.
        let chain: Vec<(usize, usize)> = (1..6).map(|i| (i, i - 1)).collect();
        let g = group_inputs(6, &chain, 4);
        assert!(g.small.is_empty());
        assert_eq!(g.groups.len(), 2);
        assert!(g.pairs.contains(&(0, 1)) || g.pairs.contains(&(1, 0)));
    }
}
