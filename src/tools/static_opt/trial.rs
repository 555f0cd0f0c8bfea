//! A whole trial: frames in, per-frame activations, forces, cost, status and KKT residuals
//! out; OpenSim-style `.sto` tables (`*_StaticOptimization_activation.sto`, `*_force.sto`).

use super::kkt::KktResidual;
use super::{Frame, FrameStatus, StaticOptError, StaticOptimization};
use crate::trajectory::{write_atomic, Trajectory};
use std::path::Path;

/// One frame's numbers, owned (see [`Frame`] for the meaning and layout of each field).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameData {
    /// Time (s).
    pub time: f64,
    /// Column-major `nc × nm` moment arms.
    pub moment_arms: Vec<f64>,
    /// Fᵃ per muscle (N).
    pub active_force: Vec<f64>,
    /// Fᵖ per muscle (N).
    pub passive_force: Vec<f64>,
    /// τ per coordinate.
    pub tau: Vec<f64>,
    /// Per-frame reserve columns, column-major `nc × nr`.
    pub reserve_columns: Option<Vec<f64>>,
}

impl FrameData {
    /// Borrow as a [`Frame`].
    pub fn as_frame(&self) -> Frame<'_> {
        Frame {
            time: self.time,
            moment_arms: &self.moment_arms,
            active_force: &self.active_force,
            passive_force: &self.passive_force,
            tau: &self.tau,
            reserve_columns: self.reserve_columns.as_deref(),
            muscle_bounds: None,
        }
    }
}

/// Results of [`StaticOptimization::solve_trial`]; rows are frames.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrialResult {
    /// Cost exponent p.
    pub exponent: f64,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Muscle names.
    pub muscles: Vec<String>,
    /// Reserve names.
    pub reserves: Vec<String>,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Activations per frame (NaN on unsolved frames).
    pub activations: Vec<Vec<f64>>,
    /// Muscle forces per frame (N).
    pub muscle_forces: Vec<Vec<f64>>,
    /// Reserve controls per frame.
    pub controls: Vec<Vec<f64>>,
    /// Reserve outputs F°c per frame.
    pub reserve_forces: Vec<Vec<f64>>,
    /// Co-contraction index per frame and coordinate (NaN where no muscle moment acts).
    pub cocontraction: Vec<Vec<f64>>,
    /// Cost per frame.
    pub cost: Vec<f64>,
    /// Status per frame.
    pub status: Vec<FrameStatus>,
    /// KKT residuals per frame.
    pub kkt: Vec<KktResidual>,
    /// Interior-point iterations per frame.
    pub iterations: Vec<u32>,
    /// Wall time of the frame loop (s), setup excluded.
    pub solve_seconds: f64,
}

impl StaticOptimization {
    /// Solve every frame (setup from the first). Unsolved frames are marked, not fatal.
    pub fn solve_trial(&self, frames: &[FrameData]) -> Result<TrialResult, StaticOptError> {
        let first = frames
            .first()
            .ok_or_else(|| StaticOptError::Invalid("trial has no frames".into()))?;
        let mut d = self.create_data(&first.as_frame())?;
        let n = frames.len();
        let mut r = TrialResult {
            exponent: self.exponent(),
            coordinates: self.coordinates.clone(),
            muscles: self.muscles.iter().map(|m| m.name.clone()).collect(),
            reserves: self.reserves.iter().map(|m| m.name.clone()).collect(),
            time: Vec::with_capacity(n),
            activations: Vec::with_capacity(n),
            muscle_forces: Vec::with_capacity(n),
            controls: Vec::with_capacity(n),
            reserve_forces: Vec::with_capacity(n),
            cocontraction: Vec::with_capacity(n),
            cost: Vec::with_capacity(n),
            status: Vec::with_capacity(n),
            kkt: Vec::with_capacity(n),
            iterations: Vec::with_capacity(n),
            solve_seconds: 0.0,
        };
        let t0 = std::time::Instant::now();
        for f in frames {
            let status = self.solve_frame(&mut d, &f.as_frame())?;
            r.time.push(f.time);
            r.activations.push(d.activations.clone());
            r.muscle_forces.push(d.muscle_forces.clone());
            r.controls.push(d.controls.clone());
            r.reserve_forces.push(d.reserve_forces.clone());
            r.cocontraction.push(d.cocontraction.clone());
            r.cost.push(d.cost);
            r.status.push(status);
            r.kkt.push(d.kkt);
            r.iterations.push(d.iterations);
        }
        r.solve_seconds = t0.elapsed().as_secs_f64();
        Ok(r)
    }

    /// [`Self::solve_trial`] on `threads` contiguous chunks of frames at once (each thread
    /// sets up its own solver from its chunk's first frame); results in frame order.
    /// `solve_seconds` is the wall time of the whole parallel loop, setup included.
    pub fn solve_trial_parallel(
        &self,
        frames: &[FrameData],
        threads: usize,
    ) -> Result<TrialResult, StaticOptError> {
        let threads = threads.clamp(1, frames.len().max(1));
        if threads == 1 {
            return self.solve_trial(frames);
        }
        let t0 = std::time::Instant::now();
        let chunk = frames.len().div_ceil(threads);
        let parts: Vec<Result<TrialResult, StaticOptError>> = std::thread::scope(|sc| {
            let handles: Vec<_> = frames
                .chunks(chunk)
                .map(|c| sc.spawn(move || self.solve_trial(c)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("static optimisation worker panicked"))
                .collect()
        });
        let mut parts = parts.into_iter();
        let mut r = parts.next().expect("at least one chunk")?;
        for p in parts {
            r.append(p?);
        }
        r.solve_seconds = t0.elapsed().as_secs_f64();
        Ok(r)
    }
}

impl TrialResult {
    fn append(&mut self, o: TrialResult) {
        self.time.extend(o.time);
        self.activations.extend(o.activations);
        self.muscle_forces.extend(o.muscle_forces);
        self.controls.extend(o.controls);
        self.reserve_forces.extend(o.reserve_forces);
        self.cocontraction.extend(o.cocontraction);
        self.cost.extend(o.cost);
        self.status.extend(o.status);
        self.kkt.extend(o.kkt);
        self.iterations.extend(o.iterations);
    }

