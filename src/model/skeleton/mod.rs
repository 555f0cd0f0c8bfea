//! Rigid multibody tree: bodies, joints, coordinates, and the recursive algorithms on them.
//!
//! Conventions (seed Def. 2.1): ground x anterior, y up, z right; SI units. Body 0 is ground;
//! every other body has exactly one joint to a parent added before it, so body indices are in
//! topological order. Gravity defaults to `(0, −9.81, 0)`.
//!
//! State: generalized positions `q` (length `nq`) and velocities `v` (length `nv`). They have
//! the same length except for ball (nq 4, nv 3) and free (nq 7, nv 6) joints, which store unit
//! quaternions; use [`Skeleton::qdot`] / [`Skeleton::integrate`] to move between them.
//!
//! Model/Data split: [`Skeleton`] is immutable; [`SkeletonData`] (from
//! [`Skeleton::create_data`]) holds every intermediate result, so the algorithms in
//! `kinematics` and `dynamics` never allocate.
//!
//! Algorithms (all generic over `T: Real`, so `Dual64`, `DualSVec64`, `HyperDual64` give exact
//! derivatives): [`Skeleton::forward_kinematics`], [`Skeleton::forward_velocities`],
//! [`Skeleton::point_position`], [`Skeleton::point_velocity`], [`Skeleton::point_jacobian`],
//! [`Skeleton::inverse_dynamics`] (RNEA with external wrenches), [`Skeleton::mass_matrix`]
//! (CRBA), [`Skeleton::forward_dynamics`] (CRBA + Cholesky), [`Skeleton::center_of_mass`],
//! [`Skeleton::kinetic_energy`], [`Skeleton::potential_energy`]. For `f64` callers,
//! [`Skeleton::inverse_dynamics_derivatives`] / [`Skeleton::forward_dynamics_derivatives`]
//! return exact partial Jacobians.
//!
//! Velocity conventions: pin/slider/planar/universal/custom speeds are the coordinate rates
//! (`q̇ = v`, as OpenSim). Ball: `v = ω` of the child frame relative to the parent frame,
//! expressed in the child frame. Free: `v = [ω; v_origin]`, both expressed in the child frame
//! (Pinocchio's convention; Simbody's Free mobilizer expresses them in the parent frame, so an
//! `.osim` importer must map speeds — or model OpenSim FreeJoints as custom joints, which is
//! exact and what the example models do for the pelvis).
//!
//! ```
//! use nalgebra::{Matrix3, Vector3};
//! use sinew::model::skeleton::{Body, Coordinate, Joint, JointKind, Skeleton};
//! let mut b = Skeleton::builder();
//! b.add_body(
//!     Body::new("link", 1.0, Vector3::new(0.0, -0.5, 0.0), Matrix3::identity() * 0.1),
//!     Joint::new("hinge", "ground", JointKind::Pin { axis: Vector3::z() }, vec![Coordinate::new("theta")]),
//! );
//! let skel = b.build().unwrap();
//! let mut d = skel.create_data::<f64>();
//! let tau = skel.inverse_dynamics(&mut d, &[0.3], &[0.0], &[0.0], &[]).to_vec();
//! assert!((tau[0] - 9.81 * 0.5 * 0.3f64.sin()).abs() < 1e-12);
//! ```

pub mod anthropometry;
mod builder;
mod data;
mod derivatives;
mod dynamics;
#[cfg(test)]
mod energy_tests;
pub mod examples;
mod joint;
mod kinematics;
#[cfg(test)]
mod kinematics_tests;
pub mod limits;
pub mod spatial;
#[cfg(test)]
mod tests;
mod weld;
#[cfg(test)]
pub(crate) mod tests_support {
    pub(crate) use super::tests::ad_jacobian;
}

pub use builder::SkeletonBuilder;
pub use data::SkeletonData;
pub use derivatives::DerivativeData;
pub use joint::{JointKind, SpatialTransform, TransformAxis};
pub use weld::WeldMap;

pub(crate) use joint::JointModel;
use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// Errors found while building or using a skeleton.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SkeletonError {
    /// Two bodies, joints or coordinates share a name.
    #[error("duplicate {what} name '{name}'")]
    DuplicateName {
        /// "body", "joint" or "coordinate".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a parent body that was not added before it.
    #[error("joint '{joint}': parent body '{parent}' does not exist (add parents first)")]
    UnknownParent {
        /// Joint name.
        joint: String,
        /// Missing parent.
        parent: String,
    },
    /// Invalid inertial properties.
    #[error("body '{body}': {reason}")]
    InvalidInertia {
        /// Body name.
        body: String,
        /// What is wrong.
        reason: String,
    },
    /// Joint definition problem.
    #[error("joint '{joint}': {reason}")]
    InvalidJoint {
        /// Joint name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// The mass matrix is not positive definite (massless chain?).
    #[error("mass matrix is not positive definite at dof {dof} ('{coordinate}')")]
    SingularMassMatrix {
        /// Velocity index.
        dof: usize,
        /// Coordinate name.
        coordinate: String,
    },
}

/// A rigid body: mass (kg), centre of mass (m, body frame) and inertia about the COM
/// (kg·m², body frame axes).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the COM (kg·m²), symmetric positive semidefinite, triangle inequality.
    pub inertia: Matrix3<f64>,
}

impl Body {
    /// New body.
    pub fn new(name: &str, mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self {
            name: name.to_string(),
            mass,
            com,
            inertia,
        }
    }
}

