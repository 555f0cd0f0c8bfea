//! Musculotendon paths: length ℓMT(q), lengthening speed, moment arms `r = −∂ℓMT/∂q` and the
//! moment-arm matrix R(q) (seed eq 5.1–5.2), exact through dual numbers.
//!
//! A [`PointPath`] is an ordered list of [`PathPoint`]s; its length is the sum of straight
//! segments between consecutive *active* points, positions taken in ground through
//! [`PointKinematics`]. Points are fixed in a body, conditional (active only while one
//! coordinate lies in a closed range; OpenSim `ConditionalPathPoint`), or moving (each location
//! component a [`Function`] of a coordinate; OpenSim `MovingPathPoint`). Wrapping surfaces will
//! be a further [`MusclePath`] variant whose segments may be replaced by geodesics.
//!
//! Derivatives: evaluate the skeleton's kinematics at dual `q` (e.g. `DualSVec64<N>` seeded with
//! the identity) and pass the same `q`: the length's dual part is `∂ℓ/∂q`, so `r = −∂ℓ/∂q`
//! ([`moment_arms`]). With `q + ε q̇` (a `Dual64`), the dual part is the lengthening speed
//! `ℓ̇MT = −rᵀq̇`. Conditional points switch on the real part of `q` only.

use super::math::{re, sqrt};
use super::polynomial::PolynomialPath;
use super::MuscleError;
use crate::model::function::Function;
use crate::model::PointKinematics;
use crate::scalar::Real;
use nalgebra::Vector3;
use num_dual::DualSVec64;

/// One location component driven by a coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct CoordinateDriven {
    /// Index of the coordinate in `q`.
    pub coordinate: usize,
    /// Location component (m) as a function of that coordinate.
    pub function: Function,
}

/// A point of a path.
#[derive(Clone, Debug, PartialEq)]
pub enum PathPoint {
    /// Fixed in `body` at `location` (m, body frame).
    Fixed {
        /// Body index (0 = ground).
        body: usize,
        /// Location in the body frame (m).
        location: Vector3<f64>,
    },
    /// Fixed in `body`, active only while `range.0 ≤ q[coordinate] ≤ range.1`.
    Conditional {
        /// Body index.
        body: usize,
        /// Location in the body frame (m).
        location: Vector3<f64>,
        /// Coordinate index in `q`.
        coordinate: usize,
        /// Closed activity range (coordinate units).
        range: (f64, f64),
    },
    /// Each location component a function of a coordinate.
    Moving {
        /// Body index.
        body: usize,
        /// x, y, z components (boxed: keeps the enum small for the common fixed points).
        location: Box<[CoordinateDriven; 3]>,
    },
}

impl PathPoint {
    /// Body the point is attached to.
    pub fn body(&self) -> usize {
        match self {
            Self::Fixed { body, .. }
            | Self::Conditional { body, .. }
            | Self::Moving { body, .. } => *body,
        }
    }

    /// Is the point part of the path at `q`?
    #[inline]
    pub fn is_active<T: Real>(&self, q: &[T]) -> bool {
        match self {
            Self::Conditional {
                coordinate, range, ..
            } => {
                let x = re(q[*coordinate]);
                x >= range.0 && x <= range.1
            }
            _ => true,
        }
    }

    /// Position in ground at the kinematic state behind `kin` (coordinates `q`).
    #[inline]
    pub fn position<T: Real, K: PointKinematics<T>>(&self, kin: &K, q: &[T]) -> Vector3<T> {
        match self {
            Self::Fixed { body, location } | Self::Conditional { body, location, .. } => {
                kin.point_in_ground_f64(*body, location)
            }
            Self::Moving { body, location } => {
                let p =
                    Vector3::from_fn(|k, _| location[k].function.eval(q[location[k].coordinate]));
                kin.point_in_ground(*body, &p)
            }
        }
    }
}

/// A path made of straight segments between points.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PointPath {
    /// Ordered points, origin first.
    pub points: Vec<PathPoint>,
}

impl PointPath {
    /// Path length at `q` (m). Never allocates.
    pub fn length<T: Real, K: PointKinematics<T>>(&self, kin: &K, q: &[T]) -> T {
        let mut total = T::c(0.0);
        let mut prev: Option<Vector3<T>> = None;
        for p in self.points.iter().filter(|p| p.is_active(q)) {
            let x = p.position(kin, q);
            if let Some(y) = prev {
                let d = x - y;
                total += sqrt(d.dot(&d));
            }
            prev = Some(x);
        }
        total
    }
}

