//! Soft joint limits: OpenSim `CoordinateLimitForce` semantics in SI units.
//!
//! Beyond the upper limit `q_up` the stiffness ramps from 0 to `K_up` over `transition` with
//! the quintic step `σ(s) = 10s³ − 15s⁴ + 6s⁵` (Simbody `Function::Step`), likewise below
//! `q_low`. Generalized force (N·m for rotational, N for translational coordinates):
//!
//! `τ = −K_up σ_up (q − q_up) + K_low σ_low (q_low − q) − c (σ_up + σ_low) q̇`,
//!
//! with `σ_up = σ((q − q_up)/transition)`, `σ_low = σ((q_low − q)/transition)`. OpenSim states
//! limits in degrees and stiffness per degree for rotational coordinates; here everything is
//! in radians (convert with `K_rad = K_deg · 180/π`).

use super::{Skeleton, SkeletonError};
use crate::scalar::Real;

/// Parameters of one soft limit (SI units: rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitParameters {
    /// Stiffness above the upper limit (N·m/rad or N/m), ≥ 0.
    pub upper_stiffness: f64,
    /// Upper limit.
    pub upper_limit: f64,
    /// Stiffness below the lower limit, ≥ 0.
    pub lower_stiffness: f64,
    /// Lower limit (< upper limit).
    pub lower_limit: f64,
    /// Damping (N·m·s/rad or N·s/m), applied only beyond the limits, ≥ 0.
    pub damping: f64,
    /// Width of the smooth onset region (> 0).
    pub transition: f64,
}

/// A soft limit acting on one coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateLimitForce {
    q_index: usize,
    v_index: usize,
    p: LimitParameters,
}

/// Quintic smooth step on `[0, 1]`, clamped outside (branches on the real part only).
#[inline]
pub fn smooth_step<T: Real>(s: T) -> T {
    if s.re() <= 0.0 {
        T::zero()
    } else if s.re() >= 1.0 {
        T::one()
    } else {
        s * s * s * (T::c(10.0) + s * (T::c(-15.0) + s * 6.0))
    }
}

impl CoordinateLimitForce {
    /// Limit on coordinate `coordinate` of `skeleton`. Errors name the coordinate.
    pub fn new(
        skeleton: &Skeleton,
        coordinate: &str,
        p: LimitParameters,
    ) -> Result<Self, SkeletonError> {
        let bad = |reason: &str| SkeletonError::InvalidJoint {
            joint: format!("limit on '{coordinate}'"),
            reason: reason.into(),
        };
        let v_index = skeleton
            .coordinate_index(coordinate)
            .ok_or_else(|| bad("no such coordinate"))?;
        let body = (1..skeleton.n_bodies())
            .find(|&b| {
                let (_, _, vs, nv) = skeleton.joint_range(b);
                (vs..vs + nv).contains(&v_index)
            })
            .ok_or_else(|| bad("coordinate has no joint"))?;
        let (qs, nq, vs, nv) = skeleton.joint_range(body);
        if nq != nv {
            return Err(bad("quaternion joint coordinates cannot have limit forces"));
        }
        if p.transition.is_nan()
            || p.transition <= 0.0
            || p.lower_limit.is_nan()
            || p.upper_limit.is_nan()
            || p.lower_limit >= p.upper_limit
        {
            return Err(bad("need transition > 0 and lower_limit < upper_limit"));
        }
        if p.upper_stiffness < 0.0 || p.lower_stiffness < 0.0 || p.damping < 0.0 {
            return Err(bad("stiffness and damping must be >= 0"));
        }
        Ok(Self {
            q_index: qs + (v_index - vs),
            v_index,
            p,
        })
    }

    /// The limit's parameters (SI units).
    pub fn params(&self) -> &LimitParameters {
        &self.p
    }

    /// Velocity index of the coordinate.
    pub fn coordinate_index(&self) -> usize {
        self.v_index
    }

