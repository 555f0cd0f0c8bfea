//! Smooth foot–ground contact: spheres fixed on bodies against the ground half-space.
//!
//! Force law of OpenSim's `SmoothSphereHalfSpaceForce` (Serrancolí et al. 2019, IEEE TNSRE
//! 27(9); Falisse et al. 2019), reproduced formula by formula. With penetration `δ` (sphere
//! radius minus height of the centre above the plane), sphere radius `R`, `k = ½E^{2/3}`:
//!
//! * Hertz: `f_H = (4/3) k √(R k) (√(δ² + c_f))^{3/2} · (½ + ½ tanh(b_d δ))`
//! * Hunt–Crossley: `f_HC = f_H (1 + (3/2) c v_n) · (½ + ½ tanh(b_v (v_n + 2/(3c))))`,
//!   `v_n` = velocity of the contact point *into* the ground.
//! * Friction: `v_s = √(|v_t|² + c_f)`, `v_r = v_s / v_t^trans`,
//!   `f_f = f_HC (min(v_r, 1)(μ_d + 2(μ_s − μ_d)/(1 + v_r²)) + μ_v v_s)`, opposing `v_t`.
//!
//! The force acts on the sphere body at the contact point `centre − (R − δ/2) n` (midway into the
//! overlap), `n` the plane's outward normal (ground +y by default). Forces are in N, in ground.

mod grf;

pub use grf::{ground_reaction, GroundReaction};

use crate::model::skeleton::spatial::{ang, crossf, dot3f, mat3_vec, scalef3};
use crate::model::skeleton::{Skeleton, SkeletonData};
use crate::scalar::Real;
use nalgebra::{Vector3, Vector6};
use thiserror::Error;

/// Invalid contact definition.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ContactError {
    /// A parameter is out of range.
    #[error("contact sphere '{name}': {reason}")]
    InvalidParameter {
        /// Sphere name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// Parameters of the smooth Hunt–Crossley contact (OpenSim property names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParameters {
    /// Effective Young's modulus `E` (N/m²).
    pub stiffness: f64,
    /// Hunt–Crossley dissipation `c` (s/m), > 0.
    pub dissipation: f64,
    /// Static friction coefficient.
    pub static_friction: f64,
    /// Dynamic friction coefficient.
    pub dynamic_friction: f64,
    /// Viscous friction coefficient (s/m).
    pub viscous_friction: f64,
    /// Slip speed at which friction saturates (m/s).
    pub transition_velocity: f64,
    /// Small constant `c_f` keeping derivatives non-zero (N).
    pub constant_contact_force: f64,
    /// Smoothness `b_d` of the Hertz onset (1/m).
    pub hertz_smoothing: f64,
    /// Smoothness `b_v` of the Hunt–Crossley cut-off (s/m).
    pub hunt_crossley_smoothing: f64,
}

impl Default for ContactParameters {
    /// The values used in the predictive gait simulations of Falisse et al. (2019):
    /// E = 1e6, c = 2, μ_s = μ_d = 0.8, μ_v = 0.5, v_t = 0.2, c_f = 1e-5, b_d = 300, b_v = 50.
    fn default() -> Self {
        Self {
            stiffness: 1e6,
            dissipation: 2.0,
            static_friction: 0.8,
            dynamic_friction: 0.8,
            viscous_friction: 0.5,
            transition_velocity: 0.2,
            constant_contact_force: 1e-5,
            hertz_smoothing: 300.0,
            hunt_crossley_smoothing: 50.0,
        }
    }
}

/// The contact plane: a point on it and its outward (upward) unit normal, in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// A point on the plane (m).
    pub point: Vector3<f64>,
    /// Outward unit normal (pointing out of the ground).
    pub normal: Vector3<f64>,
}

impl Default for HalfSpace {
    /// The ground plane y = 0.
    fn default() -> Self {
        Self {
            point: Vector3::zeros(),
            normal: Vector3::y(),
        }
    }
}

/// A contact sphere fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSphere {
    /// Name (for messages and outputs).
    pub name: String,
    /// Body index in the skeleton.
    pub body: usize,
    /// Sphere centre in the body frame (m).
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Force-law parameters.
    pub params: ContactParameters,
    /// Ground plane.
    pub plane: HalfSpace,
}

/// Contact force on a sphere and where it acts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce<T: Real> {
    /// Force on the sphere body (N, ground frame).
    pub force: Vector3<T>,
    /// Application point (m, ground frame).
    pub point: Vector3<T>,
    /// Penetration depth δ (m; negative when separated).
    pub penetration: T,
}

impl<T: Real> ContactForce<T> {
    /// Ground-frame wrench `[p × f; f]` for [`Skeleton::inverse_dynamics`] external forces.
    pub fn wrench(&self) -> Vector6<T> {
        crate::model::skeleton::spatial::wrench_at_point(&self.force, &self.point)
    }
}

