//! The collocation NLP of a single-phase problem: construction, bounds, guesses and output.
//! Evaluation and derivatives live in `nlp_impl.rs`, the sparsity in `assemble.rs`.

use super::assemble::{self, JacSrc};
use super::layout::Layout;
use super::mesh::Mesh;
use super::pattern::{PointPattern, SparsityDetection};
use super::point::PointDims;
use super::stencil::Stencil;
use super::{hermite_simpson, trapezoidal, TranscriptionError};
use crate::ad::{AdWorkspace, SeedGroup};
use crate::nlp::Sparsity;
use crate::ocp::{Bounds, CheckedPhase, EndVar, Ocp, PhaseDynamics, PhaseTerms, Variable};
use crate::trajectory::solution::worst_rows;
use crate::trajectory::{GoalValue, OcpSolution, Trajectory};

/// A collocation scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// [`trapezoidal`].
    Trapezoidal,
    /// [`hermite_simpson`] (separated form).
    #[default]
    HermiteSimpson,
}

/// The controls at Hermite–Simpson midpoints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MidpointControls {
    /// Free variables, like the states there.
    #[default]
    Free,
    /// `u_{k+½} = (u_k + u_{k+1})/2` for every control that is not a state derivative
    /// ([`crate::ocp::PhaseDynamics::control_is_derivative`]): linear rows after the boundary
    /// rows. This is Moco's default. It removes the node/midpoint zig-zag that free midpoint
    /// controls allow.
    Interpolated,
}

/// The mesh of a transcription.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSpec {
    /// `N` equal intervals.
    Uniform(usize),
    /// Increasing mesh points (times or fractions, rescaled onto the phase).
    Points(Vec<f64>),
}

/// Settings of a collocation transcription.
#[derive(Clone, Debug, PartialEq)]
pub struct CollocationSettings {
    /// Scheme.
    pub scheme: Scheme,
    /// Mesh.
    pub mesh: MeshSpec,
    /// Offer Ipopt variable scaling factors `1/(hi − lo)` for variables with finite bounds
    /// (active with `nlp_scaling = user-scaling`).
    pub scale_variables: bool,
    /// How the nonzeros inside each point block are found.
    pub sparsity: SparsityDetection,
    /// Threads evaluating the point constraints and Jacobians (1 = the calling thread only).
    pub threads: usize,
    /// Take the residual's Hessian from the dynamics when it offers one
    /// ([`crate::ocp::PhaseDynamics::has_residual_hessian`]); `false` differentiates the whole
    /// point function by hyper-dual passes (a reference for tests and benchmarks).
    pub structured_hessian: bool,
    /// Hermite–Simpson midpoint controls (ignored by the trapezoidal scheme).
    pub midpoint_controls: MidpointControls,
}

/// Threads used by default: the machine's available parallelism (at most 8).
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

impl Default for CollocationSettings {
    fn default() -> Self {
        Self {
            scheme: Scheme::HermiteSimpson,
            mesh: MeshSpec::Uniform(50),
            scale_variables: false,
            sparsity: SparsityDetection::Probed,
            threads: default_threads(),
            structured_hessian: true,
            midpoint_controls: MidpointControls::Free,
        }
    }
}

impl CollocationSettings {
    /// `scheme` on `intervals` equal intervals.
    pub fn new(scheme: Scheme, intervals: usize) -> Self {
        Self {
            scheme,
            mesh: MeshSpec::Uniform(intervals),
            ..Self::default()
        }
    }
}

/// Reusable evaluation buffers (sized once).
#[derive(Default)]
pub(super) struct Workspace {
    pub ad: AdWorkspace,
    pub zeta: Vec<f64>,
    pub fv: Vec<f64>,
    pub jv: Vec<f64>,
    pub gv: Vec<f64>,
    pub gj: Vec<f64>,
    /// Per point: the integrands' weighted gradient and duration term (gradient pass).
    pub gpt: Vec<f64>,
    pub hess: Vec<f64>,
    pub wa: Vec<f64>,
    pub wb: Vec<f64>,
    pub mu: Vec<f64>,
    pub goals: Vec<f64>,
    pub scale: Vec<f64>,
    /// Hessian buffers of the calling thread.
    pub main: ThreadWorkspace,
    /// Buffers of the extra evaluation threads.
    pub extra: Vec<ThreadWorkspace>,
    /// The extra evaluation threads, kept between calls so that their per-thread model
    /// workspaces ([`crate::dynamics`]' scratch) are built once; `None` with one thread, or
    /// when the threads could not be started (then the calling thread does all the work).
    pub pool: Option<rayon_core::ThreadPool>,
    /// Per point and per output integral divided by a displacement: the integrand `g` and its
    /// gradient over `ζ` (from `y` and `yjac`), as the last Hessian's point pass stored them.
    pub div: Vec<f64>,
    /// Whether [`Self::div`] holds the last Hessian's values.
    pub div_stored: bool,
}

