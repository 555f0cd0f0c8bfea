//! Closed-form checks on one coordinate with a linear force model `F = a F0`.
//!
//! Without active bounds, stationarity p wᵢ aᵢ^(p−1) = λ rᵢ F0ᵢ and Σ rᵢ F0ᵢ aᵢ = τ give
//! `aᵢ = κ (rᵢF0ᵢ/wᵢ)^(1/(p−1))` with `κ = τ / Σⱼ rⱼF0ⱼ (rⱼF0ⱼ/wⱼ)^(1/(p−1))`
//! (p = 2: aᵢ = τ (rᵢF0ᵢ/wᵢ) / Σⱼ (rⱼF0ⱼ)²/wⱼ).
#![allow(clippy::needless_range_loop)] // index loops mirror the maths

use super::trial::FrameData;
use super::*;

const R: [f64; 3] = [0.04, 0.03, 0.05];
const F0: [f64; 3] = [624.3, 987.26, 261.33];
const W: [f64; 3] = [1.0, 1.0, 2.0];

fn muscles() -> Vec<SoMuscle> {
    (0..3)
        .map(|i| SoMuscle {
            weight: W[i],
            ..SoMuscle::new(&format!("m{i}"))
        })
        .collect()
}

fn frame(tau: f64) -> FrameData {
    FrameData {
        time: 0.5,
        moment_arms: R.to_vec(),
        active_force: F0.to_vec(),
        passive_force: vec![0.0; 3],
        tau: vec![tau],
        reserve_columns: None,
    }
}

fn analytic(p: f64, tau: f64) -> [f64; 3] {
    let g: Vec<f64> = (0..3).map(|i| R[i] * F0[i]).collect();
    let e = |i: usize| (g[i] / W[i]).powf(1.0 / (p - 1.0));
    let kappa = tau / (0..3).map(|i| g[i] * e(i)).sum::<f64>();
    std::array::from_fn(|i| kappa * e(i))
}

fn solve(
    p: f64,
    form: Formulation,
    reserves: Vec<Reserve>,
    f: &FrameData,
) -> (StaticOptimization, StaticOptimizationData, FrameStatus) {
    let s = StaticOptSettings {
        formulation: form,
        ..StaticOptSettings::with_exponent(p)
    };
    let so = StaticOptimization::new(vec!["elbow".into()], muscles(), reserves, s).unwrap();
    let mut d = so.create_data(&f.as_frame()).unwrap();
    let st = so.solve_frame(&mut d, &f.as_frame()).unwrap();
    (so, d, st)
}

#[test]
fn interior_optimum_matches_closed_form_for_every_exponent() {
    let tau = 20.0;
    for (p, form) in [
        (2.0, Formulation::Auto),
        (2.0, Formulation::PowerCone),
        (1.5, Formulation::Auto),
        (3.0, Formulation::Auto),
        (10.0, Formulation::Auto),
    ] {
        let (so, d, st) = solve(p, form, vec![], &frame(tau));
        assert_eq!(st, FrameStatus::Solved, "p = {p}");
        assert_eq!(so.is_qp(), p == 2.0 && form == Formulation::Auto);
        let a = analytic(p, tau);
        for i in 0..3 {
            assert!(
                (d.activations[i] - a[i]).abs() < 1e-7,
                "p = {p} {form:?}: {:?} vs {a:?}",
                d.activations
            );
        }
        assert!(d.kkt.max_scaled() < 1e-7, "p = {p}: {:?}", d.kkt);
        let cost: f64 = (0..3).map(|i| W[i] * a[i].powf(p)).sum();
        assert!((d.cost - cost).abs() < 1e-7 * cost.max(1.0));
    }
}

/// p = 2 with upper bounds: muscles whose unconstrained share exceeds 1 saturate, the rest
/// share what is left by the closed form (iterated until no new muscle saturates).
fn water_filling(tau: f64) -> [f64; 3] {
    let g: Vec<f64> = (0..3).map(|i| R[i] * F0[i]).collect();
    let mut sat = [false; 3];
    loop {
        let rest = tau - (0..3).filter(|&i| sat[i]).map(|i| g[i]).sum::<f64>();
        let den: f64 = (0..3)
            .filter(|&i| !sat[i])
            .map(|i| g[i] * g[i] / W[i])
            .sum();
        let a: [f64; 3] = std::array::from_fn(|i| {
            if sat[i] {
                1.0
            } else {
                rest * g[i] / W[i] / den
            }
        });
        match (0..3).find(|&i| !sat[i] && a[i] > 1.0) {
            Some(i) => sat[i] = true,
            None => return a,
        }
    }
}

