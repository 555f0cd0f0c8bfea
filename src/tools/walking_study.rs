//! `study.kind = "track" | "predict"`: a walking problem file ([`crate::spec::walking`]) →
//! [`crate::tools::walking`] phase → Hermite–Simpson collocation → Ipopt, with the run
//! directory of every study plus `grf.sto` (model GRF per foot), `metabolics.sto` (the
//! whole-body metabolic rate, W, when a metabolic goal is set), `reference.sto` and
//! `grf_reference.sto` (what was tracked) for plots.

use super::{versions, write_file, RunOutcome};
use crate::backends::ipopt::IpoptSolver;
use crate::dynamics::musculoskeletal::MuscleDriven;
use crate::model::muscle::metabolics::Bhargava2004;
use crate::model::{Model, MotionType};
use crate::nlp::Nlp;
use crate::observe::{History, Observe, StopFlag};
use crate::ocp::{Bounds, Constraint, Exponent, Goal, NoTerms, Ocp};
use crate::spec::model_edit::{apply_edits, EditLog};
use crate::spec::walking::{GoalSpec, MetabolicPer, TimeSpec, Unit, WalkingFile, WalkingKind};
use crate::spec::SpecError;
use crate::tools::walking::{self, Feet, WalkingOptions, WalkingPhase};
use crate::tools::walking_guess::walking_guess;
use crate::trajectory::{storage, Trajectory};
use crate::transcription::{Collocation, CollocationSettings, MeshSpec};
use crate::Error;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn invalid(file: &Path, message: String) -> Error {
    Error::Spec(SpecError::Invalid {
        path: file.into(),
        message,
    })
}

/// Load the model named by `[model] file` (relative to the problem file's directory) and
/// apply the `[[model.edit]]` tables in order.
pub fn load_model(file: &Path, spec: &WalkingFile) -> Result<(Model, EditLog), Error> {
    let mut model = load_model_file(file, spec)?;
    let log = apply_edits(&mut model, &spec.model.edits).map_err(|m| invalid(file, m))?;
    Ok((model, log))
}

fn load_model_file(file: &Path, spec: &WalkingFile) -> Result<Model, Error> {
    let path = resolve(file, &spec.model.file);
    match path.extension().and_then(|e| e.to_str()) {
        #[cfg(feature = "osim")]
        Some("osim") => crate::model::import::osim::load_osim(&path)
            .map_err(|e| invalid(file, format!("model.file: {e}"))),
        Some("toml") => {
            crate::model::file::load(&path).map_err(|e| invalid(file, format!("model.file: {e}")))
        }
        _ => Err(invalid(
            file,
            format!(
                "model.file: '{}': expected an .osim or sinew .toml model",
                spec.model.file.display()
            ),
        )),
    }
}

fn resolve(file: &Path, rel: &Path) -> PathBuf {
    file.parent().unwrap_or(Path::new(".")).join(rel)
}

fn read_table(file: &Path, rel: &Path, key: &str) -> Result<Trajectory, Error> {
    storage::read(&resolve(file, rel)).map_err(|e| invalid(file, format!("{key}: {e}")))
}

/// Coordinate bounds in SI units; `deg` only on rotational coordinates.
fn options(
    file: &Path,
    spec: &WalkingFile,
    model: &Model,
    log: &EditLog,
) -> Result<WalkingOptions, Error> {
    let mut opts = WalkingOptions {
        bounds: Vec::new(),
        effort_weight: 0.0,
        forward: spec.walking.forward.clone(),
    };
    for (k, b) in spec.bounds.iter().enumerate() {
        let i = model.coordinate_index(&b.coordinate).ok_or_else(|| {
            invalid(
                file,
                format!(
                    "bounds #{}: the model has no coordinate '{}'{}",
                    k + 1,
                    b.coordinate,
                    log.gone("coordinate", &b.coordinate)
                ),
            )
        })?;
        let rotational = model.motion_types[i] == MotionType::Rotational;
        let scale = match (b.unit, rotational) {
            (Unit::Deg, true) => std::f64::consts::PI / 180.0,
            (Unit::Deg, false) | (Unit::M, true) => {
                return Err(invalid(
                    file,
                    format!(
                        "bounds #{} ({}): unit {:?} does not fit a {} coordinate",
                        k + 1,
                        b.coordinate,
                        b.unit,
                        if rotational {
                            "rotational"
                        } else {
                            "translational"
                        }
                    ),
                ))
            }
            _ => 1.0,
        };
        opts.bounds
            .push((b.coordinate.clone(), b.range[0] * scale, b.range[1] * scale));
    }
    Ok(opts)
}

