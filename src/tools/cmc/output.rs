//! CMC outputs in OpenSim's naming, written atomically into a results folder:
//!
//! | file | columns |
//! |------|---------|
//! | `<name>_states.sto` | `<coord>/value`, `<coord>/speed` (rad, m), `<muscle>/activation`, `<muscle>/normalized_tendon_force` |
//! | `<name>_controls.sto` | muscle excitations then reserve controls (OpenSim `_controls.sto`) |
//! | `<name>_Actuation_force.sto` | tendon forces (N) then reserve outputs F°c (N, N·m) |
//! | `<name>_pErr.sto` | `q_exp − q` per coordinate (rad, m), OpenSim `_pErr.sto` |
//! | `<name>_Kinematics_q.sto` | simulated coordinates, rotations in degrees |
//! | `<name>_cmc_summary.json` | tracking RMS/peak per coordinate, reserve usage vs ID, intervals, failure |
//!
//! A stopped run writes the rows computed before the failure and names it in the summary.

use super::run::{CmcResult, IntervalStatus};
use super::CmcError;
use crate::trajectory::{write_atomic, Trajectory};
use std::path::{Path, PathBuf};

/// Tracking error of one coordinate over the recorded rows.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrackingStat {
    /// Coordinate.
    pub coordinate: String,
    /// Unit of the numbers (`deg` or `m`).
    pub unit: &'static str,
    /// RMS of q_exp − q.
    pub rms: f64,
    /// Largest |q_exp − q|.
    pub peak: f64,
}

/// Usage of one reserve over the recorded rows.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReserveStat {
    /// Reserve name.
    pub reserve: String,
    /// Peak |F°c| (N or N·m).
    pub peak: f64,
    /// RMS F°c.
    pub rms: f64,
    /// Coordinate it acts on most (largest column entry at the first row) ...
    pub coordinate: String,
    /// ... and that coordinate's peak |τ_ID| along the desired kinematics.
    pub id_peak: f64,
}

/// The JSON summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    /// Rows written.
    pub rows: usize,
    /// Recorded time range (s).
    pub time_range: (f64, f64),
    /// Control intervals (settling included).
    pub intervals: usize,
    /// Intervals solved in penalty form.
    pub penalty_intervals: Vec<(f64, String, f64)>,
    /// Per coordinate.
    pub tracking: Vec<TrackingStat>,
    /// Per reserve.
    pub reserves: Vec<ReserveStat>,
    /// Run wall time (s).
    pub seconds: f64,
    /// Set if the run stopped early.
    pub failure: Option<super::CmcFailure>,
}

impl CmcResult {
    fn table(&self, name: &str, labels: Vec<String>, rows: Vec<Vec<f64>>) -> Trajectory {
        Trajectory {
            name: name.into(),
            in_degrees: false,
            time: self.time.clone(),
            labels,
            values: rows,
        }
    }

    fn actuator_labels(&self) -> Vec<String> {
        self.muscles.iter().chain(&self.reserves).cloned().collect()
    }