#[test]
fn saturated_muscles_follow_water_filling() {
    let g: Vec<f64> = (0..3).map(|i| R[i] * F0[i]).collect();
    let cap: f64 = g.iter().sum();
    for tau in [0.8 * cap, 0.95 * cap] {
        let want = water_filling(tau);
        assert!(want.contains(&1.0), "test must saturate a muscle");
        let (_, d, st) = solve(2.0, Formulation::Auto, vec![], &frame(tau));
        assert!(st.is_solved());
        for i in 0..3 {
            assert!(
                (d.activations[i] - want[i]).abs() < 1e-7,
                "{:?} vs {want:?}",
                d.activations
            );
        }
        assert!(d.kkt.max_scaled() < 1e-7, "{:?}", d.kkt);
    }
}

#[test]
fn linear_cost_recruits_the_cheapest_muscle_first() {
    // p = 1: cost per unit torque wᵢ/(rᵢF0ᵢ): m1 (1/29.6) < m0 (1/24.97) < m2 (2/13.07).
    let g1 = R[1] * F0[1];
    let (_, d, st) = solve(1.0, Formulation::Auto, vec![], &frame(0.5 * g1));
    assert!(st.is_solved());
    let want = [0.0, 0.5, 0.0];
    for i in 0..3 {
        assert!(
            (d.activations[i] - want[i]).abs() < 1e-6,
            "{:?}",
            d.activations
        );
    }
    // Beyond m1's capacity m0 takes the rest.
    let (_, d, _) = solve(
        1.0,
        Formulation::Auto,
        vec![],
        &frame(g1 + 0.25 * R[0] * F0[0]),
    );
    assert!((d.activations[1] - 1.0).abs() < 1e-6 && (d.activations[0] - 0.25).abs() < 1e-6);
    assert!(d.kkt.max_scaled() < 1e-6, "{:?}", d.kkt);
}

