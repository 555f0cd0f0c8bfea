//! Values and exact derivatives of the collocation NLP.
//!
//! With `T = t_f − t_0`, quadrature weights `q_j` and defect coefficients `α, β`
//! ([`super::stencil`]):
//!
//! ```text
//! J = Σ_j T q_j Σ_g g(ζ_j) + Σ endpoint goals + φ(x_N, p)
//! defect rows  = Σ α_a x_a + T Σ β_b f(ζ_b)
//! L = σ J + λᵀ g  ⇒  per point  φ_j = Σ_i (μ_ji T) f_i + Σ_k λ_k F_k + σ T q_j Σ g,
//!     μ_ji = Σ_{blocks ∋ j} β λ_i
//! ```
//!
//! `φ_j` is differentiated over `(ζ_j, T)` when a time is free (its weights are affine in
//! `T`, see [`crate::ad::AdWorkspace::weighted_hessian`]) and over `ζ_j` otherwise.
//!
//! The constraint Jacobian takes first-order passes over groups of inputs; the passes of
//! inputs no residual row reads (the excitations, which only the activation dynamics sees)
//! skip the residual ([`crate::ad::AdWorkspace::jacobian_seeded`]), and so do those of the
//! inputs whose residual columns the dynamics gives directly (for muscle-driven dynamics:
//! the accelerations, the actuator controls and rigid-tendon activations;
//! [`crate::ocp::PhaseDynamics::residual_direct_jacobian`]). The goal gradient seeds only
//! the inputs some goal integrand reads ([`super::pattern::PointPattern::goals`]); its
//! passes over the inputs no model output reads (the excitations of an effort goal beside a
//! contact-force tracking goal) take the outputs as constants
//! ([`super::pattern::PointPattern::outputs`]), and it runs over threads like the other
//! point passes.
//!
//! Hessian passes go over the block pairs of the point pattern ([`super::pattern`]). When the
//! dynamics supplies its residual's Hessian
//! ([`crate::ocp::PhaseDynamics::add_residual_hessian`], e.g. the muscle-driven dynamics
//! assembled from skeleton, path and muscle parts), the passes skip the residual, take the
//! model outputs `y` as constants, and cover only the pairs of input groups where the rest
//! of `φ_j` has curvature (groups rather than fixed-width blocks, so that an activation and
//! its excitation share one, and compressed passes for components of at most two inputs:
//! [`super::pattern::group_inputs`], [`crate::ad::HessianGroups`]). With a free time range that
//! rest is affine in `T` and does not otherwise read it: its `(T, ζ)` row, the gradient of
//! `Σ_i b_i f_i` with `b_i` the weights' `T` coefficients (`μ_ji`, `σ q_j`), comes from
//! first-order passes, and its `(T, T)` entry is zero
//! ([`crate::ad::AdWorkspace::weighted_hessian_timed`]). The dynamics then adds
//! `Σ λ_k ∇²F_k` and, for output-tracking goals
//! `φ_y = Σ_k w_k Σ_i c_ki (y_i − r_ki)²`, also `Σ_i (∂φ_y/∂y_i) ∇²y_i` and the Jacobian
//! `J = ∂y/∂ζ`, from which the Gauss–Newton part `Jᵀ (∂²φ_y/∂y²) J` (diagonal middle)
//! follows here. (Tracking goals need a fixed time range, checked in [`crate::ocp`], so the
//! tracking terms never meet the duration.) Output integrals `Σ_k c_k y_k` are linear in `y`:
//! they add to `∂φ_y/∂y` only, and with a free time range (weight `σ T q_j`) their
//! `(T, ζ)` block `σ q_j Σ_k c_k ∂y_k/∂ζ` comes from the same Jacobian. An integral divided
//! by the duration has weight `σ q_j`, free of `T`.

