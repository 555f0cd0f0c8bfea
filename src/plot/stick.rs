//! Sagittal stick figures: the chain of joint centres in the ground x–y plane (x anterior,
//! y up) at evenly spaced times, each figure shifted along x so they sit side by side.
//!
//! For a [`Model`] the points come from [`crate::model::skeleton::Skeleton::forward_kinematics`]:
//! the joint centre of body `i` in ground is `X_i · c_i`, with `X_i` the body pose and `c_i`
//! the joint frame origin in the child body; every body is joined to its parent's joint
//! centre (bodies hanging off ground are not joined to the ground origin), and a leaf body
//! (torso, toes) is drawn on to its centre of mass when that is > 5 cm away. For the built-in
//! pendulum/acrobot (angles from hanging down) and the planar arms (angles from +x, seen from
//! above) the links are drawn from the pivot at the origin.

use super::columns::{classify, looks_translational, Quantity};
use super::figure::{palette, Figure};
use super::{PlotError, FAMILY};
use crate::model::{Model, MotionType};
use crate::trajectory::Trajectory;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Vertical padding as a fraction of the height range (room for the time labels below).
const PAD: f64 = 0.08;

/// One frame: time, segments and named points (joint centres), in metres.
#[derive(Clone, Debug, Default)]
pub struct StickFrame {
    /// Time (s).
    pub time: f64,
    /// Line segments `[from, to]`.
    pub segments: Vec<[[f64; 2]; 2]>,
    /// Joint centres (or link ends) by body name.
    pub points: Vec<(String, [f64; 2])>,
}

impl StickFrame {
    /// The point named `name`.
    pub fn point(&self, name: &str) -> Option<[f64; 2]> {
        self.points.iter().find(|(n, _)| n == name).map(|p| p.1)
    }
}

/// Built-in models with a hand-drawn linkage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Linkage {
    /// One link of length `l`, angle from hanging down.
    Pendulum(f64),
    /// Two links, absolute first angle from hanging down, relative second (acrobot).
    Hanging([f64; 2]),
    /// Two links, angles from +x (horizontal planar arm seen from above).
    Planar([f64; 2]),
}

/// `n` row indices evenly spread over `rows` (first and last included).
fn pick(rows: usize, n: usize) -> Vec<usize> {
    if rows == 0 {
        return vec![];
    }
    let n = n.clamp(1, rows);
    if n == 1 {
        return vec![0];
    }
    (0..n).map(|k| k * (rows - 1) / (n - 1)).collect()
}

/// Frames of an `.osim` model at `n` evenly spaced rows of `traj` (coordinate columns matched
/// by name under either OpenSim naming; missing coordinates stay at their default values).
pub fn model_frames(
    model: &Model,
    traj: &Trajectory,
    n: usize,
) -> Result<Vec<StickFrame>, PlotError> {
    let data_err = |message: String| PlotError::Data {
        plot: "stick_figure".into(),
        message,
    };
    let skel = &model.skeleton;
    if skel.nq() != skel.nv() {
        return Err(data_err(
            "models with ball/free joints are not drawn yet".into(),
        ));
    }
    let mut t = traj.clone();
    t.convert_degrees(|l| {
        let c = classify(l);
        model
            .coordinate_index(&c.name)
            .is_some_and(|i| model.motion_types[i] == MotionType::Rotational)
    });
    let cols: Vec<Option<usize>> = skel
        .coordinates()
        .iter()
        .map(|c| t.column_index(&c.name))
        .collect();
    if cols.iter().all(Option::is_none) {
        return Err(data_err(format!(
            "no column of the motion names a coordinate of model '{}'",
            model.name
        )));
    }
    let mut q = skel.default_q();
    let mut d = skel.create_data::<f64>();
    let mut frames = Vec::new();
    for row in pick(t.time.len(), n) {
        for (qi, c) in q.iter_mut().zip(&cols) {
            if let Some(c) = c {
                *qi = t.values[row][*c];
            }
        }
        skel.forward_kinematics(&mut d, &q);
        let centre = |i: usize| {
            let p = d
                .body_pose(i)
                .apply(&skel.nodes[i].child_offset.translation);
            [p.x, p.y]
        };
        let mut f = StickFrame {
            time: t.time[row],
            ..StickFrame::default()
        };
        for i in 1..skel.n_bodies() {
            let node = &skel.nodes[i];
            f.points.push((node.body.name.clone(), centre(i)));
            if node.parent != 0 {
                f.segments.push([centre(node.parent), centre(i)]);
            }
            // A leaf body (torso, head, toes) would end at its joint: draw it to its COM.
            let leaf = !skel.nodes.iter().any(|n| n.parent == i);
            let com = d.body_pose(i).apply(&node.body.com);
            let c = centre(i);
            if leaf && (com.x - c[0]).hypot(com.y - c[1]) > 0.05 {
                f.segments.push([c, [com.x, com.y]]);
            }
        }
        frames.push(f);
    }
    Ok(frames)
}

