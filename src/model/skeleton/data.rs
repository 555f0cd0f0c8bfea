//! Workspace for the skeleton algorithms (one per scalar type and thread).

use super::joint::JointModel;
use super::kinematics::RevoluteFrames;
use super::spatial::{Pose, SpatialInertia};
use super::Skeleton;
use crate::scalar::Real;
use nalgebra::{DMatrix, DVector, Vector6};

/// Reusable results and scratch space of the skeleton algorithms, created by
/// [`Skeleton::create_data`]. All per-body quantities are indexed by body (0 = ground) and
/// expressed in the body frame unless stated.
#[derive(Debug, Clone)]
pub struct SkeletonData<T: Real> {
    /// Pose of each body in its parent body.
    pub(crate) x_parent: Vec<Pose<T>>,
    /// Pose of each body in ground (valid after forward kinematics).
    pub(crate) x_world: Vec<Pose<T>>,
    /// Motion subspace columns (body frame), one per velocity index.
    pub(crate) s: Vec<Vector6<T>>,
    /// Joint bias `Ṡq̇` (body frame).
    pub(crate) c_j: Vec<Vector6<T>>,
    /// Joint twist `S q̇` (body frame).
    pub(crate) v_j: Vec<Vector6<T>>,
    /// Body twists `[ω; v_origin]` (body frame).
    pub(crate) v: Vec<Vector6<T>>,
    /// Spatial accelerations (body frame, includes −g at the root).
    pub(crate) a: Vec<Vector6<T>>,
    /// Body wrenches (body frame).
    pub(crate) f: Vec<Vector6<T>>,
    /// Constant spatial inertias about the body origins.
    pub(crate) inertia: Vec<SpatialInertia<T>>,
    /// The same in `f64` (the RNEA multiplies by constants).
    pub(crate) inertia_f: Vec<SpatialInertia<f64>>,
    /// Composite inertias (CRBA).
    pub(crate) ic: Vec<SpatialInertia<T>>,
    /// Joint frames in parent (`P`) and child (`C`) bodies, and `C⁻¹`.
    /// (Constants: kept in `f64` so that products with them stay cheap for dual numbers.)
    pub(crate) po: Vec<Pose<f64>>,
    pub(crate) co: Vec<Pose<f64>>,
    pub(crate) co_inv: Vec<Pose<f64>>,
    /// Per body with a revolute joint, the constants of its pose in the parent
    /// ([`RevoluteFrames`]).
    pub(crate) revolute: Vec<Option<RevoluteFrames>>,
    /// Generalized forces (inverse dynamics output / bias).
    pub(crate) tau: DVector<T>,
    /// Mass matrix (lower and upper triangles filled).
    pub(crate) mass: DMatrix<T>,
    /// Cholesky factor scratch.
    pub(crate) chol: DMatrix<T>,
    /// Generalized accelerations (forward dynamics output).
    pub(crate) qdd: DVector<T>,
    /// Zero vector of length nv.
    pub(crate) zeros: Vec<T>,
}

impl Skeleton {
    /// Allocate a workspace for scalar type `T`.
    pub fn create_data<T: Real>(&self) -> SkeletonData<T> {
        let nb = self.nodes.len();
        let nv = self.nv;
        let pose = |o: &super::Offset| Pose::from_f64(&o.rotation, &o.translation);
        let co: Vec<Pose<f64>> = self.nodes.iter().map(|n| pose(&n.child_offset)).collect();
        let inertia_f: Vec<SpatialInertia<f64>> = self
            .nodes
            .iter()
            .map(|n| SpatialInertia::from_body(n.body.mass, &n.body.com, &n.body.inertia))
            .collect();
        let inertia = inertia_f
            .iter()
            .map(|i| SpatialInertia {
                m: T::c(i.m),
                h: i.h.map(T::c),
                i: i.i.map(T::c),
            })
            .collect();
        let po: Vec<Pose<f64>> = self.nodes.iter().map(|n| pose(&n.parent_offset)).collect();
        let co_inv: Vec<Pose<f64>> = co.iter().map(|p| p.inverse()).collect();
        let revolute = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| match &n.joint {
                JointModel::Revolute(a) => Some(RevoluteFrames::new(a, &po[i], &co[i], &co_inv[i])),
                _ => None,
            })
            .collect();
        SkeletonData {
            x_parent: vec![Pose::identity(); nb],
            x_world: vec![Pose::identity(); nb],
            s: vec![Vector6::zeros(); nv],
            c_j: vec![Vector6::zeros(); nb],
            v_j: vec![Vector6::zeros(); nb],
            v: vec![Vector6::zeros(); nb],
            a: vec![Vector6::zeros(); nb],
            f: vec![Vector6::zeros(); nb],
            inertia,
            inertia_f,
            ic: inertia_zero(nb),
            po,
            co_inv,
            co,
            revolute,
            tau: DVector::zeros(nv),
            mass: DMatrix::zeros(nv, nv),
            chol: DMatrix::zeros(nv, nv),
            qdd: DVector::zeros(nv),
            zeros: vec![T::zero(); nv],
        }
    }
}

fn inertia_zero<T: Real>(nb: usize) -> Vec<SpatialInertia<T>> {
    let z = SpatialInertia {
        m: T::zero(),
        h: nalgebra::Vector3::zeros(),
        i: nalgebra::Matrix3::zeros(),
    };
    vec![z; nb]
}

impl<T: Real> SkeletonData<T> {
    /// Pose of body `i` in ground (after forward kinematics).
    pub fn body_pose(&self, i: usize) -> &Pose<T> {
        &self.x_world[i]
    }

    /// Twist `[ω; v_origin]` of body `i` in its own frame (after [`Skeleton::forward_velocities`]).
    pub fn body_twist(&self, i: usize) -> &Vector6<T> {
        &self.v[i]
    }

    /// Last mass matrix computed by [`Skeleton::mass_matrix`] or forward dynamics.
    pub fn mass_matrix(&self) -> &DMatrix<T> {
        &self.mass
    }
}