use super::assemble::{columns, time_cols};
use super::collocation::{ThreadWorkspace, Workspace};
use super::point::{Outputs, PointFn, MAX_OUTPUTS};
use super::Collocation;
use crate::ad::{ScalarFunction, VectorFunction};
use crate::nlp::{EvalError, EvalResult};
use crate::ocp::{PhaseDynamics, PhaseTerms};
use crate::scalar::Real;

/// `∂φ_y/∂y` and the diagonal of `∂²φ_y/∂y²` of the output terms at one point, and
/// `∂²φ_y/∂y∂T` (output integrals under a free time range).
struct OutputWeights {
    grad: [f64; MAX_OUTPUTS],
    curv: [f64; MAX_OUTPUTS],
    time: [f64; MAX_OUTPUTS],
}

/// The Mayer term as a one-output function of `(x_N, p)`.
struct MayerFn<'a, U> {
    terms: &'a U,
    nx: usize,
    np: usize,
}

impl<U: PhaseTerms> VectorFunction for MayerFn<'_, U> {
    fn n_in(&self) -> usize {
        self.nx + self.np
    }
    fn n_out(&self) -> usize {
        1
    }
    fn eval<T: Real>(&self, z: &[T], out: &mut [T]) {
        out[0] = self.terms.mayer(&z[..self.nx], &z[self.nx..]);
    }
}

impl<U: PhaseTerms> ScalarFunction for MayerFn<'_, U> {
    fn n_in(&self) -> usize {
        self.nx + self.np
    }
    fn eval<T: Real>(&self, z: &[T]) -> T {
        self.terms.mayer(&z[..self.nx], &z[self.nx..])
    }
}

