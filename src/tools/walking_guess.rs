//! A walking guess that needs no data: one step (half a gait cycle, duration `T`), built from textbook joint-angle shapes and made roughly consistent with the dynamics.
//!
//! Gait phase of the right leg `τ = t / 2T` (right heel strike at `τ = 0`), the left leg half
//! a cycle later. Sagittal patterns in degrees, in the sign conventions of OpenSim's 2D gait
//! models (hip + flexion relative to a pelvis tilted ≈ −15°, knee − flexion, ankle +
//! dorsiflexion). The shapes are our smooth fit, by eye, to the measured half cycle of Moco's
//! example2DWalking (`referenceCoordinates.sto`, Falisse/Umberger data): hip ≈ 1…39°, stance
//! knee ≈ −7…−15°, swing knee peak ≈ −45°, ankle push-off dip to ≈ −3.5° at τ ≈ 0.6 and
//! ≈ 16° in late swing. A starting point, not data:
//!
//! ```text
//! hip flexion   20 + 19 cos 2πτ
//! knee angle    −(9 + 36 G(τ; 0.75, 0.15))
//! ankle angle   10 − 14 G(τ; 0.6, 0.06) + 6 G(τ; 0.9, 0.1)
//! G(τ; c, w) = exp(−((τ − c)/w)²), τ taken periodically
//! ```
//!
//! The pelvis height at each instant is the one at which the (static, `q̇ = 0`) contact
//! forces carry body weight, Σ F_y = m g, found by bisection — so the guess starts with feet
//! on the ground and without free fall — and the forward coordinate moves so that the loaded
//! contact points do not slide on average (the speed the patterns imply, not `v`). Speeds and
//! accelerations are central differences of those curves (a guess, not a derivative used by
//! the optimiser); activations and excitations start at a low, steady 0.05. Other
//! coordinates keep the values given in `base` (e.g. the middle of their bounds).

use crate::dynamics::musculoskeletal::MuscleDriven;
use crate::trajectory::Trajectory;
use std::f64::consts::PI;

/// Activation and excitation of every muscle in the guess.
const ACTIVATION: f64 = 0.05;
/// Samples of the guess table over the step.
const SAMPLES: usize = 41;

fn bump(tau: f64, c: f64, w: f64) -> f64 {
    let d = (tau - c + 0.5).rem_euclid(1.0) - 0.5;
    (-(d / w).powi(2)).exp()
}

/// Textbook sagittal angle (rad) of a coordinate named like `hip_flexion_r`, `knee_angle_l`,
/// `ankle_angle_r` at right-leg phase `tau`; `None` for other coordinates.
fn pattern(name: &str, tau: f64) -> Option<f64> {
    let tau = match name.rsplit('_').next() {
        Some("r") => tau,
        Some("l") => tau + 0.5,
        _ => return None,
    };
    let deg = PI / 180.0;
    let v = if name.starts_with("hip_flexion") {
        20.0 + 19.0 * (2.0 * PI * tau).cos()
    } else if name.starts_with("knee_angle") {
        -(9.0 + 36.0 * bump(tau, 0.75, 0.15))
    } else if name.starts_with("ankle_angle") {
        10.0 - 14.0 * bump(tau, 0.6, 0.06) + 6.0 * bump(tau, 0.9, 0.1)
    } else {
        return None;
    };
    Some(v * deg)
}

/// Coordinates at time `t` (forward coordinate at 0): patterns, pelvis height supporting
/// body weight (coordinate `height`, when given), `base` elsewhere.
struct Poser<'a> {
    dynamics: &'a MuscleDriven,
    base: &'a [f64],
    forward: usize,
    height: Option<usize>,
    duration: f64,
}

impl Poser<'_> {
    fn q(&self, t: f64) -> Vec<f64> {
        let m = self.dynamics.model();
        let tau = t / (2.0 * self.duration);
        let mut q = self.base.to_vec();
        for (i, c) in m.skeleton.coordinates().iter().enumerate() {
            if let Some(v) = pattern(&c.name, tau) {
                q[i] = v;
            }
        }
        q[self.forward] = 0.0;
        if let Some(k) = self.height {
            q[k] = self.supporting_height(&mut q, k);
        }
        q
    }

    /// Static (`q̇ = 0`) contact forces at `q`: (vertical force, application point x) per sphere.
    fn loads(&self, q: &[f64]) -> Vec<(f64, f64)> {
        let m = self.dynamics.model();
        let mut d = m.create_data::<f64>();
        m.contact_forces(&mut d, q, &vec![0.0; q.len()]);
        d.contact_forces
            .iter()
            .map(|c| (c.force[1], c.point[0]))
            .collect()
    }

    /// Value of coordinate `k` at which static contact carries body weight (bisection on
    /// the monotone vertical contact force).
    fn supporting_height(&self, q: &mut [f64], k: usize) -> f64 {
        let m = self.dynamics.model();
        let weight = m.skeleton.total_mass() * m.skeleton.gravity().norm();
        let (mut lo, mut hi) = (q[k] - 0.5, q[k] + 0.5);
        for _ in 0..50 {
            q[k] = 0.5 * (lo + hi);
            let fy: f64 = self.loads(q).iter().map(|l| l.0).sum();
            if fy > weight {
                lo = q[k];
            } else {
                hi = q[k];
            }
        }
        0.5 * (lo + hi)
    }

    /// Forward speed that keeps the loaded contact points from sliding on average:
    /// `−Σ_s w_s ẋ_s` with `w_s` the share of body weight on sphere `s` and `ẋ_s` its
    /// application point's forward speed relative to the forward coordinate.
    fn no_slip_speed(&self, t: f64) -> f64 {
        let h = 1e-4 * self.duration;
        let (l0, lm, lp) = (
            self.loads(&self.q(t)),
            self.loads(&self.q(t - h)),
            self.loads(&self.q(t + h)),
        );
        let total: f64 = l0.iter().map(|l| l.0).sum();
        let mean: f64 = (0..l0.len())
            .map(|s| l0[s].0 * (lp[s].1 - lm[s].1) / (2.0 * h))
            .sum();
        -mean / total.max(f64::MIN_POSITIVE)
    }
}