impl ContactSphere {
    /// Validated sphere on `body` of `skeleton` (the plane normal is normalised).
    pub fn new(
        name: &str,
        skeleton: &Skeleton,
        body: &str,
        center: Vector3<f64>,
        radius: f64,
        params: ContactParameters,
    ) -> Result<Self, ContactError> {
        let bad = |reason: &str| ContactError::InvalidParameter {
            name: name.into(),
            reason: reason.into(),
        };
        let body = skeleton
            .body_index(body)
            .ok_or_else(|| bad("unknown body"))?;
        if ![radius, params.stiffness, params.dissipation]
            .iter()
            .all(|&x| x > 0.0)
        {
            return Err(bad("radius, stiffness and dissipation must be > 0"));
        }
        if params.transition_velocity.is_nan()
            || params.transition_velocity <= 0.0
            || params.constant_contact_force < 0.0
        {
            return Err(bad(
                "transition_velocity must be > 0 and constant_contact_force >= 0",
            ));
        }
        let p = params;
        if p.static_friction < 0.0 || p.dynamic_friction < 0.0 || p.viscous_friction < 0.0 {
            return Err(bad("friction coefficients must be >= 0"));
        }
        Ok(Self {
            name: name.into(),
            body,
            center,
            radius,
            params,
            plane: HalfSpace::default(),
        })
    }

    /// Use another contact plane (its normal is normalised; must be non-zero).
    pub fn with_plane(
        mut self,
        point: Vector3<f64>,
        normal: Vector3<f64>,
    ) -> Result<Self, ContactError> {
        let norm = normal.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ContactError::InvalidParameter {
                name: self.name.clone(),
                reason: "plane normal must be non-zero".into(),
            });
        }
        self.plane = HalfSpace {
            point,
            normal: normal / norm,
        };
        Ok(self)
    }

    /// Force on the sphere from the kinematics in `d` (after
    /// [`Skeleton::forward_velocities`]).
    pub fn calc<T: Real>(&self, skeleton: &Skeleton, d: &SkeletonData<T>) -> ContactForce<T> {
        let pose = d.body_pose(self.body);
        let center = pose.apply_f64(&self.center);
        let omega = mat3_vec(&pose.r, &ang(d.body_twist(self.body)));
        let vel = skeleton.point_velocity_f64(d, self.body, &self.center);
        self.force_from_motion(&center, &vel, &omega)
    }

    /// Force law given the sphere centre position and velocity and the body's angular velocity,
    /// all in ground.
    pub fn force_from_motion<T: Real>(
        &self,
        center: &Vector3<T>,
        vel: &Vector3<T>,
        omega: &Vector3<T>,
    ) -> ContactForce<T> {
        let p = &self.params;
        // The plane's normal and point are constants: products with them go through
        // `dot3f`/`scalef3`, which skip their zero entries.
        let nf = &self.plane.normal;
        let n3 = [nf[0], nf[1], nf[2]];
        let r = self.radius;
        let rel = Vector3::from_fn(|i, _| center[i] - self.plane.point[i]);
        let height = dot3f([&rel[0], &rel[1], &rel[2]], n3);
        let delta = -height + r;
        // point − centre = −n (r − δ/2), so ω × (point − centre) = (n × ω)(r − δ/2).
        let depth = -delta * 0.5 + r;
        let nd = scalef3(nf, depth);
        let point = Vector3::from_fn(|i, _| center[i].sub_r(&nd[i]));
        let nxw = crossf(nf, omega);
        let v = Vector3::from_fn(|i, _| vel[i].add_r(&nxw[i].mul_r(&depth)));
        let vn = -dot3f([&v[0], &v[1], &v[2]], n3); // into the ground
        let nvn = scalef3(nf, vn);
        let vt = Vector3::from_fn(|i, _| v[i].add_r(&nvn[i]));
        let k = 0.5 * p.stiffness.powf(2.0 / 3.0);
        let cf = p.constant_contact_force;
        let root4 = (delta * delta + cf).sqrt().sqrt(); // (√(δ²+c_f))^{3/2} = root4³
        let fh = root4 * root4 * root4 * ((4.0 / 3.0) * k * (r * k).sqrt());
        let fh = fh * ((delta * p.hertz_smoothing).tanh() * 0.5 + 0.5);
        let c = p.dissipation;
        let fhc = fh * (vn * (1.5 * c) + 1.0);
        let fhc = fhc * (((vn + 2.0 / (3.0 * c)) * p.hunt_crossley_smoothing).tanh() * 0.5 + 0.5);
        let vslip = (vt.norm_squared() + cf).sqrt();
        let vrel = vslip / p.transition_velocity;
        let sat = if vrel.re() < 1.0 { vrel } else { T::one() };
        let (us, ud) = (p.static_friction, p.dynamic_friction);
        let mu = sat * ((vrel * vrel + 1.0).recip() * (2.0 * (us - ud)) + ud)
            + vslip * p.viscous_friction;
        let (nf_c, tang) = (scalef3(nf, fhc), fhc * mu / vslip);
        let force = Vector3::from_fn(|i, _| nf_c[i].sub_r(&vt[i].mul_r(&tang)));
        ContactForce {
            force,
            point,
            penetration: delta,
        }
    }
}

/// Evaluate every sphere (after [`Skeleton::forward_velocities`]), write the forces into `out`
/// (same length as `spheres`) and add their wrenches to `f_ext` (one per body, ground frame).
pub fn apply_contacts<T: Real>(
    spheres: &[ContactSphere],
    skeleton: &Skeleton,
    d: &SkeletonData<T>,
    f_ext: &mut [Vector6<T>],
    out: &mut [ContactForce<T>],
) {
    assert_eq!(
        out.len(),
        spheres.len(),
        "apply_contacts: one output per sphere"
    );
    for (s, o) in spheres.iter().zip(out.iter_mut()) {
        *o = s.calc(skeleton, d);
        f_ext[s.body] += o.wrench();
    }
}

#[cfg(test)]
mod tests;
