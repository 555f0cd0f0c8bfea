//! Separated Hermite–Simpson collocation. Points, in time order: node 0, midpoint 0, node 1,
//! …, node N (states and controls at every point, midpoint controls free). Per interval `k`
//! (`h_k = δ_k T`), two blocks of `nx` rows:
//!
//! ```text
//! x_{k+½} − (x_k + x_{k+1})/2 − h_k/8 (f_k − f_{k+1}) = 0        (Hermite interpolation)
//! x_{k+1} − x_k − h_k/6 (f_k + 4 f_{k+½} + f_{k+1}) = 0            (Simpson defect)
//! ```
//!
//! Quadrature (Simpson) `∫ l dt ≈ Σ_k h_k/6 (l_k + 4 l_{k+½} + l_{k+1})`.
//!
//! With [`super::MidpointControls::Interpolated`], rows `u_{k+½} − (u_k + u_{k+1})/2 = 0`
//! tie the midpoint controls that are not state derivatives to their nodes (the stencil's
//! `midpoints`).

use super::mesh::Mesh;
use super::stencil::{DefectBlock, DefectKind, Point, PointLabel, Stencil};

/// The Hermite–Simpson stencil on `mesh`.
pub fn stencil(mesh: &Mesh) -> Stencil {
    let n = mesh.intervals();
    let mut points = Vec::with_capacity(2 * n + 1);
    for k in 0..=n {
        let before = if k > 0 { mesh.delta(k - 1) } else { 0.0 };
        let after = if k < n { mesh.delta(k) } else { 0.0 };
        points.push(Point {
            tau: mesh.node(k),
            quad: (before + after) / 6.0,
            label: PointLabel::Node(k),
        });
        if k < n {
            points.push(Point {
                tau: 0.5 * (mesh.node(k) + mesh.node(k + 1)),
                quad: 4.0 * after / 6.0,
                label: PointLabel::Midpoint(k),
            });
        }
    }
    let mut blocks = Vec::with_capacity(2 * n);
    let midpoints = (0..n).map(|k| (2 * k, 2 * k + 1, 2 * k + 2)).collect();
    for k in 0..n {
        let (a, m, b, d) = (2 * k, 2 * k + 1, 2 * k + 2, mesh.delta(k));
        blocks.push(DefectBlock {
            interval: k,
            kind: DefectKind::Midpoint,
            x: vec![(a, -0.5), (m, 1.0), (b, -0.5)],
            f: vec![(a, -d / 8.0), (b, d / 8.0)],
        });
        blocks.push(DefectBlock {
            interval: k,
            kind: DefectKind::Defect,
            x: vec![(a, -1.0), (b, 1.0)],
            f: vec![(a, -d / 6.0), (m, -4.0 * d / 6.0), (b, -d / 6.0)],
        });
    }
    Stencil {
        points,
        blocks,
        midpoints,
    }
}
