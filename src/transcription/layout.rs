//! Where every variable and constraint row of a collocation NLP lives, and its name.
//!
//! Variables: for each point `j` (time order) its states then controls (`nz = nx + nu`
//! values at `j·nz`), then the `np` parameters, then `t_0` and `t_f` when free.
//! Constraint rows: `nx` rows per defect block (interval order), then the implicit residuals
//! and path constraints of each point, then the linear boundary rows, then (Hermite–Simpson
//! with interpolated midpoint controls) one row per interval and interpolated control,
//! `u_{k+½} − (u_k + u_{k+1})/2` (interval order, controls inner).
//!
//! Names read like `"theta_dot @ midpoint 3"`, `"defect theta_dot @ interval 3"`,
//! `"midpoint theta @ interval 3"`, `"residual qdd[knee] @ node 12"`.

use super::stencil::{DefectKind, Stencil};
use crate::ocp::{CheckedPhase, EndVar};

/// Index maps and names of a single-phase collocation NLP.
#[derive(Clone, Debug)]
pub struct Layout {
    /// States.
    pub nx: usize,
    /// Controls.
    pub nu: usize,
    /// Parameters.
    pub np: usize,
    /// Implicit residual rows per point.
    pub nr: usize,
    /// Path constraints per point.
    pub npath: usize,
    /// Points.
    pub n_points: usize,
    /// First parameter column.
    pub param_offset: usize,
    /// Column of `t_0` when free.
    pub t0: Option<usize>,
    /// Column of `t_f` when free.
    pub tf: Option<usize>,
    /// Number of variables.
    pub n_vars: usize,
    /// Defect rows (`nx` per block).
    pub n_defect_rows: usize,
    /// Number of linear boundary rows.
    pub n_linear: usize,
    /// `(start node, midpoint, end node)` per interval and the controls interpolated there
    /// (rows after the boundary rows).
    pub midpoint_controls: (Vec<(usize, usize, usize)>, Vec<usize>),
    /// Number of rows.
    pub n_rows: usize,
    names: Names,
}

#[derive(Clone, Debug)]
struct Names {
    states: Vec<String>,
    controls: Vec<String>,
    params: Vec<String>,
    residuals: Vec<String>,
    path: Vec<String>,
    points: Vec<String>,
    blocks: Vec<String>,
    linear: Vec<String>,
}

