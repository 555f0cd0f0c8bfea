//! Muscle force prediction over one control interval, and the excitation that reaches a
//! target force (OpenSim CMC's actuator-force predictor and root solve).
//!
//! Over `[t0, t1]` the musculotendon length follows the cubic Hermite `ℓMT(t)` through
//! `(ℓ0, v0)` at t0 (the simulated state) and `(ℓ1, v1)` at t1 (the predicted configuration,
//! see [`super::DynamicsAt`]), and `vMT = dℓMT/dt`. With the excitation `u` held constant,
//! the muscle's own states `(a, s)` are integrated over the interval
//! ([`super::integrator::Dopri5`]) and the tendon force `F(t1; u)` is returned. `F` increases
//! with `u`, so
//! - `[F(t1; u_min), F(t1; u_max)]` is the force range reachable by the end of the interval
//!   (the bounds of the interval's optimisation), and
//! - the excitation for a target force `F*` is the root of `F(t1; u) − F*`, found by the
//!   Illinois variant of regula falsi starting from the two bounds — i.e. the linearisation
//!   of force against excitation over the interval, refined until `|F − F*| ≤ 1e-6 F0`.

use super::integrator::{Dopri5, IntegratorError};
use crate::model::muscle::{Muscle, TendonModel};

/// ℓMT(t), vMT(t) over one interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LengthPath {
    /// Interval start and end (s).
    pub t: (f64, f64),
    /// ℓMT at the ends (m).
    pub length: (f64, f64),
    /// vMT at the ends (m/s).
    pub speed: (f64, f64),
}

impl LengthPath {
    /// `(ℓMT, vMT)` at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let h = self.t.1 - self.t.0;
        if h <= 0.0 {
            return (self.length.0, self.speed.0);
        }
        let s = ((t - self.t.0) / h).clamp(0.0, 1.0);
        let (l0, l1, m0, m1) = (
            self.length.0,
            self.length.1,
            self.speed.0 * h,
            self.speed.1 * h,
        );
        let l = (2.0 * s.powi(3) - 3.0 * s * s + 1.0) * l0
            + (s.powi(3) - 2.0 * s * s + s) * m0
            + (-2.0 * s.powi(3) + 3.0 * s * s) * l1
            + (s.powi(3) - s * s) * m1;
        let dl = (6.0 * s * s - 6.0 * s) * l0
            + (3.0 * s * s - 4.0 * s + 1.0) * m0
            + (-6.0 * s * s + 6.0 * s) * l1
            + (3.0 * s * s - 2.0 * s) * m1;
        (l, dl / h)
    }
}

/// `(tendon force, d state/dt)` of one muscle in its explicit form.
fn muscle_rhs(m: &Muscle, a: f64, s: f64, lmt: f64, vmt: f64) -> (f64, f64) {
    match m.params.tendon {
        TendonModel::Rigid => (m.rigid(a, lmt, vmt).tendon_force, 0.0),
        TendonModel::CompliantTendonForce => {
            let (o, d) = m.tendon_force_explicit(a, s, lmt, vmt);
            (o.tendon_force, d)
        }
        TendonModel::CompliantFiberLength => {
            let (o, d) = m.fiber_length_explicit(a, s, lmt, vmt);
            (o.tendon_force, d)
        }
    }
}

/// Which predicted force the interval's optimisation constrains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceTarget {
    /// The force at the end of the interval (OpenSim's CMC).
    #[default]
    End,
    /// The mean force over the interval, `(1/Δt) ∫ F dt`: the accelerations the forward
    /// simulation realises on average over the interval then match the desired ones.
    Mean,
}

/// Tendon force of muscle `m` over `path` from states `(a, s)` with constant excitation
/// `u` — at the end or averaged over the interval per `target`; `y` receives the end states
/// `[a, s, ∫F dt]`.
pub fn predict_force(
    m: &Muscle,
    ig: &mut Dopri5,
    (a, s): (f64, f64),
    u: f64,
    path: &LengthPath,
    target: ForceTarget,
    y: &mut [f64; 3],
) -> Result<f64, IntegratorError> {
    *y = [a, s, 0.0];
    let act = &m.params.activation;
    let mut f = |t: f64, x: &[f64], dx: &mut [f64]| {
        let (lmt, vmt) = path.at(t);
        let (ft, ds) = muscle_rhs(m, x[0], x[1], lmt, vmt);
        if !(ft.is_finite() && ds.is_finite()) {
            return Err(format!(
                "muscle '{}': force prediction not finite",
                m.name()
            ));
        }
        dx[0] = act.derivative(u, x[0]);
        dx[1] = ds;
        dx[2] = ft;
        Ok(())
    };
    ig.h_next = 0.0;
    ig.integrate(&mut f, path.t.0, path.t.1, y)?;
    match target {
        ForceTarget::Mean if path.t.1 > path.t.0 => Ok(y[2] / (path.t.1 - path.t.0)),
        _ => {
            let (lmt, vmt) = path.at(path.t.1);
            Ok(muscle_rhs(m, y[0], y[1], lmt, vmt).0)
        }
    }
}