/// The guess table (see the module docs): values, speeds, accelerations of every coordinate,
/// activations and excitations. `base` holds one value per coordinate for those without a
/// pattern; `forward` names the forward coordinate; a coordinate named `pelvis_ty` (if any)
/// gets the weight-supporting height. `None` when `forward` is not a coordinate.
pub fn walking_guess(
    dynamics: &MuscleDriven,
    base: &[f64],
    forward: &str,
    duration: f64,
) -> Option<Trajectory> {
    let m = dynamics.model();
    let nq = m.nq();
    let poser = Poser {
        dynamics,
        base,
        forward: m.coordinate_index(forward)?,
        height: m.coordinate_index("pelvis_ty"),
        duration,
    };
    let path = |i: usize| dynamics.coordinate_path(i);
    let mut labels: Vec<String> = (0..nq).map(|i| format!("{}/value", path(i))).collect();
    labels.extend((0..nq).map(|i| format!("{}/speed", path(i))));
    labels.extend((0..nq).map(|i| format!("{}/accel", path(i))));
    for mu in &m.muscles.muscles {
        labels.push(format!("/forceset/{}/activation", mu.name()));
        labels.push(format!("/forceset/{}", mu.name()));
    }
    // Samples k = −1 ..= SAMPLES: one extra on each side for central differences over the
    // sample spacing (the supporting height has kinks where the load passes between
    // spheres; finer steps would turn them into huge accelerations).
    let dt = duration / (SAMPLES - 1) as f64;
    let ts: Vec<f64> = (0..SAMPLES + 2).map(|k| (k as f64 - 1.0) * dt).collect();
    let mut qs: Vec<Vec<f64>> = ts.iter().map(|&t| poser.q(t)).collect();
    let vf: Vec<f64> = ts.iter().map(|&t| poser.no_slip_speed(t)).collect();
    // Forward coordinate: trapezoidal integral of the no-slip speed, 0 at t = 0.
    let mut x = -0.5 * dt * (vf[0] + vf[1]);
    for k in 0..qs.len() {
        if k > 0 {
            x += 0.5 * dt * (vf[k - 1] + vf[k]);
        }
        qs[k][poser.forward] = x;
    }
    let values = (1..=SAMPLES)
        .map(|k| {
            let (qm, q0, qp) = (&qs[k - 1], &qs[k], &qs[k + 1]);
            let mut row = q0.clone();
            row.extend((0..nq).map(|i| (qp[i] - qm[i]) / (2.0 * dt)));
            row[nq + poser.forward] = vf[k];
            row.extend((0..nq).map(|i| (qp[i] - 2.0 * q0[i] + qm[i]) / (dt * dt)));
            row.extend(std::iter::repeat_n(ACTIVATION, 2 * m.nm()));
            row
        })
        .collect();
    Some(Trajectory {
        name: "walking guess".into(),
        in_degrees: false,
        time: ts[1..=SAMPLES].to_vec(),
        labels,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_have_textbook_extremes() {
        let deg = 180.0 / PI;
        let sample = |name: &str| -> Vec<f64> {
            (0..1000)
                .map(|k| pattern(name, k as f64 / 1000.0).unwrap() * deg)
                .collect()
        };
        let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::MAX, f64::min);
        // Moco example2DWalking reference half cycle: hip 1…39°, swing knee peak ≈ −45°,
        // ankle −3.5…16°.
        let hip = sample("hip_flexion_r");
        assert!((max(&hip) - 39.0).abs() < 0.1 && (min(&hip) - 1.0).abs() < 0.1);
        let knee = sample("knee_angle_r");
        assert!((43.0..47.0).contains(&-min(&knee)) && (7.0..10.0).contains(&-max(&knee)));
        let ankle = sample("ankle_angle_r");
        assert!((15.0..18.0).contains(&max(&ankle)));
        assert!((-5.0..-2.0).contains(&min(&ankle)));
        // The left leg is half a cycle behind.
        let (r, l) = (pattern("knee_angle_r", 0.72), pattern("knee_angle_l", 0.22));
        assert!((r.unwrap() - l.unwrap()).abs() < 1e-12);
        assert!(pattern("pelvis_ty", 0.3).is_none());
    }
}