/// Buffers of one evaluation thread.
pub(super) struct ThreadWorkspace {
    pub ad: AdWorkspace,
    pub zeta: Vec<f64>,
    /// The residual's Jacobian in its linear controls.
    pub lin: Vec<f64>,
    pub hess: Vec<f64>,
    pub wa: Vec<f64>,
    pub wb: Vec<f64>,
    /// Model outputs at the current point.
    pub y: [f64; super::point::MAX_OUTPUTS],
    /// Their Jacobian over the point's inputs (row-major).
    pub yjac: Vec<f64>,
    /// Integrand values and their Jacobian over `ζ` (gradient pass).
    pub gv: Vec<f64>,
    pub gj: Vec<f64>,
}

impl Default for ThreadWorkspace {
    fn default() -> Self {
        Self {
            ad: AdWorkspace::default(),
            zeta: Vec::new(),
            lin: Vec::new(),
            hess: Vec::new(),
            wa: Vec::new(),
            wb: Vec::new(),
            y: [0.0; super::point::MAX_OUTPUTS],
            yjac: Vec::new(),
            gv: Vec::new(),
            gj: Vec::new(),
        }
    }
}

impl ThreadWorkspace {
    /// Grow the buffers to `(zeta, hess, weights)` lengths (no-op once sized).
    pub fn fit(&mut self, (nz, nh, nw): (usize, usize, usize)) {
        self.zeta.resize(nz.max(self.zeta.len()), 0.0);
        self.hess.resize(nh.max(self.hess.len()), 0.0);
        self.wa.resize(nw.max(self.wa.len()), 0.0);
        self.wb.resize(nw.max(self.wb.len()), 0.0);
    }
}

/// Direct collocation of a single-phase [`Ocp`]: an [`crate::nlp::Nlp`].
pub struct Collocation<D, U> {
    pub(super) dynamics: D,
    pub(super) terms: U,
    pub(super) phase: CheckedPhase,
    pub(super) stencil: Stencil,
    pub(super) layout: Layout,
    pub(super) dims: PointDims,
    pub(super) settings: CollocationSettings,
    /// Tracking reference values, `n_ref` per point.
    pub(super) refs: Vec<f64>,
    pub(super) n_ref: usize,
    pub(super) guess: Vec<f64>,
    pub(super) jac: Sparsity,
    pub(super) jac_src: Vec<JacSrc>,
    pub(super) hess: Sparsity,
    pub(super) hess_per_point: usize,
    pub(super) hess_squares: Vec<f64>,
    pub(super) ws: Workspace,
    /// Nonzeros inside each point block.
    pub(super) pattern: PointPattern,
    /// First-order passes of a point's constraint Jacobian
    /// ([`PointPattern::jacobian_groups`]).
    pub(super) jac_groups: Vec<SeedGroup>,
    /// First-order passes of a point's goal integrands (the objective gradient): the inputs
    /// they read ([`PointPattern::goals`]).
    pub(super) goal_groups: Vec<SeedGroup>,
    /// Local columns whose residual entries the dynamics gives directly
    /// ([`crate::ocp::PhaseDynamics::residual_direct_inputs`]).
    pub(super) lin_cols: Vec<usize>,
    /// Goal index of each integrand output (effort, tracking, output integrals, user).
    pub(super) slots: Vec<usize>,
    /// Per slot: the goal is divided by the duration, so its quadrature weights are `q_j`
    /// rather than `T q_j` (and it does not depend on `T` directly).
    pub(super) per_duration: Vec<bool>,
}

