//! CMC of the shared Gait10dof18musc walk (issue 10 item 4b): `CMC/walk_Setup_CMC.xml` run
//! unchanged through `sinew cmc`'s code path, t ∈ [0.63, 1.9] s after the 0.03 s settling.
//!
//! Asserted (robust floors, the measured figures are printed and kept in results/cmc):
//! the run reaches 1.9 s; tracking RMS ≤ 1 mm for translations and ≤ 1° for rotations (issue
//! 10 asks for ≤ 0.1°, OpenSim reaches ≤ 0.03°: sinew does not yet meet that, see
//! results/cmc/README.md); the reserves of coordinates that muscles span peak below 25 % of
//! that coordinate's peak inverse-dynamics moment; excitations correlate with OpenSim's
//! reference CMC controls (`OutputReference/CMC/ResultsCMC`, Millard muscles) with a mean
//! Pearson r ≥ 0.45 and r ≥ 0.7 for at least 7 of the 18 muscles.
#![cfg(feature = "osim")]

mod common;

use sinew::tools::cmc::tool::run_setup;
use sinew::trajectory::storage;

#[test]
fn gait10dof18musc_cmc_tracks_the_walk() {
    let Some(dir) = common::shared::shared("opensim/Gait10dof18musc") else {
        return;
    };
    let out = std::env::temp_dir().join(format!("sinew-cmc-trial-{}", std::process::id()));
    let run = run_setup(&dir.join("CMC/walk_Setup_CMC.xml"), Some(&out), false).unwrap();
    let r = &run.result;
    println!(
        "sinew CMC: {} intervals in {:.2} s (+{:.2} s setup)",
        r.intervals.len(),
        r.seconds,
        run.setup_seconds
    );
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!((r.time[0] - 0.63).abs() < 1e-9 && (r.time.last().unwrap() - 1.9).abs() < 1e-9);
    for t in r.tracking() {
        println!(
            "tracking {:>18}: RMS {:.4} {} (peak {:.4})",
            t.coordinate, t.rms, t.unit, t.peak
        );
        let limit = if t.unit == "m" { 1e-3 } else { 1.0 };
        assert!(t.rms <= limit, "{}: RMS {} {}", t.coordinate, t.rms, t.unit);
    }
    for s in r.reserve_usage() {
        println!(
            "reserve {:>26}: peak {:8.3}, RMS {:8.3}; ID peak of {} {:8.3}",
            s.reserve, s.peak, s.rms, s.coordinate, s.id_peak
        );
        let spanned = !matches!(
            s.coordinate.as_str(),
            "lumbar_extension" | "pelvis_tx" | "pelvis_ty" | "pelvis_tilt"
        );
        if spanned {
            assert!(
                s.peak < 0.25 * s.id_peak,
                "{}: peak {} vs ID {}",
                s.reserve,
                s.peak,
                s.id_peak
            );
        }
    }
    let reference =
        storage::read(&dir.join("OutputReference/CMC/ResultsCMC/walk_subject_controls.sto"))
            .unwrap();
    let mut row = vec![0.0; reference.labels.len()];
    let osim: Vec<Vec<f64>> = r
        .time
        .iter()
        .map(|&t| {
            reference.interpolate(t, &mut row);
            row.clone()
        })
        .collect();
    let mut rs = Vec::new();
    for (i, m) in r.muscles.iter().enumerate() {
        let c = reference
            .column_index(m)
            .unwrap_or_else(|| panic!("reference lacks {m}"));
        let x: Vec<f64> = r.controls.iter().map(|u| u[i]).collect();
        let y: Vec<f64> = osim.iter().map(|u| u[c]).collect();
        let corr = pearson(&x, &y);
        println!("excitation {m:>14}: r = {corr:.3} vs OpenSim reference CMC");
        rs.push(corr);
    }
    let mean = rs.iter().sum::<f64>() / rs.len() as f64;
    println!("mean r = {mean:.3}");
    assert!(mean >= 0.45, "mean correlation {mean}");
    assert!(rs.iter().filter(|&&c| c >= 0.7).count() >= 7, "{rs:?}");
    std::fs::remove_dir_all(&out).ok();
}

fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    sxy / (sxx * syy).sqrt()
}
