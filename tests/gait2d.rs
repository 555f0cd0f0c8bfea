//! Muscle-driven implicit dynamics and the 2D walking problems on the shared
//! `example2DWalking/2D_gait.osim` (skipped with a reason when `../shared` is absent).

mod common;

use common::shared::shared;
use sinew::dynamics::musculoskeletal::MuscleDriven;
use sinew::model::import::osim::load_osim;
use sinew::model::muscle::TendonModel;
use sinew::model::Model;
use sinew::nlp::check::check_derivatives;
use sinew::nlp::Nlp;
use sinew::ocp::{Ocp, PhaseDynamics};
use sinew::tools::walking::{self, Feet, WalkingOptions};
use sinew::trajectory::storage;
use sinew::transcription::{Collocation, CollocationSettings, Scheme};
use std::sync::Arc;

fn model() -> Option<Arc<Model>> {
    let p = shared("opensim/example2DWalking/2D_gait.osim")?;
    Some(Arc::new(load_osim(p).expect("2D_gait.osim loads")))
}

/// A deterministic pseudo-random sequence in [0, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Path forces applied as body wrenches (+ moving-point terms) give the same generalised
/// forces as `R(q) F` with moment arms `−∂ℓ/∂q` from dual numbers.
/// The residual's columns that the Jacobian takes from `residual_direct_jacobian` (the
/// accelerations: the mass matrix; actuator controls; rigid-tendon activations: force
/// derivative times moment arms) equal dual-number derivatives of the residual (rigid and
/// compliant tendons; random states, controls, accelerations).
#[test]
fn direct_residual_columns_equal_dual_derivatives() {
    use num_dual::Dual64;
    let Some(m) = model() else { return };
    for compliant in [false, true] {
        let mut m = (*m).clone();
        if compliant {
            for mu in &mut m.muscles.muscles {
                mu.params.tendon = TendonModel::CompliantTendonForce;
            }
        }
        let (nv, nm, na) = (m.nv(), m.nm(), m.actuators.len());
        let d = walking::dynamics(Arc::new(m), &Feet::gait2d()).unwrap();
        let (nx, nu, nr) = (d.nx(), d.nu(), d.n_residual());
        let lin = d.residual_direct_inputs().to_vec();
        let rigid = if compliant { 0 } else { nm };
        assert_eq!(lin.len(), rigid + na + nv);
        let accel = &lin[rigid + na..];
        assert!(accel.iter().all(|&k| d.control_is_derivative(k - nx)));
        let mut seed = 3;
        let x: Vec<f64> = (0..nx).map(|_| 0.2 + 0.3 * lcg(&mut seed)).collect();
        let u: Vec<f64> = (0..nu).map(|_| 0.2 + 0.5 * lcg(&mut seed)).collect();
        let mut got = vec![f64::NAN; nr * lin.len()];
        d.residual_direct_jacobian(&x, &u, &[], &mut got);
        let mut xdot = vec![Dual64::from(0.0); nx];
        let mut r = vec![Dual64::from(0.0); nr];
        let mut nonzero = 0;
        for (k, &c) in lin.iter().enumerate() {
            let dual = |v: &[f64], off: usize| -> Vec<Dual64> {
                let seed = |i: usize| if i + off == c { 1.0 } else { 0.0 };
                v.iter()
                    .enumerate()
                    .map(|(i, &vi)| Dual64::new(vi, seed(i)))
                    .collect()
            };
            let (xd, ud) = (dual(&x, 0), dual(&u, nx));
            d.xdot(&xd, &ud, &[], &mut xdot);
            d.residual(&xd, &xdot, &ud, &[], &mut r);
            for (row, ri) in r.iter().enumerate() {
                let g = got[row * lin.len() + k];
                nonzero += usize::from(ri.eps != 0.0);
                assert!(
                    (g - ri.eps).abs() <= 1e-9 * (1.0 + ri.eps.abs()),
                    "compliant {compliant}, row {row}, input {c}: {g} vs {}",
                    ri.eps
                );
            }
        }
        // Every column is tested on something that moves.
        assert!(nonzero >= lin.len(), "{nonzero} nonzero entries");
    }
}