/// Left/right symmetry needs the mirror (`_r` ↔ `_l`) of every coordinate, muscle and
/// actuator; say which is missing and which `[[model.edit]]` removed it.
fn check_mirrors(model: &Model, log: &EditLog) -> Result<(), String> {
    let coords = model
        .skeleton
        .coordinates()
        .iter()
        .map(|c| ("coordinate", &c.name));
    let muscles = model
        .muscles
        .muscles
        .iter()
        .map(|m| ("muscle", &m.params.name));
    let actuators = model.actuators.iter().map(|a| ("actuator", &a.name));
    let all: Vec<(&str, &String)> = coords.chain(muscles).chain(actuators).collect();
    for (what, name) in &all {
        let m = walking::mirror(name);
        if m != **name && !all.iter().any(|(w, n)| w == what && **n == m) {
            return Err(format!(
                "walking symmetry: {what} '{name}' has no mirror '{m}'{}",
                log.gone(what, &m)
            ));
        }
    }
    Ok(())
}

/// The metabolics model of the problem's metabolic goal, if it has one.
fn metabolics_model(spec: &WalkingFile, model: &Model) -> Result<Option<Bhargava2004>, String> {
    let Some(GoalSpec::Metabolic {
        force_dependent_shortening,
        slow_twitch,
        ..
    }) = spec
        .goals
        .iter()
        .find(|g| matches!(g, GoalSpec::Metabolic { .. }))
    else {
        return Ok(None);
    };
    let muscles = &model.muscles.muscles;
    let mut met = Bhargava2004::new(muscles.iter().map(|m| &m.params));
    met.force_dependent_shortening = *force_dependent_shortening;
    for (name, &r) in slow_twitch {
        let i = muscles
            .iter()
            .position(|m| m.name() == name)
            .ok_or_else(|| {
                format!("goal kind = \"metabolic\": slow_twitch names no muscle '{name}'")
            })?;
        met.muscles[i].slow_twitch_ratio = r;
    }
    Ok(Some(met))
}

