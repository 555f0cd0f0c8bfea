//! The CMC problem (model, desired kinematics, tasks, reserves, loads, bounds) and its run:
//! settling, then one [`Cmc::step`] per control interval (see the module docs for the maths).

use super::desired::Desired;
use super::plant::{Actuator, Plant, PlantWork};
use super::setup::{ControlBound, Task};
use super::work::{gains, qp, Workspace};
use super::{CmcError, CmcSettings};
use crate::model::Model;
use crate::tools::static_opt::reserves::ActuatorDef;
use crate::tools::static_opt::StaticOptimization;
use crate::trajectory::external_loads::ExternalLoads;
use crate::trajectory::Trajectory;

/// Everything a CMC run needs besides the model.
#[derive(Clone, Debug)]
pub struct CmcInputs {
    /// Desired kinematics (coordinate columns; degrees handled).
    pub desired: Trajectory,
    /// Low-pass cutoff for the desired kinematics (Hz).
    pub lowpass_cutoff: Option<f64>,
    /// Tracking tasks; every coordinate must have one.
    pub tasks: Vec<Task>,
    /// Reserve/residual actuators.
    pub actuators: Vec<ActuatorDef>,
    /// External loads.
    pub loads: Option<ExternalLoads>,
    /// Control bounds overriding muscles' excitation bounds or reserves' control bounds.
    pub control_bounds: Vec<ControlBound>,
    /// Time range `(initial_time, final_time)` (s).
    pub time_range: (f64, f64),
}

/// How an interval's optimisation ended.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum IntervalStatus {
    /// Acceleration constraints met.
    Solved,
    /// Infeasible: solved in penalty form; `coordinate` lacked `residual` (N·m or N).
    Penalty {
        /// Coordinate index.
        coordinate: usize,
        /// Missing generalised force.
        residual: f64,
    },
}

/// One control interval, as printed by the progress callback.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct IntervalReport {
    /// Interval start (s).
    pub t0: f64,
    /// Interval end (s).
    pub t1: f64,
    /// Whether this interval belongs to the settling phase (not recorded).
    pub settling: bool,
    /// Optimisation outcome.
    pub status: IntervalStatus,
    /// Largest |q_exp − q| at t1 over rotational coordinates (rad) ...
    pub worst_rotation_error: f64,
    /// ... and over translational ones (m).
    pub worst_translation_error: f64,
    /// Coordinate of the largest rotational error.
    pub worst_coordinate: usize,
    /// Time in the QP (s).
    pub qp_seconds: f64,
    /// Whole interval (s).
    pub seconds: f64,
    /// Accepted integrator steps of the forward simulation.
    pub steps: usize,
}

/// A run that stopped early: when and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CmcFailure {
    /// Interval start (s).
    pub time: f64,
    /// Cause, naming the muscle, coordinate or solver status.
    pub cause: String,
}

/// What a run produced. Rows are the recorded times (the settled start, then each interval
/// end); controls of row k are those applied over the interval ending at `time[k]` (row 0
/// repeats the first interval's).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct CmcResult {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Whether each coordinate is rotational.
    pub rotational: Vec<bool>,
    /// Muscle names.
    pub muscles: Vec<String>,
    /// Reserve names.
    pub reserves: Vec<String>,
    /// Recorded times (s).
    pub time: Vec<f64>,
    /// States `[q | v | a | s]` per row.
    pub states: Vec<Vec<f64>>,
    /// Controls `[u (nm) | c (nr)]` per row.
    pub controls: Vec<Vec<f64>>,
    /// Actuator forces `[F_T (nm, N) | F°c (nr)]` per row.
    pub forces: Vec<Vec<f64>>,
    /// `q_exp − q` per row (rad or m).
    pub position_errors: Vec<Vec<f64>>,
    /// Inverse-dynamics generalised forces along the desired kinematics per row.
    pub required: Vec<Vec<f64>>,
    /// Per interval.
    pub intervals: Vec<IntervalReport>,
    /// Set if the run stopped early.
    pub failure: Option<CmcFailure>,
    /// Reserve columns at the first recorded row (`nv × nr`, per unit force).
    pub reserve_columns: Vec<f64>,
    /// Wall time of the run (s), setup excluded.
    pub seconds: f64,
}

/// A checked CMC problem.
#[derive(Clone, Debug)]
pub struct Cmc<'m> {
    pub(super) plant: Plant<'m>,
    pub(super) desired: Desired,
    pub(super) kp: Vec<f64>,
    pub(super) kv: Vec<f64>,
    pub(super) excitation_bounds: Vec<(f64, f64)>,
    pub(super) so: StaticOptimization,
    pub(super) reserve_names: Vec<String>,
    pub(super) time_range: (f64, f64),
    pub(super) settings: CmcSettings,
}