    /// Per-coordinate tracking RMS and peak (degrees for rotations, metres otherwise).
    pub fn tracking(&self) -> Vec<TrackingStat> {
        let n = self.time.len().max(1) as f64;
        self.coordinates
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let s = if self.rotational[j] {
                    180.0 / std::f64::consts::PI
                } else {
                    1.0
                };
                let e = self.position_errors.iter().map(|r| r[j] * s);
                TrackingStat {
                    coordinate: c.clone(),
                    unit: if self.rotational[j] { "deg" } else { "m" },
                    rms: (e.clone().map(|x| x * x).sum::<f64>() / n).sqrt(),
                    peak: e.fold(0.0, |m, x| m.max(x.abs())),
                }
            })
            .collect()
    }

    /// Reserve usage; [`CmcResult::reserve_columns`] name the coordinate each acts on.
    pub fn reserve_usage(&self) -> Vec<ReserveStat> {
        let columns = &self.reserve_columns;
        let (nm, nv) = (self.muscles.len(), self.coordinates.len());
        let n = self.time.len().max(1) as f64;
        self.reserves
            .iter()
            .enumerate()
            .map(|(r, name)| {
                let col = columns.get(r * nv..(r + 1) * nv).unwrap_or(&[]);
                let j =
                    (0..col.len()).fold(0, |b, j| if col[j].abs() > col[b].abs() { j } else { b });
                let f = self.forces.iter().map(|row| row[nm + r]);
                ReserveStat {
                    reserve: name.clone(),
                    peak: f.clone().fold(0.0, |m, x| m.max(x.abs())),
                    rms: (f.map(|x| x * x).sum::<f64>() / n).sqrt(),
                    coordinate: self.coordinates[j].clone(),
                    id_peak: self.required.iter().fold(0.0, |m, row| m.max(row[j].abs())),
                }
            })
            .collect()
    }

    /// The summary (see [`Summary`]).
    pub fn summary(&self) -> Summary {
        Summary {
            rows: self.time.len(),
            time_range: (
                self.time.first().copied().unwrap_or(f64::NAN),
                self.time.last().copied().unwrap_or(f64::NAN),
            ),
            intervals: self.intervals.len(),
            penalty_intervals: self
                .intervals
                .iter()
                .filter_map(|i| match i.status {
                    IntervalStatus::Penalty {
                        coordinate,
                        residual,
                    } => Some((i.t0, self.coordinates[coordinate].clone(), residual)),
                    IntervalStatus::Solved => None,
                })
                .collect(),
            tracking: self.tracking(),
            reserves: self.reserve_usage(),
            seconds: self.seconds,
            failure: self.failure.clone(),
        }
    }

    /// Write every output file into `dir` (created if missing); returns the paths.
    pub fn write(&self, dir: &Path, name: &str) -> Result<Vec<PathBuf>, CmcError> {
        let io = |p: &Path, source| CmcError::Io {
            path: p.display().to_string(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let nq = self.coordinates.len();
        let mut state_labels: Vec<String> = Vec::new();
        for suffix in ["value", "speed"] {
            state_labels.extend(self.coordinates.iter().map(|c| format!("{c}/{suffix}")));
        }
        for suffix in ["activation", "normalized_tendon_force"] {
            state_labels.extend(self.muscles.iter().map(|c| format!("{c}/{suffix}")));
        }
        let deg: Vec<Vec<f64>> = self
            .states
            .iter()
            .map(|x| {
                (0..nq)
                    .map(|j| {
                        if self.rotational[j] {
                            x[j].to_degrees()
                        } else {
                            x[j]
                        }
                    })
                    .collect()
            })
            .collect();
        let mut q_table = self.table("Coordinates", self.coordinates.clone(), deg);
        q_table.in_degrees = true;
        let files = [
            (
                "states",
                self.table("States", state_labels, self.states.clone()),
            ),
            (
                "controls",
                self.table("controls", self.actuator_labels(), self.controls.clone()),
            ),
            (
                "Actuation_force",
                self.table(
                    "ActuatorForces",
                    self.actuator_labels(),
                    self.forces.clone(),
                ),
            ),
            (
                "pErr",
                self.table(
                    "PositionErrors",
                    self.coordinates.clone(),
                    self.position_errors.clone(),
                ),
            ),
            ("Kinematics_q", q_table),
        ];
        let mut out = Vec::new();
        for (suffix, t) in files {
            let p = dir.join(format!("{name}_{suffix}.sto"));
            write_atomic(&p, t.to_sto(&t.name).as_bytes()).map_err(|e| io(&p, e))?;
            out.push(p);
        }
        let p = dir.join(format!("{name}_cmc_summary.json"));
        let text = serde_json::to_string_pretty(&self.summary()).unwrap_or_default() + "\n";
        write_atomic(&p, text.as_bytes()).map_err(|e| io(&p, e))?;
        out.push(p);
        Ok(out)
    }
}