/// Tracked tables by output name (`reference`, `grf_reference`).
type Tables = Vec<(&'static str, Trajectory)>;

/// The phase and (for tracking) the reference tables.
fn phase(
    file: &Path,
    spec: &WalkingFile,
    model: Arc<Model>,
    log: &EditLog,
) -> Result<(WalkingPhase, Tables), Error> {
    let feet = Feet {
        right: spec.walking.right_foot.clone(),
        left: spec.walking.left_foot.clone(),
    };
    let bad = |e: String| invalid(file, e);
    check_mirrors(&model, log).map_err(bad)?;
    let opts = options(file, spec, &model, log)?;
    let mut dynamics = walking::dynamics(model.clone(), &feet).map_err(|e| bad(e.to_string()))?;
    if let Some(met) = metabolics_model(spec, &model).map_err(bad)? {
        dynamics = dynamics
            .with_metabolics(met)
            .map_err(|e| bad(e.to_string()))?;
    }
    let fwd = model.coordinate_index(&opts.forward).ok_or_else(|| {
        let gone = log.gone("coordinate", &opts.forward);
        bad(format!(
            "walking.forward: no coordinate '{}'{gone}",
            opts.forward
        ))
    })?;
    let fwd_value = format!("{}/value", dynamics.coordinate_path(fwd));
    let mut goals = Vec::new();
    let mut tables = Vec::new();
    for (k, g) in spec.goals.iter().enumerate() {
        let key = format!("goal #{}", k + 1);
        goals.push(match g {
            GoalSpec::Effort {
                weight,
                exponent,
                divide_by_displacement,
            } => {
                let p = if *exponent == 3 {
                    Exponent::Three
                } else {
                    Exponent::Two
                };
                let e = walking::effort_goal(&dynamics, *weight, p);
                if *divide_by_displacement {
                    e.divided_by_displacement(&fwd_value)
                } else {
                    e
                }
            }
            GoalSpec::Acceleration { weight } => walking::acceleration_goal(&dynamics, *weight),
            GoalSpec::Metabolic {
                weight,
                per,
                per_kg,
                ..
            } => {
                let c = if *per_kg {
                    1.0 / model.skeleton.total_mass()
                } else {
                    1.0
                };
                let rate = vec![(MuscleDriven::METABOLIC_RATE.to_string(), c)];
                let g = match per {
                    MetabolicPer::Total => Goal::output_integral(*weight, rate),
                    MetabolicPer::Time => {
                        Goal::output_integral(*weight, rate).divided_by_duration()
                    }
                    MetabolicPer::Distance => {
                        Goal::output_integral(*weight, rate).divided_by_displacement(&fwd_value)
                    }
                };
                g.named("metabolic")
            }
            GoalSpec::StateTracking {
                weight,
                reference,
                lowpass_hz,
            } => {
                let raw = read_table(file, reference, &format!("{key} reference"))?;
                let r = walking::filtered_reference(&dynamics, &raw, *lowpass_hz)
                    .map_err(|e| bad(format!("{key}: {e}")))?;
                tables.push(("reference", r.clone()));
                Goal::state_tracking(*weight, r).named("state_tracking")
            }
            GoalSpec::ContactTracking { weight, reference } => {
                let grf = read_table(file, reference, &format!("{key} reference"))?;
                tables.push(("grf_reference", grf.clone()));
                let w = model.skeleton.total_mass() * 9.80665;
                walking::grf_goal(*weight, grf, 1.0 / w)
            }
        });
    }
    let mut phase = walking::base_phase(&spec.name, dynamics, &opts).map_err(bad)?;
    let (t0, tf) = match (spec.study.kind, spec.problem.final_time) {
        (_, Some(TimeSpec::Fixed(t))) => (Bounds::fixed(0.0), Bounds::fixed(t)),
        (_, Some(TimeSpec::Range([lo, hi]))) => (Bounds::fixed(0.0), Bounds::new(lo, hi)),
        (WalkingKind::Track, None) => {
            let r = &tables
                .iter()
                .find(|t| t.0 == "reference")
                .expect("validated")
                .1;
            let last = r.time[r.time.len() - 1];
            (Bounds::fixed(r.time[0]), Bounds::fixed(last))
        }
        (WalkingKind::Predict, None) => unreachable!("validated"),
    };
    phase = phase.time(t0, tf);
    for g in goals {
        phase = phase.goal(g);
    }
    if let Some(speed) = spec.problem.speed {
        phase = phase.constraint(Constraint::AverageSpeed {
            state: fwd_value,
            speed,
        });
    }
    Ok((phase, tables))
}

fn settings(spec: &WalkingFile) -> CollocationSettings {
    CollocationSettings {
        scheme: spec.problem.transcription,
        mesh: MeshSpec::Uniform(spec.problem.intervals),
        midpoint_controls: spec.problem.midpoint_controls,
        ..CollocationSettings::default()
    }
}

/// Everything short of solving: load the model, resolve every name and transcribe.
pub fn check(file: &Path, spec: &WalkingFile) -> Result<(), Error> {
    let (model, log) = load_model(file, spec)?;
    let (phase, _) = phase(file, spec, Arc::new(model), &log)?;
    let settings = settings(spec);
    Collocation::new(Ocp::new(phase), settings)?;
    Ok(())
}

/// Solve a walking file and write the run directory (`problem.toml` is written by the
/// caller's generic path: here `source_text`).
pub fn run(
    file: &Path,
    spec: &WalkingFile,
    source_text: &str,
    out_dir: &Path,
    observer: &mut dyn Observe,
    stop: StopFlag,
) -> Result<RunOutcome, Error> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    write_file(&out_dir.join("problem.toml"), source_text.as_bytes())?;
    let (model, log) = load_model(file, spec)?;
    let edited = write_edited_model(&model, &log, spec, out_dir)?;
    let (phase, tables) = phase(file, spec, Arc::new(model), &log)?;
    let settings = settings(spec);
    let mut nlp = Collocation::new(Ocp::new(phase), settings)?;
    if let Some(g) = &spec.guess.file {
        let t = read_table(file, g, "guess.file")?;
        nlp.set_guess_trajectory(&t)?;
    } else if let Some((_, r)) = tables.iter().find(|t| t.0 == "reference") {
        nlp.set_guess_trajectory(r)?;
    } else if let (Some(_), Some(t)) = (spec.problem.speed, final_time_guess(spec)) {
        let nq = nlp.dynamics().model().nq();
        let base: Vec<f64> = nlp.phase().states[..nq].iter().map(|s| s.guess()).collect();
        let ramp = walking_guess(nlp.dynamics(), &base, &spec.walking.forward, t);
        if let Some(r) = ramp {
            nlp.set_guess_trajectory(&r)?;
        }
    }
    for (name, t) in &tables {
        write_file(
            &out_dir.join(format!("{name}.sto")),
            t.to_sto(name).as_bytes(),
        )?;
    }
    let mut ipopt = spec.solver.ipopt.clone();
    ipopt.log_file = Some(out_dir.join("solver.log"));
    let mut history = History::new(observer);
    let sol = IpoptSolver::new(ipopt)
        .with_stop_flag(stop)
        .solve(&mut nlp, &mut history);
    let written = write_file(&out_dir.join("iterations.csv"), history.to_csv().as_bytes());
    let outcome = write_outputs(&mut nlp, sol?, spec, out_dir, edited.as_ref());
    written?;
    outcome
}

