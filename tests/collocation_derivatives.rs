//! Exact derivatives of the collocation NLPs against finite differences
//! (`nlp::check::check_derivatives`), for every scheme, with fixed and free time, parameters,
//! implicit residuals, path constraints and every goal kind.

use sinew::nlp::check::check_derivatives;
use sinew::nlp::Nlp;
use sinew::ocp::*;
use sinew::scalar::Real;
use sinew::trajectory::Trajectory;
use sinew::transcription::{
    Collocation, CollocationSettings, MeshSpec, MidpointControls, Scheme, SparsityDetection,
};

/// A pendulum in implicit form: states (θ, ω), controls (torque, α = ω̇), parameter damping c;
/// `ẋ = (ω, α)`, residual `m l² α + m g l sin θ + c ω − torque = 0`.
struct ImplicitPendulum;

impl PhaseDynamics for ImplicitPendulum {
    fn nx(&self) -> usize {
        2
    }
    fn nu(&self) -> usize {
        2
    }
    fn np(&self) -> usize {
        1
    }
    fn n_residual(&self) -> usize {
        1
    }
    fn state_name(&self, i: usize) -> String {
        ["theta", "omega"][i].into()
    }
    fn control_name(&self, i: usize) -> String {
        ["torque", "alpha"][i].into()
    }
    fn parameter_name(&self, _i: usize) -> String {
        "damping".into()
    }
    fn residual_name(&self, _i: usize) -> String {
        "inverse dynamics".into()
    }
    fn control_is_derivative(&self, i: usize) -> bool {
        i == 1 // alpha = ω̇
    }
    fn xdot<T: Real>(&self, x: &[T], u: &[T], _p: &[T], xdot: &mut [T]) {
        xdot[0] = x[1];
        xdot[1] = u[1];
    }
    fn residual<T: Real>(&self, x: &[T], xdot: &[T], u: &[T], p: &[T], r: &mut [T]) {
        let (m, l, g) = (T::c(1.0), T::c(0.5), T::c(9.81));
        r[0] = m * l * l * xdot[1] + m * g * l * x[0].sin() + p[0] * x[1] - u[0];
    }
}

/// A nonlinear integrand, path constraint and Mayer term coupling states, controls and p.
struct Terms;

impl PhaseTerms for Terms {
    fn n_integrands(&self) -> usize {
        1
    }
    fn integrands<T: Real>(&self, x: &[T], u: &[T], p: &[T], out: &mut [T]) {
        out[0] = (x[0] * u[0]).sin() + p[0] * p[0] * x[1] * x[1];
    }
    fn has_mayer(&self) -> bool {
        true
    }
    fn mayer<T: Real>(&self, x: &[T], p: &[T]) -> T {
        (x[0] - T::c(3.0)).powi(2) + x[1].cos() * p[0]
    }
    fn n_path(&self) -> usize {
        1
    }
    fn path_bounds(&self, _i: usize) -> Bounds {
        Bounds::new(-10.0, 10.0)
    }
    fn path<T: Real>(&self, x: &[T], u: &[T], _p: &[T], out: &mut [T]) {
        out[0] = x[1] * x[1] + u[1] * x[0].cos();
    }
}

fn reference() -> Trajectory {
    Trajectory {
        name: "ref".into(),
        in_degrees: false,
        time: vec![0.0, 0.5, 1.0],
        labels: vec!["theta".into(), "omega".into()],
        values: vec![vec![0.0, 1.0], vec![0.7, 2.0], vec![3.0, 0.0]],
    }
}

