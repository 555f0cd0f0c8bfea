//! Desired (experimental) kinematics q_exp(t), q̇_exp(t), q̈_exp(t) at any time.
//!
//! The table is resampled onto a uniform grid with its most frequent row spacing (an RRA
//! output holds a 1 ms grid plus integrator steps in between; grid rows fall on its rows),
//! then filtered (optional) and differentiated exactly as sinew's inverse-dynamics tool does
//! ([`crate::tools::inverse_dynamics::kinematics`]: odd padding, 3rd-order Butterworth
//! forward–backward, 5-point central differences). Between grid rows, q and q̇ are cubic
//! Hermite interpolants (using q̇ and q̈ as slopes) and q̈ is linear.

use crate::model::Model;
use crate::tools::inverse_dynamics::{kinematics, IdError, IdSettings, Kinematics};
use crate::trajectory::Trajectory;

/// Desired kinematics on a uniform grid.
#[derive(Clone, Debug)]
pub struct Desired {
    kin: Kinematics,
    t0: f64,
    h: f64,
}

/// Most frequent positive spacing of `time`, to 1e-9 s.
fn grid_step(time: &[f64]) -> Option<f64> {
    let mut steps: Vec<i64> = time
        .windows(2)
        .map(|w| ((w[1] - w[0]) * 1e9).round() as i64)
        .filter(|&s| s > 0)
        .collect();
    steps.sort_unstable();
    let mut best = (0usize, None);
    let mut k = 0;
    while k < steps.len() {
        let n = steps[k..].iter().take_while(|&&s| s == steps[k]).count();
        if n > best.0 {
            best = (n, Some(steps[k]));
        }
        k += n;
    }
    best.1.map(|s| s as f64 * 1e-9)
}

impl Desired {
    /// From a coordinates table (degrees handled), with an optional low-pass cutoff (Hz).
    pub fn new(model: &Model, table: &Trajectory, cutoff: Option<f64>) -> Result<Self, IdError> {
        let bad = |m: String| IdError::Rows(m);
        let h = grid_step(&table.time).ok_or_else(|| bad("fewer than 2 distinct times".into()))?;
        let (t0, t1) = (table.time[0], table.time[table.time.len() - 1]);
        let n = ((t1 - t0) / h + 1e-6).floor() as usize + 1;
        let mut grid = Trajectory {
            time: (0..n).map(|k| t0 + k as f64 * h).collect(),
            values: vec![vec![0.0; table.labels.len()]; n],
            ..table.clone()
        };
        for (k, row) in grid.values.iter_mut().enumerate() {
            table.interpolate(t0 + k as f64 * h, row);
        }
        let s = IdSettings {
            lowpass_cutoff: cutoff,
            time_range: None,
        };
        Ok(Self {
            kin: kinematics(model, &grid, &s)?,
            t0,
            h,
        })
    }

    /// First and last time of the grid (s).
    pub fn range(&self) -> (f64, f64) {
        (self.t0, self.kin.time[self.kin.time.len() - 1])
    }

    /// q, q̇, q̈ at `t` (clamped to the range) into the three slices.
    pub fn eval(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let n = self.kin.time.len();
        let x = ((t - self.t0) / self.h).clamp(0.0, (n - 1) as f64);
        let k = (x.floor() as usize).min(n - 2);
        let s = x - k as f64;
        let h = self.h;
        // Cubic Hermite basis on [0, 1].
        let (h00, h10) = (
            2.0 * s.powi(3) - 3.0 * s * s + 1.0,
            s.powi(3) - 2.0 * s * s + s,
        );
        let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
        let (q0, q1) = (&self.kin.q[k], &self.kin.q[k + 1]);
        let (v0, v1) = (&self.kin.v[k], &self.kin.v[k + 1]);
        let (a0, a1) = (&self.kin.a[k], &self.kin.a[k + 1]);
        for j in 0..q.len() {
            q[j] = h00 * q0[j] + h10 * h * v0[j] + h01 * q1[j] + h11 * h * v1[j];
            v[j] = h00 * v0[j] + h10 * h * a0[j] + h01 * v1[j] + h11 * h * a1[j];
            a[j] = (1.0 - s) * a0[j] + s * a1[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_step_is_the_most_frequent_spacing() {
        let t = [0.0, 0.001, 0.0013, 0.002, 0.003, 0.004, 0.0041, 0.005];
        assert!((grid_step(&t).unwrap() - 0.001).abs() < 1e-12);
        assert_eq!(grid_step(&[1.0]), None);
    }
}