#[test]
fn path_forces_equal_moment_arms_times_force() {
    let Some(m) = model() else { return };
    let (nq, nm) = (m.nq(), m.nm());
    let mut seed = 7;
    let mut d = m.create_data::<f64>();
    let mut dd = m.create_data::<num_dual::Dual64>();
    for _ in 0..5 {
        let q: Vec<f64> = m
            .skeleton
            .coordinates()
            .iter()
            .map(|c| {
                let (lo, hi) = (c.range.0.max(-1.0), c.range.1.min(1.0));
                lo + (hi - lo) * lcg(&mut seed)
            })
            .collect();
        let f: Vec<f64> = (0..nm).map(|_| 100.0 + 900.0 * lcg(&mut seed)).collect();
        let zeros = vec![0.0; nq];
        m.skeleton.forward_velocities(&mut d.skeleton, &q, &zeros);
        d.f_ext.iter_mut().for_each(|w| *w = Default::default());
        let mut extra = vec![0.0; nq];
        m.apply_path_forces(&mut d, &q, &f, &mut extra);
        let with = m
            .skeleton
            .inverse_dynamics(&mut d.skeleton, &q, &zeros, &zeros, &d.f_ext)
            .to_vec();
        let none = vec![Default::default(); d.f_ext.len()];
        let without = m
            .skeleton
            .inverse_dynamics(&mut d.skeleton, &q, &zeros, &zeros, &none)
            .to_vec();
        let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nq * nm]);
        m.moment_arms(&mut dd, &q, &mut len, &mut r);
        for j in 0..nq {
            let from_paths = without[j] - with[j] + extra[j];
            let from_arms: f64 = (0..nm).map(|i| r[i * nq + j] * f[i]).sum();
            let err = (from_paths - from_arms).abs();
            assert!(
                err <= 1e-9 * (1.0 + from_arms.abs()),
                "coordinate {j}: path forces {from_paths}, R·F {from_arms}"
            );
        }
    }
}

fn tracking(intervals: usize) -> Option<Collocation<MuscleDriven, sinew::ocp::NoTerms>> {
    tracking_with(intervals, true)
}

/// [`tracking`] with the residual Hessian structured (from the dynamics) or not.
fn tracking_with(
    intervals: usize,
    structured_hessian: bool,
) -> Option<Collocation<MuscleDriven, sinew::ocp::NoTerms>> {
    tracking_of(model()?, intervals, structured_hessian)
}

fn tracking_of(
    m: Arc<Model>,
    intervals: usize,
    structured_hessian: bool,
) -> Option<Collocation<MuscleDriven, sinew::ocp::NoTerms>> {
    let dir = shared("opensim/example2DWalking")?;
    let dynamics = walking::dynamics(m, &Feet::gait2d()).unwrap();
    let inputs = walking::TrackingInputs {
        coordinates: storage::read(&dir.join("referenceCoordinates.sto")).unwrap(),
        cutoff: 6.0,
        state_weight: 1.0,
        grf: Some((storage::read(&dir.join("referenceGRF.sto")).unwrap(), 1.0)),
    };
    let (phase, reference) =
        walking::tracking_phase(dynamics, &inputs, &WalkingOptions::gait2d()).unwrap();
    let settings = CollocationSettings {
        structured_hessian,
        ..CollocationSettings::new(Scheme::HermiteSimpson, intervals)
    };
    let mut nlp = Collocation::new(Ocp::new(phase), settings).unwrap();
    nlp.set_guess_trajectory(&reference).unwrap();
    Some(nlp)
}

