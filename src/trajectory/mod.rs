//! Trajectories and result files: CSV and OpenSim storage (`.sto`/`.mot`) tables, external
//! loads, JSON summaries. Every file is written atomically (a temporary file in the same
//! directory, then a rename), so a crash or Ctrl-C never leaves a half-written result.

pub mod external_loads;
pub mod filter;
pub mod solution;
pub mod storage;

pub use solution::{GoalValue, NamedViolation, OcpSolution};

use std::io::Write;
use std::path::Path;

/// A time-indexed table: `values[row][col]` for the named columns.
///
/// Column labels are OpenSim paths (`/jointset/hip_r/hip_flexion_r/value`,
/// `/forceset/soleus_r/activation`) or legacy short names (`hip_flexion_r`);
/// [`Trajectory::column_index`] finds a coordinate's column under either.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Table name (first line of an OpenSim storage file).
    pub name: String,
    /// Whether angles are in degrees (`inDegrees=yes`).
    pub in_degrees: bool,
    /// Time of each row (s).
    pub time: Vec<f64>,
    /// Column labels (OpenSim paths where they exist).
    pub labels: Vec<String>,
    /// One row per time.
    pub values: Vec<Vec<f64>>,
}

/// Time derivative of samples `y(t)`: central differences inside, one-sided at the ends
/// (non-uniform spacing allowed; `t` increasing, at least two samples).
pub fn derivative(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (y[b] - y[a]) / (t[b] - t[a])
        })
        .collect()
}

impl Trajectory {
    /// Index of the column named `name`: an exact label, the coordinate-value column under
    /// the other naming (`knee_angle_r` ↔ `/jointset/<joint>/knee_angle_r/value`), or a force
    /// path with or without the `/forceset` prefix (`/forceset/soleus_r/activation` ↔
    /// `/soleus_r/activation`: OpenSim writes the path a component has in its model, and
    /// models list muscles either in their force set or at the top level).
    pub fn column_index(&self, name: &str) -> Option<usize> {
        if let Some(i) = self.labels.iter().position(|l| l == name) {
            return Some(i);
        }
        let other = match name.strip_prefix("/forceset/") {
            Some(rest) => Some(format!("/{rest}")),
            None if name.starts_with('/') && !name.starts_with("/jointset/") => {
                Some(format!("/forceset{name}"))
            }
            None => None,
        };
        if let Some(i) = other.and_then(|o| self.labels.iter().position(|l| *l == o)) {
            return Some(i);
        }
        let short = |l: &str| -> Option<String> {
            let rest = l.strip_prefix("/jointset/")?.strip_suffix("/value")?;
            rest.rsplit('/').next().map(str::to_string)
        };
        match short(name) {
            Some(coord) => self.labels.iter().position(|l| *l == coord),
            None => self
                .labels
                .iter()
                .position(|l| short(l).as_deref() == Some(name)),
        }
    }

    /// The values of column `name` (see [`Self::column_index`]).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.column_index(name)?;
        Some(self.values.iter().map(|r| r[c]).collect())
    }

    /// Convert the columns for which `is_angle(label)` holds from degrees to radians and
    /// clear `in_degrees`. Does nothing when the table is not in degrees.
    pub fn convert_degrees(&mut self, is_angle: impl Fn(&str) -> bool) {
        if !self.in_degrees {
            return;
        }
        let cols: Vec<usize> = (0..self.labels.len())
            .filter(|&c| is_angle(&self.labels[c]))
            .collect();
        for row in &mut self.values {
            for &c in &cols {
                row[c] = row[c].to_radians();
            }
        }
        self.in_degrees = false;
    }

    /// Linear interpolation of every column at time `t` (clamped to the table's range).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let n = self.time.len();
        if n == 0 {
            out.fill(0.0);
            return;
        }
        let k = self
            .time
            .partition_point(|&s| s <= t)
            .clamp(1, n.max(2) - 1);
        if n == 1 || t <= self.time[0] {
            out.copy_from_slice(&self.values[0]);
            return;
        }
        if t >= self.time[n - 1] {
            out.copy_from_slice(&self.values[n - 1]);
            return;
        }
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        for (c, o) in out.iter_mut().enumerate() {
            *o = (1.0 - w) * self.values[k - 1][c] + w * self.values[k][c];
        }
    }

    /// Bytes to reserve for the text of the table (≈ 24 per number plus the labels), so the
    /// string is not regrown row by row.
    fn text_capacity(&self) -> usize {
        let labels: usize = self.labels.iter().map(|l| l.len() + 1).sum();
        256 + labels + 24 * self.time.len() * (self.labels.len() + 1)
    }

    /// CSV text: header `time,<labels>` then one line per row.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(self.text_capacity());
        s.push_str("time");
        for l in &self.labels {
            s.push(',');
            s.push_str(l);
        }
        s.push('\n');
        let mut buf = zmij::Buffer::new();
        for (t, row) in self.time.iter().zip(&self.values) {
            s.push_str(buf.format(*t));
            for v in row {
                s.push(',');
                s.push_str(buf.format(*v));
            }
            s.push('\n');
        }
        s
    }

    /// OpenSim storage text (version 1 header, tab-separated). Numbers are the shortest text
    /// that reads back to the same `f64` (as [`Self::to_csv`]; `NaN`, `inf` for non-finite).
    pub fn to_sto(&self, name: &str) -> String {
        let mut s = String::with_capacity(self.text_capacity());
        s.push_str(&format!(
            "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\nendheader\ntime",
            self.time.len(),
            self.labels.len() + 1,
            if self.in_degrees { "yes" } else { "no" }
        ));
        for l in &self.labels {
            s.push('\t');
            s.push_str(l);
        }
        s.push('\n');
        let mut buf = zmij::Buffer::new();
        for (t, row) in self.time.iter().zip(&self.values) {
            s.push_str(buf.format(*t));
            for v in row {
                s.push('\t');
                s.push_str(buf.format(*v));
            }
            s.push('\n');
        }
        s
    }
}

