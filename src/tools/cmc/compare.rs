//! Comparison of a CMC run with reference outputs (e.g. OpenSim's CMC `_controls.sto`):
//! the Pearson correlation of each muscle's excitation over the run's recorded rows, the
//! reference linearly interpolated at those times (muscles are matched by name).

use super::run::CmcResult;
use crate::trajectory::Trajectory;

/// Pearson correlation coefficient of two equally long series (NaN if either is constant).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len()) as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// One muscle's excitation compared with the reference.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ExcitationMatch {
    /// Muscle.
    pub muscle: String,
    /// Pearson r over the recorded rows.
    pub r: f64,
}

/// `(muscle, r)` for every muscle of the run that the reference has a column for, in the
/// run's muscle order.
pub fn excitation_correlations(run: &CmcResult, reference: &Trajectory) -> Vec<ExcitationMatch> {
    let mut row = vec![0.0; reference.labels.len()];
    let rows: Vec<Vec<f64>> = run
        .time
        .iter()
        .map(|&t| {
            reference.interpolate(t, &mut row);
            row.clone()
        })
        .collect();
    run.muscles
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let c = reference.column_index(m)?;
            let x: Vec<f64> = run.controls.iter().map(|u| u[i]).collect();
            let y: Vec<f64> = rows.iter().map(|u| u[c]).collect();
            Some(ExcitationMatch {
                muscle: m.clone(),
                r: pearson(&x, &y),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_of_affine_and_opposite_series() {
        let x = [0.0, 1.0, 2.0, 4.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v + 1.0).collect();
        assert!((pearson(&x, &y) - 1.0).abs() < 1e-12);
        let z: Vec<f64> = x.iter().map(|v| -v).collect();
        assert!((pearson(&x, &z) + 1.0).abs() < 1e-12);
        // x = (-1, 1, -1, 1)·…: orthogonal to a symmetric bump.
        assert!(pearson(&[-1.0, 1.0, -1.0, 1.0], &[0.0, 1.0, 1.0, 0.0]).abs() < 1e-12);
    }
}