/// Middle of the final-time range (or the fixed final time).
fn final_time_guess(spec: &WalkingFile) -> Option<f64> {
    match spec.problem.final_time? {
        TimeSpec::Fixed(t) => Some(t),
        TimeSpec::Range([lo, hi]) => Some(0.5 * (lo + hi)),
    }
}

/// With `[[model.edit]]`s, the edited model as `model.toml` in the run directory (what was
/// solved; the plots draw it) and the edit log; `None` without edits or when the model-file
/// format cannot hold the model (polynomial paths).
fn write_edited_model(
    model: &Model,
    log: &EditLog,
    spec: &WalkingFile,
    out_dir: &Path,
) -> Result<Option<(PathBuf, Vec<String>)>, Error> {
    if spec.model.edits.is_empty() {
        return Ok(None);
    }
    let header = format!(
        "{} after the [[model.edit]] tables of problem '{}'",
        spec.model.file.display(),
        spec.name
    );
    let Ok(text) = crate::model::file::to_toml(model, &header) else {
        return Ok(None);
    };
    let path = out_dir.join("model.toml");
    write_file(&path, text.as_bytes())?;
    let path = std::fs::canonicalize(&path).unwrap_or(path);
    Ok(Some((path, log.notes.clone())))
}

fn write_outputs(
    nlp: &mut Collocation<MuscleDriven, NoTerms>,
    sol: crate::nlp::NlpSolution,
    spec: &WalkingFile,
    out_dir: &Path,
    edited: Option<&(PathBuf, Vec<String>)>,
) -> Result<RunOutcome, Error> {
    let out = nlp.solution(sol, 10);
    let traj = &out.phases[0];
    write_file(
        &out_dir.join("solution.sto"),
        traj.to_sto(&spec.name).as_bytes(),
    )?;
    write_file(&out_dir.join("solution.csv"), traj.to_csv().as_bytes())?;
    let grf = walking::grf_table(nlp.dynamics(), traj);
    write_file(&out_dir.join("grf.sto"), grf.to_sto("grf").as_bytes())?;
    if let Some(met) = walking::metabolics_table(nlp.dynamics(), traj) {
        write_file(
            &out_dir.join("metabolics.sto"),
            met.to_sto("metabolics").as_bytes(),
        )?;
    }
    let mut summary = out.summary(&*nlp as &dyn Nlp);
    summary["problem"] = spec.name.clone().into();
    summary["study"] = match spec.study.kind {
        WalkingKind::Track => "track",
        WalkingKind::Predict => "predict",
    }
    .into();
    summary["final_time"] = nlp.times_of(&out.nlp.x).1.into();
    summary["versions"] = versions();
    if let Some((path, notes)) = edited {
        summary["model_file"] = path.display().to_string().into();
        summary["model_edit_notes"] = notes.clone().into();
    }
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    write_file(&out_dir.join("summary.json"), text.as_bytes())?;
    Ok(RunOutcome::from_nlp(&out.nlp))
}
