//! Plots of a CMC run, written into `<dir>/plots/` as SVG and PNG:
//!
//! | stem | shows |
//! |------|-------|
//! | `tracking_error` | `q_exp − q` per coordinate vs time (deg for rotations, mm for translations), with the RMS in the panel title |
//! | `excitations` | excitation per muscle vs time (0–1); a reference's (e.g. OpenSim's CMC controls) dashed, with the Pearson r in the title |
//!
//! [`replot_run_dir`] draws the same figures again from a run directory's files
//! (`<prefix>_cmc_summary.json`, `_pErr.sto`, `_controls.sto`), for `sinew plot`.

use super::compare::pearson;
use super::run::CmcResult;
use crate::plot::{Figure, Line, LineStyle, Panel, PanelGrid, PlotError};
use crate::trajectory::{storage, Trajectory};
use std::path::{Path, PathBuf};

fn panel(title: String, y_label: &str, lines: Vec<Line>) -> Panel {
    Panel {
        title,
        x_label: "time (s)".into(),
        y_label: y_label.into(),
        log_y: false,
        lines,
    }
}

fn columns(n: usize) -> usize {
    match n {
        0..=3 => n.max(1),
        4 => 2,
        5..=9 => 3,
        _ => 4,
    }
}

/// The tracking-error figure: one panel per coordinate.
pub fn tracking_figure(run: &CmcResult, title: &str) -> PanelGrid {
    let panels = run
        .coordinates
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let (scale, unit) = if run.rotational[j] {
                (180.0 / std::f64::consts::PI, "error (deg)")
            } else {
                (1e3, "error (mm)")
            };
            let points: Vec<(f64, f64)> = run
                .time
                .iter()
                .zip(&run.position_errors)
                .map(|(&t, e)| (t, e[j] * scale))
                .collect();
            let n = points.len().max(1) as f64;
            let rms = (points.iter().map(|p| p.1 * p.1).sum::<f64>() / n).sqrt();
            let line = Line {
                name: "q_exp − q".into(),
                points,
                style: LineStyle::Solid,
                color: 0,
            };
            let u = if run.rotational[j] { "°" } else { " mm" };
            panel(format!("{name} (RMS {rms:.3}{u})"), unit, vec![line])
        })
        .collect::<Vec<_>>();
    PanelGrid {
        title: format!("{title}: tracking error"),
        columns: columns(panels.len()),
        panels,
    }
}

/// The excitation figure: one panel per muscle, `reference` dashed where it has the muscle.
pub fn excitation_figure(
    run: &CmcResult,
    title: &str,
    reference: Option<&Trajectory>,
) -> PanelGrid {
    let (t0, t1) = (
        run.time.first().copied().unwrap_or(0.0),
        run.time.last().copied().unwrap_or(0.0),
    );
    let panels = run
        .muscles
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let x: Vec<f64> = run.controls.iter().map(|u| u[i]).collect();
            let mut lines = vec![Line {
                name: "sinew".into(),
                points: run.time.iter().copied().zip(x.iter().copied()).collect(),
                style: LineStyle::Solid,
                color: 0,
            }];
            let mut title = name.clone();
            if let Some((r, c)) = reference.and_then(|r| r.column_index(name).map(|c| (r, c))) {
                let points: Vec<(f64, f64)> = r
                    .time
                    .iter()
                    .zip(&r.values)
                    .filter(|(t, _)| (t0..=t1).contains(*t))
                    .map(|(&t, row)| (t, row[c]))
                    .collect();
                let mut row = vec![0.0; r.labels.len()];
                let y: Vec<f64> = run
                    .time
                    .iter()
                    .map(|&t| {
                        r.interpolate(t, &mut row);
                        row[c]
                    })
                    .collect();
                title = format!("{name} (r = {:.2})", pearson(&x, &y));
                lines.push(Line {
                    name: "reference".into(),
                    points,
                    style: LineStyle::Dashed,
                    color: 1,
                });
            }
            panel(title, "excitation (0–1)", lines)
        })
        .collect::<Vec<_>>();
    let what = if reference.is_some() {
        "excitations (dashed: reference)"
    } else {
        "excitations"
    };
    PanelGrid {
        title: format!("{title}: {what}"),
        columns: columns(panels.len()),
        panels,
    }
}

