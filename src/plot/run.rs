//! Everything [`plot_run_dir`] draws, read back from the files of a run directory.

use super::columns::looks_translational;
use super::figure::Figure;
use super::history::IterationsFigure;
use super::series::{grf_figure, time_series_figures};
use super::stick::{linkage_frames, Linkage, StickFigure, StickFrame};
use super::{PlotError, PlotReport};
use crate::trajectory::{storage, Trajectory};
use std::path::{Path, PathBuf};

/// Frames in the stick-figure sequence.
const STICK_FRAMES: usize = 10;

/// Regenerate every plot of the run directory `dir` into `dir/plots/` (see the module docs).
/// Only an unusable `dir` is an error; each plot that cannot be made is a warning.
pub fn plot_run_dir(dir: &Path) -> Result<PlotReport, PlotError> {
    if !dir.is_dir() {
        return Err(PlotError::File {
            path: dir.to_path_buf(),
            message: "not a run directory".into(),
        });
    }
    let out = dir.join("plots");
    let mut report = PlotReport::default();
    let problem = std::fs::read_to_string(dir.join("problem.toml")).unwrap_or_default();
    let doc: toml::Table = problem.parse().unwrap_or_default();
    let title = doc
        .get("name")
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .unwrap_or_else(|| {
            dir.file_name()
                .map_or("run".into(), |n| n.to_string_lossy().into())
        });
    if let Some(r) = crate::tools::cmc::plots::replot_run_dir(dir, &title) {
        return r.map(|written| PlotReport {
            written,
            warnings: Vec::new(),
        });
    }
    let summary = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
    if let Some(r) = summary.and_then(|s| super::analysis::plot_analysis(dir, &title, &s)) {
        return r;
    }
    let mut keep = |r: Result<Vec<PathBuf>, PlotError>| match r {
        Ok(files) => report.written.extend(files),
        Err(e) => report.warnings.push(e.to_string()),
    };
    let history = dir.join("iterations.csv");
    if history.is_file() {
        keep(iterations(&history, &title).and_then(|f| f.save(&out, "iterations")));
    }
    let model = RunModel::find(dir, &problem, &doc);
    let solution = read_first(dir, &["solution.sto", "solution.csv"]);
    match &solution {
        Some(Ok(sol)) => {
            let reference = read_first(dir, &["reference.sto"]).and_then(Result::ok);
            let rotational = |c: &str| model.is_rotational(c);
            for (stem, fig) in time_series_figures(&title, sol, reference.as_ref(), &rotational) {
                keep(fig.save(&out, stem));
            }
            keep(
                model
                    .stick(&title, sol)
                    .and_then(|f| f.save(&out, "stick_figure")),
            );
        }
        Some(Err(e)) => keep(Err(e.clone())),
        None => keep(Err(PlotError::File {
            path: dir.to_path_buf(),
            message: "no solution.sto or solution.csv".into(),
        })),
    }
    if let Some(grf) = read_first(dir, &["grf.sto"]) {
        let reference = read_first(dir, &["grf_reference.sto"]).and_then(Result::ok);
        keep(
            grf.and_then(|g| grf_figure(&title, &g, reference.as_ref()))
                .and_then(|f| f.save(&out, "grf")),
        );
    }
    Ok(report)
}

fn iterations(path: &Path, title: &str) -> Result<IterationsFigure, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| PlotError::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let rows = crate::observe::parse_history_csv(&text).map_err(|message| PlotError::File {
        path: path.to_path_buf(),
        message,
    })?;
    Ok(IterationsFigure::new(title, &rows))
}

/// The first of `names` that exists in `dir`, read as a storage/CSV table.
fn read_first(dir: &Path, names: &[&str]) -> Option<Result<Trajectory, PlotError>> {
    let path = names.iter().map(|n| dir.join(n)).find(|p| p.is_file())?;
    Some(storage::read(&path).map_err(|e| PlotError::File {
        path: path.clone(),
        message: e.to_string(),
    }))
}

/// The model of a run, as far as the plots need it.
enum RunModel {
    /// An OpenSim model (from the path in `summary.json` or `problem.toml`).
    #[cfg(feature = "osim")]
    Osim(Box<crate::model::Model>),
    /// A built-in linkage (all coordinates are angles).
    Builtin(Linkage),
    /// Unknown: coordinate names decide (`_tx/_ty/_tz` are translations).
    Unknown(String),
}