#[test]
fn tracking_problem_derivatives_match_finite_differences() {
    let Some(mut nlp) = tracking(2) else { return };
    let d = nlp.dynamics();
    assert_eq!(d.nx(), 38);
    assert_eq!(d.nu(), 29);
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_guess(&mut x);
    let mut seed = 3;
    for v in x.iter_mut() {
        *v += 0.01 * (lcg(&mut seed) - 0.5);
    }
    let rep = check_derivatives(&mut nlp, &x, 5).unwrap();
    println!("{rep}");
    // Contact (Hertz, E = 3e6) makes the Lagrangian stiff in pelvis_ty: central differences of
    // the gradient then carry ~1e-5 relative truncation error there (exact AD does not).
    assert!(rep.passed(1e-4), "{rep}");
}

/// The residual Hessian that `MuscleDriven` assembles from its parts (skeleton, paths,
/// muscles, chain rule) equals hyper-dual passes over the whole point function, entry by
/// entry, at a perturbed guess with random multipliers.
#[test]
fn structured_hessian_equals_whole_point_hyper_duals() {
    let (Some(a), Some(b)) = (tracking_with(3, true), tracking_with(3, false)) else {
        return;
    };
    assert_same_hessians(a, b);
}

/// The same with compliant tendons (both state choices) on two thirds of the muscles, which
/// adds the tendon states and the equilibrium rows to the muscle parts.
#[test]
fn structured_hessian_equals_whole_point_hyper_duals_compliant() {
    let Some(m) = model() else { return };
    let m = compliant_mix(&m);
    let a = tracking_of(m.clone(), 3, true).unwrap();
    let b = tracking_of(m, 3, false).unwrap();
    assert!(a.dynamics().nx() > 38, "compliant tendons add states");
    assert_same_hessians(a, b);
}

/// The prediction (free final time) with the whole-body metabolic rate as three extra goals,
/// per kilogram: its integral, its time average and its integral per metre of pelvis travel. `force_dependent` switches the
/// shortening-heat form.
fn metabolic_prediction(
    m: Arc<Model>,
    intervals: usize,
    structured_hessian: bool,
    force_dependent: bool,
) -> Collocation<MuscleDriven, sinew::ocp::NoTerms> {
    metabolic_prediction_with(m, intervals, structured_hessian, force_dependent, [true; 3])
}

/// [`metabolic_prediction`] with a choice of its three metabolic goals.
fn metabolic_prediction_with(
    m: Arc<Model>,
    intervals: usize,
    structured_hessian: bool,
    force_dependent: bool,
    goals: [bool; 3],
) -> Collocation<MuscleDriven, sinew::ocp::NoTerms> {
    use sinew::model::muscle::metabolics::Bhargava2004;
    use sinew::ocp::{Bounds, Goal};
    let mass = m.skeleton.total_mass();
    let mut met = Bhargava2004::new(m.muscles.muscles.iter().map(|mu| &mu.params));
    met.force_dependent_shortening = force_dependent;
    let dynamics = walking::dynamics(m, &Feet::gait2d())
        .unwrap()
        .with_metabolics(met)
        .unwrap();
    let rate = MuscleDriven::METABOLIC_RATE.to_string();
    let opts = WalkingOptions::gait2d();
    let mut phase = walking::prediction_phase(dynamics, 1.2, Bounds::new(0.4, 0.6), &opts).unwrap();
    let per_kg = vec![(rate, 1.0 / mass)];
    if goals[0] {
        phase = phase.goal(Goal::output_integral(0.3, per_kg.clone()).named("metabolic"));
    }
    if goals[1] {
        let g = Goal::output_integral(0.2, per_kg.clone()).divided_by_duration();
        phase = phase.goal(g.named("average metabolic rate"));
    }
    if goals[2] {
        let g = Goal::output_integral(0.1, per_kg)
            .divided_by_displacement("/jointset/groundPelvis/pelvis_tx/value");
        phase = phase.goal(g.named("cost of transport"));
    }
    let settings = CollocationSettings {
        structured_hessian,
        ..CollocationSettings::new(Scheme::HermiteSimpson, intervals)
    };
    let mut nlp = Collocation::new(Ocp::new(phase), settings).unwrap();
    let dir = shared("opensim/example2DWalking").unwrap();
    let coords = storage::read(&dir.join("referenceCoordinates.sto")).unwrap();
    let reference = walking::filtered_reference(nlp.dynamics(), &coords, 6.0).unwrap();
    nlp.set_guess_trajectory(&reference).unwrap();
    nlp
}