fn phase(free_time: bool) -> Phase<ImplicitPendulum, Terms> {
    let tf = if free_time {
        Bounds::new(0.5, 2.0)
    } else {
        Bounds::fixed(1.2)
    };
    let t0 = if free_time {
        Bounds::new(-0.1, 0.1)
    } else {
        Bounds::fixed(0.0)
    };
    let mut p = Phase::new("swing", ImplicitPendulum, Terms)
        .time(t0, tf)
        .bounds("damping", Bounds::new(0.0, 1.0))
        .goal(Goal::effort(0.3, Exponent::Three))
        .goal(
            Goal::effort(0.2, Exponent::Two)
                .divided_by_displacement("theta")
                .named("cost of transport"),
        )
        .goal(Goal::periodicity(
            2.0,
            vec![Pair::same("omega"), Pair::new("torque", "alpha", -1.0)],
        ))
        .constraint(Constraint::Periodicity {
            pairs: vec![Pair::new("omega", "omega", -1.0)],
        })
        .constraint(Constraint::AverageSpeed {
            state: "theta".into(),
            speed: 2.0,
        });
    if free_time {
        p = p.goal(Goal::final_time(0.7));
    } else {
        p = p.goal(Goal::state_tracking(1.5, reference()));
    }
    p
}

fn check(scheme: Scheme, free_time: bool) {
    for sparsity in [SparsityDetection::Dense, SparsityDetection::Probed] {
        for mid in [MidpointControls::Free, MidpointControls::Interpolated] {
            check_with(scheme, free_time, sparsity, mid);
        }
    }
}

fn check_with(
    scheme: Scheme,
    free_time: bool,
    sparsity: SparsityDetection,
    midpoint_controls: MidpointControls,
) {
    let settings = CollocationSettings {
        scheme,
        mesh: MeshSpec::Points(vec![0.0, 0.2, 0.5, 1.0]),
        scale_variables: false,
        sparsity,
        // Three threads over 7 (or 4) points: uneven chunks exercise the parallel paths.
        threads: 3,
        structured_hessian: true,
        midpoint_controls,
    };
    let mut nlp = Collocation::new(Ocp::new(phase(free_time)), settings).unwrap();
    let x: Vec<f64> = (0..nlp.num_variables())
        .map(|i| 0.4 + 0.6 * (i as f64 * 0.37).sin())
        .collect();
    let rep = check_derivatives(&mut nlp, &x, 5).unwrap();
    assert!(
        rep.passed(1e-6),
        "{scheme:?} free_time={free_time} {sparsity:?} {midpoint_controls:?}\n{rep}"
    );
    // Interpolated midpoint controls: one row per interval for `torque` (not for the
    // derivative control `alpha`), valued u_mid − (u_a + u_b)/2.
    let extra = match (scheme, midpoint_controls) {
        (Scheme::HermiteSimpson, MidpointControls::Interpolated) => 3,
        _ => 0,
    };
    let mut g = vec![0.0; nlp.num_constraints()];
    nlp.constraints(&x, &mut g).unwrap();
    let l = nlp.layout();
    assert_eq!(l.n_rows - l.midpoint_control_row(), extra);
    for (r, a, m, b, i) in l.midpoint_control_rows() {
        assert_eq!(i, 0);
        let u = |j: usize| x[l.col(j, l.nx + i)];
        assert!((g[r] - (u(m) - 0.5 * (u(a) + u(b)))).abs() < 1e-15);
    }
    // The objective is the sum of the reported goals.
    let goals = nlp.goal_values(&x);
    let total: f64 = goals.iter().map(|g| g.1).sum();
    assert!((total - nlp.objective(&x).unwrap()).abs() < 1e-12);
    assert_eq!(goals.len(), 6, "{goals:?}");
    assert_eq!(goals[1].0, "cost of transport");
}

#[test]
fn trapezoidal_fixed_time() {
    check(Scheme::Trapezoidal, false);
}

#[test]
fn trapezoidal_free_time() {
    check(Scheme::Trapezoidal, true);
}

#[test]
fn hermite_simpson_fixed_time() {
    check(Scheme::HermiteSimpson, false);
}

#[test]
fn hermite_simpson_free_time() {
    check(Scheme::HermiteSimpson, true);
}