impl RunModel {
    /// An `.osim` model named by the run first (see [`find_model_path`]), else a built-in
    /// model of a problem file that parses.
    fn find(dir: &Path, problem: &str, doc: &toml::Table) -> Self {
        if let Some(path) = find_model_path(dir, problem, doc) {
            if path.extension().is_some_and(|e| e == "toml") {
                return match crate::model::file::load(&path) {
                    Ok(m) => RunModel::Osim(Box::new(m)),
                    Err(e) => RunModel::Unknown(e.to_string()),
                };
            }
            #[cfg(feature = "osim")]
            return match crate::model::import::osim::load_osim(&path) {
                Ok(m) => RunModel::Osim(Box::new(m)),
                Err(e) => RunModel::Unknown(e.to_string()),
            };
            #[cfg(not(feature = "osim"))]
            return RunModel::Unknown(format!("{}: built without OpenSim import", path.display()));
        }
        let Ok(p) = crate::spec::parse(problem, Path::new("problem.toml")) else {
            return RunModel::Unknown("the run names no model".into());
        };
        use crate::spec::ModelSpec;
        let lengths = p.model.link_lengths().unwrap_or([1.0, 1.0]);
        #[allow(unreachable_patterns)] // model kinds added later are not drawn as linkages
        match &p.model {
            ModelSpec::Pendulum(m) => RunModel::Builtin(Linkage::Pendulum(m.length)),
            ModelSpec::Acrobot(_) => RunModel::Builtin(Linkage::Hanging(lengths)),
            ModelSpec::Arm2(_) | ModelSpec::Arm2Muscle(_) => {
                RunModel::Builtin(Linkage::Planar(lengths))
            }
            _ => RunModel::Unknown("no linkage for this model type".into()),
        }
    }

    fn is_rotational(&self, coordinate: &str) -> bool {
        match self {
            #[cfg(feature = "osim")]
            RunModel::Osim(m) => m
                .coordinate_index(coordinate)
                .map_or(!looks_translational(coordinate), |i| {
                    m.motion_types[i] == crate::model::MotionType::Rotational
                }),
            RunModel::Builtin(_) => true,
            RunModel::Unknown(_) => !looks_translational(coordinate),
        }
    }

    fn stick(&self, title: &str, sol: &Trajectory) -> Result<StickFigure, PlotError> {
        let frames: Vec<StickFrame> = match self {
            #[cfg(feature = "osim")]
            RunModel::Osim(m) => super::stick::model_frames(m, sol, STICK_FRAMES)?,
            RunModel::Builtin(l) => linkage_frames(*l, sol, STICK_FRAMES)?,
            RunModel::Unknown(why) => {
                return Err(PlotError::Data {
                    plot: "stick_figure".into(),
                    message: format!("no model to draw ({why})"),
                })
            }
        };
        let (view, y_label) = match self {
            RunModel::Builtin(Linkage::Planar(_)) => ("top view (x–y plane)", "y (m)"),
            _ => (
                "sagittal view (x anterior →, frames spread along x)",
                "height y (m)",
            ),
        };
        Ok(StickFigure {
            title: format!("{title}: stick figures, {view}"),
            frames,
            y_label: y_label.into(),
        })
    }
}

/// The model file of a run: `summary.json`'s `model_file`, else the first string in
/// `problem.toml`'s `[model]` table that ends in `.osim` (or `.osim.xml`), relative to the
/// directory the resolved file's header names (or to the run directory).
pub fn find_model_path(dir: &Path, problem: &str, doc: &toml::Table) -> Option<PathBuf> {
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
    let from_summary = summary
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
        .and_then(|v| v.get("model_file")?.as_str().map(PathBuf::from));
    if let Some(p) = from_summary.filter(|p| p.is_file()) {
        return Some(p);
    }
    let rel = model_string(doc.get("model")?)?;
    let base = problem
        .lines()
        .find_map(|l| l.strip_prefix("# Relative paths in it are relative to: "))
        .map_or_else(|| dir.to_path_buf(), PathBuf::from);
    Some(base.join(rel))
}

fn model_string(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::String(s)
            if s.ends_with(".osim") || s.ends_with(".osim.xml") || s.ends_with(".model.toml") =>
        {
            Some(s.clone())
        }
        toml::Value::Table(t) => t.values().find_map(model_string),
        _ => None,
    }
}