/// Write both figures into `<dir>/plots/`; returns the files.
pub fn write_plots(
    run: &CmcResult,
    dir: &Path,
    title: &str,
    reference: Option<&Trajectory>,
) -> Result<Vec<PathBuf>, PlotError> {
    let plots = dir.join("plots");
    let mut files = tracking_figure(run, title).save(&plots, "tracking_error")?;
    files.extend(excitation_figure(run, title, reference).save(&plots, "excitations")?);
    Ok(files)
}

/// The figures of a CMC run directory redrawn from its files, or `None` when `dir` holds no
/// `*_cmc_summary.json`. The reference overlay is not redrawn (its path is relative to the
/// problem file, which the run directory does not keep).
pub fn replot_run_dir(dir: &Path, title: &str) -> Option<Result<Vec<PathBuf>, PlotError>> {
    let summary = std::fs::read_dir(dir).ok()?.find_map(|e| {
        let name = e.ok()?.file_name().to_string_lossy().into_owned();
        name.strip_suffix("_cmc_summary.json").map(str::to_string)
    })?;
    Some(replot(dir, &summary, title))
}

fn replot(dir: &Path, prefix: &str, title: &str) -> Result<Vec<PathBuf>, PlotError> {
    let file_error = |path: PathBuf, message: String| PlotError::File { path, message };
    let path = dir.join(format!("{prefix}_cmc_summary.json"));
    let text =
        std::fs::read_to_string(&path).map_err(|e| file_error(path.clone(), e.to_string()))?;
    let s: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| file_error(path.clone(), e.to_string()))?;
    let names = |key: &str, field: &str| -> Vec<(String, String)> {
        let list = s
            .get(key)
            .and_then(|v| v.as_array())
            .cloned()
            .unwrap_or_default();
        list.iter()
            .filter_map(|t| {
                let n = t.get(field)?.as_str()?.to_string();
                let unit = t.get("unit").and_then(|u| u.as_str()).unwrap_or("");
                Some((n, unit.to_string()))
            })
            .collect()
    };
    let tracking = names("tracking", "coordinate");
    let reserves: Vec<String> = names("reserves", "reserve")
        .into_iter()
        .map(|r| r.0)
        .collect();
    let read = |suffix: &str| {
        let p = dir.join(format!("{prefix}_{suffix}"));
        storage::read(&p).map_err(|e| file_error(p.clone(), e.to_string()))
    };
    let (perr, controls) = (read("pErr.sto")?, read("controls.sto")?);
    let pick = |t: &Trajectory, cols: &[usize]| -> Vec<Vec<f64>> {
        t.values
            .iter()
            .map(|row| cols.iter().map(|&c| row[c]).collect())
            .collect()
    };
    let coordinates: Vec<String> = tracking
        .iter()
        .filter(|(n, _)| perr.column_index(n).is_some())
        .map(|(n, _)| n.clone())
        .collect();
    let cols: Vec<usize> = coordinates
        .iter()
        .filter_map(|n| perr.column_index(n))
        .collect();
    let muscles: Vec<String> = controls
        .labels
        .iter()
        .filter(|l| !reserves.contains(l))
        .cloned()
        .collect();
    let mcols: Vec<usize> = muscles
        .iter()
        .filter_map(|n| controls.column_index(n))
        .collect();
    let pe = CmcResult {
        rotational: coordinates
            .iter()
            .map(|n| tracking.iter().any(|(m, u)| m == n && u == "deg"))
            .collect(),
        coordinates,
        time: perr.time.clone(),
        position_errors: pick(&perr, &cols),
        ..CmcResult::default()
    };
    let plots = dir.join("plots");
    let mut files = tracking_figure(&pe, title).save(&plots, "tracking_error")?;
    let ex = CmcResult {
        muscles,
        time: controls.time.clone(),
        controls: pick(&controls, &mcols),
        ..CmcResult::default()
    };
    files.extend(excitation_figure(&ex, title, None).save(&plots, "excitations")?);
    Ok(files)
}
