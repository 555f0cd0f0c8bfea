//! Per-frame input checks and the data written into Clarabel's A, b and q.

use super::build::Kind;
use super::{Frame, ReserveAction, StaticOptError, StaticOptimization};

impl StaticOptimization {
    pub(crate) fn check_frame(&self, f: &Frame) -> Result<(), StaticOptError> {
        let (nc, nm, nr) = (self.nc(), self.nm(), self.nr());
        let chk = |what: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(StaticOptError::Invalid(format!(
                    "frame at t = {}: {what} has {got} values, expected {want}",
                    f.time
                )))
            }
        };
        chk("moment_arms", f.moment_arms.len(), nc * nm)?;
        chk("active_force", f.active_force.len(), nm)?;
        chk("passive_force", f.passive_force.len(), nm)?;
        chk("tau", f.tau.len(), nc)?;
        let per_frame = self
            .reserves
            .iter()
            .any(|r| r.action == ReserveAction::PerFrame);
        match f.reserve_columns {
            Some(c) => chk("reserve_columns", c.len(), nc * nr),
            None if per_frame => Err(StaticOptError::Invalid(format!(
                "frame at t = {}: reserve_columns needed by per-frame reserves",
                f.time
            ))),
            None => Ok(()),
        }?;
        if let Some(bd) = f.muscle_bounds {
            chk("muscle_bounds", bd.len(), nm)?;
            if let Some((i, &(lo, hi))) = bd
                .iter()
                .enumerate()
                .find(|(_, (lo, hi))| !(lo.is_finite() && hi.is_finite() && lo <= hi))
            {
                return Err(StaticOptError::Invalid(format!(
                    "frame at t = {}: muscle '{}': bounds [{lo}, {hi}] must be finite with \
                     min ≤ max",
                    f.time, self.muscles[i].name
                )));
            }
        }
        match self
            .layout
            .off_pattern
            .iter()
            .find(|&&k| f.moment_arms[k] != 0.0)
        {
            Some(&k) => Err(StaticOptError::Invalid(format!(
                "frame at t = {}: muscle '{}' has moment arm {} on coordinate '{}', which is \
                 not among its declared coordinates",
                f.time,
                self.muscles[k / nc].name,
                f.moment_arms[k],
                self.coordinates[k % nc]
            ))),
            None => Ok(()),
        }
    }

    /// Write the frame's numbers into A's per-frame entries and b's equality rows.
    pub(crate) fn fill(&self, f: &Frame, a_vals: &mut [f64], b: &mut [f64], q: &mut [f64]) -> bool {
        let nc = self.nc();
        for (k, &(i, j)) in self.layout.muscle_entries.iter().enumerate() {
            a_vals[k] = f.moment_arms[i * nc + j] * f.active_force[i];
        }
        for (j, bj) in b.iter_mut().take(nc).enumerate() {
            *bj = f.tau[j];
            for i in 0..self.nm() {
                *bj -= f.moment_arms[i * nc + j] * f.passive_force[i];
            }
        }
        for (r, res) in self.reserves.iter().enumerate() {
            if let (ReserveAction::PerFrame, Some(col)) = (&res.action, f.reserve_columns) {
                let s = self.layout.reserve_start[r];
                for j in 0..nc {
                    a_vals[s + j] = col[r * nc + j] * res.optimal_force;
                }
            }
        }
        // Muscle bound rows come first among the bounds: (−a ≤ −min, a ≤ max) per muscle.
        for (i, m) in self.muscles.iter().enumerate() {
            let (lo, hi) = f
                .muscle_bounds
                .map_or((m.min_activation, m.max_activation), |bd| bd[i]);
            b[nc + 2 * i] = -lo;
            b[nc + 2 * i + 1] = hi;
        }
        if self.layout.kind == Kind::Cone {
            self.cone_scales(f, b, q);
        }
        a_vals.iter().chain(b.iter()).all(|v| v.is_finite())
    }

    /// σ of each actuator's power cone and the matching cost `w σ^(p−1)` on its t.
    fn cone_scales(&self, f: &Frame, b: &mut [f64], q: &mut [f64]) {
        let (nc, nm, p) = (self.nc(), self.nm(), self.exponent());
        let na = nm + self.nr();
        for (r, res) in self.reserves.iter().enumerate() {
            let need = match res.action {
                ReserveAction::Coordinate(j) => f.tau[j].abs(),
                ReserveAction::PerFrame => {
                    let col = &f.reserve_columns.unwrap_or(&[])[r * nc..(r + 1) * nc];
                    let c = col.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let t = f.tau.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    if c > 0.0 {
                        t / c
                    } else {
                        0.0
                    }
                }
            };
            let sigma = (need / res.optimal_force).clamp(1.0, 1e6);
            b[self.layout.first_cone_row + 3 * (nm + r) + 1] = sigma;
            q[na + nm + r] = res.weight * sigma.powf(p - 1.0);
        }
    }
}