    /// Number of solved frames.
    pub fn n_solved(&self) -> usize {
        self.status.iter().filter(|s| s.is_solved()).count()
    }

    /// One line per unsolved frame, naming the time and, if infeasible, the coordinate.
    pub fn unsolved_report(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (t, s) in self.time.iter().zip(&self.status) {
            match *s {
                FrameStatus::Infeasible {
                    coordinate,
                    residual,
                } => out.push(format!(
                    "t = {t:.4} s: infeasible; coordinate '{}' lacks {residual:.4} (N·m or N)",
                    self.coordinates[coordinate]
                )),
                s if s.is_solved() => {}
                other => out.push(format!("t = {t:.4} s: {other:?}")),
            }
        }
        out
    }

    /// Largest scaled KKT residual over solved frames.
    pub fn max_kkt(&self) -> f64 {
        self.kkt
            .iter()
            .zip(&self.status)
            .filter(|(_, s)| s.is_solved())
            .fold(0.0, |m, (k, _)| m.max(k.max_scaled()))
    }

    fn table(&self, name: &str, muscles: &[Vec<f64>], reserves: &[Vec<f64>]) -> Trajectory {
        Trajectory {
            name: name.to_string(),
            in_degrees: false,
            time: self.time.clone(),
            labels: self.muscles.iter().chain(&self.reserves).cloned().collect(),
            values: muscles
                .iter()
                .zip(reserves)
                .map(|(m, r)| m.iter().chain(r).copied().collect())
                .collect(),
        }
    }

    /// Activations (muscles) and controls (reserves), OpenSim SO's activation table.
    pub fn activation_table(&self) -> Trajectory {
        self.table("Static Optimization", &self.activations, &self.controls)
    }

    /// Forces (muscles, N) and reserve outputs, OpenSim SO's force table.
    pub fn force_table(&self) -> Trajectory {
        self.table(
            "Static Optimization",
            &self.muscle_forces,
            &self.reserve_forces,
        )
    }

    /// Per frame: the reserves' share of the cost `Σᵣ wᵣ|cᵣ|ᵖ` (from the controls), the
    /// largest |reserve output| F°|c| and the reserve producing it (`""` if none).
    pub fn reserve_usage(&self, weights: &[f64]) -> Vec<(f64, f64, &str)> {
        let p = self.exponent;
        (0..self.time.len())
            .map(|k| {
                let cost = self.controls[k]
                    .iter()
                    .zip(weights)
                    .map(|(c, w)| w * c.abs().powf(p))
                    .sum::<f64>();
                let (mut peak, mut name) = (0.0, "");
                for (r, f) in self.reserve_forces[k].iter().enumerate() {
                    if f.abs() > peak {
                        (peak, name) = (f.abs(), self.reserves[r].as_str());
                    }
                }
                (cost, peak, name)
            })
            .collect()
    }

    /// Write `<prefix>_StaticOptimization_activation.sto`, `..._force.sto` and
    /// `<prefix>_frames.csv` (time, status, cost, reserve cost, peak |reserve output| and its
    /// reserve, KKT, iterations) into `dir`; `reserve_weights` are the reserves' cost weights.
    pub fn write(&self, dir: &Path, prefix: &str, reserve_weights: &[f64]) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let activation = || {
            let text = self.activation_table().to_sto("Static Optimization");
            let name = format!("{prefix}_StaticOptimization_activation.sto");
            write_atomic(&dir.join(name), text.as_bytes())
        };
        let force = || {
            let text = self.force_table().to_sto("Static Optimization");
            let name = format!("{prefix}_StaticOptimization_force.sto");
            write_atomic(&dir.join(name), text.as_bytes())
        };
        let frames = || {
            let text = self.frames_csv(reserve_weights);
            write_atomic(&dir.join(format!("{prefix}_frames.csv")), text.as_bytes())
        };
        // Three independent files: formatted and written side by side.
        std::thread::scope(|sc| {
            let a = sc.spawn(activation);
            let f = sc.spawn(force);
            let r = frames();
            for h in [a, f] {
                h.join().expect("table writer panicked")?;
            }
            r
        })
    }

    fn frames_csv(&self, reserve_weights: &[f64]) -> String {
        let mut csv = String::from(
            "time,status,cost,reserve_cost,max_abs_reserve,max_reserve,kkt,iterations\n",
        );
        for (k, (rc, peak, name)) in self.reserve_usage(reserve_weights).iter().enumerate() {
            csv.push_str(&format!(
                "{},{},{:.10e},{:.10e},{:.6e},{},{:.3e},{}\n",
                self.time[k],
                self.status[k].label(),
                self.cost[k],
                rc,
                peak,
                name,
                self.kkt[k].max_scaled(),
                self.iterations[k]
            ));
        }
        csv
    }
}
