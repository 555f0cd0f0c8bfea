//! The `sinew` command line: thin on purpose (parse → spec::load → tools::run → report).
//!
//! Exit codes: 0 solved; 2 bad input (problem file, options); 3 the solver did not converge
//! (results from the best iterate are written all the same); 1 anything else (I/O).

use clap::{Parser, Subcommand};
use sinew::observe::{ProgressLine, StopFlag};
use sinew::spec::Override;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(name = "sinew", version = &*Box::leak(version().into_boxed_str()), about = "Trajectory optimisation and predictive simulation of musculoskeletal systems")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a problem file and write results into a run directory.
    Solve {
        /// The problem file (TOML).
        file: PathBuf,
        /// Output directory (default: runs/<name>-<UTC timestamp>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a value of the problem file before it is read, e.g.
        /// `--set problem.intervals=50`, `--set solver.ipopt.tol=1e-6`,
        /// `--set 'cost.goal=[3.14, 0]'` (repeatable; the value is TOML, bare words are strings).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
        set: Vec<Override>,
    },
    /// Validate a problem file without solving.
    Check {
        /// The problem file (TOML).
        file: PathBuf,
        /// Override a value before checking (as for `solve`).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
        set: Vec<Override>,
    },
    /// Regenerate the plots of a run directory (SVG and PNG into <run-dir>/plots/).
    Plot {
        /// The run directory written by `sinew solve`.
        run_dir: PathBuf,
    },
    /// Inverse dynamics from an OpenSim InverseDynamicsTool setup file (model, coordinates,
    /// external loads, time range, low-pass cutoff); writes the generalised forces `.sto`.
    Id {
        /// The setup file (e.g. walk_Setup_ID.xml).
        #[arg(long)]
        setup: PathBuf,
        /// Output directory (default: the setup's results_directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Computed Muscle Control from an OpenSim CMCTool setup file (model, reserves, tasks,
    /// control constraints, external loads, desired kinematics); writes states, controls,
    /// actuation forces, position errors and a summary.
    Cmc {
        /// The setup file (e.g. walk_Setup_CMC.xml).
        #[arg(long)]
        setup: PathBuf,
        /// Output directory (default: the setup's results_directory).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not print a line per control interval.
        #[arg(long)]
        quiet: bool,
    },
    /// Work with musculoskeletal model files (OpenSim .osim or sinew .toml).
    Model {
        #[command(subcommand)]
        command: ModelCommand,
    },
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Bodies, joints, coordinates, muscles, contacts, actuators and import warnings.
    Inspect {
        /// The model file (.osim, or .toml for a sinew model file).
        model: PathBuf,
        /// Apply the `[[model.edit]]` tables of this file (a problem file or edits only) first.
        #[arg(long)]
        edit: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Muscle lengths, moment arms and inverse dynamics (gravity only) for each row of a states file.
    Eval {
        /// The model file (.osim, or .toml for a sinew model file).
        model: PathBuf,
        /// States: .sto, .mot or .csv with coordinate values (optional /speed, /accel columns).
        #[arg(long)]
        states: PathBuf,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
        /// Apply the `[[model.edit]]` tables of this file (a problem file or edits only) first.
        #[arg(long)]
        edit: Option<PathBuf>,
    },
    /// Convert a model (.osim or .toml) to a sinew model file (.toml) that loads to the same numbers.
    Convert {
        /// Input model.
        input: PathBuf,
        /// Output .toml.
        output: PathBuf,
        /// Apply the `[[model.edit]]` tables of this file (a problem file or edits only) first.
        #[arg(long)]
        edit: Option<PathBuf>,
    },
}

fn version() -> String {
    #[cfg(feature = "ipopt")]
    return format!(
        "{} (Ipopt {})",
        env!("CARGO_PKG_VERSION"),
        sinew::backends::ipopt::ipopt_version()
    );
    #[cfg(not(feature = "ipopt"))]
    format!("{} (built without Ipopt)", env!("CARGO_PKG_VERSION"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { file, set } if is_cmc(&file) => check_cmc(&file, &set),
        Command::Check { file, set } if is_walking(&file) => check_walking(&file, &set),
        Command::Check { file, set } if is_analysis(&file) => check_analysis(&file, &set),
        Command::Check { file, set } => match sinew::spec::load_with(&file, &set) {
            Ok((p, _)) => {
                println!("{}: ok ({})", file.display(), p.name);
                ExitCode::SUCCESS
            }
            Err(e) => fail(2, &e),
        },
        Command::Solve { file, out, set } => solve(&file, out, &set),
        Command::Model { command } => model_command(command),
        Command::Plot { run_dir } => plot(&run_dir, true),
        Command::Id { setup, out } => inverse_dynamics(&setup, out),
        Command::Cmc { setup, out, quiet } => cmc(&setup, out, quiet),
    }
}

#[cfg(feature = "osim")]
fn inverse_dynamics(setup: &Path, out: Option<PathBuf>) -> ExitCode {
    use sinew::tools::inverse_dynamics::setup::{run_setup, IdSetup};
    let out = match out {
        Some(o) => o,
        None => match IdSetup::read(setup) {
            Ok(s) => s.results_directory,
            Err(e) => return fail(2, &e),
        },
    };
    match run_setup(setup, &out) {
        Ok(path) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail(2, &e),
    }
}

/// Exit 0 when the run reached the final time, 3 when it stopped early (outputs hold the
/// rows computed before), 2 for bad input.
#[cfg(feature = "osim")]
fn cmc(setup: &Path, out: Option<PathBuf>, quiet: bool) -> ExitCode {
    cmc_outcome(sinew::tools::cmc::tool::run_setup(
        setup,
        out.as_deref(),
        !quiet,
    ))
}

/// Whether `file` is a CMC study (`[study] kind = "cmc"`).
fn is_cmc(file: &Path) -> bool {
    let source = std::fs::read_to_string(file).unwrap_or_default();
    sinew::spec::study_kind(&source).as_deref() == Some("cmc")
}

#[cfg(feature = "osim")]
fn check_cmc(file: &Path, set: &[Override]) -> ExitCode {
    let r = sinew::spec::cmc::load_with(file, set)
        .map_err(|e| e.to_string())
        .and_then(|(spec, _)| {
            sinew::tools::cmc::tool::check(&spec.resolved(file))
                .map(|()| spec)
                .map_err(|e| e.to_string())
        });
    match r {
        Ok(spec) => {
            println!("{}: ok ({})", file.display(), spec.name);
            ExitCode::SUCCESS
        }
        Err(e) => fail(2, &e),
    }
}

/// A CMC study: the resolved file as `problem.toml`, then the run's outputs and plots.
#[cfg(feature = "osim")]
fn solve_cmc(file: &Path, out: Option<PathBuf>, set: &[Override]) -> ExitCode {
    let (spec, text) = match sinew::spec::cmc::load_with(file, set) {
        Ok(p) => p,
        Err(e) => return fail(2, &e),
    };
    let out = out.unwrap_or_else(|| default_run_dir(&spec.name));
    if let Err(e) = sinew::tools::cmc::tool::check(&spec.resolved(file)) {
        return fail(2, &e);
    }
    eprintln!(
        "sinew: solving {} ({}) -> {}",
        file.display(),
        spec.name,
        out.display()
    );
    let written = std::fs::create_dir_all(&out)
        .and_then(|()| std::fs::write(out.join("problem.toml"), &text));
    if let Err(e) = written {
        return fail(1, &format!("{}: {e}", out.display()));
    }
    cmc_outcome(sinew::tools::cmc::tool::run_spec(
        &spec.resolved(file),
        Some(&out),
        true,
    ))
}

#[cfg(not(feature = "osim"))]
fn check_cmc(_file: &Path, _set: &[Override]) -> ExitCode {
    fail(2, &"CMC studies need OpenSim import (feature `osim`)")
}

#[cfg(not(feature = "osim"))]
fn solve_cmc(_file: &Path, _out: Option<PathBuf>, _set: &[Override]) -> ExitCode {
    fail(2, &"CMC studies need OpenSim import (feature `osim`)")
}

#[cfg(feature = "osim")]
fn cmc_outcome(
    r: Result<sinew::tools::cmc::tool::CmcRun, sinew::tools::cmc::CmcError>,
) -> ExitCode {
    match r {
        Ok(run) => {
            for p in &run.files {
                println!("wrote {}", p.display());
            }
            eprintln!(
                "sinew cmc: {} intervals in {:.2} s (+ {:.2} s setup)",
                run.result.intervals.len(),
                run.result.seconds,
                run.setup_seconds
            );
            if !run.correlations.is_empty() {
                let n = run.correlations.len() as f64;
                let mean = run.correlations.iter().map(|m| m.r).sum::<f64>() / n;
                eprintln!(
                    "sinew cmc: excitation correlation with the reference: mean r = {mean:.3}"
                );
            }
            match &run.result.failure {
                None => ExitCode::SUCCESS,
                Some(f) => {
                    eprintln!("error: CMC stopped at t = {:.4} s: {}", f.time, f.cause);
                    ExitCode::from(3)
                }
            }
        }
        Err(e) => fail(2, &e),
    }
}

#[cfg(not(feature = "osim"))]
fn cmc(_setup: &Path, _out: Option<PathBuf>, _quiet: bool) -> ExitCode {
    fail(2, &"`sinew cmc` needs OpenSim import (feature `osim`)")
}

#[cfg(not(feature = "osim"))]
fn inverse_dynamics(_setup: &Path, _out: Option<PathBuf>) -> ExitCode {
    fail(2, &"`sinew id` needs OpenSim import (feature `osim`)")
}

/// Load a model file by extension: `.toml` is a sinew model file, anything else `.osim`.
#[cfg(feature = "osim")]
fn load_model(path: &Path) -> Result<sinew::model::Model, String> {
    if path.extension().is_some_and(|e| e == "toml") {
        sinew::model::file::load(path).map_err(|e| e.to_string())
    } else {
        sinew::model::import::osim::load_osim(path).map_err(|e| e.to_string())
    }
}

/// [`load_model`], then the `[[model.edit]]` tables of `edit` (notes printed to stderr).
#[cfg(feature = "osim")]
fn load_edited(path: &Path, edit: Option<&Path>) -> Result<sinew::model::Model, String> {
    let mut m = load_model(path)?;
    if let Some(file) = edit {
        let edits = sinew::spec::model_edit::load_edits(file).map_err(|e| e.to_string())?;
        let log = sinew::spec::model_edit::apply_edits(&mut m, &edits)
            .map_err(|e| format!("{}: {e}", file.display()))?;
        for n in &log.notes {
            eprintln!("sinew: {n}");
        }
    }
    Ok(m)
}

#[cfg(feature = "osim")]
fn model_command(command: ModelCommand) -> ExitCode {
    use sinew::tools::model_report::{eval_header, evaluate, summarize};
    match command {
        ModelCommand::Convert {
            input,
            output,
            edit,
        } => {
            let m = match load_edited(&input, edit.as_deref()) {
                Ok(m) => m,
                Err(e) => return fail(2, &e),
            };
            let mut header = format!("sinew model file converted from {}", input.display());
            if let Some(e) = &edit {
                header.push_str(&format!(
                    ", edited by the [[model.edit]] tables of {}",
                    e.display()
                ));
            }
            for w in &m.warnings {
                header.push_str(&format!("\nimport warning: {}", w.replace('\n', " ")));
            }
            if let Err(e) = sinew::model::file::write(&m, &output, &header) {
                return fail(1, &e);
            }
            eprintln!("sinew: wrote {}", output.display());
            ExitCode::SUCCESS
        }
        ModelCommand::Inspect { model, json, edit } => {
            let m = match load_edited(&model, edit.as_deref()) {
                Ok(m) => m,
                Err(e) => return fail(2, &e),
            };
            let s = summarize(&m);
            if json {
                match serde_json::to_string_pretty(&s) {
                    Ok(t) => println!("{t}"),
                    Err(e) => return fail(1, &e),
                }
            } else {
                print!("{s}");
            }
            ExitCode::SUCCESS
        }
        ModelCommand::Eval {
            model,
            states,
            out,
            edit,
        } => {
            let m = match load_edited(&model, edit.as_deref()) {
                Ok(m) => m,
                Err(e) => return fail(2, &e),
            };
            let t = match sinew::trajectory::storage::read(&states) {
                Ok(t) => t,
                Err(e) => return fail(2, &e),
            };
            let rows = match evaluate(&m, &t, &states.display().to_string()) {
                Ok(r) => r,
                Err(e) => return fail(2, &e),
            };
            let mut text = eval_header(&m).join(",");
            text.push('\n');
            for r in &rows {
                let line: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
                text.push_str(&line.join(","));
                text.push('\n');
            }
            if let Err(e) = sinew::trajectory::write_atomic(&out, text.as_bytes()) {
                return fail(1, &format!("{}: {e}", out.display()));
            }
            eprintln!("sinew: {} rows -> {}", rows.len(), out.display());
            ExitCode::SUCCESS
        }
    }
}

#[cfg(not(feature = "osim"))]
fn model_command(_command: ModelCommand) -> ExitCode {
    fail(
        2,
        &"this sinew was built without OpenSim import (feature `osim`)",
    )
}

/// Write the plots of `dir`; failures are warnings. With `strict`, an unusable directory
/// is bad input (exit 2).
#[cfg(feature = "plot")]
fn plot(dir: &Path, strict: bool) -> ExitCode {
    match sinew::plot::plot_run_dir(dir) {
        Ok(r) => {
            for w in &r.warnings {
                eprintln!("sinew: warning: plot skipped: {w}");
            }
            let n = r.written.len() / 2;
            eprintln!(
                "sinew: {n} plots (SVG + PNG) in {}",
                dir.join("plots").display()
            );
            ExitCode::SUCCESS
        }
        Err(e) if strict => fail(2, &e),
        Err(e) => {
            eprintln!("sinew: warning: no plots: {e}");
            ExitCode::SUCCESS
        }
    }
}

#[cfg(not(feature = "plot"))]
fn plot(_dir: &Path, strict: bool) -> ExitCode {
    if strict {
        return fail(2, &"this sinew was built without plots (feature `plot`)");
    }
    ExitCode::SUCCESS
}

/// Record where the run came from in `summary.json` (`source_file`, `overrides`, and
/// `model_file` when the problem names an `.osim` model), so plots and readers can find the
/// model without the original directory layout.
fn annotate_summary(out: &Path, file: &Path, set: &[Override], resolved: &str) {
    let path = out.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return;
    };
    let Ok(mut v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return;
    };
    let abs = std::path::absolute(file).unwrap_or_else(|_| file.to_path_buf());
    v["source_file"] = abs.display().to_string().into();
    v["overrides"] = set
        .iter()
        .map(|o| o.text.clone())
        .collect::<Vec<_>>()
        .into();
    #[cfg(feature = "plot")]
    {
        let doc: toml::Table = resolved.parse().unwrap_or_default();
        if let Some(m) = sinew::plot::find_model_path(out, resolved, &doc) {
            v["model_file"] = std::path::absolute(&m)
                .unwrap_or(m)
                .display()
                .to_string()
                .into();
        }
    }
    #[cfg(not(feature = "plot"))]
    let _ = resolved;
    let text = serde_json::to_string_pretty(&v).unwrap_or_default() + "\n";
    if let Err(e) = sinew::trajectory::write_atomic(&path, text.as_bytes()) {
        eprintln!("sinew: warning: {}: {e}", path.display());
    }
}

fn parse_override(s: &str) -> Result<Override, String> {
    s.parse()
}

fn fail(code: u8, e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(code)
}

fn default_run_dir(name: &str) -> PathBuf {
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .replace([':', '-'], "");
    PathBuf::from("runs").join(format!("{name}-{}", stamp.trim_end_matches('Z')))
}

/// Announce a solve and install the handler that stops it cleanly on Ctrl-C, SIGTERM or
/// SIGHUP.
fn start(file: &Path, name: &str, out: &Path) -> StopFlag {
    let stop = StopFlag::new();
    let handler_flag = stop.clone();
    let _ = ctrlc::set_handler(move || {
        eprintln!("\nsinew: stopping after this iteration (interrupted); results will be written");
        handler_flag.raise();
    });
    eprintln!(
        "sinew: solving {} ({name}) -> {}",
        file.display(),
        out.display()
    );
    stop
}

fn solve(file: &Path, out: Option<PathBuf>, set: &[Override]) -> ExitCode {
    if is_cmc(file) {
        return solve_cmc(file, out, set);
    }
    if is_walking(file) {
        return solve_walking(file, out, set);
    }
    if is_analysis(file) {
        return solve_analysis(file, out, set);
    }
    let (problem, text) = match sinew::spec::load_with(file, set) {
        Ok(p) => p,
        Err(e) => return fail(2, &e),
    };
    let out = out.unwrap_or_else(|| default_run_dir(&problem.name));
    let stop = start(file, &problem.name, &out);
    let mut progress = ProgressLine::new(std::io::stderr());
    let r = sinew::tools::run(&problem, &text, &out, &mut progress, stop);
    finish(r, &out, file, set, &text)
}

#[cfg(feature = "ipopt")]
fn solve_walking(file: &Path, out: Option<PathBuf>, set: &[Override]) -> ExitCode {
    let (spec, text) = match sinew::spec::load_walking_with(file, set) {
        Ok(p) => p,
        Err(e) => return fail(2, &e),
    };
    let out = out.unwrap_or_else(|| default_run_dir(&spec.name));
    let stop = start(file, &spec.name, &out);
    let mut progress = ProgressLine::new(std::io::stderr());
    let r = sinew::tools::walking_study::run(file, &spec, &text, &out, &mut progress, stop);
    finish(r, &out, file, set, &text)
}

/// Annotate and plot the run directory, print the outcome and choose the exit code
/// (0 solved, 3 not converged but results written, 2 bad input, 1 other).
fn finish(
    result: Result<sinew::tools::RunOutcome, sinew::Error>,
    out: &Path,
    file: &Path,
    set: &[Override],
    text: &str,
) -> ExitCode {
    if out.join("summary.json").is_file() {
        annotate_summary(out, file, set, text);
    }
    if out.is_dir() && !plots_disabled(text) {
        let _ = plot(out, false);
    }
    match result {
        Ok(s) => {
            eprintln!(
                "sinew: {} after {} iterations, objective {:.8e}, max violation {:.2e}, {:.3} s",
                s.status, s.iterations, s.objective, s.violation, s.total_s
            );
            if let Some(m) = &s.message {
                eprintln!("sinew: {m}");
            }
            eprintln!("sinew: results in {}", out.display());
            if s.converged {
                ExitCode::SUCCESS
            } else {
                eprintln!("sinew: not converged; files hold the best iterate");
                ExitCode::from(3)
            }
        }
        Err(e @ (sinew::Error::Spec(_) | sinew::Error::Backend(_))) => fail(2, &e),
        Err(e) => fail(1, &e),
    }
}

#[cfg(not(feature = "ipopt"))]
fn solve_walking(_file: &Path, _out: Option<PathBuf>, _set: &[Override]) -> ExitCode {
    fail(
        2,
        &"walking studies (track/predict) need Ipopt; this sinew was built without it",
    )
}

/// Whether `file` is a walking problem (`[study] kind = "track" | "predict"`).
fn is_walking(file: &Path) -> bool {
    let source = std::fs::read_to_string(file).unwrap_or_default();
    matches!(
        sinew::spec::study_kind(&source).as_deref(),
        Some("track" | "predict")
    )
}

#[cfg(feature = "ipopt")]
fn check_walking(file: &Path, set: &[Override]) -> ExitCode {
    let r = sinew::spec::load_walking_with(file, set)
        .map_err(sinew::Error::from)
        .and_then(|(spec, _)| sinew::tools::walking_study::check(file, &spec).map(|()| spec));
    match r {
        Ok(spec) => {
            println!("{}: ok ({})", file.display(), spec.name);
            ExitCode::SUCCESS
        }
        Err(e) => fail(2, &e),
    }
}

#[cfg(not(feature = "ipopt"))]
fn check_walking(_file: &Path, _set: &[Override]) -> ExitCode {
    fail(
        2,
        &"walking studies (track/predict) need Ipopt; this sinew was built without it",
    )
}

/// Whether the problem text says `[output] plots = false`.
fn plots_disabled(text: &str) -> bool {
    let doc: toml::Table = text.parse().unwrap_or_default();
    doc.get("output")
        .and_then(|o| o.get("plots"))
        .and_then(|p| p.as_bool())
        == Some(false)
}

/// Whether `file` is an analysis (`[study] kind = "inverse-dynamics" | "static-optimization"`).
fn is_analysis(file: &Path) -> bool {
    let source = std::fs::read_to_string(file).unwrap_or_default();
    matches!(
        sinew::spec::study_kind(&source).as_deref(),
        Some("inverse-dynamics" | "static-optimization")
    )
}

fn check_analysis(file: &Path, set: &[Override]) -> ExitCode {
    let r = sinew::spec::load_analysis_with(file, set)
        .map_err(sinew::Error::from)
        .and_then(|(spec, _)| sinew::tools::analysis::check(file, &spec).map(|()| spec));
    match r {
        Ok(spec) => {
            println!("{}: ok ({})", file.display(), spec.name);
            ExitCode::SUCCESS
        }
        Err(e) => fail(2, &e),
    }
}

/// Exit 0 when every frame is solved, 3 when some are not (all files written, those frames
/// marked), 2 for bad input.
fn solve_analysis(file: &Path, out: Option<PathBuf>, set: &[Override]) -> ExitCode {
    let (spec, text) = match sinew::spec::load_analysis_with(file, set) {
        Ok(p) => p,
        Err(e) => return fail(2, &e),
    };
    let out = out.unwrap_or_else(|| default_run_dir(&spec.name));
    eprintln!(
        "sinew: {} {} -> {}",
        spec.study.kind.as_str(),
        file.display(),
        out.display()
    );
    let r = sinew::tools::analysis::run(file, &spec, &text, &out);
    finish(r, &out, file, set, &text)
}
