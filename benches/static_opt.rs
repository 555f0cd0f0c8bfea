//! Static optimisation throughput on a synthetic gait-sized trial: 10 coordinates (3 of them
//! pelvis-like with reserves only), 18 muscles, 10 reserves, 1321 frames (the
//! Gait10dof18musc trial over t ∈ [0.6, 1.9] s). One JSON line per exponent:
//! frames/s, whole-trial seconds, iterations, KKT, and the speed-up over OpenSim 4.6
//! StaticOptimization's measured 16 s (α = 2) and 125 s (α = 3) for that trial (issue 9).
//!
//! Each exponent runs with the warm start (Newton from the previous frame, the default) and
//! without it (Clarabel on every frame), same process, for the ratio.
//!
//! Run: `cargo bench --bench static_opt` (one thread; `SO_THREADS=2` splits the frames over
//! two threads). Times include solver setup; best of 3 runs.

use sinew::tools::static_opt::synthetic::synthetic_trial;
use sinew::tools::static_opt::{StaticOptSettings, StaticOptimization};
use std::time::Instant;

fn main() {
    let t = synthetic_trial(10, 18, 3, 1321);
    for (p, opensim_s, warm_start) in [
        (2.0, 16.0, true),
        (2.0, 16.0, false),
        (3.0, 125.0, true),
        (3.0, 125.0, false),
    ] {
        let settings = StaticOptSettings {
            warm_start,
            ..StaticOptSettings::with_exponent(p)
        };
        let so = StaticOptimization::new(
            t.coordinates.clone(),
            t.muscles.clone(),
            t.reserves.clone(),
            settings,
        )
        .unwrap();
        let threads: usize = std::env::var("SO_THREADS").map_or(1, |v| v.parse().unwrap());
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let r = so.solve_trial_parallel(&t.frames, threads).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
            last = Some(r);
        }
        let r = last.unwrap();
        let n = r.time.len();
        let iters: u32 = r.iterations.iter().sum();
        let polished = r.status.iter().filter(|s| s.label() == "polished").count();
        let retried = {
            let mut d = so.create_data(&t.frames[0].as_frame()).unwrap();
            t.frames
                .iter()
                .filter(|f| {
                    so.solve_frame(&mut d, &f.as_frame()).unwrap();
                    d.retried
                })
                .count()
        };
        println!(
            "{}",
            serde_json::json!({
                "bench": "static_opt",
                "exponent": p,
                "threads": threads,
                "warm_start": warm_start,
                "warm_frames": r.status.iter().filter(|s| s.label() == "warm").count(),
                "qp": so.is_qp(),
                "frames": n,
                "solved": r.n_solved(),
                "polished_after_stall": polished,
                "retried_at_tight_tolerance": retried,
                "trial_seconds": best,
                "frames_per_second": n as f64 / best,
                "mean_iterations": iters as f64 / n as f64,
                "max_kkt_scaled": r.max_kkt(),
                "opensim_seconds": opensim_s,
                "speedup_vs_opensim": opensim_s / best,
            })
        );
    }
}
