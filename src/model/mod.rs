//! Physics of musculoskeletal systems. Knows nothing about optimisation.
//!
//! Conventions (seed Def. 2.1): ground frame x anterior, y up, z right; SI units, angles in
//! radians. Body index 0 is ground.

pub mod contact;
pub mod edit;
pub mod file;
pub mod function;
pub mod import;
mod loads;
pub mod muscle;
pub mod skeleton;
mod system;

pub use system::{CoordinateActuator, Model, ModelData, MotionType};

use crate::scalar::Real;
use nalgebra::Vector3;

/// Positions of body-fixed points in ground, after forward kinematics at some `q`.
///
/// The seam between the skeleton (which implements it on its kinematics workspace) and
/// everything that attaches to bodies: muscle paths, contact spheres, markers.
pub trait PointKinematics<T: Real> {
    /// Position in ground (m) of point `p` given in the frame of body `body` (0 = ground).
    fn point_in_ground(&self, body: usize, p: &Vector3<T>) -> Vector3<T>;
    /// [`Self::point_in_ground`] of a constant point (cheaper for wide dual numbers).
    fn point_in_ground_f64(&self, body: usize, p: &Vector3<f64>) -> Vector3<T> {
        self.point_in_ground(body, &p.map(T::c))
    }
}