impl<D: PhaseDynamics, U: PhaseTerms> Collocation<D, U> {
    pub(super) fn point_fn<'a>(&'a self, j: usize, outputs: Outputs) -> PointFn<'a, D, U> {
        PointFn {
            dynamics: &self.dynamics,
            terms: &self.terms,
            phase: &self.phase,
            dims: self.dims,
            refs: &self.refs[j * self.n_ref..(j + 1) * self.n_ref],
            outputs,
            residual: true,
            fixed_outputs: None,
        }
    }

    /// Copy point `j`'s `(x, u, p)` into `zeta`.
    pub(super) fn gather_point(&self, x: &[f64], j: usize, zeta: &mut [f64]) {
        self.gather(x, j, zeta)
    }

    /// Copy point `j`'s `(x, u, p)` into `zeta`.
    fn gather(&self, x: &[f64], j: usize, zeta: &mut [f64]) {
        let l = &self.layout;
        let nz = l.nz();
        zeta[..nz].copy_from_slice(&x[j * nz..(j + 1) * nz]);
        zeta[nz..nz + l.np].copy_from_slice(&x[l.param_offset..l.param_offset + l.np]);
    }

    /// Copy `(x_N, p)` into `zeta`.
    fn mayer_input(&self, x: &[f64], zeta: &mut [f64]) {
        let l = &self.layout;
        let last = l.col(l.n_points - 1, 0);
        zeta[..l.nx].copy_from_slice(&x[last..last + l.nx]);
        zeta[l.nx..l.nx + l.np].copy_from_slice(&x[l.param_offset..l.param_offset + l.np]);
    }

    /// Weighted value of every goal at `x`, in [`crate::ocp::CheckedPhase::goal_names`] order.
    pub fn goal_values(&mut self, x: &[f64]) -> Vec<(String, f64)> {
        let mut ws = std::mem::take(&mut self.ws);
        if self.fill_goals(x, &mut ws).is_err() {
            ws.goals.fill(f64::NAN);
        }
        let names = self.phase.goal_names.iter().cloned();
        let out = names.zip(ws.goals.iter().copied()).collect();
        self.ws = ws;
        out
    }

    pub(super) fn fill_goals(&self, x: &[f64], ws: &mut Workspace) -> EvalResult {
        self.slot_scales(x, &mut ws.scale)?;
        let (t0, tf) = self.times_of(x);
        let (ng, nzeta) = (self.dims.ng, self.layout.nzeta());
        ws.goals.fill(0.0);
        for j in 0..self.layout.n_points {
            self.gather(x, j, &mut ws.zeta);
            self.point_fn(j, Outputs::Goals)
                .eval(&ws.zeta[..nzeta], &mut ws.gv[..ng]);
            let q = self.stencil.points[j].quad;
            for (k, &slot) in self.slots.iter().enumerate() {
                let w = if self.per_duration[k] {
                    q
                } else {
                    (tf - t0) * q
                };
                ws.goals[slot] += w * ws.scale[k] * ws.gv[k];
            }
        }
        for e in &self.phase.endpoint {
            let lin = self.expr(x, &e.linear);
            let sq: f64 = e.squares.iter().map(|s| self.expr(x, s).powi(2)).sum();
            ws.goals[e.goal] += e.weight * (lin + sq);
        }
        if let Some(m) = self.phase.mayer_goal {
            self.mayer_input(x, &mut ws.zeta);
            let f = self.mayer_fn();
            let n = f.nx + f.np;
            ws.goals[m] += ScalarFunction::eval(&f, &ws.zeta[..n]);
        }
        Ok(())
    }

    fn mayer_fn(&self) -> MayerFn<'_, U> {
        MayerFn {
            terms: &self.terms,
            nx: self.layout.nx,
            np: self.layout.np,
        }
    }

    pub(super) fn expr(&self, x: &[f64], e: &crate::ocp::LinearExpr) -> f64 {
        e.terms
            .iter()
            .map(|&(v, c)| c * self.endvar_value(x, v))
            .sum()
    }

    fn endpoint_gradient(&self, x: &[f64], grad: &mut [f64], ws: &mut Workspace) {
        let l = &self.layout;
        for e in &self.phase.endpoint {
            for (c, a) in columns(l, &e.linear) {
                grad[c] += e.weight * a;
            }
            for sq in &e.squares {
                let r = self.expr(x, sq);
                for (c, a) in columns(l, sq) {
                    grad[c] += 2.0 * e.weight * r * a;
                }
            }
        }
        if self.phase.mayer_goal.is_some() {
            self.mayer_input(x, &mut ws.zeta);
            let (nx, n) = (l.nx, l.nx + l.np);
            let (last, po) = (l.col(l.n_points - 1, 0), l.param_offset);
            let mut v = [0.0];
            ws.ad
                .jacobian(&self.mayer_fn(), &ws.zeta[..n], &mut v, &mut ws.gj[..n]);
            for a in 0..n {
                let c = if a < nx { last + a } else { po + a - nx };
                grad[c] += ws.gj[a];
            }
        }
    }

    /// Per-point constraint values and (optionally) Jacobians into the workspace, over
    /// [`super::CollocationSettings::threads`] threads ([`share`]; each point writes only its
    /// own slices).
    pub(super) fn eval_points(
        &self,
        x: &[f64],
        with_jacobian: bool,
        ws: &mut Workspace,
    ) -> EvalResult {
        let (m, nzeta, n) = (self.dims.m_con, self.layout.nzeta(), self.layout.n_points);
        let per = self.workers(ws);
        let nl = self.phase.residual_names.len() * self.lin_cols.len();
        for t in std::iter::once(&mut ws.main).chain(ws.extra.iter_mut()) {
            t.lin.resize(nl, 0.0);
        }
        let mut jv = ws.jv[..n * m * nzeta].chunks_mut((per * m * nzeta).max(1));
        let items = ws.fv[..n * m]
            .chunks_mut((per * m).max(1))
            .enumerate()
            .map(move |(k, f)| (k * per, f, jv.next().filter(|_| with_jacobian)));
        share(
            ws.pool.as_ref(),
            items,
            (&mut ws.main, &mut ws.extra),
            |t, (j0, f, j)| {
                let bufs = (&mut t.ad, &mut t.zeta[..], &mut t.lin[..]);
                self.eval_range(x, j0, f, j, bufs)
            },
        )
    }

    /// Sizes the workers' buffers (one per thread: `ws.main`, then `ws.extra`) and returns
    /// the points per work item of a pass over the points: small items, so that a worker
    /// slowed by something else on the machine leaves its share to the others.
    fn workers(&self, ws: &mut Workspace) -> usize {
        let n = self.layout.n_points;
        let mut threads = self.settings.threads.clamp(1, n.max(1));
        if threads > 1
            && ws
                .pool
                .as_ref()
                .is_none_or(|p| p.current_num_threads() != threads - 1)
        {
            ws.pool = rayon_core::ThreadPoolBuilder::new()
                .num_threads(threads - 1)
                .thread_name(|i| format!("sinew-eval-{i}"))
                .build()
                .ok();
            if ws.pool.is_none() {
                threads = 1;
            }
        }
        ws.extra.resize_with(threads - 1, Default::default);
        let size = (ws.zeta.len(), ws.hess.len(), ws.wa.len());
        for t in std::iter::once(&mut ws.main).chain(ws.extra.iter_mut()) {
            t.fit(size);
        }
        if threads == 1 {
            n.max(1)
        } else {
            n.div_ceil(8 * threads).max(1)
        }
    }

    /// Points `j0 .. j0 + fv.len() / m` into `fv` (and `jv`).
    fn eval_range(
        &self,
        x: &[f64],
        j0: usize,
        fv: &mut [f64],
        jv: Option<&mut [f64]>,
        (ad, zeta, lin): (&mut crate::ad::AdWorkspace, &mut [f64], &mut [f64]),
    ) -> EvalResult {
        let (m, nzeta) = (self.dims.m_con, self.layout.nzeta());
        let mut jv = jv;
        for (k, out) in fv.chunks_mut(m).enumerate() {
            let j = j0 + k;
            self.gather(x, j, zeta);
            let f = self.point_fn(j, Outputs::Constraints);
            match jv.as_deref_mut() {
                Some(jac) => {
                    let jac = &mut jac[k * m * nzeta..(k + 1) * m * nzeta];
                    let light = PointFn {
                        residual: false,
                        ..self.point_fn(j, Outputs::Constraints)
                    };
                    let (groups, nx) = (&self.jac_groups, self.dims.nx);
                    let skip = nx..nx + self.phase.residual_names.len();
                    ad.jacobian_seeded(&f, &light, &zeta[..nzeta], groups, skip, out, jac);
                    // The residual's columns of its linear inputs (light above).
                    if !self.lin_cols.is_empty() {
                        let (x, up) = zeta[..nzeta].split_at(nx);
                        let (u, p) = up.split_at(self.dims.nu);
                        self.dynamics.residual_direct_jacobian(x, u, p, lin);
                        let (nl, nr) = (self.lin_cols.len(), self.phase.residual_names.len());
                        for r in 0..nr {
                            for (k, &c) in self.lin_cols.iter().enumerate() {
                                jac[(nx + r) * nzeta + c] = lin[r * nl + k];
                            }
                        }
                    }
                }
                None => f.eval(&zeta[..nzeta], out),
            }
            if let Some(i) = out.iter().position(|v| !v.is_finite()) {
                return Err(EvalError::new(format!(
                    "non-finite dynamics output {i} at {}",
                    self.stencil.points[j].label
                )));
            }
        }
        Ok(())
    }

    /// Derivatives of point `j`'s output terms in the outputs `y`: tracking
    /// `Σ_k w_k Σ_i c_ki (y_i − r_ki)²` (constant weights: the time is fixed) and integrals
    /// `Σ_k (wa_k + wb_k T) Σ_i c_ki y_i`, at the goal slots' weights `(wa, wb)`.
    fn output_weights(
        &self,
        j: usize,
        y: &[f64],
        (wa, wb): (&[f64], &[f64]),
        dur: f64,
    ) -> OutputWeights {
        let refs = &self.refs[j * self.n_ref..(j + 1) * self.n_ref];
        let mut o = OutputWeights {
            grad: [0.0; MAX_OUTPUTS],
            curv: [0.0; MAX_OUTPUTS],
            time: [0.0; MAX_OUTPUTS],
        };
        let slot0 = self.dims.m_con + self.phase.effort.len();
        let mut r = 0;
        for (k, g) in self.phase.tracking.iter().enumerate() {
            let w = wa[slot0 + k];
            for &(i, _, c) in &g.states {
                if g.outputs {
                    o.grad[i] += w * 2.0 * c * (y[i] - refs[r]);
                    o.curv[i] += w * 2.0 * c;
                }
                r += 1;
            }
        }
        let slot0 = slot0 + self.phase.tracking.len();
        for (k, g) in self.phase.integrals.iter().enumerate() {
            let (a, b) = (wa[slot0 + k], wb[slot0 + k]);
            for &(i, c) in &g.outputs {
                o.grad[i] += (a + b * dur) * c;
                o.time[i] += b * c;
            }
        }
        o
    }

    /// Whether [`Self::point_hessian`] computes the model outputs and their Jacobian.
    fn outputs_from_structured_hessian(&self) -> bool {
        self.settings.structured_hessian
            && self.dynamics.has_residual_hessian()
            && self.phase.uses_outputs()
    }

    /// Lagrangian Hessian of point `j` into `t.hess`; returns the Hessian's leading size.
    /// `mu` are the per-point dynamics weights, `scale` the goal-slot scales.
    fn point_hessian(
        &self,
        x: &[f64],
        j: usize,
        sl: (f64, &[f64]),
        dur: f64,
        (mu, scale): (&[f64], &[f64]),
        t: &mut ThreadWorkspace,
    ) -> usize {
        let (sigma, lambda) = sl;
        let (l, d) = (&self.layout, self.dims);
        let free = l.t0.is_some() || l.tf.is_some();
        let nzeta = l.nzeta();
        let (q, nr_np) = (self.stencil.points[j].quad, d.m_con - d.nx);
        let row0 = l.point_row(j);
        for i in 0..d.nx {
            let mu = mu[j * d.nx + i];
            (t.wa[i], t.wb[i]) = if free { (0.0, mu) } else { (dur * mu, 0.0) };
        }
        for k in 0..nr_np {
            (t.wa[d.nx + k], t.wb[d.nx + k]) = (lambda[row0 + k], 0.0);
        }
        let (ga, gb) = if free {
            (0.0, sigma * q)
        } else {
            (sigma * dur * q, 0.0)
        };
        for (k, &sc) in scale[..d.ng].iter().enumerate() {
            (t.wa[d.m_con + k], t.wb[d.m_con + k]) = if self.per_duration[k] {
                (sigma * q * sc, 0.0)
            } else {
                (ga * sc, gb * sc)
            };
        }
        self.gather(x, j, &mut t.zeta);
        t.zeta[nzeta] = dur;
        let f = self.point_fn(j, Outputs::All);
        let m = d.m_con + d.ng;
        let n = nzeta + usize::from(free);
        let (z, wa, wb) = (&t.zeta[..n], &t.wa[..m], &t.wb[..m]);
        let h = &mut t.hess[..n * n];
        if self.settings.structured_hessian && self.dynamics.has_residual_hessian() {
            h.iter_mut().for_each(|v| *v = 0.0);
            let (x, up) = z[..nzeta].split_at(d.nx);
            let (u, p) = up.split_at(d.nu);
            // The passes take the model outputs as constants; their curvature comes from the
            // dynamics below.
            let ny = self.dynamics.n_outputs();
            let tracks_outputs = self.phase.uses_outputs();
            if tracks_outputs {
                self.dynamics.outputs(x, u, p, &mut t.y[..ny]);
            }
            let rest = PointFn {
                residual: false,
                fixed_outputs: tracks_outputs.then_some(&t.y[..ny]),
                ..f
            };
            let groups = &self.pattern.rest;
            if free {
                let time = &self.pattern.rest_time;
                t.ad.weighted_hessian_timed(&rest, z, (wa, wb), groups, time, h);
            } else {
                t.ad.weighted_hessian_groups(&rest, z, wa, groups, (&mut *h, n));
            }
            let ot = tracks_outputs.then(|| self.output_weights(j, &t.y[..ny], (wa, wb), dur));
            let c = ot.as_ref().map_or(&[][..], |o| &o.grad[..ny]);
            if t.yjac.len() < ny * n {
                t.yjac.resize(ny * n, 0.0);
            }
            let nr = self.phase.residual_names.len();
            let out = crate::ocp::HessianOut {
                h: &mut *h,
                ld: n,
                output_jacobian: &mut t.yjac[..ny * n],
            };
            self.dynamics
                .add_residual_hessian(x, u, p, &wa[d.nx..d.nx + nr], c, out);
            if let Some(o) = ot {
                let jy = &t.yjac[..ny * n];
                // (T, ζ) block of the output integrals under a free time range.
                for i in (0..ny).filter(|&i| free && o.time[i] != 0.0) {
                    for a in 0..nzeta {
                        let v = o.time[i] * jy[i * n + a];
                        h[nzeta * n + a] += v;
                        h[a * n + nzeta] += v;
                    }
                }
                // Gauss–Newton part Jᵀ (∇²_y φ) J (∇²_y φ is diagonal).
                for i in (0..ny).filter(|&i| o.curv[i] != 0.0) {
                    let row = &jy[i * n..(i + 1) * n];
                    for a in (0..nzeta).filter(|&a| row[a] != 0.0) {
                        let ca = o.curv[i] * row[a];
                        for b in (0..nzeta).filter(|&b| row[b] != 0.0) {
                            h[a * n + b] += ca * row[b];
                        }
                    }
                }
            }
            return n;
        }
        let full = Some(&self.pattern.blocks[..]);
        t.ad.weighted_hessian_blocks(&f, z, (wa, wb), free, full, h);
        if !self.pattern.light.is_empty() {
            let light = PointFn {
                residual: false,
                ..f
            };
            let blocks = Some(&self.pattern.light[..]);
            t.ad.weighted_hessian_blocks(&light, z, (wa, wb), free, blocks, h);
        }
        n
    }

    /// Hessian entries of points `j0 ..` into `v` (`hess_per_point` entries each) and, when
    /// `div` is not empty, their divided output integrands into it.
    fn hessian_range(
        &self,
        x: &[f64],
        j0: usize,
        sl: (f64, &[f64]),
        ms: (&[f64], &[f64]),
        (v, div): (&mut [f64], &mut [f64]),
        t: &mut ThreadWorkspace,
    ) {
        let (t0, tf) = self.times_of(x);
        let nzeta = self.layout.nzeta();
        let per = self.hess_per_point.max(1);
        let stride = self.divided_output_stride();
        for (k, vp) in v.chunks_mut(per).enumerate() {
            let n = self.point_hessian(x, j0 + k, sl, tf - t0, ms, t);
            if !div.is_empty() {
                self.store_divided_outputs(t, &mut div[k * stride..(k + 1) * stride], n);
            }
            let mut e = 0;
            for &(a, b) in &self.pattern.hess {
                vp[e] = t.hess[a * n + b];
                e += 1;
            }
            for (_, sign) in time_cols(&self.layout) {
                for &b in &self.pattern.time {
                    vp[e] = sign * t.hess[nzeta * n + b];
                    e += 1;
                }
            }
        }
    }

    /// Every point's Hessian block into `v[..n_points · hess_per_point]`, over threads.
    fn point_hessians(&self, x: &[f64], sl: (f64, &[f64]), v: &mut [f64], ws: &mut Workspace) {
        let n = self.layout.n_points;
        let per = self.workers(ws);
        let per_pt = self.hess_per_point;
        let stride = self.divided_output_stride();
        ws.div_stored = per_pt > 0 && stride > 0 && self.outputs_from_structured_hessian();
        let sd = if ws.div_stored { stride } else { 0 };
        ws.div.resize(n * sd, 0.0);
        if per_pt == 0 {
            return;
        }
        let mut div = ws.div.chunks_mut((per * sd).max(1));
        let items = v[..n * per_pt]
            .chunks_mut(per * per_pt)
            .enumerate()
            .map(move |(k, c)| (k * per, c, div.next().unwrap_or_default()));
        let ms = (&ws.mu[..], &ws.scale[..]);
        let none = share(
            ws.pool.as_ref(),
            items,
            (&mut ws.main, &mut ws.extra),
            |t, (j0, c, d)| {
                self.hessian_range(x, j0, sl, ms, (c, d), t);
                Ok::<(), std::convert::Infallible>(())
            },
        );
        none.unwrap_or_else(|e| match e {});
    }

    pub(super) fn gradient_ws(
        &self,
        x: &[f64],
        grad: &mut [f64],
        ws: &mut Workspace,
    ) -> EvalResult {
        self.slot_scales(x, &mut ws.scale)?;
        grad.fill(0.0);
        let (n, nzeta) = (self.layout.n_points, self.layout.nzeta());
        let stride = nzeta + 1;
        ws.gpt.resize(n * stride, 0.0);
        let per = self.workers(ws);
        let scale = &ws.scale[..];
        let items = ws.gpt.chunks_mut(per * stride).enumerate();
        let none = share(
            ws.pool.as_ref(),
            items,
            (&mut ws.main, &mut ws.extra),
            |t, (k, c)| {
                self.goal_gradients(x, k * per, scale, c, t);
                Ok::<(), std::convert::Infallible>(())
            },
        );
        none.unwrap_or_else(|e| match e {});
        let mut dt = 0.0;
        for (j, g) in ws.gpt.chunks(stride).enumerate() {
            for (a, &v) in g[..nzeta].iter().enumerate() {
                grad[self.layout.col(j, a)] += v;
            }
            dt += g[nzeta];
        }
        for (c, sign) in time_cols(&self.layout) {
            grad[c] += sign * dt;
        }
        self.endpoint_gradient(x, grad, ws);
        self.ratio_gradient(x, grad, ws);
        Ok(())
    }

    /// Points `j0 ..` of [`Self::gradient_ws`]: per point, the weighted integrands' gradient
    /// over `ζ` and (last) their quadrature-weighted sum, which the duration multiplies.
    fn goal_gradients(
        &self,
        x: &[f64],
        j0: usize,
        scale: &[f64],
        out: &mut [f64],
        t: &mut ThreadWorkspace,
    ) {
        let (t0, tf) = self.times_of(x);
        let (ng, nzeta) = (self.dims.ng, self.layout.nzeta());
        t.gv.resize(ng.max(1), 0.0);
        t.gj.resize(ng * nzeta, 0.0);
        for (k, o) in out.chunks_mut(nzeta + 1).enumerate() {
            let j = j0 + k;
            self.gather(x, j, &mut t.zeta);
            let f = self.point_fn(j, Outputs::Goals);
            let z = &t.zeta[..nzeta];
            // Passes over inputs no output reads take the outputs as constants.
            let ny = self.dynamics.n_outputs();
            if self.phase.uses_outputs() {
                let (x, up) = z.split_at(self.dims.nx);
                let (u, p) = up.split_at(self.dims.nu);
                self.dynamics.outputs(x, u, p, &mut t.y[..ny]);
            }
            let light = PointFn {
                fixed_outputs: Some(&t.y[..ny]),
                ..self.point_fn(j, Outputs::Goals)
            };
            let (gv, gj) = (&mut t.gv[..ng], &mut t.gj[..ng * nzeta]);
            t.ad.jacobian_seeded(&f, &light, z, &self.goal_groups, 0..0, gv, gj);
            let q = self.stencil.points[j].quad;
            let w = |k: usize| {
                if self.per_duration[k] {
                    q
                } else {
                    (tf - t0) * q
                }
            };
            for (a, v) in o[..nzeta].iter_mut().enumerate() {
                *v = (0..ng).map(|k| w(k) * scale[k] * t.gj[k * nzeta + a]).sum();
            }
            o[nzeta] = q
                * (0..ng)
                    .filter(|&k| !self.per_duration[k])
                    .map(|k| scale[k] * t.gv[k])
                    .sum::<f64>();
        }
    }

    pub(super) fn hessian_ws(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        v: &mut [f64],
        ws: &mut Workspace,
    ) -> EvalResult {
        self.slot_scales(x, &mut ws.scale)?;
        let nx = self.layout.nx;
        ws.mu.fill(0.0);
        for (bi, b) in self.stencil.blocks.iter().enumerate() {
            for &(j, beta) in &b.f {
                for i in 0..nx {
                    ws.mu[j * nx + i] += beta * lambda[bi * nx + i];
                }
            }
        }
        self.point_hessians(x, (sigma, lambda), v, ws);
        let mut e = self.hess_per_point * self.layout.n_points;
        debug_assert_eq!(e, self.hess_per_point * self.layout.n_points);
        if self.phase.mayer_goal.is_some() {
            self.mayer_input(x, &mut ws.zeta);
            let n = nx + self.layout.np;
            let h = &mut ws.hess[..n * n];
            ws.ad
                .weighted_hessian(&self.mayer_fn(), &ws.zeta[..n], &[sigma], &[0.0], false, h);
            for a in 0..n {
                for b in 0..=a {
                    v[e] = ws.hess[a * n + b];
                    e += 1;
                }
            }
        }
        for &c in &self.hess_squares {
            v[e] = sigma * c;
            e += 1;
        }
        self.ratio_hessian(x, sigma, v, &mut e, ws);
        debug_assert_eq!(e, v.len());
        Ok(())
    }
}

