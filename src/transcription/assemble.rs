//! Sparsity, built once from per-point blocks, and the recipe that fills each Jacobian entry.
//!
//! Jacobian rows:
//! * defect block row `i`: for each point `b` whose `f` enters, the dense row
//!   `T β_b ∂f_i/∂ζ_b` over that point's `(x, u, p)` (plus `α_b` on its state `i`); for each
//!   point entering only through `x`, the single entry `α_a`; and, when times are free,
//!   `∂/∂t_f = −∂/∂t_0 = Σ_b β_b f_i(ζ_b)`;
//! * residual and path rows of point `j`: the dense row over `ζ_j`;
//! * linear boundary rows: constant coefficients.
//!
//! Hessian (lower triangle): per point the dense block over `ζ_j` and, with free times, the
//! rows of `t_0`/`t_f` against `ζ_j` (the Lagrangian is linear in `T`, so no time–time
//! entries); then the Mayer block over `(x_N, p)`; then the constant blocks of squared
//! endpoint goals. Repeated entries (parameters shared by all points) are summed.

use super::layout::Layout;
use super::pattern::PointPattern;
use super::stencil::Stencil;
use crate::nlp::Sparsity;
use crate::ocp::{CheckedPhase, LinearExpr};

/// How to compute one Jacobian entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JacSrc {
    /// `scale · J_point[row][a] + alpha`, scale `= β T` (defects) or 1 (point rows).
    Point {
        /// Point.
        point: u32,
        /// Output row of the point function.
        row: u32,
        /// Local input.
        a: u32,
        /// β (multiplied by `T` when `times_t`).
        coeff: f64,
        /// Whether `coeff` is multiplied by the duration.
        times_t: bool,
        /// Added constant.
        alpha: f64,
    },
    /// Constant.
    Const(f64),
    /// `sign · Σ_b β_b f_i(ζ_b)` for block `block`, state `i`.
    Time {
        /// Block.
        block: u32,
        /// State.
        i: u32,
        /// `+1` for `t_f`, `−1` for `t_0`.
        sign: f64,
    },
}

/// Time columns with their signs.
pub fn time_cols(l: &Layout) -> impl Iterator<Item = (usize, f64)> {
    l.t0.map(|c| (c, -1.0))
        .into_iter()
        .chain(l.tf.map(|c| (c, 1.0)))
}

/// Jacobian sparsity and recipe.
pub fn jacobian(
    l: &Layout,
    st: &Stencil,
    phase: &CheckedPhase,
    pat: &PointPattern,
) -> (Sparsity, Vec<JacSrc>) {
    let (mut s, mut src) = (Sparsity::new(), Vec::new());
    let nzeta = l.nzeta();
    for (bi, b) in st.blocks.iter().enumerate() {
        for i in 0..l.nx {
            let row = bi * l.nx + i;
            for &(j, beta) in &b.f {
                let alpha = b.x.iter().find(|e| e.0 == j).map_or(0.0, |e| e.1);
                for a in 0..nzeta {
                    if !(pat.jac[i * nzeta + a] || (a == i && alpha != 0.0)) {
                        continue;
                    }
                    s.push(row, l.col(j, a));
                    src.push(JacSrc::Point {
                        point: j as u32,
                        row: i as u32,
                        a: a as u32,
                        coeff: beta,
                        times_t: true,
                        alpha: if a == i { alpha } else { 0.0 },
                    });
                }
            }
            for &(j, alpha) in b.x.iter().filter(|e| !b.f.iter().any(|f| f.0 == e.0)) {
                s.push(row, l.col(j, i));
                src.push(JacSrc::Const(alpha));
            }
            for (c, sign) in time_cols(l) {
                s.push(row, c);
                src.push(JacSrc::Time {
                    block: bi as u32,
                    i: i as u32,
                    sign,
                });
            }
        }
    }
    for j in 0..l.n_points {
        for k in 0..l.nr + l.npath {
            for a in (0..nzeta).filter(|&a| pat.jac[(l.nx + k) * nzeta + a]) {
                s.push(l.point_row(j) + k, l.col(j, a));
                src.push(JacSrc::Point {
                    point: j as u32,
                    row: (l.nx + k) as u32,
                    a: a as u32,
                    coeff: 1.0,
                    times_t: false,
                    alpha: 0.0,
                });
            }
        }
    }
    for (r, lr) in phase.rows.iter().enumerate() {
        for (c, coeff) in columns(l, &lr.expr) {
            s.push(l.linear_row() + r, c);
            src.push(JacSrc::Const(coeff));
        }
    }
    for (r, a, m, b, i) in l.midpoint_control_rows() {
        for (j, coeff) in [(a, -0.5), (m, 1.0), (b, -0.5)] {
            s.push(r, l.col(j, l.nx + i));
            src.push(JacSrc::Const(coeff));
        }
    }
    (s, src)
}

/// The variable columns of a linear expression (fixed times dropped).
pub fn columns<'a>(l: &'a Layout, e: &'a LinearExpr) -> impl Iterator<Item = (usize, f64)> + 'a {
    e.terms
        .iter()
        .filter_map(|&(v, c)| l.endvar(v).map(|col| (col, c)))
}

/// Hessian sparsity, entries per point, and the constant values (per unit σ) of the squared
/// endpoint goals in their order.
pub fn hessian(
    l: &Layout,
    phase: &CheckedPhase,
    mayer: bool,
    pat: &PointPattern,
) -> (Sparsity, usize, Vec<f64>) {
    let mut s = Sparsity::new();
    for j in 0..l.n_points {
        for &(a, b) in &pat.hess {
            s.push(l.col(j, a), l.col(j, b));
        }
        for (c, _) in time_cols(l) {
            for &b in &pat.time {
                s.push(c, l.col(j, b));
            }
        }
    }
    let per_point = s.nnz().checked_div(l.n_points).unwrap_or(0);
    if mayer {
        let last = l.n_points - 1;
        let col = |a: usize| {
            if a < l.nx {
                l.col(last, a)
            } else {
                l.param_offset + a - l.nx
            }
        };
        for a in 0..l.nx + l.np {
            for b in 0..=a {
                s.push(col(a), col(b));
            }
        }
    }
    let mut consts = Vec::new();
    for e in &phase.endpoint {
        for sq in &e.squares {
            let terms: Vec<(usize, f64)> = columns(l, sq).collect();
            for (p, &(cp, ap)) in terms.iter().enumerate() {
                for (q, &(cq, aq)) in terms[..=p].iter().enumerate() {
                    let factor = if q != p && cp == cq { 4.0 } else { 2.0 };
                    s.push(cp.max(cq), cp.min(cq));
                    consts.push(factor * e.weight * ap * aq);
                }
            }
        }
    }
    super::ratio::structure(l, phase, &mut s);
    (s, per_point, consts)
}
