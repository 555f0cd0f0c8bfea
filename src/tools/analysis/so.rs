//! The static-optimisation part of an analysis: muscles and reserves resolved against the
//! model, frames built once, one trial per exponent (frames split over threads), tables and
//! the exponent comparison written.

use super::inputs::{did_you_mean, Inputs};
use crate::backends::clarabel::ClarabelSettings;
use crate::spec::analysis::{ActivationBounds, AnalysisFile, SoSpec};
use crate::tools::inverse_dynamics::Kinematics;
use crate::tools::static_opt::frames::{build_frames, spanned_coordinates, FrameOptions};
use crate::tools::static_opt::report::{summarise, write_report};
use crate::tools::static_opt::reserves::{read_actuators, ActuatorDef, ActuatorKind};
use crate::tools::static_opt::trial::TrialResult;
use crate::tools::static_opt::{
    FrameStatus, Reserve, SoMuscle, StaticOptSettings, StaticOptimization,
};
use crate::tools::RunOutcome;
use crate::trajectory::Trajectory;
use crate::Error;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

/// Clarabel's tolerance when the file sets no `[static_optimization.clarabel]`: loose, since
/// the Newton polish then brings each frame to `kkt_tolerance` (checked; a frame that misses
/// it is re-solved at 1e-10). On the Gait10dof18musc trial: 11.6 instead of 15.0 interior-point
/// iterations per frame for α = 3 (5.5 instead of 7.3 for α = 2), KKT residuals unchanged.
const DEFAULT_TOLERANCE: f64 = 1e-4;

/// Moment arms at or below this (m) in every frame count as structural zeros.
const MOMENT_ARM_ZERO: f64 = 1e-10;

/// Muscles, reserves and settings of a static optimisation, checked against the model.
pub(super) struct Setup {
    spec: SoSpec,
    coordinates: Vec<String>,
    muscles: Vec<SoMuscle>,
    defs: Vec<ActuatorDef>,
    reserves: Vec<Reserve>,
    notes: Vec<String>,
}

impl Setup {
    pub(super) fn new(file: &Path, spec: &AnalysisFile, inputs: &Inputs) -> Result<Self, Error> {
        let so = spec.static_optimization.clone().unwrap_or_default();
        let model = &inputs.model;
        let coordinates: Vec<String> = model
            .skeleton
            .coordinates()
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let muscles = muscles(&so, inputs)?;
        let (defs, reserves, notes) = reserves(file, spec, inputs, &coordinates)?;
        crate::tools::static_opt::frames::check_actuator_bodies(model, &defs)
            .map_err(|e| inputs.invalid(format!("reserves: {e}")))?;
        let s = Self {
            spec: so,
            coordinates,
            muscles,
            defs,
            reserves,
            notes,
        };
        for p in s.spec.exponent_list() {
            s.model_for(p, &s.muscles)
                .map_err(|e| inputs.invalid(format!("static_optimization: {e}")))?;
        }
        Ok(s)
    }

    fn model_for(
        &self,
        p: f64,
        muscles: &[SoMuscle],
    ) -> Result<StaticOptimization, crate::tools::static_opt::StaticOptError> {
        let mut settings = StaticOptSettings::with_exponent(p);
        settings.kkt_tolerance = self.spec.kkt_tolerance;
        settings.warm_start = self.spec.warm_start;
        settings.clarabel = match &self.spec.clarabel {
            Some(c) => c.clone(),
            None => ClarabelSettings {
                iterative_refinement: false,
                ..ClarabelSettings::default().with_tolerance(DEFAULT_TOLERANCE)
            },
        };
        StaticOptimization::new(
            self.coordinates.clone(),
            muscles.to_vec(),
            self.reserves.clone(),
            settings,
        )
    }

    /// Threads of the frame, SO and inverse-dynamics loops (0 in the file: one per core).
    pub(super) fn threads(&self) -> usize {
        match self.spec.threads {
            0 => Self::default_threads(),
            n => n,
        }
    }

    /// One thread per available core.
    pub(super) fn default_threads() -> usize {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }

