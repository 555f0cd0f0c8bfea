//! Per-frame data update, solve and result extraction (no allocation on solved frames).

use super::build::Kind;
use super::kkt::{self, KktResidual};
use super::polish::{Polish, Warm};
use super::{Frame, StaticOptError, StaticOptimization};
use crate::backends::clarabel::{ClarabelSolver, ConicStatus};

/// Outcome of one frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum FrameStatus {
    /// Solved to full accuracy.
    Solved,
    /// Solved to Clarabel's reduced accuracy.
    AlmostSolved,
    /// Solved without Clarabel: Newton from the previous frame's solution and active bounds
    /// reached `kkt_tolerance` (`polish.rs`, warm start).
    Warm,
    /// No activations within bounds (plus reserves) produce τ: `coordinate` (index into
    /// [`StaticOptimization::coordinates`]) needs the largest extra generalised force,
    /// `residual` (N·m or N).
    Infeasible {
        /// Coordinate index.
        coordinate: usize,
        /// The missing generalised force there.
        residual: f64,
    },
    /// Clarabel stopped early with this status, but the Newton polish from its last iterate
    /// satisfies the KKT conditions to `kkt_tolerance`.
    Polished(ConicStatus),
    /// The solver stopped without a solution or certificate.
    Failed(ConicStatus),
    /// The frame's inputs contain NaN or infinity.
    NonFiniteInput,
}

impl FrameStatus {
    /// Solved, at full or reduced accuracy.
    pub fn is_solved(self) -> bool {
        matches!(
            self,
            Self::Solved | Self::AlmostSolved | Self::Warm | Self::Polished(_)
        )
    }

    /// Short label for tables: `solved`, `almost-solved`, `warm`, `polished`, `infeasible`,
    /// `failed`, `non-finite-input`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Solved => "solved",
            Self::AlmostSolved => "almost-solved",
            Self::Warm => "warm",
            Self::Polished(_) => "polished",
            Self::Infeasible { .. } => "infeasible",
            Self::Failed(_) => "failed",
            Self::NonFiniteInput => "non-finite-input",
        }
    }
}

/// Workspace and results of one frame. Made by [`StaticOptimization::create_data`].
pub struct StaticOptimizationData {
    solver: ClarabelSolver,
    a_vals: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    work_n: Vec<f64>,
    work_m: Vec<f64>,
    work_kkt: Vec<f64>,
    pub(crate) elastic: Option<Box<(StaticOptimization, StaticOptimizationData)>>,
    /// Activations aᵢ (NaN if the frame was not solved).
    pub activations: Vec<f64>,
    /// Reserve controls cᵣ (NaN if not solved).
    pub controls: Vec<f64>,
    /// Muscle forces Fᵃᵢ aᵢ + Fᵖᵢ (N).
    pub muscle_forces: Vec<f64>,
    /// Reserve outputs F°ᵣ cᵣ (N·m or N).
    pub reserve_forces: Vec<f64>,
    /// Co-contraction index per coordinate: 2 min(M⁺, M⁻)/(M⁺ + M⁻) of the muscle moments.
    pub cocontraction: Vec<f64>,
    /// Σ wᵢ aᵢᵖ + Σ wᵣ |cᵣ|ᵖ.
    pub cost: f64,
    /// Outcome.
    pub status: FrameStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Optimality residuals of the original problem at the returned point (polished if
    /// [`Self::polished`]).
    pub kkt: KktResidual,
    /// The same residuals at Clarabel's own solution (before any polish).
    pub conic_kkt: KktResidual,
    /// Whether the Newton polish was accepted.
    pub polished: bool,
    /// Whether the frame was re-solved at `retry_tolerance` (polish alone did not reach
    /// `kkt_tolerance`).
    pub retried: bool,
    polish: Polish,
    warm: Warm,
}

/// Mutable views of the per-frame outputs (disjoint from the solver).
struct Outputs<'a> {
    activations: &'a mut [f64],
    controls: &'a mut [f64],
    muscle_forces: &'a mut [f64],
    reserve_forces: &'a mut [f64],
    cocontraction: &'a mut [f64],
    cost: &'a mut f64,
}