/// A frame fixed in a body: rotation (columns = frame axes in the body) and origin (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    /// Orientation of the frame in the body.
    pub rotation: Matrix3<f64>,
    /// Origin of the frame in the body (m).
    pub translation: Vector3<f64>,
}

impl Default for Offset {
    fn default() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }
}

impl Offset {
    /// Pure translation.
    pub fn at(translation: Vector3<f64>) -> Self {
        Self {
            translation,
            ..Self::default()
        }
    }

    /// Translation plus OpenSim-style body-fixed X-Y-Z Euler angles (rad).
    pub fn from_xyz_euler(translation: Vector3<f64>, angles: Vector3<f64>) -> Self {
        let r = |a: Vector3<f64>, t| spatial::axis_rotation(&a, t);
        let rotation =
            r(Vector3::x(), angles[0]) * r(Vector3::y(), angles[1]) * r(Vector3::z(), angles[2]);
        Self {
            rotation,
            translation,
        }
    }
}

/// A generalized coordinate (one per generalized velocity).
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Unique name.
    pub name: String,
    /// Default value (rad or m; ignored for quaternion joints, whose default is identity).
    pub default_value: f64,
    /// Allowed range `[min, max]`.
    pub range: (f64, f64),
    /// Locked at its default value (consumers keep q̇ = 0; dynamics here treat it as free).
    pub locked: bool,
    /// Clamp to `range` (see [`Skeleton::clamp_q`]).
    pub clamped: bool,
}

impl Coordinate {
    /// Unlocked, unclamped coordinate with default 0 and range (−∞, ∞).
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            default_value: 0.0,
            range: (f64::NEG_INFINITY, f64::INFINITY),
            locked: false,
            clamped: false,
        }
    }

    /// Set the default value.
    pub fn with_default(mut self, v: f64) -> Self {
        self.default_value = v;
        self
    }

    /// Set the range and clamp to it.
    pub fn with_range(mut self, min: f64, max: f64) -> Self {
        self.range = (min, max);
        self.clamped = true;
        self
    }

    /// Lock the coordinate.
    pub fn locked(mut self) -> Self {
        self.locked = true;
        self
    }
}

/// A joint connecting `parent` body to the body it is added with.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// Parent body name ("ground" for the ground).
    pub parent: String,
    /// Joint type.
    pub kind: JointKind,
    /// Coordinates, one per generalized velocity, in the joint's order.
    pub coordinates: Vec<Coordinate>,
    /// Joint frame in the parent body.
    pub parent_offset: Offset,
    /// Joint frame in the child body.
    pub child_offset: Offset,
}

impl Joint {
    /// New joint with identity offset frames.
    pub fn new(name: &str, parent: &str, kind: JointKind, coordinates: Vec<Coordinate>) -> Self {
        let (parent_offset, child_offset) = (Offset::default(), Offset::default());
        Self {
            name: name.to_string(),
            parent: parent.to_string(),
            kind,
            coordinates,
            parent_offset,
            child_offset,
        }
    }

    /// Set the joint frame in the parent.
    pub fn in_parent(mut self, o: Offset) -> Self {
        self.parent_offset = o;
        self
    }

    /// Set the joint frame in the child.
    pub fn in_child(mut self, o: Offset) -> Self {
        self.child_offset = o;
        self
    }
}

/// Per-body data of a built skeleton (index 0 = ground).
#[derive(Debug, Clone)]
pub(crate) struct BodyNode {
    pub body: Body,
    pub parent: usize,
    pub joint_name: String,
    pub joint: JointModel,
    pub q_start: usize,
    pub v_start: usize,
    pub parent_offset: Offset,
    pub child_offset: Offset,
}

/// Immutable kinematic tree. Build with [`Skeleton::builder`].
#[derive(Debug, Clone)]
pub struct Skeleton {
    pub(crate) nodes: Vec<BodyNode>,
    pub(crate) coordinates: Vec<Coordinate>,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) gravity: Vector3<f64>,
}

impl Skeleton {
    /// Start building a skeleton.
    pub fn builder() -> SkeletonBuilder {
        SkeletonBuilder::new()
    }

    /// Number of generalized positions.
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Number of generalized velocities.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Number of bodies including ground.
    pub fn n_bodies(&self) -> usize {
        self.nodes.len()
    }

    /// Gravity vector in ground (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Coordinates in velocity order.
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    /// Index of a body by name (0 = "ground").
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.body.name == name)
    }

    /// Body by index.
    pub fn body(&self, i: usize) -> &Body {
        &self.nodes[i].body
    }

    /// Velocity index of a coordinate by name.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Index into `q` of a coordinate, or `None` for ball/free joint coordinates (stored as
    /// quaternions) and unknown names.
    pub fn coordinate_q_index(&self, name: &str) -> Option<usize> {
        let v = self.coordinate_index(name)?;
        let n = self
            .nodes
            .iter()
            .find(|n| (n.v_start..n.v_start + n.joint.nv()).contains(&v))?;
        (n.joint.nq() == n.joint.nv()).then(|| n.q_start + (v - n.v_start))
    }

    /// Name of the joint that moves body `i`.
    pub fn joint_name(&self, i: usize) -> &str {
        &self.nodes[i].joint_name
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.nodes.iter().map(|n| n.body.mass).sum()
    }

    /// `(q_start, nq, v_start, nv)` of the joint of body `i`.
    pub fn joint_range(&self, i: usize) -> (usize, usize, usize, usize) {
        let n = &self.nodes[i];
        (n.q_start, n.joint.nq(), n.v_start, n.joint.nv())
    }
}