    /// Build the frames, solve every exponent, write the tables and fill `summary`.
    pub(super) fn run(
        self,
        spec: &AnalysisFile,
        inputs: &Inputs,
        (tau, kin): (&Trajectory, &Kinematics),
        out_dir: &Path,
        summary: &mut Value,
        [load_s, id_s]: [f64; 2],
    ) -> Result<RunOutcome, Error> {
        let t0 = Instant::now();
        let opts = FrameOptions {
            force: self.spec.force,
            passive: self.spec.passive_force,
        };
        let threads = self.threads();
        let mut frames = build_frames(&inputs.model, kin, &tau.values, &self.defs, opts, threads)
            .map_err(|e| inputs.invalid(e.to_string()))?;
        let spans = spanned_coordinates(&mut frames, self.coordinates.len(), MOMENT_ARM_ZERO);
        let mut muscles = self.muscles.clone();
        for (m, c) in muscles.iter_mut().zip(spans) {
            m.coordinates = c;
        }
        let frames_s = t0.elapsed().as_secs_f64();
        let list = self.spec.exponent_list();
        let mut runs = Vec::with_capacity(list.len());
        for &p in &list {
            let so = self
                .model_for(p, &muscles)
                .map_err(|e| inputs.invalid(e.to_string()))?;
            let r = so
                .solve_trial_parallel(&frames, threads)
                .map_err(|e| inputs.invalid(e.to_string()))?;
            runs.push(r);
        }
        let t_write = Instant::now();
        let weights: Vec<f64> = self.reserves.iter().map(|r| r.weight).collect();
        let mut entries = Vec::new();
        for r in &runs {
            let prefix = match list.len() {
                1 => spec.prefix().to_string(),
                _ => format!("{}_p{}", spec.prefix(), r.exponent),
            };
            r.write(out_dir, &prefix, &weights)
                .map_err(|e| Error::io(out_dir, e))?;
            entries.push(run_entry(r, &prefix, threads));
        }
        if runs.len() > 1 {
            let refs: Vec<&TrialResult> = runs.iter().collect();
            write_report(&refs, out_dir).map_err(|e| Error::io(out_dir, e))?;
        }
        let solve_s: f64 = runs.iter().map(|r| r.solve_seconds).sum();
        summary["static_optimization"] = json!({
            "force": self.spec.force,
            "passive_force": self.spec.passive_force,
            "threads": threads,
            "muscles": self.muscles.iter().map(|m| &m.name).collect::<Vec<_>>(),
            "reserves": self.reserves.iter().map(|r| &r.name).collect::<Vec<_>>(),
            "notes": self.notes,
            "runs": entries,
        });
        summary["seconds"] = json!({
            "load": load_s, "inverse_dynamics": id_s, "frames": frames_s,
            "static_optimization": solve_s, "write": t_write.elapsed().as_secs_f64(),
        });
        Ok(outcome(&runs, solve_s))
    }
}

/// Actuator definitions (for the frames' columns), SO reserves, notes.
type ResolvedReserves = (Vec<ActuatorDef>, Vec<Reserve>, Vec<String>);

/// Reserve definitions (for the frames' columns), SO reserves and notes: the actuators file's
/// then the `[[reserves.actuator]]` list's.
fn reserves(
    file: &Path,
    spec: &AnalysisFile,
    inputs: &Inputs,
    coordinates: &[String],
) -> Result<ResolvedReserves, Error> {
    let model = &inputs.model;
    let mut notes = Vec::new();
    let mut defs = Vec::new();
    if let Some(rel) = &spec.reserves.file {
        let shown = rel.display().to_string();
        let path = file.parent().unwrap_or(Path::new(".")).join(rel);
        if !path.is_file() {
            return Err(inputs.at(
                &shown,
                format!(
                    "reserves.file: file '{shown}' not found ({})",
                    path.display()
                ),
            ));
        }
        let f = read_actuators(&path)
            .and_then(|f| f.require_all_supported(&shown).map(|()| f))
            .map_err(|e| inputs.at(&shown, format!("reserves.file: {e}")))?;
        notes.extend(f.notes.iter().cloned());
        defs.extend(f.actuators);
    }
    let mut weights = vec![1.0; defs.len()];
    for r in &spec.reserves.actuators {
        if model.coordinate_index(&r.coordinate).is_none() {
            return Err(inputs.at(
                &r.coordinate,
                format!(
                    "reserves.actuator: the model has no coordinate '{}'{}",
                    r.coordinate,
                    did_you_mean(&r.coordinate, coordinates.iter().map(String::as_str))
                ),
            ));
        }
        defs.push(ActuatorDef {
            name: r
                .name
                .clone()
                .unwrap_or_else(|| format!("{}_reserve", r.coordinate)),
            optimal_force: r.optimal_force,
            min_control: r.min_control,
            max_control: r.max_control,
            kind: ActuatorKind::Coordinate {
                coordinate: r.coordinate.clone(),
            },
        });
        weights.push(r.weight);
    }
    let file_reserves = crate::tools::static_opt::reserves::ActuatorFile {
        actuators: defs.clone(),
        ..Default::default()
    };
    let mut reserves = file_reserves
        .reserves(coordinates)
        .map_err(|e| inputs.invalid(format!("reserves: {e}")))?;
    for (r, w) in reserves.iter_mut().zip(weights) {
        r.weight = w;
    }
    Ok((defs, reserves, notes))
}

