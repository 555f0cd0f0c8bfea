//! `sinew cmc --setup walk_Setup_CMC.xml`: an OpenSim CMCTool setup in, CMC results out.
//!
//! Loads the model, appends the reserves of `force_set_files` (CoordinateActuator,
//! PointActuator, TorqueActuator; anything else is an error naming it), reads the tasks,
//! control constraints, external loads and desired kinematics, runs [`Cmc`] with the setup's
//! time window and integrator settings, prints one progress line per control interval and
//! writes the outputs of [`super::output`] — also after a failure, with what was computed.

use super::compare::{excitation_correlations, ExcitationMatch};
use super::run::{Cmc, CmcInputs, CmcResult, IntervalReport, IntervalStatus};
use super::setup::{read_control_bounds, read_tasks, CmcSetup};
use super::{CmcError, CmcSettings};
use crate::model::import::osim::load_osim;
use crate::spec::cmc::CmcSpec;
use crate::tools::static_opt::reserves::read_actuators;
use crate::trajectory::{external_loads, storage};
use std::path::{Path, PathBuf};

/// What [`run_setup`] did.
#[derive(Debug)]
pub struct CmcRun {
    /// The parsed setup.
    pub setup: CmcSetup,
    /// The result (possibly stopped early, see [`CmcResult::failure`]).
    pub result: CmcResult,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Setup time: model import, files, desired kinematics (s).
    pub setup_seconds: f64,
    /// Excitation correlation per muscle with the reference controls (empty without).
    pub correlations: Vec<ExcitationMatch>,
}

/// Settings from a setup (time window, integrator); `settle` stays OpenSim's 0.03 s.
pub fn settings_of(s: &CmcSetup) -> CmcSettings {
    CmcSettings {
        time_window: s.time_window,
        integrator: s.integrator,
        ..CmcSettings::default()
    }
}

/// Inputs of a setup, with the model.
pub fn load(s: &CmcSetup) -> Result<(crate::model::Model, CmcInputs), CmcError> {
    let model = load_osim(&s.model_file)?;
    let mut actuators = Vec::new();
    for f in &s.force_set_files {
        let file = read_actuators(f)?;
        file.require_all_supported(&f.display().to_string())?;
        actuators.extend(file.actuators);
    }
    let inputs = CmcInputs {
        desired: storage::read(&s.desired_kinematics_file)?,
        lowpass_cutoff: s.lowpass_cutoff,
        tasks: read_tasks(&s.task_set_file)?,
        actuators,
        loads: match &s.external_loads_file {
            Some(f) => Some(external_loads::read(f)?),
            None => None,
        },
        control_bounds: match &s.constraints_file {
            Some(f) => read_control_bounds(f)?,
            None => vec![],
        },
        time_range: (s.initial_time, s.final_time),
    };
    Ok((model, inputs))
}

/// One progress line: time, status, worst errors, solve and interval times.
pub fn progress_line(r: &IntervalReport, coordinates: &[String]) -> String {
    let status = match r.status {
        IntervalStatus::Solved => "ok".to_string(),
        IntervalStatus::Penalty { coordinate, .. } => {
            format!("penalty({})", coordinates[coordinate])
        }
    };
    format!(
        "t = {:.4} s{} {status:>8}  worst |err| {:.4}° ({}) {:.3} mm  qp {:.2} ms  interval {:.2} ms  {} steps",
        r.t1,
        if r.settling { " (settling)" } else { "" },
        r.worst_rotation_error.to_degrees(),
        coordinates[r.worst_coordinate],
        r.worst_translation_error * 1e3,
        r.qp_seconds * 1e3,
        r.seconds * 1e3,
        r.steps
    )
}

/// A setup with a study file's overrides applied, loaded and ready to run.
#[derive(Debug)]
pub struct Prepared {
    /// The setup, its times, window and tolerance overridden.
    pub setup: CmcSetup,
    /// The model.
    pub model: crate::model::Model,
    /// The inputs (task gains overridden).
    pub inputs: CmcInputs,
    /// The settings.
    pub settings: CmcSettings,
    /// Reference controls to compare and plot against.
    pub reference: Option<crate::trajectory::Trajectory>,
}

