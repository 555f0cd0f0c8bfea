//! Time-series figures: coordinates, speeds, muscles, controls and ground reaction forces,
//! each column a panel, the reference (matched by name) dashed.

use super::columns::{classify, Column, Quantity};
use super::figure::{Line, LineStyle, Panel, PanelGrid};
use super::PlotError;
use crate::trajectory::Trajectory;

/// Panels collected per figure.
#[derive(Default)]
struct Groups {
    coords: Vec<Panel>,
    speeds: Vec<Panel>,
    muscles: Vec<Panel>,
    controls: Vec<Panel>,
}

fn panel(title: &str, y_label: &str, lines: Vec<Line>) -> Panel {
    Panel {
        title: title.to_string(),
        x_label: "time (s)".into(),
        y_label: y_label.into(),
        log_y: false,
        lines,
    }
}

impl Groups {
    /// File the lines of column `col` (`rot`: a rotational coordinate, shown in degrees;
    /// `muscle`: the name has an activation column, so a control is its excitation).
    fn add(&mut self, col: &Column, rot: bool, muscle: bool, mut lines: Vec<Line>) {
        match col.quantity {
            Quantity::Value => {
                let unit = if rot { "angle (deg)" } else { "position (m)" };
                self.coords.push(panel(&col.name, unit, lines));
            }
            Quantity::Speed => {
                let unit = if rot { "speed (deg/s)" } else { "speed (m/s)" };
                self.speeds.push(panel(&col.name, unit, lines));
            }
            Quantity::Activation | Quantity::Control if muscle => {
                let act = col.quantity == Quantity::Activation;
                let name = if act { "activation" } else { "excitation" };
                lines[0].name = name.into();
                lines[0].color = if act { 0 } else { 2 };
                if let Some(r) = lines.get_mut(1) {
                    r.name = format!("reference {name}");
                }
                let title = muscle_title(&col.name);
                match self.muscles.iter_mut().find(|p| p.title == title) {
                    Some(p) => p.lines.extend(lines),
                    None => {
                        let p = panel(&title, "activation, excitation (0–1)", lines);
                        self.muscles.push(p);
                    }
                }
            }
            Quantity::Control => {
                let unit = if col.name == "torque" {
                    "torque (N·m)"
                } else {
                    "control (model units)"
                };
                self.controls.push(panel(&col.name, unit, lines));
            }
            _ => {}
        }
    }
}

/// The time-series figures of a solution (stems `coordinates`, `speeds`, `muscles`,
/// `controls`; empty ones left out), the reference dashed where its columns match by name.
/// `rotational(coordinate)` decides degrees (values and speeds of rotational coordinates are
/// shown in deg and deg/s; nothing else is converted).
pub fn time_series_figures(
    title: &str,
    sol: &Trajectory,
    reference: Option<&Trajectory>,
    rotational: &dyn Fn(&str) -> bool,
) -> Vec<(&'static str, PanelGrid)> {
    let angle =
        |c: &Column| matches!(c.quantity, Quantity::Value | Quantity::Speed) && rotational(&c.name);
    let in_rad = |t: &Trajectory| {
        let mut t = t.clone();
        t.convert_degrees(|l| angle(&classify(l)));
        t
    };
    let sol = in_rad(sol);
    let reference = reference.map(in_rad);
    let activated: Vec<String> = sol
        .labels
        .iter()
        .map(|l| classify(l))
        .filter(|c| c.quantity == Quantity::Activation)
        .map(|c| c.name)
        .collect();
    let mut groups = Groups::default();
    for (k, label) in sol.labels.iter().enumerate() {
        let col = classify(label);
        let rot = angle(&col);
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
        let lines = std::iter::once(ours).chain(theirs).collect();
        groups.add(&col, rot, activated.contains(&col.name), lines);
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
    let g = groups;
    [
        (
            "coordinates",
            grid(&format!("coordinates{with_ref}"), g.coords),
        ),
        ("speeds", grid(&format!("speeds{with_ref}"), g.speeds)),
        (
            "muscles",
            grid("muscle activations and excitations", g.muscles),
        ),
        ("controls", grid("controls", g.controls)),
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
pub(super) fn grf_figure(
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
