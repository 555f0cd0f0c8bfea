//! Joint types and their kinematics.
//!
//! A joint connects a parent offset frame `P` (fixed in the parent body) to a child offset frame
//! `C` (fixed in the child body). [`JointKind`] gives the pose of `C` in `P` as a function of the
//! joint's coordinates, the motion subspace `S(q)` (joint twist of `C` relative to `P`, expressed
//! in `C`, is `S(q)·q̇`) and the bias `Ṡ(q, q̇)·q̇`.
//!
//! * Weld: 0 coordinates. Pin (revolute, any axis) and slider: 1 coordinate.
//! * Planar (OpenSim `PlanarJoint`): `[rz, tx, ty]`, rotation about z, translation in the x–y
//!   plane of `P`.
//! * Universal: two body-fixed rotations (default x then y).
//! * Ball: 3D rotation as a unit quaternion, `q = [w, x, y, z]` (nq = 4), `v = ω` in `C`
//!   (nv = 3). No gimbal lock.
//! * Free: `q = [px, py, pz, w, x, y, z]` (position of C in P, quaternion; nq = 7),
//!   `v = [ω; v]` angular and linear velocity of C expressed in C (nv = 6), so `ṗ = R·v`.
//! * Custom (OpenSim `CustomJoint` / `SpatialTransform`): three rotation axes applied in
//!   sequence about body-fixed (successively rotated) axes, `R = R₁(θ₁)R₂(θ₂)R₃(θ₃)`, then three
//!   translations expressed in `P`, `p = Σ τⱼ tⱼ`; every `θ`, `τ` is a [`Function`] of one
//!   coordinate (or a constant).
//!
//! Custom-joint velocity terms are exact: with `uₖ = (Rₖ₊₁…R₃)ᵀ aₖ` the angular velocity is
//! `ω = Σ uₖ θ̇ₖ`, `u̇ₖ = uₖ × Σ_{j>k} uⱼθ̇ⱼ`, `θ̇ = f'(q)q̇`, `θ̈|_{q̈=0} = f''(q)q̇²`; the linear
//! velocity is `v = Rᵀṗ` with `v̇|_{q̈=0} = −ω×v + Rᵀ Σ tⱼ τⱼ'' q̇²`.

use super::spatial::{
    axis_rotation, cross3, join, mat3_mul, mat3_tr_vec, mat3_tr_vecf, quat_rotation, scale3,
    scalef3, Pose,
};
use crate::model::function::Function;
use crate::scalar::Real;
use nalgebra::{Matrix3, Vector3, Vector6};

/// One axis of a custom joint's spatial transform.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    /// Axis direction (normalised when the skeleton is built).
    pub axis: Vector3<f64>,
    /// Index into the joint's coordinate list, or `None` for a constant axis (evaluated at 0).
    pub coordinate: Option<usize>,
    /// Angle (rad) or displacement (m) as a function of the coordinate.
    pub function: Function,
}

impl TransformAxis {
    /// Axis driven by coordinate `coordinate` through `function`.
    pub fn new(axis: Vector3<f64>, coordinate: usize, function: Function) -> Self {
        Self {
            axis,
            coordinate: Some(coordinate),
            function,
        }
    }

    /// Axis equal to coordinate `coordinate` (identity function).
    pub fn identity(axis: Vector3<f64>, coordinate: usize) -> Self {
        Self::new(axis, coordinate, Function::identity())
    }

    /// Axis with constant value (no coordinate).
    pub fn constant(axis: Vector3<f64>, value: f64) -> Self {
        Self {
            axis,
            coordinate: None,
            function: Function::Constant(value),
        }
    }

    /// True for a constant-zero axis (identity rotation / no translation), skipped in kinematics.
    fn is_zero(&self) -> bool {
        self.coordinate.is_none() && self.function == Function::Constant(0.0)
    }

    fn eval<T: Real>(&self, q: &[T], v: &[T]) -> (T, T, T, Option<usize>) {
        match self.coordinate {
            Some(c) => {
                let (f, d1, d2) = self.function.eval_d2(q[c]);
                (f, d1, d2 * v[c] * v[c], Some(c))
            }
            None => (self.function.eval(T::zero()), T::zero(), T::zero(), None),
        }
    }
}

/// OpenSim-style spatial transform: three rotations then three translations.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialTransform {
    /// Rotation axes, applied in order about successively rotated (body-fixed) axes.
    pub rotations: [TransformAxis; 3],
    /// Translation axes, expressed in the parent offset frame.
    pub translations: [TransformAxis; 3],
}

