//! Plots of a CMC run, written into `<dir>/plots/` as SVG and PNG:
//!
//! | stem | shows |
//! |------|-------|
//! | `tracking_error` | `q_exp − q` per coordinate vs time (deg for rotations, mm for translations), with the RMS in the panel title |
//! | `excitations` | excitation per muscle vs time (0–1); a reference's (e.g. OpenSim's CMC controls) dashed, with the Pearson r in the title |

use super::compare::pearson;
use super::run::CmcResult;
use crate::plot::{Figure, Line, LineStyle, Panel, PanelGrid, PlotError};
use crate::trajectory::Trajectory;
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
