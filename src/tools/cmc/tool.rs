//! `sinew cmc --setup walk_Setup_CMC.xml`: an OpenSim CMCTool setup in, CMC results out.
//!
//! Loads the model, appends the reserves of `force_set_files` (CoordinateActuator,
//! PointActuator, TorqueActuator; anything else is an error naming it), reads the tasks,
//! control constraints, external loads and desired kinematics, runs [`Cmc`] with the setup's
//! time window and integrator settings, prints one progress line per control interval and
//! writes the outputs of [`super::output`] — also after a failure, with what was computed.

use super::run::{Cmc, CmcInputs, CmcResult, IntervalReport, IntervalStatus};
use super::setup::{read_control_bounds, read_tasks, CmcSetup};
use super::{CmcError, CmcSettings};
use crate::model::import::osim::load_osim;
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

/// Read `setup`, run CMC, write the outputs into `out_dir` (default: the setup's results
/// directory). `verbose` prints one line per interval to stderr.
pub fn run_setup(setup: &Path, out_dir: Option<&Path>, verbose: bool) -> Result<CmcRun, CmcError> {
    let t0 = std::time::Instant::now();
    let s = CmcSetup::read(setup)?;
    for n in &s.notes {
        eprintln!("sinew cmc: note: {n}");
    }
    if !s.use_fast_target {
        eprintln!("sinew cmc: note: use_fast_optimization_target = false; sinew runs the fast target with its penalty fallback");
    }
    let (model, inputs) = load(&s)?;
    let cmc = Cmc::new(&model, inputs, settings_of(&s))?;
    let setup_seconds = t0.elapsed().as_secs_f64();
    let names: Vec<String> = model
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
    let files = result.write(&dir, &s.name)?;
    Ok(CmcRun {
        setup: s,
        result,
        files,
        setup_seconds,
    })
}