impl<D: PhaseDynamics, U: PhaseTerms> Collocation<D, U> {
    /// Check `ocp` and transcribe it.
    pub fn new(ocp: Ocp<D, U>, settings: CollocationSettings) -> Result<Self, TranscriptionError> {
        let checked = ocp.check()?;
        if checked.len() != 1 {
            return Err(TranscriptionError::MultiPhase(checked.len()));
        }
        let phase = checked.into_iter().next().expect("one phase");
        let p = ocp.phases.into_iter().next().expect("one phase");
        let mesh = match &settings.mesh {
            MeshSpec::Uniform(n) => Mesh::uniform(*n)?,
            MeshSpec::Points(pts) => Mesh::from_points(pts)?,
        };
        let stencil = match settings.scheme {
            Scheme::Trapezoidal => trapezoidal::stencil(&mesh),
            Scheme::HermiteSimpson => hermite_simpson::stencil(&mesh),
        };
        let interpolated: Vec<usize> = match settings.midpoint_controls {
            MidpointControls::Free => Vec::new(),
            MidpointControls::Interpolated => (0..phase.controls.len())
                .filter(|&i| !p.dynamics.control_is_derivative(i))
                .collect(),
        };
        let layout = Layout::new(&phase, &stencil, &interpolated);
        let dims = PointDims::new(&phase, p.terms.n_integrands());
        let mut me = Self {
            dynamics: p.dynamics,
            terms: p.terms,
            phase,
            stencil,
            layout,
            dims,
            settings,
            refs: Vec::new(),
            n_ref: 0,
            guess: Vec::new(),
            jac: Sparsity::new(),
            jac_src: Vec::new(),
            hess: Sparsity::new(),
            hess_per_point: 0,
            hess_squares: Vec::new(),
            pattern: PointPattern::dense(0, 0, false),
            jac_groups: Vec::new(),
            goal_groups: Vec::new(),
            lin_cols: Vec::new(),
            ws: Workspace::default(),
            slots: Vec::new(),
            per_duration: Vec::new(),
        };
        let ph = &me.phase;
        let e = ph.effort.iter().map(|t| t.goal);
        let t = ph.tracking.iter().map(|t| t.goal);
        let o = ph.integrals.iter().map(|t| t.goal);
        me.slots = e
            .chain(t)
            .chain(o)
            .chain(ph.user_integrand_goals.iter().copied())
            .collect();
        let n_before = ph.effort.len() + ph.tracking.len();
        me.per_duration = vec![false; me.slots.len()];
        for (k, t) in ph.integrals.iter().enumerate() {
            me.per_duration[n_before + k] = t.per_duration;
        }
        me.sample_references();
        me.guess = me.bounds_guess();
        me.size_workspace();
        me.pattern = me.point_pattern(me.settings.sparsity);
        let nr = me.phase.residual_names.len();
        let nx = me.dims.nx;
        me.lin_cols = me.dynamics.residual_direct_inputs().to_vec();
        me.jac_groups = me
            .pattern
            .jacobian_groups(nx, nr, me.layout.nzeta(), &me.lin_cols);
        let (read, light): (Vec<usize>, Vec<usize>) = me
            .pattern
            .goals
            .iter()
            .partition(|&&a| me.pattern.outputs[a]);
        me.goal_groups = [SeedGroup::pack(&read, false), SeedGroup::pack(&light, true)].concat();
        (me.jac, me.jac_src) = assemble::jacobian(&me.layout, &me.stencil, &me.phase, &me.pattern);
        let mayer = me.terms.has_mayer();
        (me.hess, me.hess_per_point, me.hess_squares) =
            assemble::hessian(&me.layout, &me.phase, mayer, &me.pattern);
        Ok(me)
    }

    fn size_workspace(&mut self) {
        let (l, d) = (&self.layout, self.dims);
        let (nzeta, np) = (l.nzeta(), l.n_points);
        let nt = nzeta + 1;
        let m_all = d.m_con + d.ng;
        let w = &mut self.ws;
        w.zeta = vec![0.0; nt];
        w.fv = vec![0.0; np * d.m_con];
        w.jv = vec![0.0; np * d.m_con * nzeta];
        w.gv = vec![0.0; d.ng.max(1)];
        w.gj = vec![0.0; d.ng * nzeta];
        w.hess = vec![0.0; nt.max(d.nx + d.np) * nt.max(d.nx + d.np)];
        w.wa = vec![0.0; m_all.max(1)];
        w.wb = vec![0.0; m_all.max(1)];
        w.mu = vec![0.0; np * d.nx];
        w.goals = vec![0.0; self.phase.goal_names.len()];
        w.scale = vec![1.0; d.ng];
    }