/// Gradient, Jacobian and Hessian of the metabolic goals (free time: `T` enters the integral
/// but not the average) against central differences.
#[test]
fn metabolic_goal_derivatives_match_finite_differences() {
    let Some(m) = model() else { return };
    let mut nlp = metabolic_prediction(m, 2, true, false);
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_guess(&mut x);
    let mut seed = 5;
    for v in x.iter_mut() {
        *v += 0.01 * (lcg(&mut seed) - 0.5);
    }
    let names: Vec<String> = nlp.goal_values(&x).into_iter().map(|g| g.0).collect();
    assert!(
        names.contains(&"average metabolic rate".to_string()),
        "{names:?}"
    );
    let goals = nlp.goal_values(&x);
    let integral = goals.iter().find(|g| g.0 == "metabolic").unwrap().1;
    let average = goals
        .iter()
        .find(|g| g.0 == "average metabolic rate")
        .unwrap()
        .1;
    let l = nlp.layout();
    let t = x[l.tf.unwrap()];
    // Same integrand: weight 0.3 on ∫ vs 0.2 on ∫/T.
    let ratio = (integral / 0.3) / (average / 0.2);
    assert!(
        (ratio - t).abs() < 1e-9 * t,
        "∫ / average = {ratio}, T = {t}"
    );
    let rep = check_derivatives(&mut nlp, &x, 5).unwrap();
    println!("{rep}");
    assert!(rep.passed(1e-4), "{rep}");
}

/// The structured Hessian with the metabolic goals equals whole-point hyper-duals: rigid
/// tendons with Bhargava's constant shortening heat, and compliant tendons (both state
/// choices) with the force-dependent form.
#[test]
fn structured_hessian_equals_whole_point_hyper_duals_metabolic() {
    let Some(m) = model() else { return };
    let a = metabolic_prediction(m.clone(), 3, true, false);
    let b = metabolic_prediction(m.clone(), 3, false, false);
    assert_same_hessians(a, b);
    let m = compliant_mix(&m);
    let a = metabolic_prediction(m.clone(), 3, true, true);
    let b = metabolic_prediction(m, 3, false, true);
    assert_same_hessians(a, b);
}

/// The model with compliant tendons on two thirds of the muscles (both state choices).
fn compliant_mix(m: &Model) -> Arc<Model> {
    let mut m = m.clone();
    for (i, mus) in m.muscles.muscles.iter_mut().enumerate() {
        mus.params.tendon = [
            TendonModel::CompliantTendonForce,
            TendonModel::CompliantFiberLength,
            TendonModel::Rigid,
        ][i % 3];
    }
    Arc::new(m)
}

/// Every entry of the structured Hessian `a` equals the whole-point one `b` to 1e-9 relative,
/// at a perturbed guess with random multipliers.
fn assert_same_hessians(
    mut a: Collocation<MuscleDriven, sinew::ocp::NoTerms>,
    mut b: Collocation<MuscleDriven, sinew::ocp::NoTerms>,
) {
    let mut x = vec![0.0; a.num_variables()];
    a.initial_guess(&mut x);
    let mut seed = 11;
    for v in x.iter_mut() {
        *v += 0.02 * (lcg(&mut seed) - 0.5);
    }
    let lam: Vec<f64> = (0..a.num_constraints())
        .map(|_| 2.0 * lcg(&mut seed) - 1.0)
        .collect();
    let nnz = a.hessian_structure().nnz();
    assert_eq!(nnz, b.hessian_structure().nnz());
    let (mut ha, mut hb) = (vec![0.0; nnz], vec![0.0; nnz]);
    a.hessian_values(&x, 0.7, &lam, &mut ha).unwrap();
    b.hessian_values(&x, 0.7, &lam, &mut hb).unwrap();
    let scale = hb.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut worst, mut at) = (0.0f64, 0);
    for (k, (p, q)) in ha.iter().zip(&hb).enumerate() {
        let e = (p - q).abs() / (1.0 + q.abs());
        if e > worst {
            (worst, at) = (e, k);
        }
    }
    println!("largest |H| {scale:.3e}; worst relative difference {worst:.2e} at entry {at}");
    assert!(worst < 1e-9, "entry {at}: {} vs {}", ha[at], hb[at]);
}