#[test]
fn rows_and_variables_are_named() {
    let s = CollocationSettings {
        midpoint_controls: MidpointControls::Interpolated,
        ..CollocationSettings::new(Scheme::HermiteSimpson, 3)
    };
    let nlp = Collocation::new(Ocp::new(phase(true)), s).unwrap();
    let names: Vec<String> = (0..nlp.num_constraints())
        .map(|j| nlp.constraint_name(j))
        .collect();
    for expected in [
        "midpoint theta @ interval 0",
        "defect omega @ interval 2",
        "residual inverse dynamics @ midpoint 1",
        "path path0 @ node 3",
        "periodicity omega → omega",
        "average speed theta",
        "midpoint control torque @ interval 2",
    ] {
        assert!(names.iter().any(|n| n == expected), "{expected} missing");
    }
    assert!(!names
        .iter()
        .any(|n| n.starts_with("midpoint control alpha")));
    let n = nlp.num_variables();
    assert_eq!(nlp.variable_name(n - 1), "final time");
    assert_eq!(nlp.variable_name(n - 2), "initial time");
    assert_eq!(nlp.variable_name(n - 3), "damping");
    assert_eq!(nlp.variable_name(4 + 3), "alpha @ midpoint 0");
}

/// The probed pattern drops structural zeros: `θ̇ = ω` has a single nonzero.
#[test]
fn probed_pattern_is_sparser() {
    let nnz = |sparsity| {
        let s = CollocationSettings {
            sparsity,
            ..CollocationSettings::new(Scheme::HermiteSimpson, 4)
        };
        let nlp = Collocation::new(Ocp::new(phase(true)), s).unwrap();
        (
            nlp.jacobian_structure().nnz(),
            nlp.hessian_structure().nnz(),
        )
    };
    let (dense, probed) = (
        nnz(SparsityDetection::Dense),
        nnz(SparsityDetection::Probed),
    );
    assert!(
        probed.0 < dense.0 && probed.1 < dense.1,
        "{probed:?} vs {dense:?}"
    );
}

/// The anchor dynamics (two-link arm and six-muscle arm) with least-squares costs, probed
/// pattern, Hermite–Simpson: every declared and undeclared entry checked.
#[test]
fn anchor_dynamics_derivatives() {
    use sinew::dynamics::cost::{QuadraticCost, ReachCost};
    use sinew::dynamics::{MuscleArm, TwoLink};
    let reach = ReachCost {
        lengths: [0.30, 0.33],
        target: [0.25, 0.40],
        w: [1e4, 1e4, 10.0, 10.0],
    };
    let terms = LeastSquares {
        running: QuadraticCost::new(&[0.1; 10], &[0.5; 10], &[100.0; 6]),
        terminal: reach.clone(),
    };
    let p = Phase::new("muscle", Explicit(MuscleArm::default()), terms)
        .time(Bounds::fixed(0.0), Bounds::new(0.2, 1.0));
    let mut nlp = Collocation::new(
        Ocp::new(p),
        CollocationSettings::new(Scheme::HermiteSimpson, 2),
    )
    .unwrap();
    let x: Vec<f64> = (0..nlp.num_variables())
        .map(|i| 0.3 + 0.2 * (i as f64 * 0.61).sin())
        .collect();
    let rep = check_derivatives(&mut nlp, &x, 5).unwrap();
    assert!(rep.passed(1e-6), "muscle arm\n{rep}");
    let terms = LeastSquares {
        running: QuadraticCost::new(&[0.0; 4], &[0.3; 4], &[1.0, 1.0]),
        terminal: reach,
    };
    let p = Phase::new("arm", Explicit(TwoLink::arm2()), terms);
    let mut nlp = Collocation::new(
        Ocp::new(p),
        CollocationSettings::new(Scheme::Trapezoidal, 3),
    )
    .unwrap();
    let x: Vec<f64> = (0..nlp.num_variables())
        .map(|i| (i as f64 * 0.37).cos())
        .collect();
    let rep = check_derivatives(&mut nlp, &x, 5).unwrap();
    assert!(rep.passed(1e-6), "arm2\n{rep}");
}

/// The multi-phase seam: a two-phase problem checks, but collocation says it transcribes one.
#[test]
fn two_phases_are_refused_with_a_clear_error() {
    let ocp = Ocp::new(phase(false)).add_phase(phase(false));
    assert_eq!(ocp.check().unwrap().len(), 2);
    let e = Collocation::new(ocp, CollocationSettings::default())
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "collocation transcribes single-phase problems; this one has 2 phases"
    );
}
