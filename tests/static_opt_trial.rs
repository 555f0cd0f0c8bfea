//! Static optimisation of the measured Gait10dof18musc walk against OpenSim 4.6's
//! StaticOptimization on the same inputs (issue 9 item 5): subject01.osim (Millard muscles as
//! DeGrooteFregly2016, sinew's import choice; OpenSim runs the model processed by
//! `ModOpReplaceMusclesWithDeGrooteFregly2016`), `gait10dof_Reserve_Actuators.xml` reserves,
//! GRF external loads, RRA-adjusted kinematics, t ∈ [0.6, 1.9] s, use_muscle_physiology,
//! no low-pass (the RRA output is already smooth; see `tests/oracle/so_oracle.py`).
//! Reference: `tests/data/so/opensim_so_p2_dgf_activation.sto` (OpenSim's rows at multiples
//! of 10 ms).
//!
//! Frames: the RRA file's 1 ms grid (its off-grid integrator rows dropped, which leaves an
//! exactly uniform table); q̇, q̈ by 5-point central differences (sinew's ID procedure; OpenSim
//! differentiates interpolating quintic splines). τ from inverse dynamics with the loads.
//!
//! `cargo test --test static_opt_trial -- --nocapture` prints the table;
//! with `SINEW_SO_RESULTS=<dir>` it also writes the α comparison report there.
#![cfg(feature = "osim")]

mod common;

use sinew::model::import::osim::load_osim;
use sinew::model::Model;
use sinew::tools::inverse_dynamics::{inverse_dynamics, kinematics, IdSettings};
use sinew::tools::static_opt::forces::ForceModel;
use sinew::tools::static_opt::frames::{build_frames, FrameOptions};
use sinew::tools::static_opt::report::write_comparison;
use sinew::tools::static_opt::reserves::{read_actuators, ActuatorDef};
use sinew::tools::static_opt::trial::{FrameData, TrialResult};
use sinew::tools::static_opt::{SoMuscle, StaticOptSettings, StaticOptimization};
use sinew::trajectory::{external_loads, storage, Trajectory};

const DIR: &str = "opensim/Gait10dof18musc";
const FIXTURE: &str = "tests/data/so/opensim_so_p2_dgf_activation.sto";
/// Issue 9: per-muscle activation RMS difference vs OpenSim for α = 2.
const TOLERANCE: f64 = 0.02;

/// Keep only the rows on the 1 ms grid (the RRA output adds integrator steps between them).
fn on_grid(t: Trajectory) -> Trajectory {
    let keep: Vec<usize> = (0..t.time.len())
        .filter(|&k| {
            let x = t.time[k] * 1000.0;
            (x - x.round()).abs() < 1e-6 && (k == 0 || t.time[k] > t.time[k - 1])
        })
        .collect();
    Trajectory {
        time: keep.iter().map(|&k| t.time[k]).collect(),
        values: keep.iter().map(|&k| t.values[k].clone()).collect(),
        ..t
    }
}

/// The static-optimisation problem and one frame per RRA row in [0.6, 1.9] s.
fn build(dir: &std::path::Path) -> (Model, Vec<String>, Vec<ActuatorDef>, Vec<FrameData>) {
    let model = load_osim(dir.join("subject01.osim")).unwrap();
    let coords =
        on_grid(storage::read(&dir.join("RRA/Results/subject_adjusted_Kinematics_q.sto")).unwrap());
    let loads = external_loads::read(&dir.join("ExperimentalData/subject01_walk_grf.xml")).unwrap();
    let s = IdSettings {
        lowpass_cutoff: None,
        time_range: Some((0.6, 1.9)),
    };
    let kin = kinematics(&model, &coords, &s).unwrap();
    let tau = inverse_dynamics(&model, &coords, Some(&loads), &s).unwrap();
    assert_eq!(tau.time, kin.time);
    let names: Vec<String> = model
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let defs = read_actuators(&dir.join("gait10dof_Reserve_Actuators.xml"))
        .unwrap()
        .actuators;
    // Moment arms, f_L f_V coefficients, τ and reserve columns: the library's frame builder
    // (what `sinew solve` on problems/so/*.toml uses).
    let opts = FrameOptions {
        force: ForceModel::Physiology,
        passive: true,
    };
    let frames = build_frames(&model, &kin, &tau.values, &defs, opts, 1).unwrap();
    (model, names, defs, frames)
}

/// The SO problem of the trial with exponent `p` (OpenSim's reserves and activation bounds).
fn problem(model: &Model, coords: &[String], defs: &[ActuatorDef], p: f64) -> StaticOptimization {
    let dir = common::shared::shared(DIR).unwrap();
    let file = read_actuators(&dir.join("gait10dof_Reserve_Actuators.xml")).unwrap();
    assert_eq!(file.actuators.len(), defs.len());
    let reserves = file.reserves(coords).unwrap();
    // OpenSim bounds each activation by the muscle's control bounds (min_control 0.01 here).
    let muscles = model
        .muscles
        .muscles
        .iter()
        .map(|m| SoMuscle {
            min_activation: m.params.activation.min_excitation,
            max_activation: m.params.activation.max_excitation,
            ..SoMuscle::new(&m.params.name)
        })
        .collect();
    StaticOptimization::new(
        coords.to_vec(),
        muscles,
        reserves,
        StaticOptSettings::with_exponent(p),
    )
    .unwrap()
}

fn solve(
    model: &Model,
    coords: &[String],
    defs: &[ActuatorDef],
    frames: &[FrameData],
    p: f64,
) -> TrialResult {
    problem(model, coords, defs, p).solve_trial(frames).unwrap()
}