impl SpatialTransform {
    /// All six axes constant zero about x, y, z (a weld); set axes to drive them.
    pub fn zero() -> Self {
        let ax = |i: usize| TransformAxis::constant(Vector3::ith(i, 1.0), 0.0);
        Self {
            rotations: [ax(0), ax(1), ax(2)],
            translations: [ax(0), ax(1), ax(2)],
        }
    }

    fn axes(&self) -> impl Iterator<Item = &TransformAxis> {
        self.rotations.iter().chain(self.translations.iter())
    }

    /// Number of coordinates: one more than the largest coordinate index used.
    pub fn n_coordinates(&self) -> usize {
        self.axes()
            .filter_map(|a| a.coordinate)
            .max()
            .map_or(0, |m| m + 1)
    }
}

/// The type of a joint.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // set-up data, not in hot loops
pub enum JointKind {
    /// Rigid connection (0 coordinates).
    Weld,
    /// Revolute joint about `axis` of `P` (1 coordinate, rad).
    Pin {
        /// Rotation axis.
        axis: Vector3<f64>,
    },
    /// Prismatic joint along `axis` of `P` (1 coordinate, m).
    Slider {
        /// Translation axis.
        axis: Vector3<f64>,
    },
    /// OpenSim PlanarJoint: `[rz, tx, ty]`.
    Planar,
    /// Two body-fixed rotations about `axis1` then `axis2`.
    Universal {
        /// First rotation axis.
        axis1: Vector3<f64>,
        /// Second rotation axis (body-fixed).
        axis2: Vector3<f64>,
    },
    /// Quaternion ball joint (nq = 4, nv = 3).
    Ball,
    /// Quaternion free joint (nq = 7, nv = 6).
    Free,
    /// OpenSim custom joint.
    Custom(SpatialTransform),
}

/// Internal joint model after validation (planar/universal become custom transforms).
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per body; boxing would add an indirection
pub(crate) enum JointModel {
    Weld,
    Revolute(Vector3<f64>),
    Prismatic(Vector3<f64>),
    Ball,
    Free,
    /// Custom transform and its number of coordinates.
    Custom(SpatialTransform, usize),
}

impl JointKind {
    /// Number of generalized velocities (= number of named coordinates).
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Weld => 0,
            JointKind::Pin { .. } | JointKind::Slider { .. } => 1,
            JointKind::Universal { .. } => 2,
            JointKind::Planar | JointKind::Ball => 3,
            JointKind::Free => 6,
            JointKind::Custom(t) => t
                .axes()
                .filter_map(|a| a.coordinate)
                .max()
                .map_or(0, |m| m + 1),
        }
    }

    pub(crate) fn to_model(&self) -> JointModel {
        let id = TransformAxis::identity;
        match self {
            JointKind::Weld => JointModel::Weld,
            JointKind::Pin { axis } => JointModel::Revolute(axis.normalize()),
            JointKind::Slider { axis } => JointModel::Prismatic(axis.normalize()),
            JointKind::Ball => JointModel::Ball,
            JointKind::Free => JointModel::Free,
            JointKind::Planar => {
                let mut t = SpatialTransform::zero();
                t.rotations[2] = id(Vector3::z(), 0);
                t.translations[0] = id(Vector3::x(), 1);
                t.translations[1] = id(Vector3::y(), 2);
                JointModel::Custom(t, 3)
            }
            JointKind::Universal { axis1, axis2 } => {
                let mut t = SpatialTransform::zero();
                t.rotations[0] = id(*axis1, 0);
                t.rotations[1] = id(*axis2, 1);
                JointModel::Custom(normalized(t), 2)
            }
            JointKind::Custom(t) => JointModel::Custom(normalized(t.clone()), t.n_coordinates()),
        }
    }
}

fn normalized(mut t: SpatialTransform) -> SpatialTransform {
    for a in t.rotations.iter_mut().chain(t.translations.iter_mut()) {
        a.axis = a.axis.normalize();
    }
    t
}

impl JointModel {
    pub(crate) fn nq(&self) -> usize {
        match self {
            JointModel::Ball => 4,
            JointModel::Free => 7,
            _ => self.nv(),
        }
    }

