//! Convergence plot: objective (top) and primal/dual infeasibility (bottom, log y) per
//! iteration, from `iterations.csv`.

use super::figure::{Figure, Line, LineStyle, Panel, PanelGrid};
use crate::observe::Iteration;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The convergence figure of one solve.
pub struct IterationsFigure {
    grid: PanelGrid,
}

impl IterationsFigure {
    /// From the recorded iterations; `title` names the run. The objective axis is
    /// logarithmic when every objective is positive.
    pub fn new(title: &str, rows: &[Iteration]) -> Self {
        let pts = |f: fn(&Iteration) -> f64| -> Vec<(f64, f64)> {
            rows.iter().map(|r| (r.iter as f64, f(r))).collect()
        };
        let line = |name: &str, points, color| Line {
            name: name.to_string(),
            points,
            style: LineStyle::Solid,
            color,
        };
        let positive = rows.iter().all(|r| r.objective > 0.0);
        let objective = Panel {
            title: "objective".into(),
            x_label: "iteration".into(),
            y_label: if positive {
                "objective (log)"
            } else {
                "objective"
            }
            .into(),
            log_y: positive,
            lines: vec![line("objective", pts(|r| r.objective), 0)],
        };
        let infeasibility = Panel {
            title: "infeasibility".into(),
            x_label: "iteration".into(),
            y_label: "infeasibility (log)".into(),
            log_y: true,
            lines: vec![
                line("primal (inf_pr)", pts(|r| r.inf_pr), 2),
                line("dual (inf_du)", pts(|r| r.inf_du), 3),
            ],
        };
        Self {
            grid: PanelGrid {
                title: format!(
                    "{title}: convergence ({} iterations)",
                    rows.len().saturating_sub(1)
                ),
                panels: vec![objective, infeasibility],
                columns: 1,
            },
        }
    }
}

impl Figure for IterationsFigure {
    fn size(&self) -> (u32, u32) {
        (800, 640)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.grid.draw(root)
    }
}
