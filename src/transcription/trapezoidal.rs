//! Trapezoidal collocation. Points are the mesh nodes `t_k` (states and controls at each).
//! Per interval `k` (`h_k = δ_k T`, `T = t_f − t_0`), `nx` defect rows:
//!
//! ```text
//! x_{k+1} − x_k − h_k/2 (f_k + f_{k+1}) = 0
//! ```
//!
//! Quadrature `∫ l dt ≈ Σ_k h_k/2 (l_k + l_{k+1})`.

use super::mesh::Mesh;
use super::stencil::{DefectBlock, DefectKind, Point, PointLabel, Stencil};

/// The trapezoidal stencil on `mesh`.
pub fn stencil(mesh: &Mesh) -> Stencil {
    let n = mesh.intervals();
    let points = (0..=n)
        .map(|k| {
            let before = if k > 0 { mesh.delta(k - 1) } else { 0.0 };
            let after = if k < n { mesh.delta(k) } else { 0.0 };
            Point {
                tau: mesh.node(k),
                quad: 0.5 * (before + after),
                label: PointLabel::Node(k),
            }
        })
        .collect();
    let blocks = (0..n)
        .map(|k| {
            let d = mesh.delta(k);
            DefectBlock {
                interval: k,
                kind: DefectKind::Defect,
                x: vec![(k, -1.0), (k + 1, 1.0)],
                f: vec![(k, -0.5 * d), (k + 1, -0.5 * d)],
            }
        })
        .collect();
    Stencil {
        points,
        blocks,
        midpoints: Vec::new(),
    }
}