/// Probe: `SINEW_GAIT_N=50 cargo test --test gait2d probe -- --ignored --nocapture`.
#[test]
#[ignore]
fn probe_tracking_solve() {
    use sinew::backends::ipopt::{Hessian, IpoptSettings, IpoptSolver, OptionValue};
    let n = std::env::var("SINEW_GAIT_N").map_or(25, |v| v.parse().unwrap());
    let Some(mut nlp) = tracking(n) else { return };
    println!(
        "variables {} constraints {}",
        nlp.num_variables(),
        nlp.num_constraints()
    );
    let mut s = IpoptSettings {
        tol: 1e-4,
        constr_viol_tol: 1e-4,
        dual_inf_tol: 1e-4,
        max_iter: 1000,
        ..IpoptSettings::default()
    };
    if std::env::var("SINEW_LBFGS").is_ok() {
        s.hessian = Hessian::LimitedMemory;
    }
    s.options
        .insert("compl_inf_tol".into(), OptionValue::Num(1e-4));
    let mut obs = sinew::observe::ProgressLine::new(std::io::stdout());
    let t = std::time::Instant::now();
    let sol = IpoptSolver::new(s).solve(&mut nlp, &mut obs).unwrap();
    println!(
        "status {:?} its {} obj {} wall {:.2}s eval {:.2}s",
        sol.status,
        sol.iterations,
        sol.objective,
        t.elapsed().as_secs_f64(),
        sol.timing.evaluation
    );
    for (g, v) in nlp.goal_values(&sol.x) {
        println!("  {g}: {v}");
    }
}

/// Probe: cost of one point evaluation in f64, Jacobian and Hessian.
#[test]
#[ignore]
fn probe_point_costs() {
    use sinew::ocp::PhaseDynamics;
    let Some(mut nlp) = tracking(4) else { return };
    let mut x0 = vec![0.0; nlp.num_variables()];
    nlp.initial_guess(&mut x0);
    let npts = nlp.layout().n_points;
    let hs = nlp.hessian_structure();
    let mut hv = vec![0.0; hs.nnz()];
    let lam = vec![0.3; nlp.num_constraints()];
    let t = std::time::Instant::now();
    nlp.hessian_values(&x0, 1.0, &lam, &mut hv).unwrap();
    println!(
        "hessian per point: {:.2} ms",
        t.elapsed().as_secs_f64() / npts as f64 * 1e3
    );
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.nnz()];
    let t = std::time::Instant::now();
    nlp.jacobian_values(&x0, &mut jv).unwrap();
    println!(
        "jacobian per point: {:.3} ms",
        t.elapsed().as_secs_f64() / npts as f64 * 1e3
    );
    let pat = nlp.point_pattern_info();
    let jnz = pat.jac.iter().filter(|&&b| b).count();
    println!(
        "point: jac nnz {jnz}, hess nnz {}, hess blocks {}",
        pat.hess.len(),
        pat.blocks.len()
    );
    let d = nlp.dynamics();
    let (nx, nu) = (d.nx(), d.nu());
    let mut x0 = vec![0.0; nlp.num_variables()];
    nlp.initial_guess(&mut x0);
    let (x, u) = (x0[..nx].to_vec(), x0[nx..nx + nu].to_vec());
    let mut r = vec![0.0; d.n_residual()];
    let xd = vec![0.0; nx];
    let n: usize = std::env::var("SINEW_PROBE_N").map_or(2000, |v| v.parse().unwrap());
    let t = std::time::Instant::now();
    for _ in 0..n {
        d.residual(&x, &xd, &u, &[], &mut r);
    }
    println!(
        "residual f64: {:.2} us",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );

    if std::env::var("SINEW_PROBE_F64").is_ok() {
        return;
    }
    type D8 = num_dual::DualSVec64<8>;
    let xs: Vec<D8> = x.iter().map(|&v| D8::from_re(v)).collect();
    let us: Vec<D8> = u.iter().map(|&v| D8::from_re(v)).collect();
    let xds = vec![D8::from_re(0.0); nx];
    let mut rs = vec![D8::from_re(0.0); d.n_residual()];
    let t = std::time::Instant::now();
    for _ in 0..n / 10 {
        d.residual(&xs, &xds, &us, &[], &mut rs);
    }
    println!(
        "residual DualSVec<8>: {:.2} us",
        t.elapsed().as_secs_f64() / (n / 10) as f64 * 1e6
    );
    type H4 = num_dual::HyperDualSVec64<4, 4>;
    let xs: Vec<H4> = x.iter().map(|&v| H4::from_re(v)).collect();
    let us: Vec<H4> = u.iter().map(|&v| H4::from_re(v)).collect();
    let xds = vec![H4::from_re(0.0); nx];
    let mut rs = vec![H4::from_re(0.0); d.n_residual()];
    let t = std::time::Instant::now();
    for _ in 0..n / 10 {
        d.residual(&xs, &xds, &us, &[], &mut rs);
    }
    println!(
        "residual HyperDual<4,4>: {:.2} us",
        t.elapsed().as_secs_f64() / (n / 10) as f64 * 1e6
    );
}