/// Frames of a built-in linkage; the angle columns are the trajectory's first value columns.
pub fn linkage_frames(
    link: Linkage,
    traj: &Trajectory,
    n: usize,
) -> Result<Vec<StickFrame>, PlotError> {
    let angles: Vec<usize> = (0..traj.labels.len())
        .filter(|&c| {
            let col = classify(&traj.labels[c]);
            col.quantity == Quantity::Value && !looks_translational(&col.name)
        })
        .collect();
    let need = if matches!(link, Linkage::Pendulum(_)) {
        1
    } else {
        2
    };
    if angles.len() < need {
        return Err(PlotError::Data {
            plot: "stick_figure".into(),
            message: format!("needs {need} angle columns, found {}", angles.len()),
        });
    }
    let deg = |v: f64| if traj.in_degrees { v.to_radians() } else { v };
    let frames = pick(traj.time.len(), n)
        .into_iter()
        .map(|row| {
            let a = |k: usize| deg(traj.values[row][angles[k]]);
            let (p1, p2) = match link {
                Linkage::Pendulum(l) => ([l * a(0).sin(), -l * a(0).cos()], None),
                Linkage::Hanging([l1, l2]) => {
                    let (q1, q12) = (a(0), a(0) + a(1));
                    let p1 = [l1 * q1.sin(), -l1 * q1.cos()];
                    (p1, Some([p1[0] + l2 * q12.sin(), p1[1] - l2 * q12.cos()]))
                }
                Linkage::Planar([l1, l2]) => {
                    let (q1, q12) = (a(0), a(0) + a(1));
                    let p1 = [l1 * q1.cos(), l1 * q1.sin()];
                    (p1, Some([p1[0] + l2 * q12.cos(), p1[1] + l2 * q12.sin()]))
                }
            };
            let mut f = StickFrame {
                time: traj.time[row],
                segments: vec![[[0.0, 0.0], p1]],
                points: vec![("pivot".into(), [0.0, 0.0]), ("link1".into(), p1)],
            };
            if let Some(p2) = p2 {
                f.segments.push([p1, p2]);
                f.points.push(("link2".into(), p2));
            }
            f
        })
        .collect();
    Ok(frames)
}

/// Stick figures side by side, each shifted so its first point (the root) sits at
/// `k · spacing` (the motion's own progression along x is removed, so frames never overlap).
pub struct StickFigure {
    /// Figure title.
    pub title: String,
    /// Frames in time order.
    pub frames: Vec<StickFrame>,
    /// Vertical axis label (`height y (m)` for sagittal views).
    pub y_label: String,
}

impl StickFigure {
    /// Frames after shifting; and the overall `(x0, x1, y0, y1)` extent (m).
    fn layout(&self) -> (Vec<StickFrame>, [f64; 4]) {
        let root_x = |f: &StickFrame| f.points.first().map_or(0.0, |p| p.1[0]);
        let coords = |f: &StickFrame| -> Vec<[f64; 2]> {
            let ends = f.segments.iter().flat_map(|s| s.iter().copied());
            f.points.iter().map(|p| p.1).chain(ends).collect()
        };
        let (mut w0, mut w1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in &self.frames {
            for p in coords(f) {
                (w0, w1) = (w0.min(p[0] - root_x(f)), w1.max(p[0] - root_x(f)));
                (y0, y1) = (y0.min(p[1]), y1.max(p[1]));
            }
        }
        let spacing = ((w1 - w0) * 1.1).max(0.2);
        let shifted: Vec<StickFrame> = self
            .frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let dx = k as f64 * spacing - root_x(f);
                let s = |p: [f64; 2]| [p[0] + dx, p[1]];
                StickFrame {
                    time: f.time,
                    segments: f.segments.iter().map(|[a, b]| [s(*a), s(*b)]).collect(),
                    points: f.points.iter().map(|(n, p)| (n.clone(), s(*p))).collect(),
                }
            })
            .collect();
        let n = self.frames.len().max(1) as f64;
        let ext = [
            w0 - 0.15 * spacing,
            w0 + (n - 1.0) * spacing + (w1 - w0) + 0.15 * spacing,
            y0,
            y1,
        ];
        (shifted, ext)
    }
}

impl Figure for StickFigure {
    /// Height fixed; width chosen so one metre has the same length along x and y.
    fn size(&self) -> (u32, u32) {
        let (_, [x0, x1, y0, y1]) = self.layout();
        let (h, plot_h) = (400.0, 400.0 - 2.0 * 12.0 - 42.0 - 32.0);
        let y_range = (y1 - y0).max(0.1) * (1.0 + 3.0 * PAD);
        let w = plot_h * (x1 - x0) / y_range + 60.0 + 2.0 * 12.0;
        (w.clamp(400.0, 3200.0) as u32, h as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (frames, [x0, x1, y0, y1]) = self.layout();
        if frames.is_empty() {
            return Err("no frames".into());
        }
        let pad = PAD * (y1 - y0).max(0.1);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 22))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, (y0 - 2.0 * pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .y_desc(&self.y_label)
            .y_label_formatter(&|y: &f64| super::figure::tick(*y, false, y1 - y0))
            .max_light_lines(1)
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        let n = frames.len();
        for (k, f) in frames.iter().enumerate() {
            let shade = 0.35 + 0.65 * k as f64 / (n.max(2) - 1) as f64;
            let c = palette(0).mix(shade);
            for [a, b] in &f.segments {
                chart
                    .draw_series(LineSeries::new(
                        [(a[0], a[1]), (b[0], b[1])],
                        c.stroke_width(3),
                    ))
                    .map_err(|e| e.to_string())?;
            }
            let dots = f
                .points
                .iter()
                .map(|(_, p)| Circle::new((p[0], p[1]), 3, palette(1).filled()));
            chart.draw_series(dots).map_err(|e| e.to_string())?;
            let x = f.points.first().map_or(0.0, |p| p.1[0]);
            let style =
                TextStyle::from((FAMILY, 14).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
            let label = Text::new(format!("t = {:.2} s", f.time), (x, y0 - 1.3 * pad), style);
            chart.draw_series([label]).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}