impl StaticOptimization {
    /// Set Clarabel up with the structure and `first`'s numbers (which also fix Clarabel's
    /// equilibration scaling for the whole trial, so pass a representative frame).
    pub fn create_data(&self, first: &Frame) -> Result<StaticOptimizationData, StaticOptError> {
        self.check_frame(first)?;
        let mut pr = self.template.clone();
        if !self.fill(first, &mut pr.a.vals, &mut pr.b, &mut pr.q) {
            return Err(StaticOptError::Invalid(format!(
                "frame at t = {}: non-finite moment arm, force or τ",
                first.time
            )));
        }
        let solver = ClarabelSolver::new(&pr, &self.settings.clarabel)?;
        let (nc, nm, nr) = (self.nc(), self.nm(), self.nr());
        Ok(StaticOptimizationData {
            work_n: vec![0.0; pr.n],
            work_m: vec![0.0; pr.b.len()],
            work_kkt: vec![0.0; nm + nr + nc],
            solver,
            a_vals: pr.a.vals,
            b: pr.b,
            q: pr.q,
            elastic: None,
            activations: vec![f64::NAN; nm],
            controls: vec![f64::NAN; nr],
            muscle_forces: vec![f64::NAN; nm],
            reserve_forces: vec![f64::NAN; nr],
            cocontraction: vec![f64::NAN; nc],
            cost: f64::NAN,
            status: FrameStatus::Failed(ConicStatus::Unsolved),
            iterations: 0,
            kkt: KktResidual::default(),
            conic_kkt: KktResidual::default(),
            polished: false,
            retried: false,
            polish: Polish::new(nc, nm + nr, self.layout.bounds.len()),
            warm: Warm::new(nc, nm + nr, self.layout.bounds.len()),
        })
    }

    /// Solve one frame into `d`. Errors only for wrong dimensions; infeasible or failed
    /// frames are a [`FrameStatus`].
    pub fn solve_frame(
        &self,
        d: &mut StaticOptimizationData,
        f: &Frame,
    ) -> Result<FrameStatus, StaticOptError> {
        self.check_frame(f)?;
        if !self.fill(f, &mut d.a_vals, &mut d.b, &mut d.q) {
            return Ok(self.mark(d, FrameStatus::NonFiniteInput));
        }
        if self.settings.warm_start && self.settings.polish && self.warm_frame(d, f) {
            d.status = FrameStatus::Warm;
            return Ok(FrameStatus::Warm);
        }
        d.solver.set_a_values(&d.a_vals)?;
        d.solver.set_b(&d.b)?;
        if self.layout.kind == Kind::Cone {
            d.solver.set_q(&d.q)?;
        }
        let mut status = self.run(d, f)?;
        d.retried = false;
        let bad = match status {
            FrameStatus::Failed(_) => true,
            s if s.is_solved() => d.kkt.max_scaled() > self.settings.kkt_tolerance,
            _ => false,
        };
        if bad && self.settings.retry_tolerance < self.settings.clarabel.tol_feas {
            // Rare path (allocates: Clarabel's settings hold a String): tighten and re-solve.
            let first = d.iterations;
            let c = &self.settings.clarabel;
            d.solver
                .set_tolerances(self.settings.retry_tolerance, None)?;
            status = self.run(d, f)?;
            d.solver
                .set_tolerances(c.tol_feas, Some((c.tol_gap_abs, c.tol_gap_rel)))?;
            d.iterations += first;
            d.retried = true;
        }
        if !status.is_solved() {
            return Ok(self.mark(d, status));
        }
        d.status = status;
        Ok(status)
    }

    /// Try the warm Newton solve; on success the outputs, KKT residuals and the next warm
    /// start are set and Clarabel is skipped.
    fn warm_frame(&self, d: &mut StaticOptimizationData, f: &Frame) -> bool {
        if !self.polish_warm(&mut d.polish, &d.a_vals, &d.b, &d.warm) {
            return false;
        }
        let k = self.polish_kkt(&d.polish, &d.a_vals, &d.b, &mut d.work_kkt);
        if !(k.max_scaled() <= self.settings.kkt_tolerance) {
            return false;
        }
        d.kkt = k;
        d.conic_kkt = KktResidual::default();
        d.polished = true;
        d.retried = false;
        d.iterations = 0;
        self.emit(d, f);
        true
    }

    /// KKT residuals at the polish's point.
    fn polish_kkt(&self, pol: &Polish, a_vals: &[f64], b: &[f64], work: &mut [f64]) -> KktResidual {
        let s = kkt::Solution {
            x: &pol.x,
            z: &pol.lam,
            z_bounds: &pol.zb,
            a_vals,
            b,
        };
        kkt::residual(self, &s, work)
    }

    /// Keep the frame's solution (the polished point if accepted, else Clarabel's) as the next
    /// warm start and fill the outputs from it.
    fn emit(&self, d: &mut StaticOptimizationData, f: &Frame) {
        let (nc, nb, na) = (self.nc(), self.layout.bounds.len(), self.nm() + self.nr());
        let rhs = &d.b[nc..];
        let x = if d.polished {
            let p = &d.polish;
            d.warm
                .store(&self.layout.bounds, (&p.x, &p.lam, &p.zb), rhs);
            &d.polish.x[..]
        } else {
            let (x, z) = (d.solver.x(), d.solver.z());
            let sol = (x, &z[..nc], &z[nc..nc + nb]);
            d.warm.store(&self.layout.bounds, sol, rhs);
            &x[..na]
        };
        let mut o = Outputs {
            activations: &mut d.activations,
            controls: &mut d.controls,
            muscle_forces: &mut d.muscle_forces,
            reserve_forces: &mut d.reserve_forces,
            cocontraction: &mut d.cocontraction,
            cost: &mut d.cost,
        };
        self.outputs(x, f, &mut o);
    }

