//! `study.kind = "inverse-dynamics" | "static-optimization"`: an analysis file
//! ([`crate::spec::analysis`]) → model, measured coordinates, external loads → inverse
//! dynamics ([`crate::tools::inverse_dynamics`]) → (static optimisation,
//! [`crate::tools::static_opt`]) → run directory.
//!
//! Run directory: `problem.toml` (the resolved input), the generalised forces `.sto`
//! (OpenSim's `<coordinate>_moment|_force` columns; default name `inverse_dynamics.sto` or
//! the setup's `output_gen_force_file`), `summary.json`; for static optimisation per exponent
//! `<prefix>[_p<p>]_StaticOptimization_activation.sto`, `…_force.sto` and `…_frames.csv`
//! (per-frame status — infeasible frames marked —, cost, reserve cost and peak reserve,
//! KKT residual, iterations), and with several exponents `comparison.md`/`comparison.json`.
//! Every file is written atomically; nothing is written before the inputs check out.

mod inputs;
mod so;

pub use inputs::Inputs;

use super::{versions, write_file, RunOutcome};
use crate::spec::analysis::{AnalysisFile, AnalysisKind};
use crate::tools::inverse_dynamics::{inverse_dynamics_of, kinematics, Kinematics};
use crate::Error;
use std::path::Path;
use std::time::Instant;

/// Everything short of solving: read the model, coordinates, loads and reserves and resolve
/// every name.
pub fn check(file: &Path, spec: &AnalysisFile) -> Result<(), Error> {
    let inputs = Inputs::load(file, spec)?;
    if spec.study.kind == AnalysisKind::StaticOptimization {
        so::Setup::new(file, spec, &inputs)?;
    }
    Ok(())
}

/// Run the analysis and write the run directory (`source_text`, the resolved document, is
/// copied as `problem.toml`). `converged` in the outcome means every frame was solved.
pub fn run(
    file: &Path,
    spec: &AnalysisFile,
    source_text: &str,
    out_dir: &Path,
) -> Result<RunOutcome, Error> {
    let t0 = Instant::now();
    let inputs = Inputs::load(file, spec)?;
    let setup = match spec.study.kind {
        AnalysisKind::StaticOptimization => Some(so::Setup::new(file, spec, &inputs)?),
        AnalysisKind::InverseDynamics => None,
    };
    let load_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    // One set of kinematics (q, q̇, q̈ per frame) for inverse dynamics and the SO frames.
    let kin = kinematics(&inputs.model, &inputs.coordinates, &inputs.settings)
        .map_err(|e| inputs.invalid(format!("kinematics: {e}")))?;
    let threads = setup
        .as_ref()
        .map_or_else(so::Setup::default_threads, so::Setup::threads);
    let tau = inverse_dynamics_of(&inputs.model, &kin, inputs.loads.as_ref(), threads)
        .map_err(|e| inputs.invalid(format!("inverse dynamics: {e}")))?;
    let id_s = t1.elapsed().as_secs_f64();
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    // The resolved input and the generalised forces are written by a second thread while
    // static optimisation builds its frames (formatting and fsync overlap the work).
    std::thread::scope(|sc| {
        let writer = sc.spawn(|| {
            write_file(&out_dir.join("problem.toml"), source_text.as_bytes())?;
            write_file(
                &out_dir.join(&inputs.id_file),
                tau.to_sto(&tau.name).as_bytes(),
            )
        });
        let r = finish_run(
            spec,
            &inputs,
            (&tau, &kin),
            setup,
            out_dir,
            t0,
            [load_s, id_s],
        );
        writer.join().expect("table writer panicked")?;
        r
    })
}

fn finish_run(
    spec: &AnalysisFile,
    inputs: &Inputs,
    (tau, kin): (&crate::trajectory::Trajectory, &Kinematics),
    setup: Option<so::Setup>,
    out_dir: &Path,
    t0: Instant,
    [load_s, id_s]: [f64; 2],
) -> Result<RunOutcome, Error> {
    let mut summary = serde_json::json!({
        "problem": spec.name,
        "study": spec.study.kind.as_str(),
        "model_file": std::path::absolute(&inputs.model_path).unwrap_or(inputs.model_path.clone()),
        "coordinates_file": std::path::absolute(&inputs.coordinates_path)
            .unwrap_or(inputs.coordinates_path.clone()),
        "frames": tau.time.len(),
        "time_range": [tau.time[0], tau.time[tau.time.len() - 1]],
        "lowpass_hz": inputs.settings.lowpass_cutoff,
        "id_file": inputs.id_file,
        "coordinates_not_in_file": inputs.missing_coordinates,
        "versions": versions(),
    });
    let outcome = match setup {
        None => {
            summary["seconds"] = serde_json::json!({"load": load_s, "inverse_dynamics": id_s});
            summary["peak_abs"] = peaks(tau);
            RunOutcome {
                converged: true,
                status: format!("inverse dynamics of {} frames", tau.time.len()),
                message: None,
                objective: 0.0,
                violation: 0.0,
                iterations: 0,
                total_s: t0.elapsed().as_secs_f64(),
                evaluation_s: id_s,
            }
        }
        Some(s) => s.run(
            spec,
            inputs,
            (tau, kin),
            out_dir,
            &mut summary,
            [load_s, id_s],
        )?,
    };
    summary["seconds"]["total"] = t0.elapsed().as_secs_f64().into();
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    write_file(&out_dir.join("summary.json"), text.as_bytes())?;
    Ok(RunOutcome {
        total_s: t0.elapsed().as_secs_f64(),
        ..outcome
    })
}

/// Peak |value| per column.
fn peaks(t: &crate::trajectory::Trajectory) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (j, l) in t.labels.iter().enumerate() {
        let p = t.values.iter().fold(0.0f64, |a, r| a.max(r[j].abs()));
        m.insert(l.clone(), p.into());
    }
    m.into()
}