/// The geometry of one muscle's path.
#[derive(Clone, Debug, PartialEq)]
pub enum MusclePath {
    /// Straight segments between (fixed, conditional, moving) points.
    Points(PointPath),
    /// Polynomial surrogate ℓMT(q) (Falisse et al. 2019).
    Polynomial(PolynomialPath),
}

impl MusclePath {
    /// ℓMT at `q`; `kin` must be the skeleton's kinematics at the same `q`.
    pub fn length<T: Real, K: PointKinematics<T>>(&self, kin: &K, q: &[T]) -> T {
        match self {
            Self::Points(p) => p.length(kin, q),
            Self::Polynomial(p) => p.length(q),
        }
    }

    /// Check indices against the model: `nq` coordinates, `nbodies` bodies (incl. ground).
    pub fn validate(&self, muscle: &str, nq: usize, nbodies: usize) -> Result<(), MuscleError> {
        let err = |message: String| MuscleError::Path {
            muscle: muscle.to_string(),
            message,
        };
        match self {
            Self::Polynomial(p) => p.validate(nq).map_err(err),
            Self::Points(p) => {
                if p.points
                    .iter()
                    .filter(|x| !matches!(x, PathPoint::Conditional { .. }))
                    .count()
                    < 2
                {
                    return Err(err("needs at least two non-conditional points".into()));
                }
                for (k, pt) in p.points.iter().enumerate() {
                    if pt.body() >= nbodies {
                        return Err(err(format!(
                            "point {k}: body {} out of range (nbodies = {nbodies})",
                            pt.body()
                        )));
                    }
                    let coords: &[usize] = match pt {
                        PathPoint::Conditional { coordinate, .. } => {
                            std::slice::from_ref(coordinate)
                        }
                        PathPoint::Moving { location, .. } => &[
                            location[0].coordinate,
                            location[1].coordinate,
                            location[2].coordinate,
                        ],
                        PathPoint::Fixed { .. } => &[],
                    };
                    if let Some(c) = coords.iter().find(|&&c| c >= nq) {
                        return Err(err(format!(
                            "point {k}: coordinate {c} out of range (nq = {nq})"
                        )));
                    }
                }
                Ok(())
            }
        }
    }
}

/// Length and moment arms `r_j = −∂ℓ/∂q_j` from a length computed at `q` seeded with the
/// identity (`q[j] = DualSVec64::from_re(q_j)` with unit derivative in slot j).
pub fn moment_arms<const N: usize>(length: &DualSVec64<N>) -> (f64, [f64; N]) {
    let g = length
        .eps
        .unwrap_generic(nalgebra::Const::<N>, nalgebra::U1);
    (length.re, std::array::from_fn(|j| -g[j]))
}

/// Lengthening speed `ℓ̇MT = −Σ_j r_j q̇_j` (m/s) from moment arms and coordinate speeds.
pub fn lengthening_speed(r: &[f64], qdot: &[f64]) -> f64 {
    -r.iter().zip(qdot).map(|(a, b)| a * b).sum::<f64>()
}

/// Seed `q` (length N) as independent dual variables.
pub fn seed_coordinates<const N: usize>(q: &[f64; N]) -> [DualSVec64<N>; N] {
    std::array::from_fn(|j| {
        let mut e = nalgebra::SVector::<f64, N>::zeros();
        e[j] = 1.0;
        DualSVec64::new(q[j], num_dual::Derivative::some(e))
    })
}

/// Moment-arm matrix R(q) of several paths: `lengths[i]` and `r[i * N + j]` (column-major
/// `N × nm`, the layout of [`super::set::generalized_forces`]).
pub fn moment_arm_matrix<const N: usize, K: PointKinematics<DualSVec64<N>>>(
    paths: &[MusclePath],
    kin: &K,
    q: &[DualSVec64<N>; N],
    lengths: &mut [f64],
    r: &mut [f64],
) {
    for (i, p) in paths.iter().enumerate() {
        let (l, ri) = moment_arms(&p.length(kin, q));
        lengths[i] = l;
        r[i * N..(i + 1) * N].copy_from_slice(&ri);
    }
}

#[cfg(test)]
#[path = "path_tests.rs"]
mod tests;
