//! Figures of analysis run directories (`summary.json` `study` = `inverse-dynamics` or
//! `static-optimization`):
//!
//! | file stem             | from                                        | shows |
//! |-----------------------|---------------------------------------------|-------|
//! | `generalized_forces`  | the ID `.sto` (`summary.json` `id_file`)    | each coordinate's moment (N·m) or force (N) vs time |
//! | `activations`         | each run's `*_StaticOptimization_activation.sto` | activation per muscle, one line per exponent |
//! | `reserves`            | each run's `*_StaticOptimization_force.sto` | each reserve's output (N·m or N), one line per exponent |
//! | `cost`                | each run's `*_frames.csv`                   | per-frame muscle and reserve parts of the cost (log y), unsolved frames marked |

use super::figure::{Figure, Line, LineStyle, Panel, PanelGrid};
use super::{PlotError, PlotReport};
use crate::trajectory::{storage, Trajectory};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn read(path: &Path) -> Result<Trajectory, PlotError> {
    storage::read(path).map_err(|e| PlotError::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn columns(n: usize) -> usize {
    match n {
        0..=3 => n.max(1),
        4 => 2,
        5..=12 => 3,
        _ => 4,
    }
}

fn series(t: &Trajectory, j: usize) -> Vec<(f64, f64)> {
    t.time
        .iter()
        .zip(&t.values)
        .map(|(x, r)| (*x, r[j]))
        .filter(|(_, y)| y.is_finite())
        .collect()
}

/// Generalised forces per coordinate.
pub fn generalized_forces_figure(title: &str, tau: &Trajectory) -> PanelGrid {
    let panels: Vec<Panel> = tau
        .labels
        .iter()
        .enumerate()
        .map(|(j, l)| Panel {
            title: l.clone(),
            x_label: "time (s)".into(),
            y_label: if l.ends_with("_force") { "N" } else { "N·m" }.into(),
            log_y: false,
            lines: vec![Line {
                name: "inverse dynamics".into(),
                points: series(tau, j),
                style: LineStyle::Solid,
                color: 0,
            }],
        })
        .collect();
    PanelGrid {
        title: format!("{title}: generalised forces (inverse dynamics)"),
        columns: columns(panels.len()),
        panels,
    }
}

/// One panel per column of `names` taken from every run (`(exponent, table)`), a line per
/// exponent; `unit` labels the y axis.
pub fn per_exponent_figure(
    title: &str,
    runs: &[(f64, Trajectory)],
    names: &[String],
    unit: &str,
) -> PanelGrid {
    let panels: Vec<Panel> = names
        .iter()
        .map(|n| Panel {
            title: n.clone(),
            x_label: "time (s)".into(),
            y_label: unit.into(),
            log_y: false,
            lines: runs
                .iter()
                .enumerate()
                .filter_map(|(k, (p, t))| {
                    let j = t.labels.iter().position(|l| l == n)?;
                    Some(Line {
                        name: format!("p = {p}"),
                        points: series(t, j),
                        style: if k == 0 {
                            LineStyle::Solid
                        } else {
                            LineStyle::Dashed
                        },
                        color: if k == 0 { 0 } else { k + 1 },
                    })
                })
                .collect(),
        })
        .collect();
    PanelGrid {
        title: title.into(),
        columns: columns(panels.len()),
        panels,
    }
}

/// Per-frame muscle and reserve parts of the cost of each run (log y).
fn cost_figure(title: &str, runs: &[(f64, PathBuf)]) -> Result<PanelGrid, PlotError> {
    let mut panels = Vec::new();
    for (p, path) in runs {
        let text = std::fs::read_to_string(path).map_err(|e| PlotError::File {
            path: path.clone(),
            message: e.to_string(),
        })?;
        let (mut total, mut reserve, mut bad) = (Vec::new(), Vec::new(), Vec::new());
        for l in text.lines().skip(1) {
            let f: Vec<&str> = l.split(',').collect();
            let (Some(t), Some(c), Some(r)) = (
                f.first().and_then(|x| x.parse::<f64>().ok()),
                f.get(2).and_then(|x| x.parse::<f64>().ok()),
                f.get(3).and_then(|x| x.parse::<f64>().ok()),
            ) else {
                continue;
            };
            total.push((t, c - r));
            reserve.push((t, r));
            if f.get(1)
                .is_some_and(|s| !matches!(*s, "solved" | "almost-solved" | "polished"))
            {
                bad.push((t, c.max(1e-12)));
            }
        }
        let mut lines = vec![
            Line {
                name: "muscles Σ w aᵖ".into(),
                points: total,
                style: LineStyle::Solid,
                color: 0,
            },
            Line {
                name: "reserves Σ w |c|ᵖ".into(),
                points: reserve,
                style: LineStyle::Dashed,
                color: 2,
            },
        ];
        if !bad.is_empty() {
            lines.push(Line {
                name: "unsolved frame".into(),
                points: bad,
                style: LineStyle::Dashed,
                color: 3,
            });
        }
        panels.push(Panel {
            title: format!("p = {p}"),
            x_label: "time (s)".into(),
            y_label: "cost per frame".into(),
            log_y: true,
            lines,
        });
    }
    Ok(PanelGrid {
        title: format!("{title}: static-optimisation cost per frame"),
        columns: columns(panels.len()),
        panels,
    })
}

/// The plots of an analysis run directory, or `None` if `summary` is not one.
pub(crate) fn plot_analysis(
    dir: &Path,
    title: &str,
    summary: &Value,
) -> Option<Result<PlotReport, PlotError>> {
    let study = summary.get("study")?.as_str()?;
    if !matches!(study, "inverse-dynamics" | "static-optimization") {
        return None;
    }
    let out = dir.join("plots");
    let mut report = PlotReport::default();
    let mut keep = |r: Result<Vec<PathBuf>, PlotError>| match r {
        Ok(files) => report.written.extend(files),
        Err(e) => report.warnings.push(e.to_string()),
    };
    if let Some(f) = summary.get("id_file").and_then(Value::as_str) {
        keep(
            read(&dir.join(f)).and_then(|t| {
                generalized_forces_figure(title, &t).save(&out, "generalized_forces")
            }),
        );
    }
    let so = summary.get("static_optimization");
    let runs: Vec<&Value> = so
        .and_then(|s| s.get("runs")?.as_array())
        .map(|a| a.iter().collect())
        .unwrap_or_default();
    let names = |key: &str| -> Vec<String> {
        so.and_then(|s| s.get(key)?.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(String::from))
                    .collect()
            })
            .unwrap_or_default()
    };
    let tables = |key: &str| -> Result<Vec<(f64, Trajectory)>, PlotError> {
        runs.iter()
            .filter_map(|r| Some((r.get("exponent")?.as_f64()?, r.get(key)?.as_str()?)))
            .map(|(p, f)| Ok((p, read(&dir.join(f))?)))
            .collect()
    };
    if !runs.is_empty() {
        let what = format!("{title}: muscle activations per exponent");
        keep(tables("activation_file").and_then(|t| {
            per_exponent_figure(&what, &t, &names("muscles"), "activation")
                .save(&out, "activations")
        }));
        let reserves = names("reserves");
        if !reserves.is_empty() {
            let what = format!("{title}: reserve outputs F°·c per exponent");
            keep(tables("force_file").and_then(|t| {
                per_exponent_figure(&what, &t, &reserves, "N·m or N").save(&out, "reserves")
            }));
        }
        let csv: Vec<(f64, PathBuf)> = runs
            .iter()
            .filter_map(|r| {
                let p = r.get("exponent")?.as_f64()?;
                Some((p, dir.join(r.get("frames_file")?.as_str()?)))
            })
            .collect();
        keep(cost_figure(title, &csv).and_then(|f| f.save(&out, "cost")));
    }
    Some(Ok(report))
}