impl Layout {
    /// The layout of `phase` on `stencil`, with the controls `interpolated` tied to their
    /// nodes at every midpoint.
    pub fn new(phase: &CheckedPhase, stencil: &Stencil, interpolated: &[usize]) -> Self {
        let (nx, nu, np) = (
            phase.states.len(),
            phase.controls.len(),
            phase.parameters.len(),
        );
        let (nr, npath) = (phase.residual_names.len(), phase.path.len());
        let n_points = stencil.points.len();
        let param_offset = n_points * (nx + nu);
        let mut next = param_offset + np;
        let mut take = |free: bool| {
            free.then(|| {
                next += 1;
                next - 1
            })
        };
        let t0 = take(!phase.initial_time.is_fixed());
        let tf = take(!phase.final_time.is_fixed());
        let n_defect_rows = stencil.blocks.len() * nx;
        let n_linear = phase.rows.len();
        let midpoint_controls = if interpolated.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            (stencil.midpoints.clone(), interpolated.to_vec())
        };
        let n_mid = midpoint_controls.0.len() * midpoint_controls.1.len();
        let names = Names {
            states: phase.states.iter().map(|v| v.name.clone()).collect(),
            controls: phase.controls.iter().map(|v| v.name.clone()).collect(),
            params: phase.parameters.iter().map(|v| v.name.clone()).collect(),
            residuals: phase.residual_names.clone(),
            path: phase.path.iter().map(|p| p.0.clone()).collect(),
            points: stencil.points.iter().map(|p| p.label.to_string()).collect(),
            blocks: stencil.blocks.iter().map(block_name).collect(),
            linear: phase.rows.iter().map(|r| r.name.clone()).collect(),
        };
        Self {
            nx,
            nu,
            np,
            nr,
            npath,
            n_points,
            param_offset,
            t0,
            tf,
            n_vars: next,
            n_defect_rows,
            n_linear,
            n_rows: n_defect_rows + n_points * (nr + npath) + n_linear + n_mid,
            midpoint_controls,
            names,
        }
    }

    /// Values per point (`nx + nu`).
    pub fn nz(&self) -> usize {
        self.nx + self.nu
    }
    /// Inputs of a point function (`nx + nu + np`).
    pub fn nzeta(&self) -> usize {
        self.nx + self.nu + self.np
    }
    /// Column of local input `a` (state, control, then parameter) of point `j`.
    #[inline]
    pub fn col(&self, j: usize, a: usize) -> usize {
        let nz = self.nz();
        if a < nz {
            j * nz + a
        } else {
            self.param_offset + a - nz
        }
    }
    /// First row of the point rows (residuals, path) of point `j`.
    pub fn point_row(&self, j: usize) -> usize {
        self.n_defect_rows + j * (self.nr + self.npath)
    }
    /// First linear boundary row.
    pub fn linear_row(&self) -> usize {
        self.midpoint_control_row() - self.n_linear
    }
    /// First midpoint-control row.
    pub fn midpoint_control_row(&self) -> usize {
        let (m, c) = &self.midpoint_controls;
        self.n_rows - m.len() * c.len()
    }
    /// Midpoint-control rows: `(row, start node, midpoint, end node, control)`.
    pub fn midpoint_control_rows(
        &self,
    ) -> impl Iterator<Item = (usize, usize, usize, usize, usize)> + '_ {
        let (m, c) = &self.midpoint_controls;
        let r0 = self.midpoint_control_row();
        m.iter().enumerate().flat_map(move |(k, &(a, mid, b))| {
            c.iter()
                .enumerate()
                .map(move |(n, &i)| (r0 + k * c.len() + n, a, mid, b, i))
        })
    }
    /// Column of an endpoint variable (`None` for a fixed time).
    pub fn endvar(&self, v: EndVar) -> Option<usize> {
        let last = self.n_points - 1;
        match v {
            EndVar::InitialState(i) => Some(self.col(0, i)),
            EndVar::FinalState(i) => Some(self.col(last, i)),
            EndVar::InitialControl(i) => Some(self.col(0, self.nx + i)),
            EndVar::FinalControl(i) => Some(self.col(last, self.nx + i)),
            EndVar::Parameter(i) => Some(self.param_offset + i),
            EndVar::T0 => self.t0,
            EndVar::Tf => self.tf,
        }
    }

    /// Name of variable `i`.
    pub fn variable_name(&self, i: usize) -> String {
        let n = &self.names;
        if i < self.param_offset {
            let (j, a) = (i / self.nz(), i % self.nz());
            let v = if a < self.nx {
                &n.states[a]
            } else {
                &n.controls[a - self.nx]
            };
            return format!("{v} @ {}", n.points[j]);
        }
        if i < self.param_offset + self.np {
            return n.params[i - self.param_offset].clone();
        }
        if Some(i) == self.t0 {
            "initial time".into()
        } else {
            "final time".into()
        }
    }

    /// Name of constraint row `r`.
    pub fn constraint_name(&self, r: usize) -> String {
        let n = &self.names;
        if r < self.n_defect_rows {
            let (b, i) = (r / self.nx, r % self.nx);
            return n.blocks[b].replace("{}", &n.states[i]);
        }
        if r >= self.midpoint_control_row() {
            let (m, c) = &self.midpoint_controls;
            let k = r - self.midpoint_control_row();
            let (interval, i) = (k / c.len(), c[k % c.len()]);
            debug_assert!(interval < m.len());
            return format!("midpoint control {} @ interval {interval}", n.controls[i]);
        }
        if r >= self.linear_row() {
            return n.linear[r - self.linear_row()].clone();
        }
        let per = self.nr + self.npath;
        let (j, k) = (
            (r - self.n_defect_rows) / per,
            (r - self.n_defect_rows) % per,
        );
        if k < self.nr {
            format!("residual {} @ {}", n.residuals[k], n.points[j])
        } else {
            format!("path {} @ {}", n.path[k - self.nr], n.points[j])
        }
    }

    /// Name of the state `i`.
    pub fn state_name(&self, i: usize) -> &str {
        &self.names.states[i]
    }
    /// Name of the control `i`.
    pub fn control_name(&self, i: usize) -> &str {
        &self.names.controls[i]
    }
    /// Name of the parameter `i`.
    pub fn parameter_name(&self, i: usize) -> &str {
        &self.names.params[i]
    }
}

fn block_name(b: &super::stencil::DefectBlock) -> String {
    match b.kind {
        DefectKind::Defect => format!("defect {{}} @ interval {}", b.interval),
        DefectKind::Midpoint => format!("midpoint {{}} @ interval {}", b.interval),
    }
}