    pub(crate) fn nv(&self) -> usize {
        match self {
            JointModel::Weld => 0,
            JointModel::Revolute(_) | JointModel::Prismatic(_) => 1,
            JointModel::Ball => 3,
            JointModel::Free => 6,
            JointModel::Custom(_, nv) => *nv,
        }
    }

    /// Pose of `C` in `P`, motion subspace columns `s` (in `C`) and bias `Ṡq̇` (in `C`).
    pub(crate) fn calc<T: Real>(
        &self,
        q: &[T],
        v: &[T],
        s: &mut [Vector6<T>],
    ) -> (Pose<T>, Vector6<T>) {
        let z3 = Vector3::zeros();
        let unit = |i: usize| Vector3::ith(i, T::one());
        match self {
            JointModel::Weld => (Pose::identity(), Vector6::zeros()),
            JointModel::Revolute(a) => {
                s[0] = join(&a.map(T::c), &z3);
                (
                    Pose {
                        r: axis_rotation(a, q[0]),
                        p: z3,
                    },
                    Vector6::zeros(),
                )
            }
            JointModel::Prismatic(a) => {
                let a = a.map(T::c);
                s[0] = join(&z3, &a);
                (
                    Pose {
                        r: Matrix3::identity(),
                        p: a * q[0],
                    },
                    Vector6::zeros(),
                )
            }
            JointModel::Ball => {
                for (i, si) in s.iter_mut().enumerate().take(3) {
                    *si = join(&unit(i), &z3);
                }
                (
                    Pose {
                        r: quat_rotation(&q[0..4]),
                        p: z3,
                    },
                    Vector6::zeros(),
                )
            }
            JointModel::Free => {
                for (i, si) in s.iter_mut().enumerate().take(6) {
                    *si = Vector6::ith(i, T::one());
                }
                let p = Vector3::new(q[0], q[1], q[2]);
                (
                    Pose {
                        r: quat_rotation(&q[3..7]),
                        p,
                    },
                    Vector6::zeros(),
                )
            }
            JointModel::Custom(t, _) => custom_calc(t, q, v, s),
        }
    }
}

fn custom_calc<T: Real>(
    t: &SpatialTransform,
    q: &[T],
    v: &[T],
    s: &mut [Vector6<T>],
) -> (Pose<T>, Vector6<T>) {
    for si in s.iter_mut() {
        *si = Vector6::zeros();
    }
    // Rotations: R = R0 R1 R2, u_k = (R_{k+1}..R_2)^T a_k.
    let mut r = Matrix3::identity();
    let mut u = [Vector3::zeros(); 3];
    let mut rate = [T::zero(); 3];
    let mut omega = Vector3::zeros();
    let mut bias_w = Vector3::zeros();
    for k in (0..3).rev() {
        let ax = &t.rotations[k];
        if ax.is_zero() {
            continue;
        }
        let (th, d1, d2q2, c) = ax.eval(q, v);
        let rk = axis_rotation(&ax.axis, th);
        u[k] = mat3_tr_vecf(&r, &ax.axis); // r = R_{k+1}..R_2 here
        r = mat3_mul(&rk, &r);
        if let Some(c) = c {
            rate[k] = d1 * v[c];
            let col = &mut s[c];
            let add = scale3(&u[k], d1);
            col[0] += add[0];
            col[1] += add[1];
            col[2] += add[2];
            // w_k = sum_{j>k} u_j rate_j is the current omega before adding this axis.
            bias_w += scale3(&cross3(&u[k], &omega), rate[k]) + scale3(&u[k], d2q2);
            omega += scale3(&u[k], rate[k]);
        }
    }
    let mut p = Vector3::zeros();
    let mut pdot = Vector3::zeros();
    let mut pdd = Vector3::zeros();
    for ax in t.translations.iter().filter(|a| !a.is_zero()) {
        let a = &ax.axis;
        let (tau, d1, d2q2, c) = ax.eval(q, v);
        p += scalef3(a, tau);
        if let Some(c) = c {
            pdot += scalef3(a, d1 * v[c]);
            pdd += scalef3(a, d2q2);
            let add = scale3(&mat3_tr_vecf(&r, a), d1);
            let col = &mut s[c];
            col[3] += add[0];
            col[4] += add[1];
            col[5] += add[2];
        }
    }
    let lin_v = mat3_tr_vec(&r, &pdot);
    let bias_v = -cross3(&omega, &lin_v) + mat3_tr_vec(&r, &pdd);
    (Pose { r, p }, join(&bias_w, &bias_v))
}