    fn mark(&self, d: &mut StaticOptimizationData, status: FrameStatus) -> FrameStatus {
        for v in [
            &mut d.activations,
            &mut d.controls,
            &mut d.muscle_forces,
            &mut d.reserve_forces,
            &mut d.cocontraction,
        ] {
            v.iter_mut().for_each(|x| *x = f64::NAN);
        }
        d.cost = f64::NAN;
        d.kkt = KktResidual::default();
        d.status = status;
        status
    }

    fn extract(&self, d: &mut StaticOptimizationData, f: &Frame) {
        let (nc, nb) = (self.nc(), self.layout.bounds.len());
        let (x, z) = (d.solver.x(), d.solver.z());
        let (z_eq, z_b) = (&z[..nc], &z[nc..nc + nb]);
        let raw = kkt::Solution {
            x,
            z: z_eq,
            z_bounds: z_b,
            a_vals: &d.a_vals,
            b: &d.b,
        };
        d.conic_kkt = kkt::residual(self, &raw, &mut d.work_kkt);
        d.kkt = d.conic_kkt;
        d.polished = false;
        if self.settings.polish && self.polish(&mut d.polish, &d.a_vals, &d.b, (x, z_eq, z_b)) {
            let k = self.polish_kkt(&d.polish, &d.a_vals, &d.b, &mut d.work_kkt);
            if k.max_scaled() < d.conic_kkt.max_scaled() {
                d.kkt = k;
                d.polished = true;
            }
        }
        self.emit(d, f);
    }

    fn outputs(&self, x: &[f64], f: &Frame, o: &mut Outputs) {
        let (nc, nm, p) = (self.nc(), self.nm(), self.exponent());
        o.activations.copy_from_slice(&x[..nm]);
        o.controls.copy_from_slice(&x[nm..nm + self.nr()]);
        *o.cost = 0.0;
        for (i, m) in self.muscles.iter().enumerate() {
            o.muscle_forces[i] = f.active_force[i] * x[i] + f.passive_force[i];
            *o.cost += m.weight * super::pow_nonneg(x[i].abs(), p);
        }
        for (r, res) in self.reserves.iter().enumerate() {
            o.reserve_forces[r] = res.optimal_force * x[nm + r];
            *o.cost += res.weight * super::pow_nonneg(x[nm + r].abs(), p);
        }
        for j in 0..nc {
            let (mut pos, mut neg) = (0.0, 0.0);
            for i in 0..nm {
                let m = f.moment_arms[i * nc + j] * o.muscle_forces[i];
                if m > 0.0 {
                    pos += m
                } else {
                    neg -= m
                }
            }
            let s = pos + neg;
            // Undefined (NaN) where the muscles produce no moment (coordinates no muscle spans,
            // or every spanning muscle slack); 1e-9 N·m absorbs round-off moment arms.
            o.cocontraction[j] = if s > 1e-9 {
                2.0 * pos.min(neg) / s
            } else {
                f64::NAN
            };
        }
    }

    /// Solve the conic problem with the current data, classify, extract and polish.
    fn run(
        &self,
        d: &mut StaticOptimizationData,
        f: &Frame,
    ) -> Result<FrameStatus, StaticOptError> {
        let st = d.solver.solve();
        d.iterations = d.solver.info().iterations;
        let status = match st {
            ConicStatus::Solved => FrameStatus::Solved,
            ConicStatus::AlmostSolved => FrameStatus::AlmostSolved,
            s if s.is_primal_infeasible() => self.diagnose(d, f)?,
            s => FrameStatus::Failed(s),
        };
        Ok(match status {
            FrameStatus::Failed(s) if s != ConicStatus::DualInfeasible => {
                // Clarabel stalled: its last iterate may still polish to a KKT point.
                self.extract(d, f);
                let ok = d.polished && d.kkt.max_scaled() <= self.settings.kkt_tolerance;
                if ok {
                    FrameStatus::Polished(s)
                } else {
                    status
                }
            }
            s if s.is_solved() => {
                self.extract(d, f);
                s
            }
            s => s,
        })
    }

    /// Whether the cost is posed as a QP (p = 2 with [`super::Formulation::Auto`]).
    pub fn is_qp(&self) -> bool {
        self.layout.kind == Kind::Qp
    }
}

impl StaticOptimizationData {
    /// Primal solution vector of the last conic solve (for diagnostics).
    pub fn raw_x(&self) -> &[f64] {
        self.solver.x()
    }

    /// Dual solution vector of the last conic solve (equality rows first).
    pub fn raw_z(&self) -> &[f64] {
        self.solver.z()
    }

    /// Residuals of Clarabel's own conic KKT conditions at the last solve.
    pub fn conic_residuals(&mut self) -> crate::backends::clarabel::ConicResiduals {
        self.solver.residuals(&mut self.work_n, &mut self.work_m)
    }
}