/// Per-muscle RMS of sinew − OpenSim over the reference rows (matched by time).
fn rms_vs_opensim(r: &TrialResult, osim: &Trajectory) -> Vec<(String, f64, usize)> {
    let rows: Vec<(usize, usize)> = osim
        .time
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let k = r.time.iter().position(|s| (s - t).abs() < 1e-6);
            (
                i,
                k.unwrap_or_else(|| panic!("OpenSim time {t} is not a sinew frame")),
            )
        })
        .collect();
    r.muscles
        .iter()
        .enumerate()
        .map(|(m, name)| {
            let col = osim
                .column(name)
                .unwrap_or_else(|| panic!("OpenSim lacks {name}"));
            let ss: f64 = rows
                .iter()
                .map(|&(i, k)| (r.activations[k][m] - col[i]).powi(2))
                .sum();
            (name.clone(), (ss / rows.len() as f64).sqrt(), rows.len())
        })
        .collect()
}

#[test]
fn gait10dof18musc_static_optimisation_matches_opensim() {
    let Some(dir) = common::shared::shared(DIR) else {
        return;
    };
    let t0 = std::time::Instant::now();
    let (model, coords, defs, frames) = build(&dir);
    let setup = t0.elapsed().as_secs_f64();
    let r2 = solve(&model, &coords, &defs, &frames, 2.0);
    let r3 = solve(&model, &coords, &defs, &frames, 3.0);
    println!(
        "{} frames; frames built in {setup:.2} s; SO α=2 {:.3} s, α=3 {:.3} s (frame loops)",
        frames.len(),
        r2.solve_seconds,
        r3.solve_seconds
    );
    for r in [&r2, &r3] {
        assert_eq!(
            r.n_solved(),
            frames.len(),
            "α={}: {:?}",
            r.exponent,
            r.unsolved_report()
        );
    }
    if let Ok(out) = std::env::var("SINEW_SO_RESULTS") {
        write_comparison(&[&r2, &r3], std::path::Path::new(&out)).unwrap();
    }
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(FIXTURE);
    let osim = storage::read(&fixture).unwrap();
    // OpenSim 4.6's StaticOptimization drives each muscle by an override actuation
    // a·Fᵃ (StaticOptimizationTarget), so passive fiber force and damping take no part in
    // its moment balance. Compared like for like, sinew drops Fᵖ too; with Fᵖ (sinew's
    // default physics) the differences are printed, not asserted (0.006–0.085 here).
    let like_opensim: Vec<FrameData> = frames
        .iter()
        .map(|f| FrameData {
            passive_force: vec![0.0; f.passive_force.len()],
            ..f.clone()
        })
        .collect();
    let r2_osim = solve(&model, &coords, &defs, &like_opensim, 2.0);
    assert_eq!(r2_osim.n_solved(), frames.len());
    let rms = rms_vs_opensim(&r2_osim, &osim);
    let rms_passive = rms_vs_opensim(&r2, &osim);
    println!("| muscle | RMS Δa, no Fᵖ (OpenSim's convention) | RMS Δa, with Fᵖ | rows |");
    println!("|---|---:|---:|---:|");
    for ((m, e, n), (_, ep, _)) in rms.iter().zip(&rms_passive) {
        println!("| {m} | {e:.4} | {ep:.4} | {n} |");
    }
    let bad: Vec<_> = rms.iter().filter(|(_, e, _)| *e > TOLERANCE).collect();
    assert!(bad.is_empty(), "RMS > {TOLERANCE}: {bad:?}");
}

/// Issue 9 item 5, α = 3: each frame's KKT residual is ≤ 1e-7 (checked over the whole trial
/// above), and a sample of frames (every 100th, 14 frames) is re-solved by Ipopt as a smooth NLP
/// with exact derivatives (`tests/common/so_nlp.rs`, tolerance 1e-12). Activations and
/// controls must agree to 1e-6, and costs to 1e-8 relative. α = 2 is checked the same way.
#[cfg(feature = "ipopt")]
#[test]
fn measured_trial_frames_match_ipopt() {
    use sinew::backends::ipopt::{IpoptSettings, IpoptSolver};
    let Some(dir) = common::shared::shared(DIR) else {
        return;
    };
    let (model, coords, defs, frames) = build(&dir);
    let ipopt = IpoptSolver::new(IpoptSettings {
        tol: 1e-12,
        print_level: 0,
        ..IpoptSettings::default()
    });
    for p in [3.0, 2.0] {
        let so = problem(&model, &coords, &defs, p);
        let r = so.solve_trial(&frames).unwrap();
        assert_eq!(r.n_solved(), frames.len(), "{:?}", r.unsolved_report());
        assert!(
            r.max_kkt() <= 1e-7,
            "p = {p}: largest scaled KKT {}",
            r.max_kkt()
        );
        let mut worst = 0.0f64;
        for k in (0..frames.len()).step_by(100) {
            let mut nlp = common::so_nlp::FrameNlp::new(so.muscles(), so.reserves(), &frames[k], p);
            let sol = ipopt.solve(&mut nlp, &mut sinew::observe::Silent).unwrap();
            assert!(
                sol.converged(),
                "Ipopt p = {p}, t = {}: {:?}",
                r.time[k],
                sol.status
            );
            let x = r.activations[k].iter().chain(&r.controls[k]);
            let dx = x.zip(&sol.x).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                dx < 1e-6,
                "p = {p}, t = {}: max |x − x_ipopt| = {dx:e}",
                r.time[k]
            );
            let dc = (r.cost[k] - sol.objective).abs() / sol.objective.max(1.0);
            assert!(
                dc < 1e-8,
                "p = {p}, t = {}: cost {} vs Ipopt {}",
                r.time[k],
                r.cost[k],
                sol.objective
            );
            worst = worst.max(dx);
        }
        println!("p = {p}: 14 sample frames agree with Ipopt, max |Δx| = {worst:.1e}");
    }
}
