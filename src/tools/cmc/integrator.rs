//! Adaptive explicit Runge–Kutta integration: Dormand–Prince 5(4) with error control
//! (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5).
//!
//! One step from `(t, y)` with size `h` evaluates the seven stages of the Dormand–Prince
//! tableau (FSAL: the last stage is the next step's first), advances with the 5th-order
//! weights and estimates the local error as the difference to the embedded 4th-order
//! solution. The step is accepted when the scaled RMS error
//! `‖e‖ = sqrt(mean((eᵢ / (atol + rtol · max(|yᵢ|, |ŷᵢ|)))²)) ≤ 1`, and the next step size is
//! `h · min(5, max(0.2, 0.9 ‖e‖^(−1/5)))` (no increase right after a rejection).
//!
//! Why our own (≈150 lines) rather than a crate: `ode_solvers` records every step's state in
//! growing vectors and owns the system per solve, `diffsol` is a large implicit-solver
//! framework; CMC integrates hundreds of short intervals and needs a workspace allocated once,
//! slices in and out, and failures that name the time and cause.
//!
//! The workspace is allocated by [`Dopri5::new`]; [`Dopri5::integrate`] never allocates.

/// Why an integration stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegratorError {
    /// The right-hand side reported a failure.
    #[error("t = {t:.6} s: {cause}")]
    Rhs {
        /// Time of the failing evaluation (s).
        t: f64,
        /// What the right-hand side reported.
        cause: String,
    },
    /// The error test kept failing down to the minimum step size.
    #[error("t = {t:.6} s: step size {h:.3e} s below the minimum (error estimate {error:.3e})")]
    StepTooSmall {
        /// Time (s).
        t: f64,
        /// Step tried (s).
        h: f64,
        /// Scaled error of the last attempt.
        error: f64,
    },
    /// More steps than allowed.
    #[error("t = {t:.6} s: more than {max_steps} integrator steps")]
    MaxSteps {
        /// Time reached (s).
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// A state or derivative became NaN or infinite.
    #[error("t = {t:.6} s: state {index} is not finite")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// Index into the state vector.
        index: usize,
    },
}

/// Tolerances and step limits (OpenSim CMC setup: `integrator_error_tolerance`,
/// `minimum_integrator_step_size`, `maximum_integrator_step_size`,
/// `maximum_number_of_integrator_steps`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntegratorSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Smallest step (s).
    pub min_step: f64,
    /// Largest step (s).
    pub max_step: f64,
    /// Step limit per [`Dopri5::integrate`] call.
    pub max_steps: usize,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-5,
            atol: 1e-5,
            min_step: 1e-8,
            max_step: 1.0,
            max_steps: 20_000,
        }
    }
}

/// Steps taken by one call.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus embedded 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Dormand–Prince 5(4) workspace for states of a fixed size.
#[derive(Clone, Debug)]
pub struct Dopri5 {
    k: [Vec<f64>; 7],
    y_new: Vec<f64>,
    settings: IntegratorSettings,
    /// Step size to try first in the next call (carried across calls).
    pub h_next: f64,
}

/// A right-hand side `ẏ = f(t, y)`: fills `dy`, or reports why it cannot.
pub type RhsResult = Result<(), String>;