fn ipopt_moco_tolerances() -> sinew::backends::ipopt::IpoptSettings {
    use sinew::backends::ipopt::{IpoptSettings, OptionValue};
    let mut s = IpoptSettings {
        tol: 1e-4,
        constr_viol_tol: 1e-4,
        dual_inf_tol: 1e-4,
        max_iter: 500,
        print_level: 0,
        ..IpoptSettings::default()
    };
    s.options
        .insert("compl_inf_tol".into(), OptionValue::Num(1e-4));
    s
}

/// Mean total vertical contact force over the phase of a solution (trapezoid over points).
fn mean_vertical_grf(nlp: &Collocation<MuscleDriven, sinew::ocp::NoTerms>, x: &[f64]) -> f64 {
    let t = nlp.trajectory(x);
    let d = nlp.dynamics();
    let (nx, nu) = (d.nx(), d.nu());
    let mut y = vec![0.0; d.n_outputs()];
    let fy: Vec<f64> = t
        .values
        .iter()
        .map(|row| {
            d.outputs(&row[..nx], &row[nx..nx + nu], &[], &mut y);
            y[1] + y[4]
        })
        .collect();
    let mut integral = 0.0;
    for k in 1..t.time.len() {
        integral += 0.5 * (fy[k] + fy[k - 1]) * (t.time[k] - t.time[k - 1]);
    }
    integral / (t.time[t.time.len() - 1] - t.time[0])
}