    /// Reference values of every tracking goal at every point (fixed times).
    fn sample_references(&mut self) {
        let times = self.point_times(self.phase.initial_time.lo, self.phase.final_time.lo);
        self.n_ref = self.phase.tracking.iter().map(|t| t.states.len()).sum();
        self.refs = Vec::with_capacity(times.len() * self.n_ref);
        for &t in &times {
            for tr in &self.phase.tracking {
                let mut row = vec![0.0; tr.reference.labels.len()];
                tr.reference.interpolate(t, &mut row);
                self.refs
                    .extend(tr.states.iter().map(|&(_, col, _)| row[col]));
            }
        }
    }

    /// The nonzero pattern of one point's blocks.
    pub fn point_pattern_info(&self) -> &super::pattern::PointPattern {
        &self.pattern
    }
    /// The checked phase.
    pub fn phase(&self) -> &CheckedPhase {
        &self.phase
    }
    /// The layout (names and index maps).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// The stencil (points and defect blocks).
    pub fn stencil(&self) -> &Stencil {
        &self.stencil
    }
    /// The dynamics.
    pub fn dynamics(&self) -> &D {
        &self.dynamics
    }

    /// Value of an endpoint variable in `x` (fixed times from their bounds).
    pub fn endvar_value(&self, x: &[f64], v: EndVar) -> f64 {
        match (self.layout.endvar(v), v) {
            (Some(c), _) => x[c],
            (None, EndVar::T0) => self.phase.initial_time.lo,
            (None, _) => self.phase.final_time.lo,
        }
    }
    /// `(t_0, t_f)` in `x`.
    pub fn times_of(&self, x: &[f64]) -> (f64, f64) {
        (
            self.endvar_value(x, EndVar::T0),
            self.endvar_value(x, EndVar::Tf),
        )
    }
    /// Times of the points for a phase on `[t0, tf]`.
    pub fn point_times(&self, t0: f64, tf: f64) -> Vec<f64> {
        let pts = &self.stencil.points;
        pts.iter().map(|p| t0 + p.tau * (tf - t0)).collect()
    }

    /// Bounds of column `i`.
    pub fn variable_bound(&self, i: usize) -> Bounds {
        let l = &self.layout;
        if i < l.param_offset {
            let (j, a) = (i / l.nz(), i % l.nz());
            let v: &Variable = if a < l.nx {
                &self.phase.states[a]
            } else {
                &self.phase.controls[a - l.nx]
            };
            if j == 0 {
                v.initial_bounds()
            } else if j + 1 == l.n_points {
                v.final_bounds()
            } else {
                v.bounds
            }
        } else if i < l.param_offset + l.np {
            self.phase.parameters[i - l.param_offset].bounds
        } else if Some(i) == l.t0 {
            self.phase.initial_time
        } else {
            self.phase.final_time
        }
    }

    fn bounds_guess(&self) -> Vec<f64> {
        let l = &self.layout;
        (0..l.n_vars)
            .map(|i| {
                let b = self.variable_bound(i);
                let v = if i < l.param_offset {
                    let a = i % l.nz();
                    if a < l.nx {
                        self.phase.states[a].guess()
                    } else {
                        self.phase.controls[a - l.nx].guess()
                    }
                } else {
                    b.guess()
                };
                b.clamp(v)
            })
            .collect()
    }