/// OpenSim's CMC raises every muscle's lower excitation bound to 0.02 ("CMC cannot compute
/// controls for muscles with muscle controls less than 0.02"); sinew does the same.
pub const MIN_EXCITATION: f64 = 0.02;

fn invalid(m: String) -> CmcError {
    CmcError::Invalid(m)
}

impl<'m> Cmc<'m> {
    /// Check the inputs against the model and lay out the per-interval QP.
    pub fn new(model: &'m Model, inp: CmcInputs, settings: CmcSettings) -> Result<Self, CmcError> {
        settings.validate()?;
        if model.nq() != model.nv() {
            return Err(invalid(
                "models with ball/free joints (nq ≠ nv) are not supported".into(),
            ));
        }
        let names: Vec<String> = model
            .skeleton
            .coordinates()
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let (kp, kv) = gains(&names, &inp.tasks)?;
        let nq = model.nq();
        let desired = Desired::new(model, &inp.desired, inp.lowpass_cutoff)?;
        let (d0, d1) = desired.range();
        let (t0, t1) = inp.time_range;
        if t0 < d0 - 1e-9 || t1 > d1 + 1e-9 || t1 <= t0 {
            return Err(invalid(format!(
                "time range [{t0}, {t1}] s is not inside the desired kinematics' [{d0}, {d1}] s"
            )));
        }
        let mut actuators = inp.actuators.clone();
        let mut excitation_bounds: Vec<(f64, f64)> = model
            .muscles
            .muscles
            .iter()
            .map(|m| {
                let a = &m.params.activation;
                (a.min_excitation.max(MIN_EXCITATION), a.max_excitation)
            })
            .collect();
        for b in &inp.control_bounds {
            if let Some(i) = model.muscle_index(&b.actuator) {
                excitation_bounds[i] = (b.min, b.max);
            } else if let Some(a) = actuators.iter_mut().find(|a| a.name == b.actuator) {
                (a.min_control, a.max_control) = (b.min, b.max);
            } else {
                eprintln!(
                    "sinew cmc: control constraint for '{}' ignored: no such actuator",
                    b.actuator
                );
            }
        }
        let reserves = actuators
            .iter()
            .map(|a| Actuator::resolve(model, a).map(|r| (r, a.optimal_force)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(invalid)?;
        let loads = match inp.loads {
            Some(l) => {
                let bodies = l
                    .forces
                    .iter()
                    .map(|f| {
                        model.body_index(&f.body).ok_or_else(|| {
                            invalid(format!(
                                "external force '{}': body '{}' is not in the model",
                                f.name, f.body
                            ))
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Some((l, bodies))
            }
            None => None,
        };
        let so = qp(model, &names, &actuators, &reserves, &settings)?;
        let samples: Vec<Vec<f64>> = (0..=8)
            .map(|k| {
                let (mut q, mut v, mut a) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
                desired.eval(t0 + (t1 - t0) * k as f64 / 8.0, &mut q, &mut v, &mut a);
                q
            })
            .collect();
        let crossed = Plant::crossed_coordinates(model, &samples);
        Ok(Self {
            plant: Plant {
                model,
                reserves,
                loads,
                crossed,
            },
            desired,
            kp,
            kv,
            excitation_bounds,
            so,
            reserve_names: actuators.iter().map(|a| a.name.clone()).collect(),
            time_range: inp.time_range,
            settings,
        })
    }

    /// The plant being simulated.
    pub fn plant(&self) -> &Plant<'m> {
        &self.plant
    }

    /// The initial state at `t`: desired q, q̇; activations `initial_activation`; fiber
    /// equilibrium.
    fn initial_state(&self, w: &mut PlantWork, t: f64, x: &mut [f64]) -> Result<(), CmcError> {
        let m = self.plant.model;
        let (nq, nm) = (m.nq(), m.nm());
        let (q, rest) = x.split_at_mut(nq);
        let (v, rest) = rest.split_at_mut(nq);
        let mut acc = vec![0.0; nq];
        self.desired.eval(t, q, v, &mut acc);
        self.plant.muscle_geometry(w, q, v);
        for (i, mus) in m.muscles.muscles.iter().enumerate() {
            let (lo, hi) = self.excitation_bounds[i];
            let a = self.settings.initial_activation.clamp(lo.max(1e-3), hi);
            rest[i] = a;
            let eq = mus.equilibrium(a, w.lengths[i], w.speeds[i])?;
            rest[nm + i] = if eq.state.is_finite() { eq.state } else { 0.0 };
        }
        Ok(())
    }

    /// Run: settle, reset the kinematics, then step to the final time. `progress` sees
    /// every interval.
    pub fn run(&self, progress: &mut dyn FnMut(&IntervalReport)) -> Result<CmcResult, CmcError> {
        let start = std::time::Instant::now();
        let m = self.plant.model;
        let (nq, nm) = (m.nq(), m.nm());
        let mut ws = self.workspace();
        let (t0, t_end) = self.time_range;
        let settle_end = (t0 + self.settings.settle).min(t_end - self.settings.time_window * 0.5);
        let mut x = vec![0.0; self.plant.nx()];
        self.initial_state(&mut ws.plant, t0, &mut x)?;
        let mut r = self.empty_result();
        let mut t = t0;
        while t < settle_end - 1e-12 {
            let t1 = (t + self.settings.time_window).min(settle_end);
            match self.step(&mut ws, t, t1, &mut x) {
                Ok(mut rep) => {
                    rep.settling = true;
                    progress(&rep);
                    r.intervals.push(rep);
                }
                Err(f) => {
                    r.failure = Some(f);
                    r.seconds = start.elapsed().as_secs_f64();
                    return Ok(r);
                }
            }
            t = t1;
        }
        // Reset q, q̇ to the desired kinematics; keep the muscle states.
        let mut acc = vec![0.0; nq];
        let (q, rest) = x.split_at_mut(nq);
        self.desired.eval(t, q, &mut rest[..nq], &mut acc);
        let _ = nm;
        self.record(&mut ws, &mut r, t, &x);
        while t < t_end - 1e-12 {
            let t1 = (t + self.settings.time_window).min(t_end);
            match self.step(&mut ws, t, t1, &mut x) {
                Ok(rep) => {
                    if r.controls.len() == 1 {
                        r.controls[0].copy_from_slice(&ws.controls);
                    }
                    progress(&rep);
                    r.intervals.push(rep);
                    self.record(&mut ws, &mut r, t1, &x);
                }
                Err(f) => {
                    r.failure = Some(f);
                    break;
                }
            }
            t = t1;
        }
        r.seconds = start.elapsed().as_secs_f64();
        Ok(r)
    }

    fn empty_result(&self) -> CmcResult {
        let m = self.plant.model;
        CmcResult {
            coordinates: m
                .skeleton
                .coordinates()
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            rotational: m
                .motion_types
                .iter()
                .map(|t| *t == crate::model::MotionType::Rotational)
                .collect(),
            muscles: m
                .muscles
                .muscles
                .iter()
                .map(|x| x.name().to_string())
                .collect(),
            reserves: self.reserve_names.clone(),
            time: vec![],
            states: vec![],
            controls: vec![],
            forces: vec![],
            position_errors: vec![],
            required: vec![],
            intervals: vec![],
            failure: None,
            reserve_columns: vec![],
            seconds: 0.0,
        }
    }

    /// Append the row at `t` (state `x`; controls and forces from the workspace).
    fn record(&self, ws: &mut Workspace, r: &mut CmcResult, t: f64, x: &[f64]) {
        let m = self.plant.model;
        let nq = m.nq();
        if r.time.is_empty() {
            r.reserve_columns = vec![0.0; ws.cols.len()];
            self.plant
                .reserve_columns(&mut ws.plant, &x[..nq], &mut r.reserve_columns);
        }
        self.desired.eval(t, &mut ws.qe, &mut ws.ve, &mut ws.ae);
        let err: Vec<f64> = (0..nq).map(|j| ws.qe[j] - x[j]).collect();
        let mut xdot = std::mem::take(&mut ws.xdot);
        let ok = self.plant.rhs(
            &mut ws.plant,
            t,
            x,
            &ws.controls[..m.nm()],
            &ws.controls[m.nm()..],
            &mut xdot,
        );
        ws.xdot = xdot;
        let mut forces: Vec<f64> = if ok.is_ok() {
            ws.plant.muscles.tendon_force.clone()
        } else {
            vec![f64::NAN; m.nm()]
        };
        let nm = m.nm();
        forces.extend(
            self.plant
                .reserves
                .iter()
                .zip(&ws.controls[nm..])
                .map(|((_, f), c)| f * c),
        );
        self.plant
            .required_forces(&mut ws.plant, t, &ws.qe, &ws.ve, &ws.ae);
        r.required.push(ws.plant.d.tau.clone());
        r.time.push(t);
        r.states.push(x.to_vec());
        r.controls.push(ws.controls.clone());
        r.forces.push(forces);
        r.position_errors.push(err);
    }
}