/// Excitation in `[u.0, u.1]` whose predicted force is `target` (N), given the forces
/// `f_bounds` already predicted at the two ends; returns `(u, iterations)`.
#[allow(clippy::too_many_arguments)]
pub fn excitation_for_force(
    m: &Muscle,
    ig: &mut Dopri5,
    state: (f64, f64),
    path: &LengthPath,
    ft: ForceTarget,
    (mut lo, mut hi): (f64, f64),
    (flo, fhi): (f64, f64),
    target: f64,
) -> Result<(f64, usize), IntegratorError> {
    let tol = 1e-6 * m.params.max_isometric_force;
    if target <= flo + tol {
        return Ok((lo, 0));
    }
    if target >= fhi - tol {
        return Ok((hi, 0));
    }
    let (mut glo, mut ghi) = (flo - target, fhi - target);
    let mut y = [0.0; 3];
    let mut side = 0i8;
    for it in 1..=40 {
        let u = (lo * ghi - hi * glo) / (ghi - glo);
        let g = predict_force(m, ig, state, u, path, ft, &mut y)? - target;
        if g.abs() <= tol || hi - lo < 1e-10 {
            return Ok((u, it));
        }
        if g < 0.0 {
            (lo, glo) = (u, g);
            if side == -1 {
                ghi *= 0.5;
            }
            side = -1;
        } else {
            (hi, ghi) = (u, g);
            if side == 1 {
                glo *= 0.5;
            }
            side = 1;
        }
    }
    Ok((0.5 * (lo + hi), 40))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::muscle::MuscleParams;
    use crate::tools::cmc::integrator::IntegratorSettings;

    #[test]
    fn hermite_path_reproduces_ends_and_a_constant_speed() {
        let p = LengthPath {
            t: (1.0, 1.01),
            length: (0.30, 0.301),
            speed: (0.1, 0.1),
        };
        let (l, v) = p.at(1.005);
        assert!(
            (l - 0.3005).abs() < 1e-12 && (v - 0.1).abs() < 1e-9,
            "{l} {v}"
        );
        assert_eq!(p.at(1.01).0, 0.301);
    }

    /// Force rises with excitation, and the root solve lands on a target inside the range.
    #[test]
    fn root_solve_reaches_the_target_force() {
        let m = Muscle::new(MuscleParams::new("vasti", 5000.0, 0.12, 0.14, 0.05)).unwrap();
        let lmt = 0.12 + 0.14 * 1.02;
        let eq = m.equilibrium(0.1, lmt, 0.0).unwrap();
        let path = LengthPath {
            t: (0.0, 0.01),
            length: (lmt, lmt),
            speed: (0.0, 0.0),
        };
        let mut ig = Dopri5::new(3, IntegratorSettings::default());
        let mut y = [0.0; 3];
        let st = (0.1, eq.state);
        let ft = ForceTarget::End;
        let fmin = predict_force(&m, &mut ig, st, 0.0, &path, ft, &mut y).unwrap();
        let fmax = predict_force(&m, &mut ig, st, 1.0, &path, ft, &mut y).unwrap();
        let mean = predict_force(&m, &mut ig, st, 1.0, &path, ForceTarget::Mean, &mut y).unwrap();
        let f_now = eq.norm_tendon_force * 5000.0;
        assert!(fmin < f_now && f_now < fmax, "{fmin} {f_now} {fmax}");
        // Rising force: its mean lies between the start and end values.
        assert!(f_now < mean && mean < fmax, "{f_now} {mean} {fmax}");
        let target = 0.3 * fmin + 0.7 * fmax;
        let (u, it) =
            excitation_for_force(&m, &mut ig, st, &path, ft, (0.0, 1.0), (fmin, fmax), target)
                .unwrap();
        let f = predict_force(&m, &mut ig, st, u, &path, ft, &mut y).unwrap();
        assert!(
            (f - target).abs() < 1e-5 * 5000.0,
            "{f} vs {target} after {it} iterations"
        );
        assert!(it < 30);
    }
}