    /// Start from `traj` (any time grid; columns matched by state/control name, OpenSim path
    /// or short coordinate name), interpolated at the point times and clamped into the
    /// bounds. Free phase times start at the table's first/last time (clamped). Variables
    /// without a column keep their bounds guess.
    pub fn set_guess_trajectory(&mut self, traj: &Trajectory) -> Result<(), TranscriptionError> {
        if traj.time.is_empty() {
            return Err(TranscriptionError::Guess(
                "the guess table has no rows".into(),
            ));
        }
        let l = &self.layout;
        let names: Vec<&str> = (0..l.nx)
            .map(|i| l.state_name(i))
            .chain((0..l.nu).map(|i| l.control_name(i)))
            .collect();
        // A derivative control (`…/accel`) missing from the table, as in solutions of explicit
        // dynamics, is the time derivative of its `…/speed` column when that one is there.
        let mut derived = None;
        let missing: Vec<(&str, usize)> = (0..l.nu)
            .filter(|&i| self.dynamics.control_is_derivative(i))
            .filter_map(|i| {
                let n = l.control_name(i);
                let speed = format!("{}/speed", n.strip_suffix("/accel")?);
                traj.column_index(n)
                    .is_none()
                    .then(|| traj.column_index(&speed))
                    .flatten()
                    .map(|c| (n, c))
            })
            .collect();
        if !missing.is_empty() && traj.time.len() >= 3 {
            let mut t = traj.clone();
            for (n, c) in &missing {
                let col: Vec<f64> = traj.values.iter().map(|r| r[*c]).collect();
                let d = crate::trajectory::derivative(&traj.time, &col);
                t.labels.push((*n).to_string());
                for (row, v) in t.values.iter_mut().zip(d) {
                    row.push(v);
                }
            }
            derived = Some(t);
        }
        let traj = derived.as_ref().unwrap_or(traj);
        let cols: Vec<Option<usize>> = names.iter().map(|n| traj.column_index(n)).collect();
        if cols.iter().all(Option::is_none) {
            return Err(TranscriptionError::Guess(
                "no state or control has a column in the guess table".into(),
            ));
        }
        // Free phase times start from the table's own time range.
        let (first, last) = (traj.time[0], traj.time[traj.time.len() - 1]);
        if let Some(i) = self.layout.t0 {
            self.guess[i] = self.phase.initial_time.clamp(first);
        }
        if let Some(i) = self.layout.tf {
            self.guess[i] = self.phase.final_time.clamp(last);
        }
        let (t0, tf) = self.times_of(&self.guess);
        let mut row = vec![0.0; traj.labels.len()];
        for (j, t) in self.point_times(t0, tf).into_iter().enumerate() {
            traj.interpolate(t, &mut row);
            for (a, c) in cols.iter().enumerate() {
                if let Some(c) = c {
                    let i = self.layout.col(j, a);
                    self.guess[i] = self.variable_bound(i).clamp(row[*c]);
                }
            }
        }
        for (k, p) in self.phase.parameters.iter().enumerate() {
            if let Some(c) = traj.column_index(&p.name) {
                let i = self.layout.param_offset + k;
                self.guess[i] = p.bounds.clamp(traj.values[0][c]);
            }
        }
        Ok(())
    }

    /// Start from the NLP vector `x` (e.g. a previous solution on the same mesh).
    pub fn set_guess_vector(&mut self, x: &[f64]) -> Result<(), TranscriptionError> {
        if x.len() != self.layout.n_vars {
            return Err(TranscriptionError::Guess(format!(
                "vector has {} values, the NLP has {} variables",
                x.len(),
                self.layout.n_vars
            )));
        }
        self.guess.copy_from_slice(x);
        Ok(())
    }

    /// The solution `x` as a table: one row per point (time order), columns states,
    /// controls, then parameters (constant). Labels are the variable names, so states named
    /// by OpenSim paths give an OpenSim-style table.
    pub fn trajectory(&self, x: &[f64]) -> Trajectory {
        let l = &self.layout;
        let (t0, tf) = self.times_of(x);
        let labels = (0..l.nx)
            .map(|i| l.state_name(i).to_string())
            .chain((0..l.nu).map(|i| l.control_name(i).to_string()))
            .chain((0..l.np).map(|i| l.parameter_name(i).to_string()))
            .collect();
        let params = &x[l.param_offset..l.param_offset + l.np];
        let values = (0..l.n_points)
            .map(|j| {
                let z = &x[j * l.nz()..(j + 1) * l.nz()];
                z.iter().chain(params).copied().collect()
            })
            .collect();
        Trajectory {
            name: self.phase.name.clone(),
            in_degrees: false,
            time: self.point_times(t0, tf),
            labels,
            values,
        }
    }
}

impl<D: PhaseDynamics, U: PhaseTerms> Collocation<D, U> {
    /// Package an NLP solution: the phase table, each goal's value at `sol.x` and the
    /// `worst` most-violated rows by name.
    pub fn solution(&mut self, sol: crate::nlp::NlpSolution, worst: usize) -> OcpSolution {
        let goals = self
            .goal_values(&sol.x)
            .into_iter()
            .map(|(name, value)| GoalValue { name, value })
            .collect();
        OcpSolution {
            phases: vec![self.trajectory(&sol.x)],
            goals,
            worst_constraints: worst_rows(self, &sol, worst),
            nlp: sol,
        }
    }
}