/// Moco's example2DWalking on a coarse mesh: tracking converges, its solution seeds the
/// prediction, which converges too; over a symmetric step the mean vertical GRF equals body
/// weight (vertical momentum is periodic), and the prediction walks at 1.2 m/s.
#[test]
fn walking_tracking_then_prediction_converge() {
    use sinew::backends::ipopt::IpoptSolver;
    use sinew::observe::Silent;
    let Some(mut track) = tracking(8) else { return };
    let sol = IpoptSolver::new(ipopt_moco_tolerances())
        .solve(&mut track, &mut Silent)
        .unwrap();
    let goals = track.goal_values(&sol.x);
    println!(
        "tracking: {:?} in {} its, J = {:.6}, {goals:?}, {:.1} s",
        sol.status, sol.iterations, sol.objective, sol.timing.total
    );
    assert!(sol.converged(), "tracking: {:?}", sol.status);
    let m = track.dynamics().model();
    let weight = m.skeleton.total_mass() * 9.80665;
    let fy = mean_vertical_grf(&track, &sol.x);
    assert!(
        (fy / weight - 1.0).abs() < 0.08,
        "mean vertical GRF {fy:.1} N vs body weight {weight:.1} N"
    );
    let guess = track.trajectory(&sol.x);

    let model = track.dynamics().model().clone();
    let dynamics = walking::dynamics(Arc::new(model), &Feet::gait2d()).unwrap();
    let phase = walking::prediction_phase(
        dynamics,
        1.2,
        sinew::ocp::Bounds::new(0.4, 0.6),
        &WalkingOptions::gait2d(),
    )
    .unwrap();
    let settings = CollocationSettings::new(Scheme::HermiteSimpson, 8);
    let mut pred = Collocation::new(Ocp::new(phase), settings).unwrap();
    pred.set_guess_trajectory(&guess).unwrap();
    let sol = IpoptSolver::new(ipopt_moco_tolerances())
        .solve(&mut pred, &mut Silent)
        .unwrap();
    let (t0, tf) = pred.times_of(&sol.x);
    println!(
        "prediction: {:?} in {} its, J = {:.6}, tf = {tf:.4} s, {:.1} s",
        sol.status, sol.iterations, sol.objective, sol.timing.total
    );
    assert!(sol.converged(), "prediction: {:?}", sol.status);
    let t = pred.trajectory(&sol.x);
    let c = t.column_index("pelvis_tx").unwrap();
    let speed = (t.values[t.values.len() - 1][c] - t.values[0][c]) / (tf - t0);
    assert!((speed - 1.2).abs() < 1e-3, "average speed {speed}");
    assert!((0.4..=0.6).contains(&tf));
    let fy = mean_vertical_grf(&pred, &sol.x);
    assert!(
        (fy / weight - 1.0).abs() < 0.08,
        "prediction: mean vertical GRF {fy:.1} N vs body weight {weight:.1} N"
    );
}

/// Probe: time of each NLP callback on the metabolic prediction at 50 intervals:
/// `cargo test --release --test gait2d probe_metabolic_costs -- --ignored --nocapture`.
#[test]
#[ignore]
fn probe_metabolic_costs() {
    let Some(m) = model() else { return };
    let goals = match std::env::var("SINEW_PROBE_GOALS").as_deref() {
        Ok("none") => [false; 3],
        Ok("integral") => [true, false, false],
        Ok("ratio") => [false, false, true],
        _ => [true; 3],
    };
    let mut nlp = metabolic_prediction_with(m, 50, true, false, goals);
    let mut x = vec![0.0; nlp.num_variables()];
    nlp.initial_guess(&mut x);
    let lam = vec![0.3; nlp.num_constraints()];
    let mut g = vec![0.0; nlp.num_variables()];
    let mut c = vec![0.0; nlp.num_constraints()];
    let mut jv = vec![0.0; nlp.jacobian_structure().nnz()];
    let mut hv = vec![0.0; nlp.hessian_structure().nnz()];
    let time = |name: &str, f: &mut dyn FnMut()| {
        let t = std::time::Instant::now();
        for _ in 0..3 {
            f();
        }
        println!("{name}: {:.1} ms", t.elapsed().as_secs_f64() / 3.0 * 1e3);
    };
    time("objective", &mut || {
        nlp.objective(&x).unwrap();
    });
    time("gradient", &mut || nlp.gradient(&x, &mut g).unwrap());
    time("constraints", &mut || nlp.constraints(&x, &mut c).unwrap());
    time("jacobian", &mut || {
        nlp.jacobian_values(&x, &mut jv).unwrap()
    });
    time("hessian", &mut || {
        nlp.hessian_values(&x, 1.0, &lam, &mut hv).unwrap()
    });
}
