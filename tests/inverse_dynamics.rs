//! Inverse dynamics of the measured Gait10dof18musc walking trial against OpenSim's own
//! InverseDynamicsTool result for the same setup (`ID/walk_Setup_ID.xml`: IK coordinates
//! low-passed at 6 Hz, both-foot GRF, t ∈ [0, 2.5] s). The reference is
//! `OutputReference/ID/Results/subject01_walk_ID.sto` from ../shared; `tests/oracle/id_oracle.py`
//! reruns OpenSim 4.6 on the setup and reproduces it to 1e-4 N·m (see results/id/README.md).
//! Criterion (issue 9): RMS difference per coordinate < 1 % of that coordinate's peak |τ|.
//!
//! `cargo test --test inverse_dynamics -- --nocapture` prints the table.

mod common;

use sinew::tools::inverse_dynamics::setup::IdSetup;
use sinew::trajectory::storage;

const SETUP: &str = "opensim/Gait10dof18musc/ID/walk_Setup_ID.xml";
const REFERENCE: &str = "opensim/Gait10dof18musc/OutputReference/ID/Results/subject01_walk_ID.sto";

#[test]
fn gait10dof18musc_matches_opensim_id() {
    let (Some(setup), Some(reference)) = (
        common::shared::shared(SETUP),
        common::shared::shared(REFERENCE),
    ) else {
        return;
    };
    let s = IdSetup::read(&setup).unwrap();
    assert_eq!(s.settings.lowpass_cutoff, Some(6.0));
    let ours = s.run().unwrap();
    let osim = storage::read(&reference).unwrap();
    assert_eq!(ours.time.len(), osim.time.len(), "same frames as OpenSim");
    for (a, b) in ours.time.iter().zip(&osim.time) {
        assert!((a - b).abs() < 1e-5, "frame times differ: {a} vs {b}");
    }
    assert_eq!(ours.labels.len(), osim.labels.len());
    println!("| generalised force | RMS diff | peak |τ| OpenSim | RMS / peak |");
    println!("|---|---:|---:|---:|");
    let mut failures = vec![];
    for label in &osim.labels {
        let want = osim.column(label).unwrap();
        let got = ours
            .column(label)
            .unwrap_or_else(|| panic!("sinew output lacks OpenSim's column '{label}'"));
        let ms: f64 = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / want.len() as f64;
        let peak = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let ratio = ms.sqrt() / peak;
        println!(
            "| {label} | {:.4} | {peak:.2} | {:.3} % |",
            ms.sqrt(),
            100.0 * ratio
        );
        if ratio >= 0.01 {
            failures.push(format!(
                "{label}: RMS {:.3} = {:.2} % of peak {peak:.2}",
                ms.sqrt(),
                100.0 * ratio
            ));
        }
    }
    assert!(failures.is_empty(), "RMS ≥ 1 % of peak: {failures:#?}");
}

/// Frames are independent: splitting them over threads changes nothing, bit for bit.
#[test]
fn threads_give_the_same_generalised_forces_bit_for_bit() {
    use sinew::tools::inverse_dynamics::{inverse_dynamics_of, kinematics};
    let Some(setup) = common::shared::shared(SETUP) else {
        return;
    };
    let s = IdSetup::read(&setup).unwrap();
    let model = sinew::model::import::osim::load_osim(&s.model_file).unwrap();
    let coords = storage::read(&s.coordinates_file).unwrap();
    let loads = s
        .external_loads_file
        .as_ref()
        .map(|f| sinew::trajectory::external_loads::read(f).unwrap());
    let kin = kinematics(&model, &coords, &s.settings).unwrap();
    let one = inverse_dynamics_of(&model, &kin, loads.as_ref(), 1).unwrap();
    for threads in [2, 3, 7] {
        let many = inverse_dynamics_of(&model, &kin, loads.as_ref(), threads).unwrap();
        assert_eq!(many.time, one.time);
        assert_eq!(many.values, one.values, "{threads} threads");
    }
}