/// Runs `work` on every item, each taken by whichever worker is free: the first worker on the
/// calling thread, the others on `pool`'s threads. Dynamic sharing keeps the cores busy when one
/// of them is slowed (another process, a virtual machine's neighbour) or when the items
/// differ in cost. Returns the error of the earliest failed item. With one worker it runs in
/// place and allocates nothing.
fn share<I: Send, W: Send, E: Send>(
    pool: Option<&rayon_core::ThreadPool>,
    items: impl Iterator<Item = I> + Send,
    (first, rest): (&mut W, &mut [W]),
    work: impl Fn(&mut W, I) -> Result<(), E> + Sync,
) -> Result<(), E> {
    use std::sync::{Mutex, PoisonError};
    let Some(pool) = pool.filter(|_| !rest.is_empty()) else {
        let mut r = Ok(());
        for item in items {
            r = r.and(work(first, item));
        }
        return r;
    };
    let queue = Mutex::new(items.enumerate());
    let failed: Mutex<Option<(usize, E)>> = Mutex::new(None);
    let run = |w: &mut W| loop {
        let next = queue.lock().unwrap_or_else(PoisonError::into_inner).next();
        let Some((k, item)) = next else { break };
        if let Err(e) = work(w, item) {
            let mut f = failed.lock().unwrap_or_else(PoisonError::into_inner);
            if f.as_ref().is_none_or(|(j, _)| k < *j) {
                *f = Some((k, e));
            }
        }
    };
    pool.in_place_scope(|sc| {
        for w in rest.iter_mut() {
            let run = &run;
            sc.spawn(move |_| run(w));
        }
        run(first);
    });
    match failed.into_inner().unwrap_or_else(PoisonError::into_inner) {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}