    /// Generalized force at coordinate value `q` and speed `qdot`.
    pub fn force<T: Real>(&self, q: T, qdot: T) -> T {
        let p = &self.p;
        let up = smooth_step((q - p.upper_limit) / p.transition);
        let low = smooth_step((-q + p.lower_limit) / p.transition);
        let elastic = -(up * p.upper_stiffness) * (q - p.upper_limit)
            + (low * p.lower_stiffness) * (-q + p.lower_limit);
        elastic - (up + low) * qdot * p.damping
    }

    /// Elastic potential energy (J), so that `−dE/dq` is the elastic part of [`Self::force`].
    pub fn potential_energy<T: Real>(&self, q: T) -> T {
        let p = &self.p;
        let e = |k: f64, delta: T| {
            if delta.re() <= 0.0 {
                return T::zero();
            }
            let tr = p.transition;
            if delta.re() >= tr {
                // integral of the ramp up to tr plus the full quadratic beyond it
                (delta * delta * 0.5 - tr * tr / 7.0) * k
            } else {
                let x = delta / tr;
                x * x * x * (T::c(2.0) - x * 2.5 + x * x * (6.0 / 7.0)) * delta * delta * k
            }
        };
        e(p.upper_stiffness, q - p.upper_limit) + e(p.lower_stiffness, -q + p.lower_limit)
    }

    /// Add this limit's generalized force to `tau` (length nv) for state `(q, v)`.
    pub fn apply<T: Real>(&self, q: &[T], v: &[T], tau: &mut [T]) {
        tau[self.v_index] += self.force(q[self.q_index], v[self.v_index]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::examples::planar_gait_10dof;
    use num_dual::{first_derivative, Dual64};

    fn knee_limit() -> CoordinateLimitForce {
        let p = LimitParameters {
            upper_stiffness: 50.0,
            upper_limit: 0.1,
            lower_stiffness: 30.0,
            lower_limit: -2.0,
            damping: 0.2,
            transition: 0.1,
        };
        CoordinateLimitForce::new(&planar_gait_10dof(), "knee_angle_r", p).unwrap()
    }

    #[test]
    fn limit_force_shape() {
        let l = knee_limit();
        assert_eq!(l.force(0.0, 3.0), 0.0, "no force inside the range");
        // fully beyond the transition: linear spring + full damping
        assert!((l.force(0.5, 1.0) - (-50.0 * 0.4 - 0.2)).abs() < 1e-12);
        assert!((l.force(-2.5, -1.0) - (30.0 * 0.5 + 0.2)).abs() < 1e-12);
        // halfway through the transition the step is 1/2
        assert!((l.force(0.15, 0.0) - (-50.0 * 0.5 * 0.05)).abs() < 1e-12);
        let sk = planar_gait_10dof();
        let bad = LimitParameters {
            transition: 0.0,
            ..l.p
        };
        let e = CoordinateLimitForce::new(&sk, "knee_angle_r", bad).unwrap_err();
        assert!(e.to_string().contains("knee_angle_r"));
        assert!(CoordinateLimitForce::new(&sk, "nope", l.p).is_err());
    }

    #[test]
    fn derivatives_and_energy_match_numdiff() {
        let l = knee_limit();
        for q in [-2.3, -2.05, -1.95, 0.0, 0.13, 0.19, 0.6] {
            let (_, dfdq) = first_derivative(|x: Dual64| l.force(x, Dual64::from(0.7)), q);
            let num = crate::numdiff::gradient(|x| l.force(x[0], 0.7), &[q])[0];
            assert!(
                (dfdq - num).abs() < 1e-6 * num.abs().max(1.0),
                "dF/dq at {q}"
            );
            let de = crate::numdiff::gradient(|x| l.potential_energy(x[0]), &[q])[0];
            assert!(
                (de + l.force(q, 0.0)).abs() < 1e-6,
                "energy gradient at {q}"
            );
        }
    }
}
