//! CMC of the shared Gait10dof18musc walk (issue 10 item 4b): `CMC/walk_Setup_CMC.xml` run
//! unchanged through `sinew cmc`'s code path, t ∈ [0.63, 1.9] s after the 0.03 s settling.
//!
//! Asserted (issue 10's targets; the measured figures are printed and kept in results/cmc):
//! the run reaches 1.9 s; tracking RMS ≤ 1 mm for translations and ≤ 0.1° for rotations
//! (measured ≤ 0.02 mm and ≤ 0.04°; OpenSim here ≤ 0.011 mm, ≤ 0.028°), peak errors ≤ 0.3°
//! and ≤ 1 mm; the reserves of coordinates that muscles span peak below 2 % of that
//! coordinate's peak inverse-dynamics moment (measured < 0.1 %), the pelvis residuals below
//! 1.1 × the inverse-dynamics residuals + 1 N (N·m) (measured: equal to them); excitations
//! correlate with OpenSim's reference CMC controls (`OutputReference/CMC/ResultsCMC`, Millard
//! muscles) with a mean Pearson r ≥ 0.65 and r ≥ 0.7 for at least 11 of the 18 muscles
//! (measured 0.71 and 13).
#![cfg(feature = "osim")]

mod common;

use sinew::tools::cmc::compare::excitation_correlations;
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
        let (rms, peak) = if t.unit == "m" {
            (1e-3, 1e-3)
        } else {
            (0.1, 0.3)
        };
        assert!(t.rms <= rms, "{}: RMS {} {}", t.coordinate, t.rms, t.unit);
        assert!(
            t.peak <= peak,
            "{}: peak {} {}",
            t.coordinate,
            t.peak,
            t.unit
        );
    }
    for s in r.reserve_usage() {
        println!(
            "reserve {:>26}: peak {:8.3}, RMS {:8.3}; ID peak of {} {:8.3}",
            s.reserve, s.peak, s.rms, s.coordinate, s.id_peak
        );
        match s.coordinate.as_str() {
            // No muscle crosses the lumbar joint: its reserve carries the whole moment.
            "lumbar_extension" => {}
            "pelvis_tx" | "pelvis_ty" | "pelvis_tilt" => assert!(
                s.peak <= 1.1 * s.id_peak + 1.0,
                "{}: peak {} vs ID residual {}",
                s.reserve,
                s.peak,
                s.id_peak
            ),
            _ => assert!(
                s.peak < 0.02 * s.id_peak,
                "{}: peak {} vs ID {}",
                s.reserve,
                s.peak,
                s.id_peak
            ),
        }
    }
    let reference =
        storage::read(&dir.join("OutputReference/CMC/ResultsCMC/walk_subject_controls.sto"))
            .unwrap();
    let rs = excitation_correlations(r, &reference);
    assert_eq!(rs.len(), r.muscles.len(), "reference lacks muscles");
    for m in &rs {
        println!(
            "excitation {:>14}: r = {:.3} vs OpenSim reference CMC",
            m.muscle, m.r
        );
    }
    let mean = rs.iter().map(|m| m.r).sum::<f64>() / rs.len() as f64;
    println!("mean r = {mean:.3}");
    assert!(mean >= 0.65, "mean correlation {mean}");
    assert!(rs.iter().filter(|m| m.r >= 0.7).count() >= 11, "{rs:?}");
    std::fs::remove_dir_all(&out).ok();
}
