//! Everything [`plot_run_dir`] draws, read back from the files of a run directory.

use super::columns::{classify, looks_translational, Quantity};
use super::figure::{Figure, Line, LineStyle, Panel, PanelGrid};
use super::history::IterationsFigure;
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
    fn find(dir: &Path, problem: &str, doc: &toml::Table) -> Self {
        if let Ok(p) = crate::spec::parse(problem, Path::new("problem.toml")) {
            use crate::spec::ModelSpec;
            let lengths = p.model.link_lengths().unwrap_or([1.0, 1.0]);
            return RunModel::Builtin(match &p.model {
                ModelSpec::Pendulum(m) => Linkage::Pendulum(m.length),
                ModelSpec::Acrobot(_) => Linkage::Hanging(lengths),
                _ => Linkage::Planar(lengths),
            });
        }
        let Some(path) = find_model_path(dir, problem, doc) else {
            return RunModel::Unknown("the run names no model".into());
        };
        #[cfg(feature = "osim")]
        match crate::model::import::osim::load_osim(&path) {
            Ok(m) => RunModel::Osim(Box::new(m)),
            Err(e) => RunModel::Unknown(e.to_string()),
        }
        #[cfg(not(feature = "osim"))]
        RunModel::Unknown(format!("{}: built without OpenSim import", path.display()))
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
        let view = match self {
            RunModel::Builtin(Linkage::Planar(_)) => "top view (x–y plane)",
            _ => "sagittal view (x anterior →, frames spread along x)",
        };
        Ok(StickFigure {
            title: format!("{title}: stick figures, {view}"),
            frames,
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
        toml::Value::String(s) if s.ends_with(".osim") || s.ends_with(".osim.xml") => {
            Some(s.clone())
        }
        toml::Value::Table(t) => t.values().find_map(model_string),
        _ => None,
    }
}

/// The time-series figures of a solution (stems `coordinates`, `speeds`, `muscles`,
/// `controls`; empty ones left out), the reference dashed where its columns match by name.
/// `rotational(coordinate)` decides degrees (values and speeds of rotational coordinates are
/// shown in deg and deg/s).
pub fn time_series_figures(
    title: &str,
    sol: &Trajectory,
    reference: Option<&Trajectory>,
    rotational: &dyn Fn(&str) -> bool,
) -> Vec<(&'static str, PanelGrid)> {
    let in_rad = |t: &Trajectory| {
        let mut t = t.clone();
        t.convert_degrees(|l| {
            let c = classify(l);
            matches!(c.quantity, Quantity::Value | Quantity::Speed) && rotational(&c.name)
        });
        t
    };
    let sol = in_rad(sol);
    let reference = reference.map(in_rad);
    let mut coords = Vec::new();
    let mut speeds = Vec::new();
    let mut muscles: Vec<Panel> = Vec::new();
    let mut controls = Vec::new();
    let activated: Vec<String> = sol
        .labels
        .iter()
        .map(|l| classify(l))
        .filter(|c| c.quantity == Quantity::Activation)
        .map(|c| c.name)
        .collect();
    for (k, label) in sol.labels.iter().enumerate() {
        let col = classify(label);
        let rot =
            matches!(col.quantity, Quantity::Value | Quantity::Speed) && rotational(&col.name);
        let scale = if rot {
            180.0 / std::f64::consts::PI
        } else {
            1.0
        };
        let ours = line("solution", &sol, k, scale, LineStyle::Solid, 0);
        let theirs = reference
            .as_ref()
            .and_then(|r| matching(r, &col.name, &col.quantity))
            .map(|(r, c)| line("reference", r, c, scale, LineStyle::Dashed, 1));
        let panel = |y_label: &str, lines: Vec<Line>| Panel {
            title: col.name.clone(),
            x_label: "time (s)".into(),
            y_label: y_label.into(),
            log_y: false,
            lines,
        };
        let lines: Vec<Line> = std::iter::once(ours).chain(theirs).collect();
        match col.quantity {
            Quantity::Value => coords.push(panel(
                if rot { "angle (deg)" } else { "position (m)" },
                lines,
            )),
            Quantity::Speed => speeds.push(panel(
                if rot { "speed (deg/s)" } else { "speed (m/s)" },
                lines,
            )),
            Quantity::Activation | Quantity::Control if activated.contains(&col.name) => {
                let name = if col.quantity == Quantity::Activation {
                    "activation"
                } else {
                    "excitation"
                };
                let mut lines = lines;
                lines[0].name = name.into();
                lines[0].color = if col.quantity == Quantity::Activation {
                    0
                } else {
                    2
                };
                if let Some(r) = lines.get_mut(1) {
                    r.name = format!("reference {name}");
                }
                match muscles
                    .iter_mut()
                    .find(|p| p.title == muscle_title(&col.name))
                {
                    Some(p) => p.lines.extend(lines),
                    None => {
                        let mut p = panel("activation, excitation (0–1)", lines);
                        p.title = muscle_title(&col.name);
                        muscles.push(p);
                    }
                }
            }
            Quantity::Control => {
                let unit = if col.name == "torque" {
                    "torque (N·m)"
                } else {
                    "control (model units)"
                };
                controls.push(panel(unit, lines));
            }
            _ => {}
        }
    }
    let grid = |what: &str, panels: Vec<Panel>| PanelGrid {
        title: format!("{title}: {what}"),
        columns: grid_columns(panels.len()),
        panels,
    };
    let with_ref = if reference.is_some() {
        " (dashed: reference)"
    } else {
        ""
    };
    [
        (
            "coordinates",
            grid(&format!("coordinates{with_ref}"), coords),
        ),
        ("speeds", grid(&format!("speeds{with_ref}"), speeds)),
        (
            "muscles",
            grid("muscle activations and excitations", muscles),
        ),
        ("controls", grid("controls", controls)),
    ]
    .into_iter()
    .filter(|(_, g)| !g.panels.is_empty())
    .collect()
}

fn muscle_title(name: &str) -> String {
    if name.chars().all(|c| c.is_ascii_digit()) {
        format!("muscle {name}")
    } else {
        name.to_string()
    }
}

fn grid_columns(n: usize) -> usize {
    match n {
        0..=3 => n.max(1),
        4 => 2,
        5..=9 => 3,
        _ => 4,
    }
}

/// The column of `t` holding `quantity` of `name` (any naming).
fn matching<'a>(
    t: &'a Trajectory,
    name: &str,
    quantity: &Quantity,
) -> Option<(&'a Trajectory, usize)> {
    let c = t.labels.iter().position(|l| {
        let c = classify(l);
        c.name == name && c.quantity == *quantity
    })?;
    Some((t, c))
}

