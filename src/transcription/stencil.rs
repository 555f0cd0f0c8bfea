//! What a collocation scheme contributes: its points (time fraction, quadrature weight) and
//! its defect blocks. Every scheme here has defects of the form
//!
//! ```text
//! Σ_a α_a x_a  +  T Σ_b β_b f(z_b) = 0          (nx rows per block, T = t_f − t_0)
//! ```
//!
//! linear in the point states and linear in `T f`, so one engine ([`super::Collocation`])
//! assembles values, sparse Jacobians and Lagrangian Hessians for all of them.

/// Where a point sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointLabel {
    /// Mesh node `k`.
    Node(usize),
    /// Midpoint of interval `k`.
    Midpoint(usize),
}

impl std::fmt::Display for PointLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PointLabel::Node(k) => write!(f, "node {k}"),
            PointLabel::Midpoint(k) => write!(f, "midpoint {k}"),
        }
    }
}

/// A collocation point.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Time as a fraction of the phase duration.
    pub tau: f64,
    /// Quadrature weight as a fraction of the phase duration.
    pub quad: f64,
    /// Node or midpoint.
    pub label: PointLabel,
}

/// The kind of a defect block (for row names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefectKind {
    /// Integration defect.
    Defect,
    /// Hermite–Simpson midpoint interpolation.
    Midpoint,
}

/// `Σ_a α_a x_a + T Σ_b β_b f_b = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct DefectBlock {
    /// Interval.
    pub interval: usize,
    /// Kind.
    pub kind: DefectKind,
    /// `(point, α)`.
    pub x: Vec<(usize, f64)>,
    /// `(point, β)`.
    pub f: Vec<(usize, f64)>,
}

/// Points and defect blocks of a scheme on a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Stencil {
    /// Points in time order.
    pub points: Vec<Point>,
    /// Defect blocks in interval order.
    pub blocks: Vec<DefectBlock>,
    /// Per interval with an interior point: `(start node, midpoint, end node)` point indices
    /// (Hermite–Simpson; empty for the trapezoidal scheme).
    pub midpoints: Vec<(usize, usize, usize)>,
}

#[cfg(test)]
mod tests {
    use super::super::{hermite_simpson, mesh::Mesh, trapezoidal};

    #[test]
    fn quadratures_integrate_polynomials() {
        let mesh = Mesh::from_points(&[0.0, 0.1, 0.45, 1.0]).unwrap();
        // Trapezoid: exact for linear; Simpson: exact for cubic.
        let trap = trapezoidal::stencil(&mesh);
        let s: f64 = trap.points.iter().map(|p| p.quad * (1.0 + p.tau)).sum();
        assert!((s - 1.5).abs() < 1e-14);
        let hs = hermite_simpson::stencil(&mesh);
        let s: f64 = hs.points.iter().map(|p| p.quad * p.tau.powi(3)).sum();
        assert!((s - 0.25).abs() < 1e-14);
        assert_eq!(hs.points.len(), 7);
        assert_eq!(hs.blocks.len(), 6);
    }
}