#[test]
fn infeasible_frame_names_the_coordinate_and_reserves_fix_it() {
    let cap: f64 = (0..3).map(|i| R[i] * F0[i]).sum();
    let (_, d, st) = solve(2.0, Formulation::Auto, vec![], &frame(cap + 7.0));
    match st {
        FrameStatus::Infeasible {
            coordinate,
            residual,
        } => {
            assert_eq!(coordinate, 0);
            assert!((residual - 7.0).abs() < 0.01, "residual {residual}");
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    assert!(d.activations.iter().all(|a| a.is_nan()));
    // With a reserve (F° = 1, cost c²): solvable; the reserve acts like a fourth "muscle"
    // with r F0 = 1, so at p = 2, c = τ·1 / (Σ (rF0)²/w + 1) while muscles stay unsaturated.
    let tau = 20.0;
    let (_, d, st) = solve(
        3.0,
        Formulation::Auto,
        vec![Reserve::coordinate("res", 0, 1.0)],
        &frame(tau),
    );
    assert!(
        st.is_solved() && d.kkt.max_scaled() < 1e-7,
        "{st:?} {:?}",
        d.kkt
    );
    let (_, d, _) = solve(
        2.0,
        Formulation::Auto,
        vec![Reserve::coordinate("res", 0, 1.0)],
        &frame(tau),
    );
    let denom: f64 = (0..3).map(|i| (R[i] * F0[i]).powi(2) / W[i]).sum::<f64>() + 1.0;
    assert!(
        (d.controls[0] - tau / denom).abs() < 1e-8,
        "{:?}",
        d.controls
    );
}

#[test]
fn passive_force_shifts_the_target_and_bad_input_is_reported() {
    let mut f = frame(20.0);
    f.passive_force = vec![100.0, 0.0, 0.0]; // 4 N·m from passive biceps
    let (so, mut d, st) = solve(2.0, Formulation::Auto, vec![], &f);
    assert!(st.is_solved());
    let a = analytic(2.0, 16.0);
    assert!((d.activations[1] - a[1]).abs() < 1e-7);
    assert!((d.muscle_forces[0] - (F0[0] * a[0] + 100.0)).abs() < 1e-4);
    f.tau[0] = f64::NAN;
    assert_eq!(
        so.solve_frame(&mut d, &f.as_frame()).unwrap(),
        FrameStatus::NonFiniteInput
    );
    f.tau = vec![1.0, 2.0];
    let e = so.solve_frame(&mut d, &f.as_frame()).unwrap_err();
    assert!(
        e.to_string().contains("tau has 2 values, expected 1"),
        "{e}"
    );
    let e = StaticOptimization::new(
        vec!["q".into()],
        muscles(),
        vec![Reserve::coordinate("r", 3, 1.0)],
        StaticOptSettings::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("reserve 'r': coordinate index 3"),
        "{e}"
    );
    assert!(StaticOptSettings::with_exponent(0.5).validate().is_err());
}

#[test]
fn synthetic_trial_qp_and_cone_agree_and_satisfy_kkt() {
    let tr = synthetic::synthetic_trial(10, 18, 3, 40);
    let run = |p: f64, form: Formulation| {
        let s = StaticOptSettings {
            formulation: form,
            ..StaticOptSettings::with_exponent(p)
        };
        let so = StaticOptimization::new(
            tr.coordinates.clone(),
            tr.muscles.clone(),
            tr.reserves.clone(),
            s,
        )
        .unwrap();
        so.solve_trial(&tr.frames).unwrap()
    };
    let qp = run(2.0, Formulation::Auto);
    let so = StaticOptimization::new(
        tr.coordinates.clone(),
        tr.muscles.clone(),
        tr.reserves.clone(),
        StaticOptSettings::default(),
    )
    .unwrap();
    let par = so.solve_trial_parallel(&tr.frames, 3).unwrap();
    assert_eq!(par.time, qp.time);
    for k in 0..40 {
        for i in 0..18 {
            assert!((par.activations[k][i] - qp.activations[k][i]).abs() < 1e-9);
        }
    }
    let cone = run(2.0, Formulation::PowerCone);
    let cube = run(3.0, Formulation::Auto);
    for r in [&qp, &cone, &cube] {
        assert_eq!(r.n_solved(), 40, "{:?}", r.unsolved_report());
        assert!(
            r.max_kkt() < 1e-7,
            "p = {}: max KKT {}",
            r.exponent,
            r.max_kkt()
        );
    }
    for k in 0..40 {
        for i in 0..18 {
            let (a, b) = (qp.activations[k][i], cone.activations[k][i]);
            assert!((a - b).abs() < 1e-6, "frame {k} muscle {i}: {a} vs {b}");
        }
    }
}

#[test]
fn warm_newton_frames_equal_cold_clarabel_frames() {
    // The warm start (Newton from the previous frame's solution and active set) must land on
    // the optimum Clarabel + polish finds, for the QP and the power-cone exponents, and
    // through active bounds (max activation 0.3 here: the synthetic trial was made with a up to 0.6).
    let tr = synthetic::synthetic_trial(10, 18, 3, 200);
    let muscles: Vec<SoMuscle> = tr
        .muscles
        .iter()
        .map(|m| SoMuscle {
            max_activation: 0.3,
            ..m.clone()
        })
        .collect();
    for p in [2.0, 3.0, 2.5] {
        let run = |warm_start: bool| {
            let s = StaticOptSettings {
                warm_start,
                ..StaticOptSettings::with_exponent(p)
            };
            let so = StaticOptimization::new(
                tr.coordinates.clone(),
                muscles.clone(),
                tr.reserves.clone(),
                s,
            )
            .unwrap();
            so.solve_trial(&tr.frames).unwrap()
        };
        let (warm, cold) = (run(true), run(false));
        let n_warm = warm
            .status
            .iter()
            .filter(|s| **s == FrameStatus::Warm)
            .count();
        assert!(n_warm > 150, "p = {p}: only {n_warm} of 200 frames warm");
        assert!(!cold.status.contains(&FrameStatus::Warm));
        assert_eq!(warm.n_solved(), 200);
        assert!(warm.max_kkt() <= 1e-9, "p = {p}: KKT {}", warm.max_kkt());
        let mut saturated = 0;
        for k in 0..200 {
            for i in 0..18 {
                let (a, b) = (warm.activations[k][i], cold.activations[k][i]);
                assert!(
                    (a - b).abs() < 1e-8,
                    "p = {p} frame {k} muscle {i}: {a} vs {b}"
                );
                saturated += usize::from(a == 0.3);
            }
        }
        assert!(saturated > 0, "p = {p}: no active upper bound exercised");
    }
}

#[test]
fn per_frame_reserve_columns_match_coordinate_reserves() {
    // Two coordinates; a per-frame reserve with column (0.5, 0) and F° = 2 acts like a
    // coordinate reserve on q0 with F° = 1, for every exponent form.
    let muscles: Vec<SoMuscle> = (0..2).map(|i| SoMuscle::new(&format!("m{i}"))).collect();
    let f = FrameData {
        time: 0.1,
        moment_arms: vec![0.04, 0.01, -0.02, 0.03],
        active_force: vec![800.0, 500.0],
        passive_force: vec![5.0, 0.0],
        tau: vec![30.0, 4.0],
        reserve_columns: Some(vec![0.5, 0.0]),
    };
    let coords = vec!["q0".to_string(), "q1".to_string()];
    for p in [1.0, 2.0, 3.0] {
        let run = |reserve: Reserve| {
            let s = StaticOptSettings::with_exponent(p);
            let so =
                StaticOptimization::new(coords.clone(), muscles.clone(), vec![reserve], s).unwrap();
            let mut d = so.create_data(&f.as_frame()).unwrap();
            assert!(so.solve_frame(&mut d, &f.as_frame()).unwrap().is_solved());
            assert!(d.kkt.max_scaled() < 1e-7, "p = {p}: {:?}", d.kkt);
            (d.activations.clone(), d.controls[0] * reserve_force(&so))
        };
        let per_frame = Reserve {
            optimal_force: 2.0,
            action: ReserveAction::PerFrame,
            ..Reserve::coordinate("r", 0, 2.0)
        };
        let (a1, t1) = run(per_frame);
        let (a2, t2) = run(Reserve::coordinate("r", 0, 1.0));
        for i in 0..2 {
            assert!((a1[i] - a2[i]).abs() < 1e-6, "p = {p}: {a1:?} vs {a2:?}");
        }
        assert!((t1 - t2).abs() < 1e-5, "p = {p}: {t1} vs {t2}");
    }
    // τ1 < 0 is out of reach (both muscles pull q1 positive, no reserve there): the
    // infeasible frame is diagnosed through the per-frame columns too.
    let mut g = f.clone();
    g.tau[1] = -4.0;
    let per_frame = Reserve {
        action: ReserveAction::PerFrame,
        ..Reserve::coordinate("r", 0, 2.0)
    };
    let so = StaticOptimization::new(
        coords,
        muscles,
        vec![per_frame],
        StaticOptSettings::default(),
    )
    .unwrap();
    let mut d = so.create_data(&g.as_frame()).unwrap();
    match so.solve_frame(&mut d, &g.as_frame()).unwrap() {
        FrameStatus::Infeasible {
            coordinate,
            residual,
        } => {
            // Passive m0 gives 0.01·5 = 0.05 N·m; the elastic torque supplies the rest.
            assert_eq!(coordinate, 1);
            assert!((residual + 4.05).abs() < 0.01, "{residual}");
        }
        s => panic!("{s:?}"),
    }
}

/// Generalised force per unit control of the only reserve on q0.
fn reserve_force(so: &StaticOptimization) -> f64 {
    let r = &so.reserves()[0];
    match r.action {
        ReserveAction::Coordinate(_) => r.optimal_force,
        ReserveAction::PerFrame => r.optimal_force * 0.5,
    }
}

#[test]
fn settings_from_toml() {
    let s: StaticOptSettings = toml::from_str(
        "exponent = 3.0\nformulation = \"power-cone\"\n[clarabel]\nmax_iter = 100\ntol_feas = 1e-6",
    )
    .unwrap();
    assert_eq!((s.exponent, s.formulation), (3.0, Formulation::PowerCone));
    assert_eq!((s.clarabel.max_iter, s.clarabel.tol_feas), (100, 1e-6));
    assert!(s.polish && s.validate().is_ok());
    assert!(toml::from_str::<StaticOptSettings>("exponant = 3.0").is_err());
}