impl Dopri5 {
    /// Workspace for `n` states.
    pub fn new(n: usize, settings: IntegratorSettings) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            y_new: vec![0.0; n],
            h_next: 0.0,
            settings,
        }
    }

    /// Settings in use.
    pub fn settings(&self) -> &IntegratorSettings {
        &self.settings
    }

    fn stage(
        &mut self,
        s: usize,
        t: f64,
        h: f64,
        y: &[f64],
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> RhsResult,
    ) -> Result<(), IntegratorError> {
        let (done, rest) = self.k.split_at_mut(s);
        for (i, yn) in self.y_new.iter_mut().enumerate() {
            let mut acc = y[i];
            for (j, kj) in done.iter().enumerate() {
                acc += h * A[s][j] * kj[i];
            }
            *yn = acc;
        }
        let ts = t + C[s] * h;
        f(ts, &self.y_new, &mut rest[0]).map_err(|cause| IntegratorError::Rhs { t: ts, cause })
    }

    /// One attempted step; leaves the 5th-order solution in `y_new` and returns the scaled
    /// error norm (k[0] must hold f(t, y)).
    fn attempt(
        &mut self,
        t: f64,
        h: f64,
        y: &[f64],
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> RhsResult,
    ) -> Result<f64, IntegratorError> {
        for s in 1..7 {
            self.stage(s, t, h, y, f)?;
        }
        // Stage 7 was evaluated at the 5th-order solution (A[6] = b), held in y_new.
        let (rtol, atol) = (self.settings.rtol, self.settings.atol);
        let mut sum = 0.0;
        for (i, (yi, yn)) in y.iter().zip(&self.y_new).enumerate() {
            let e: f64 = h * (0..7).map(|s| E[s] * self.k[s][i]).sum::<f64>();
            let sc = atol + rtol * yi.abs().max(yn.abs());
            sum += (e / sc).powi(2);
        }
        Ok((sum / y.len().max(1) as f64).sqrt())
    }

    /// Integrate `y` from `t0` to `t1` in place. Evaluations per step: 6 (FSAL).
    pub fn integrate(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> RhsResult,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<IntegratorStats, IntegratorError> {
        let s = self.settings;
        let mut st = IntegratorStats::default();
        let mut t = t0;
        let span = t1 - t0;
        if span <= 0.0 {
            return Ok(st);
        }
        let mut h = if self.h_next > 0.0 {
            self.h_next
        } else {
            (span * 0.1).max(s.min_step)
        };
        f(t, y, &mut self.k[0]).map_err(|cause| IntegratorError::Rhs { t, cause })?;
        st.evaluations += 1;
        let mut rejected_last = false;
        while t < t1 {
            if st.accepted + st.rejected >= s.max_steps {
                return Err(IntegratorError::MaxSteps {
                    t,
                    max_steps: s.max_steps,
                });
            }
            h = h.min(s.max_step).min(t1 - t);
            let last = t + h >= t1 - 1e-14 * t1.abs().max(1.0);
            // A stage the right-hand side cannot evaluate (e.g. a muscle pushed out of its
            // domain by too large a step) rejects the step like a failed error test.
            let (err, failure) = match self.attempt(t, h, y, f) {
                Ok(e) => (e, None),
                Err(e) => (f64::INFINITY, Some(e)),
            };
            st.evaluations += 6;
            if !err.is_finite() {
                let index = self.y_new.iter().position(|v| !v.is_finite()).unwrap_or(0);
                if h <= s.min_step {
                    return Err(failure.unwrap_or(IntegratorError::NonFinite { t, index }));
                }
                h = (h * 0.25).max(s.min_step);
                st.rejected += 1;
                rejected_last = true;
                continue;
            }
            if err <= 1.0 {
                t = if last { t1 } else { t + h };
                y.copy_from_slice(&self.y_new);
                self.k.swap(0, 6);
                st.accepted += 1;
                let grow = if rejected_last { 1.0 } else { 5.0 };
                h *= (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, grow);
                self.h_next = h;
                rejected_last = false;
            } else {
                if h <= s.min_step {
                    return Err(IntegratorError::StepTooSmall { t, h, error: err });
                }
                h = (h * (0.9 * err.powf(-0.2)).max(0.2)).max(s.min_step);
                st.rejected += 1;
                rejected_last = true;
            }
        }
        Ok(st)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator ÿ = −ω² y: y(t) = cos ωt, error ≤ a few tolerances per period.
    #[test]
    fn oscillator_matches_closed_form_within_tolerance() {
        let w = 2.0 * std::f64::consts::PI;
        for tol in [1e-5, 1e-8] {
            let set = IntegratorSettings {
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            let mut ig = Dopri5::new(2, set);
            let mut y = [1.0, 0.0];
            let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| {
                dy[0] = y[1];
                dy[1] = -w * w * y[0];
                Ok(())
            };
            let mut total = IntegratorStats::default();
            for k in 0..100 {
                let s = ig
                    .integrate(&mut f, k as f64 * 0.02, (k + 1) as f64 * 0.02, &mut y)
                    .unwrap();
                total.accepted += s.accepted;
            }
            let err = (y[0] - (w * 2.0).cos())
                .abs()
                .max((y[1] + w * (w * 2.0).sin()).abs() / w);
            assert!(err < 50.0 * tol, "tol {tol}: error {err}");
            assert!(total.accepted >= 100, "at least one step per interval");
        }
    }

    /// Stiff-ish decay ẏ = −1000 (y − cos t) stays stable (step control) and the error of a
    /// failing right-hand side names its time.
    #[test]
    fn step_control_and_failures_name_the_time() {
        let mut ig = Dopri5::new(1, IntegratorSettings::default());
        let mut y = [0.0];
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -1000.0 * (y[0] - t.cos());
            Ok(())
        };
        ig.integrate(&mut f, 0.0, 1.0, &mut y).unwrap();
        // Quasi-steady solution y ≈ cos t + sin t / 1000.
        assert!(
            (y[0] - (1f64.cos() + 1f64.sin() / 1000.0)).abs() < 1e-4,
            "{}",
            y[0]
        );
        let mut bad = |t: f64, _y: &[f64], dy: &mut [f64]| {
            dy[0] = 1.0;
            if t > 0.5 {
                Err("muscle 'x' left its domain".to_string())
            } else {
                Ok(())
            }
        };
        let e = Dopri5::new(1, IntegratorSettings::default())
            .integrate(&mut bad, 0.0, 1.0, &mut [0.0])
            .unwrap_err();
        assert!(
            matches!(e, IntegratorError::Rhs { t, .. } if t > 0.5),
            "{e}"
        );
        assert!(e.to_string().contains("muscle 'x'"));
        let mut nan = |_t: f64, _y: &[f64], dy: &mut [f64]| {
            dy[0] = f64::NAN;
            Ok(())
        };
        let e = Dopri5::new(1, IntegratorSettings::default())
            .integrate(&mut nan, 0.0, 1.0, &mut [0.0])
            .unwrap_err();
        assert!(matches!(e, IntegratorError::NonFinite { .. }), "{e}");
    }
}