fn line(
    name: &str,
    t: &Trajectory,
    col: usize,
    scale: f64,
    style: LineStyle,
    color: usize,
) -> Line {
    Line {
        name: name.to_string(),
        points: t
            .time
            .iter()
            .zip(&t.values)
            .map(|(x, r)| (*x, r[col] * scale))
            .collect(),
        style,
        color,
    }
}

/// `ground_force_r_vy` → `ground_force_r_vy: right, vertical`.
fn grf_title(label: &str) -> String {
    let side = if label.contains("_r_") {
        "right, "
    } else if label.contains("_l_") {
        "left, "
    } else {
        ""
    };
    let axis = match &label[label.len().saturating_sub(2)..] {
        "vx" => "fore-aft (x)",
        "vy" => "vertical (y)",
        _ => "medio-lateral (z)",
    };
    format!("{label}: {side}{axis}")
}

/// Ground reaction forces (`*_force_*_vx|vy|vz` columns that are not all zero).
fn grf_figure(
    title: &str,
    grf: &Trajectory,
    reference: Option<&Trajectory>,
) -> Result<PanelGrid, PlotError> {
    let is_force =
        |l: &str| l.contains("force") && ["_vx", "_vy", "_vz"].iter().any(|s| l.ends_with(s));
    let mut panels = Vec::new();
    for (k, label) in grf.labels.iter().enumerate() {
        let ours = line("solution", grf, k, 1.0, LineStyle::Solid, 0);
        let theirs = reference.and_then(|r| {
            r.labels
                .iter()
                .position(|l| l == label)
                .map(|c| line("reference", r, c, 1.0, LineStyle::Dashed, 1))
        });
        let lines: Vec<Line> = std::iter::once(ours).chain(theirs).collect();
        let zero = lines.iter().all(|l| l.points.iter().all(|p| p.1 == 0.0));
        if is_force(label) && !zero {
            panels.push(Panel {
                title: grf_title(label),
                x_label: "time (s)".into(),
                y_label: "force (N)".into(),
                log_y: false,
                lines,
            });
        }
    }
    if panels.is_empty() {
        return Err(PlotError::Data {
            plot: "grf".into(),
            message: "grf.sto has no non-zero *_force_*_v[xyz] column".into(),
        });
    }
    let with_ref = if reference.is_some() {
        " (dashed: reference)"
    } else {
        ""
    };
    Ok(PanelGrid {
        title: format!("{title}: ground reaction forces{with_ref}"),
        columns: grid_columns(panels.len()),
        panels,
    })
}