/// SO muscles from the model, with the file's bounds and per-muscle overrides.
fn muscles(so: &SoSpec, inputs: &Inputs) -> Result<Vec<SoMuscle>, Error> {
    let model_muscles = &inputs.model.muscles.muscles;
    let mut out: Vec<SoMuscle> = model_muscles
        .iter()
        .map(|m| {
            let a = &m.params.activation;
            let (lo, hi) = match so.activation_bounds {
                ActivationBounds::Named(_) => (a.min_excitation, a.max_excitation),
                ActivationBounds::Range([lo, hi]) => (lo, hi),
            };
            SoMuscle {
                min_activation: lo,
                max_activation: hi,
                ..SoMuscle::new(&m.params.name)
            }
        })
        .collect();
    if out.is_empty() {
        return Err(inputs.invalid(format!(
            "static optimisation: the model '{}' has no muscles",
            inputs.model.name
        )));
    }
    for m in &so.muscles {
        let Some(target) = out.iter_mut().find(|x| x.name == m.name) else {
            let names = model_muscles.iter().map(|x| x.params.name.as_str());
            return Err(inputs.at(
                &m.name,
                format!(
                    "static_optimization.muscle: the model has no muscle '{}'{}",
                    m.name,
                    did_you_mean(&m.name, names)
                ),
            ));
        };
        target.weight = m.weight.unwrap_or(target.weight);
        target.min_activation = m.min_activation.unwrap_or(target.min_activation);
        target.max_activation = m.max_activation.unwrap_or(target.max_activation);
    }
    Ok(out)
}

fn run_entry(r: &TrialResult, prefix: &str, threads: usize) -> Value {
    let s = summarise(r);
    let n = r.time.len();
    let iters: u64 = r.iterations.iter().map(|&i| i as u64).sum();
    json!({
        "exponent": r.exponent,
        "prefix": prefix,
        "activation_file": format!("{prefix}_StaticOptimization_activation.sto"),
        "force_file": format!("{prefix}_StaticOptimization_force.sto"),
        "frames_file": format!("{prefix}_frames.csv"),
        "frames": n,
        "solved": r.n_solved(),
        "unsolved": r.unsolved_report(),
        "max_kkt_scaled": r.max_kkt(),
        "mean_iterations": iters as f64 / n.max(1) as f64,
        "warm_frames": r.status.iter().filter(|s| **s == FrameStatus::Warm).count(),
        "total_cost": r.cost.iter().filter(|c| c.is_finite()).sum::<f64>(),
        "solve_seconds": r.solve_seconds,
        "frames_per_second": n as f64 / r.solve_seconds.max(1e-12),
        "threads": threads,
        "summary": s,
    })
}

fn outcome(runs: &[TrialResult], solve_s: f64) -> RunOutcome {
    let all = runs.iter().all(|r| r.n_solved() == r.time.len());
    let status: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "p = {}: {}/{} frames",
                r.exponent,
                r.n_solved(),
                r.time.len()
            )
        })
        .collect();
    let unsolved: Vec<String> = runs
        .iter()
        .flat_map(|r| {
            r.unsolved_report()
                .into_iter()
                .take(5)
                .map(move |l| format!("p = {}: {l}", r.exponent))
        })
        .collect();
    RunOutcome {
        converged: all,
        status: format!("static optimisation solved {}", status.join(", ")),
        message: (!unsolved.is_empty()).then(|| {
            format!(
                "unsolved frames (first 5 per exponent; all in *_frames.csv):\n  {}",
                unsolved.join("\n  ")
            )
        }),
        objective: runs[0].cost.iter().filter(|c| c.is_finite()).sum(),
        violation: runs.iter().fold(0.0, |m, r| m.max(r.max_kkt())),
        iterations: runs
            .iter()
            .flat_map(|r| r.iterations.iter())
            .map(|&i| i as usize)
            .sum(),
        total_s: solve_s,
        evaluation_s: solve_s,
    }
}