/// Write `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(contents)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Columns are found under OpenSim's other namings: short coordinate names, and force
    /// paths with or without `/forceset` (Moco writes `/soleus_r/activation` for a model whose
    /// muscles sit at the top level).
    #[test]
    fn column_names_match_across_namings() {
        let t = Trajectory {
            name: String::new(),
            in_degrees: false,
            time: vec![0.0],
            labels: vec![
                "knee_angle_r".into(),
                "/soleus_r/activation".into(),
                "/forceset/tib_ant_r".into(),
            ],
            values: vec![vec![1.0, 2.0, 3.0]],
        };
        assert_eq!(
            t.column_index("/jointset/knee_r/knee_angle_r/value"),
            Some(0)
        );
        assert_eq!(t.column_index("/forceset/soleus_r/activation"), Some(1));
        assert_eq!(t.column_index("/tib_ant_r"), Some(2));
        assert_eq!(t.column_index("/forceset/soleus_l/activation"), None);
        assert_eq!(t.column_index("/jointset/knee_r/knee_angle_r/speed"), None);
    }

    /// The derivative is the secant slope over a sample's neighbours (one-sided at the ends):
    /// exact for a line on any grid.
    #[test]
    fn derivative_of_samples() {
        let t = [0.0, 0.1, 0.3, 0.4];
        let line: Vec<f64> = t.iter().map(|x| 2.0 * x + 1.0).collect();
        for d in derivative(&t, &line) {
            assert!((d - 2.0).abs() < 1e-12);
        }
        let quad: Vec<f64> = t.iter().map(|x| x * x).collect();
        let d = derivative(&t, &quad);
        // (0.09 − 0)/0.3 = 0.3 at t = 0.1: the secant slope, which equals 2t only on a
        // symmetric stencil (t = 0.3: (0.16 − 0.01)/0.3 = 0.5 ≠ 0.6).
        assert!(
            (d[1] - 0.3).abs() < 1e-12 && (d[2] - 0.5).abs() < 1e-12,
            "{d:?}"
        );
    }

    #[test]
    fn tables_and_atomic_write() {
        let t = Trajectory {
            name: String::new(),
            in_degrees: false,
            time: vec![0.0, 0.5],
            labels: vec!["a".into(), "b".into()],
            values: vec![vec![1.0, 2.0], vec![3.0, 4.0]],
        };
        assert_eq!(t.to_csv(), "time,a,b\n0.0,1.0,2.0\n0.5,3.0,4.0\n");
        let sto = t.to_sto("x");
        assert!(sto.contains("nRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\ta\tb\n"));
        // Numbers read back bit for bit (shortest round-trip text).
        let odd = Trajectory {
            values: vec![vec![0.1 + 0.2, -1e-300], vec![5e-324, 6.02214076e23]],
            ..t.clone()
        };
        let back = storage::parse_storage(&odd.to_sto("x"), Path::new("x.sto")).unwrap();
        assert_eq!(back.values, odd.values);
        assert!(t.to_sto("x").ends_with("\n0.5\t3.0\t4.0\n"));
        let dir = std::env::temp_dir().join(format!("sinew-traj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        write_atomic(&p, t.to_csv().as_bytes()).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), t.to_csv());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary file left"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn columns_by_either_name_and_interpolation() {
        let t = Trajectory {
            labels: vec![
                "/jointset/knee_r/knee_angle_r/value".into(),
                "hip_flexion_r".into(),
            ],
            time: vec![0.0, 1.0],
            values: vec![vec![0.0, 10.0], vec![2.0, 20.0]],
            in_degrees: true,
            ..Default::default()
        };
        assert_eq!(t.column_index("knee_angle_r"), Some(0));
        assert_eq!(
            t.column_index("/jointset/hip_r/hip_flexion_r/value"),
            Some(1)
        );
        assert_eq!(t.column_index("ankle"), None);
        let mut out = [0.0; 2];
        t.interpolate(0.25, &mut out);
        assert_eq!(out, [0.5, 12.5]);
        t.interpolate(7.0, &mut out);
        assert_eq!(out, [2.0, 20.0]);
        let mut r = t.clone();
        r.convert_degrees(|l| l.contains("knee"));
        assert!(
            !r.in_degrees
                && (r.values[1][0] - 2f64.to_radians()).abs() < 1e-15
                && r.values[1][1] == 20.0
        );
    }
}
