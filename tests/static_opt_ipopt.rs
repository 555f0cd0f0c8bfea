//! Cross-check of static optimisation (Clarabel: QP / power cones) against Ipopt solving the
//! same frame as a smooth NLP with exact derivatives (`tests/common/so_nlp.rs`), on the
//! synthetic trial (coordinate reserves). The measured trial's check is in
//! `tests/static_opt_trial.rs`.
#![cfg(feature = "ipopt")]

mod common;

use common::so_nlp::FrameNlp;
use sinew::backends::ipopt::{IpoptSettings, IpoptSolver};
use sinew::observe::Silent;
use sinew::tools::static_opt::synthetic::synthetic_trial;
use sinew::tools::static_opt::{StaticOptSettings, StaticOptimization};

#[test]
fn clarabel_matches_ipopt_on_sample_frames() {
    let t = synthetic_trial(10, 18, 3, 41);
    let ipopt = IpoptSolver::new(IpoptSettings {
        tol: 1e-12,
        print_level: 0,
        ..IpoptSettings::default()
    });
    for p in [2.0, 3.0] {
        let so = StaticOptimization::new(
            t.coordinates.clone(),
            t.muscles.clone(),
            t.reserves.clone(),
            StaticOptSettings::with_exponent(p),
        )
        .unwrap();
        let mut d = so.create_data(&t.frames[0].as_frame()).unwrap();
        for k in [0, 10, 20, 30, 40] {
            let f = &t.frames[k];
            assert!(so.solve_frame(&mut d, &f.as_frame()).unwrap().is_solved());
            assert!(d.kkt.max_scaled() < 1e-7, "p = {p}, frame {k}: {:?}", d.kkt);
            let sol = ipopt
                .solve(
                    &mut FrameNlp::new(&t.muscles, &t.reserves, f, p),
                    &mut Silent,
                )
                .unwrap();
            assert!(
                sol.converged(),
                "Ipopt p = {p}, frame {k}: {:?}",
                sol.status
            );
            let x: Vec<f64> = d.activations.iter().chain(&d.controls).copied().collect();
            let dx = x
                .iter()
                .zip(&sol.x)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                dx < 1e-6,
                "p = {p}, frame {k}: max |x_clarabel − x_ipopt| = {dx:e}"
            );
            assert!((d.cost - sol.objective).abs() < 1e-8 * sol.objective.max(1.0));
        }
    }
}
