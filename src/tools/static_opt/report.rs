//! Exponent comparison (e.g. α = 2 vs α = 3): per-muscle peak activations, per-frame totals
//! Σa² and Σa³ (mean and peak over solved frames), mean co-contraction index, reserve use,
//! solved-frame counts; written as `comparison.md` + `comparison.json` (+ each run's `.sto`).

use super::trial::TrialResult;
use std::path::Path;

/// Summary figures of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ExponentSummary {
    /// Cost exponent p.
    pub exponent: f64,
    /// Frames solved / total.
    pub solved: usize,
    /// Frames in the trial.
    pub frames: usize,
    /// Peak activation per muscle (order of [`TrialResult::muscles`]).
    pub peak_activation: Vec<f64>,
    /// Mean over frames of Σᵢ aᵢ².
    pub mean_sum_a2: f64,
    /// Mean over frames of Σᵢ aᵢ³.
    pub mean_sum_a3: f64,
    /// Peak over frames of Σᵢ aᵢ².
    pub peak_sum_a2: f64,
    /// Peak over frames of Σᵢ aᵢ³.
    pub peak_sum_a3: f64,
    /// Mean co-contraction index over frames and coordinates spanned by muscles.
    pub mean_cocontraction: f64,
    /// Largest |reserve output| over frames and reserves.
    pub peak_reserve: f64,
    /// Largest scaled KKT residual over solved frames.
    pub max_kkt: f64,
}

fn solved_rows<'a>(r: &'a TrialResult) -> impl Iterator<Item = usize> + 'a {
    (0..r.time.len()).filter(move |&k| r.status[k].is_solved())
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Summarise one run.
pub fn summarise(r: &TrialResult) -> ExponentSummary {
    let rows: Vec<usize> = solved_rows(r).collect();
    let sum_pow = |k: usize, p: i32| r.activations[k].iter().map(|a| a.powi(p)).sum::<f64>();
    let peak_activation = (0..r.muscles.len())
        .map(|i| rows.iter().fold(0.0f64, |m, &k| m.max(r.activations[k][i])))
        .collect();
    let cci = rows
        .iter()
        .flat_map(|&k| r.cocontraction[k].iter().copied().filter(|c| c.is_finite()));
    ExponentSummary {
        exponent: r.exponent,
        solved: rows.len(),
        frames: r.time.len(),
        peak_activation,
        mean_sum_a2: mean(rows.iter().map(|&k| sum_pow(k, 2))),
        mean_sum_a3: mean(rows.iter().map(|&k| sum_pow(k, 3))),
        peak_sum_a2: rows.iter().fold(0.0, |m, &k| m.max(sum_pow(k, 2))),
        peak_sum_a3: rows.iter().fold(0.0, |m, &k| m.max(sum_pow(k, 3))),
        mean_cocontraction: mean(cci),
        peak_reserve: rows.iter().fold(0.0, |m, &k| {
            r.reserve_forces[k].iter().fold(m, |m, f| m.max(f.abs()))
        }),
        max_kkt: r.max_kkt(),
    }
}

fn markdown(runs: &[&TrialResult], s: &[ExponentSummary]) -> String {
    let head: Vec<String> = s.iter().map(|x| format!("p = {}", x.exponent)).collect();
    let mut md = format!(
        "# Static optimisation: exponent comparison\n\n| quantity | {} |\n|---|{}\n",
        head.join(" | "),
        "---|".repeat(s.len())
    );
    let mut row = |name: &str, f: &dyn Fn(&ExponentSummary) -> String| {
        let cells: Vec<String> = s.iter().map(f).collect();
        md.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
    };
    row("frames solved", &|x| format!("{}/{}", x.solved, x.frames));
    row("mean Σa²", &|x| format!("{:.4}", x.mean_sum_a2));
    row("mean Σa³", &|x| format!("{:.4}", x.mean_sum_a3));
    row("peak Σa²", &|x| format!("{:.4}", x.peak_sum_a2));
    row("peak Σa³", &|x| format!("{:.4}", x.peak_sum_a3));
    row("mean co-contraction index", &|x| {
        format!("{:.4}", x.mean_cocontraction)
    });
    row("peak abs reserve output", &|x| {
        format!("{:.4}", x.peak_reserve)
    });
    row("max KKT residual", &|x| format!("{:.1e}", x.max_kkt));
    for (i, m) in runs[0].muscles.iter().enumerate() {
        row(&format!("peak a [{m}]"), &|x| {
            format!("{:.4}", x.peak_activation[i])
        });
    }
    md.push_str(
        "\nCo-contraction index per frame and coordinate: 2·min(M⁺, M⁻)/(M⁺ + M⁻) of the muscle \
         moments R_ji F_i (0: all muscles act one way, 1: balanced), averaged.\n",
    );
    md
}

/// Write the comparison of `runs` (same muscles, different exponents) into `dir`:
/// `comparison.md`, `comparison.json`, and each run's tables under the prefix `p<exponent>`
/// (reserve cost weights 1).
pub fn write_comparison(
    runs: &[&TrialResult],
    dir: &Path,
) -> std::io::Result<Vec<ExponentSummary>> {
    for r in runs {
        r.write(
            dir,
            &format!("p{}", r.exponent),
            &vec![1.0; r.reserves.len()],
        )?;
    }
    write_report(runs, dir)
}

/// Write only `comparison.md` and `comparison.json` of `runs` into `dir`.
pub fn write_report(runs: &[&TrialResult], dir: &Path) -> std::io::Result<Vec<ExponentSummary>> {
    if runs.is_empty() {
        return Ok(Vec::new());
    }
    std::fs::create_dir_all(dir)?;
    let s: Vec<ExponentSummary> = runs.iter().map(|r| summarise(r)).collect();
    let json = serde_json::json!({ "muscles": runs[0].muscles, "runs": s });
    let json = serde_json::to_string_pretty(&json).map_err(std::io::Error::other)?;
    crate::trajectory::write_atomic(&dir.join("comparison.json"), json.as_bytes())?;
    crate::trajectory::write_atomic(&dir.join("comparison.md"), markdown(runs, &s).as_bytes())?;
    Ok(s)
}
