//! CMC throughput on the shared Gait10dof18musc walk (`CMC/walk_Setup_CMC.xml`, t ∈ [0.63,
//! 1.9] s, Δt = 0.005 s) vs OpenSim 4.6's CMCTool on the same setup and machine
//! (`python3 benches/peers/opensim_cmc.py`; 62 s wall measured on an idle machine, issue 10).
//! Prints one JSON line: run and setup seconds (best of 3), tracking RMS per coordinate,
//! reserve peaks and the speed-up. `OPENSIM_CMC_S=<s>` replaces the 62 s reference.
//!
//! Run: `cargo bench --bench cmc_trial` (needs ../shared; prints a skip message otherwise).

use sinew::tools::cmc::tool::run_setup;
use std::path::PathBuf;

fn main() {
    let setup = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/opensim/Gait10dof18musc/CMC/walk_Setup_CMC.xml");
    if !setup.exists() {
        println!("{{\"skipped\": \"{} not found\"}}", setup.display());
        return;
    }
    let out = std::env::temp_dir().join(format!("sinew-cmc-bench-{}", std::process::id()));
    let opensim: f64 = std::env::var("OPENSIM_CMC_S").map_or(62.0, |v| v.parse().unwrap());
    let (mut best, mut best_total, mut last) = (f64::INFINITY, f64::INFINITY, None);
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        let run = run_setup(&setup, Some(&out), false).unwrap();
        best_total = best_total.min(t0.elapsed().as_secs_f64());
        best = best.min(run.result.seconds);
        last = Some(run);
    }
    let run = last.unwrap();
    let tracking: serde_json::Map<String, serde_json::Value> = run
        .result
        .tracking()
        .iter()
        .map(|t| (format!("{} ({})", t.coordinate, t.unit), t.rms.into()))
        .collect();
    let reserves: serde_json::Map<String, serde_json::Value> = run
        .result
        .reserve_usage()
        .iter()
        .map(|r| (r.reserve.clone(), r.peak.into()))
        .collect();
    let j = serde_json::json!({
        "bench": "cmc_trial",
        "intervals": run.result.intervals.len(),
        "failure": run.result.failure,
        "run_s": best,
        "total_s_incl_setup_and_output": best_total,
        "opensim_s": opensim,
        "speedup_total": opensim / best_total,
        "tracking_rms": tracking,
        "reserve_peak": reserves,
    });
    println!("{j}");
    std::fs::remove_dir_all(&out).ok();
}