/// Read the setup of `spec` (paths already resolved) and apply its overrides.
pub fn prepare(spec: &CmcSpec) -> Result<Prepared, CmcError> {
    let mut s = CmcSetup::read(&spec.setup)?;
    s.initial_time = spec.initial_time.unwrap_or(s.initial_time);
    s.final_time = spec.final_time.unwrap_or(s.final_time);
    s.time_window = spec.time_window.unwrap_or(s.time_window);
    if let Some(tol) = spec.integrator_tolerance {
        (s.integrator.rtol, s.integrator.atol) = (tol, tol);
    }
    let (model, mut inputs) = load(&s)?;
    for t in &mut inputs.tasks {
        t.kp = spec.kp.unwrap_or(t.kp);
        t.kv = spec.kv.unwrap_or(t.kv);
    }
    let d = settings_of(&s);
    let settings = CmcSettings {
        settle: spec.settle.unwrap_or(d.settle),
        initial_activation: spec.initial_activation.unwrap_or(d.initial_activation),
        penalty_weight: spec.penalty_weight.unwrap_or(d.penalty_weight),
        force_target: spec.force_target.unwrap_or(d.force_target),
        dynamics_at: spec.dynamics_at.unwrap_or(d.dynamics_at),
        reserve_controls: spec.reserve_controls.unwrap_or(d.reserve_controls),
        muscle_weights: spec.muscle_weights.unwrap_or(d.muscle_weights),
        ..d
    };
    settings.validate()?;
    let reference = match &spec.reference_controls {
        Some(f) => Some(storage::read(f)?),
        None => None,
    };
    Ok(Prepared {
        setup: s,
        model,
        inputs,
        settings,
        reference,
    })
}

/// Everything [`run_spec`] would check before running: setup, files, names against the
/// model, settings.
pub fn check(spec: &CmcSpec) -> Result<(), CmcError> {
    let p = prepare(spec)?;
    Cmc::new(&p.model, p.inputs, p.settings).map(|_| ())
}

/// Read `setup`, run CMC, write the outputs into `out_dir` (default: the setup's results
/// directory). `verbose` prints one line per interval to stderr.
pub fn run_setup(setup: &Path, out_dir: Option<&Path>, verbose: bool) -> Result<CmcRun, CmcError> {
    let spec = CmcSpec {
        setup: setup.to_path_buf(),
        ..CmcSpec::default()
    };
    run_spec(&spec, out_dir, verbose)
}

/// [`prepare`] `spec`, run CMC, write the outputs (and, with feature `plot`, the plots of
/// [`super::plots`]) into `out_dir` (default: the setup's results directory); with reference
/// controls, also `<name>_excitation_correlation.csv`.
pub fn run_spec(spec: &CmcSpec, out_dir: Option<&Path>, verbose: bool) -> Result<CmcRun, CmcError> {
    let t0 = std::time::Instant::now();
    let p = prepare(spec)?;
    let s = p.setup;
    for n in &s.notes {
        eprintln!("sinew cmc: note: {n}");
    }
    if !s.use_fast_target {
        eprintln!("sinew cmc: note: use_fast_optimization_target = false; sinew runs the fast target with its penalty fallback");
    }
    let cmc = Cmc::new(&p.model, p.inputs, p.settings)?;
    let setup_seconds = t0.elapsed().as_secs_f64();
    let names: Vec<String> = p
        .model
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let mut progress = |r: &IntervalReport| {
        if verbose {
            eprintln!("{}", progress_line(r, &names));
        }
    };
    let result = cmc.run(&mut progress)?;
    let dir = out_dir.map_or_else(|| s.results_directory.clone(), Path::to_path_buf);
    let mut files = result.write(&dir, &s.name)?;
    let correlations = p
        .reference
        .as_ref()
        .map(|r| excitation_correlations(&result, r))
        .unwrap_or_default();
    if !correlations.is_empty() {
        let mut csv = String::from("muscle,r\n");
        for m in &correlations {
            csv += &format!("{},{:.4}\n", m.muscle, m.r);
        }
        let path = dir.join(format!("{}_excitation_correlation.csv", s.name));
        crate::trajectory::write_atomic(&path, csv.as_bytes()).map_err(|source| CmcError::Io {
            path: path.display().to_string(),
            source,
        })?;
        files.push(path);
    }
    #[cfg(feature = "plot")]
    match super::plots::write_plots(&result, &dir, &s.name, p.reference.as_ref()) {
        Ok(f) => files.extend(f),
        Err(e) => eprintln!("sinew cmc: warning: plots not written: {e}"),
    }
    Ok(CmcRun {
        setup: s,
        result,
        files,
        setup_seconds,
        correlations,
    })
}
