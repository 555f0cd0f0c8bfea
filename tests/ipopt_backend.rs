//! The Ipopt backend on problems with known answers, and its failure paths.
#![cfg(feature = "ipopt")]

mod common;

use common::{Hs071, Infeasible, Rosenbrock};
use sinew::backends::ipopt::{Hessian, IpoptSettings, IpoptSolver};
use sinew::nlp::SolveStatus;
use sinew::observe::{Control, Iteration, Silent, StopFlag};

const HS071_OPT: f64 = 17.014_017_3;

fn solver(hessian: Hessian) -> IpoptSolver {
    IpoptSolver::new(IpoptSettings {
        hessian,
        ..Default::default()
    })
}

#[test]
fn hs071_exact_hessian() {
    let sol = solver(Hessian::Exact)
        .solve(&mut Hs071::default(), &mut Silent)
        .unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert!(
        (sol.objective - HS071_OPT).abs() < 1e-6,
        "f = {}",
        sol.objective
    );
    let x_ref = [1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29];
    for (a, b) in sol.x.iter().zip(x_ref) {
        assert!((a - b).abs() < 1e-6, "x = {:?}", sol.x);
    }
    // Ipopt relaxes every bound by bound_relax_factor·max(1, |bound|) = 1e-8·25 for the
    // product constraint, so it may sit 2.5e-7 below 25.
    assert!(
        sol.constraint_violation < 3e-7,
        "{}",
        sol.constraint_violation
    );
    assert!(sol.iterations > 3 && sol.iterations < 30);
    assert!(!sol.from_best_iterate);
}

#[test]
fn hs071_limited_memory() {
    let sol = solver(Hessian::LimitedMemory)
        .solve(&mut Hs071::default(), &mut Silent)
        .unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert!(
        (sol.objective - HS071_OPT).abs() < 1e-6,
        "f = {}",
        sol.objective
    );
    assert_eq!(
        sol.timing.evaluations[4], 0,
        "no Hessian evaluations with L-BFGS"
    );
}

#[test]
fn rosenbrock_unconstrained() {
    // Classic 2-D start (−1.2, 1); in higher dimensions this start leads to the known local
    // minimum near x1 = −1, so the global-minimum check uses n = 2.
    let mut nlp = Rosenbrock {
        n: 2,
        panic_in_gradient: false,
    };
    let sol = solver(Hessian::Exact).solve(&mut nlp, &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert!(sol.objective < 1e-12, "f = {}", sol.objective);
    assert!(
        sol.x.iter().all(|v| (v - 1.0).abs() < 1e-6),
        "x = {:?}",
        sol.x
    );
}

#[test]
#[cfg(target_os = "linux")]
fn the_blas_under_ipopt_is_named() {
    let mut nlp = Rosenbrock {
        n: 2,
        panic_in_gradient: false,
    };
    solver(Hessian::Exact).solve(&mut nlp, &mut Silent).unwrap();
    let blas = sinew::backends::ipopt::loaded_blas().expect("Ipopt's BLAS is mapped");
    assert!(blas.starts_with('/') && blas.contains("blas"), "{blas}");
}

#[test]
fn infeasible_problem_is_a_status() {
    let sol = solver(Hessian::Exact)
        .solve(&mut Infeasible, &mut Silent)
        .unwrap();
    assert_eq!(sol.status, SolveStatus::Infeasible);
    assert!(!sol.converged());
    // The best iterate is as close to feasibility as this problem allows: the distance
    // between the disc and the half-plane in the max norm is about (3/2 − 1/√2) = 0.79.
    assert!(
        sol.constraint_violation > 0.3 && sol.constraint_violation < 2.0,
        "{}",
        sol.constraint_violation
    );
}

#[test]
fn nan_objective_gives_a_named_evaluation_error() {
    let mut nlp = Hs071 {
        nan_objective: true,
        ..Default::default()
    };
    let sol = solver(Hessian::Exact).solve(&mut nlp, &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::EvaluationError);
    let msg = sol.message.unwrap();
    assert!(msg.contains("objective is NaN"), "{msg}");
}

#[test]
fn panic_in_callback_is_caught() {
    let mut nlp = Rosenbrock {
        n: 4,
        panic_in_gradient: true,
    };
    let sol = solver(Hessian::Exact).solve(&mut nlp, &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::EvaluationError);
    assert!(sol.message.unwrap().contains("deliberate panic"));
}

#[test]
fn observer_sees_iterations_and_can_stop() {
    let mut seen = Vec::new();
    let mut obs = |it: &Iteration| {
        seen.push(it.iter);
        if it.iter >= 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let mut nlp = Rosenbrock {
        n: 10,
        panic_in_gradient: false,
    };
    let sol = solver(Hessian::Exact).solve(&mut nlp, &mut obs).unwrap();
    assert_eq!(sol.status, SolveStatus::UserStop);
    assert_eq!(seen, vec![0, 1, 2, 3]);
    assert_eq!(sol.x.len(), 10);
    assert!(sol.objective.is_finite());
}

#[test]
fn stop_flag_stops_a_solve() {
    let flag = StopFlag::new();
    flag.raise();
    let s = solver(Hessian::Exact).with_stop_flag(flag);
    let sol = s.solve(&mut Hs071::default(), &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::UserStop);
    assert_eq!(sol.iterations, 0);
}

#[test]
fn iteration_limit_returns_best_iterate() {
    let s = IpoptSolver::new(IpoptSettings {
        max_iter: 2,
        ..Default::default()
    });
    let sol = s.solve(&mut Hs071::default(), &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::MaxIterations);
    assert!(sol.objective.is_finite() && sol.x.iter().all(|v| (1.0..=5.0).contains(v)));
}

#[test]
fn bad_options_and_settings_are_errors() {
    let mut s = IpoptSettings::default();
    s.options.insert(
        "no_such_option".into(),
        sinew::backends::ipopt::OptionValue::Num(1.0),
    );
    let err = IpoptSolver::new(s)
        .solve(&mut Hs071::default(), &mut Silent)
        .unwrap_err();
    assert!(err.to_string().contains("no_such_option"), "{err}");
    let s = IpoptSettings {
        constr_viol_tol: 0.0,
        ..Default::default()
    };
    let err = IpoptSolver::new(s)
        .solve(&mut Hs071::default(), &mut Silent)
        .unwrap_err();
    assert!(err.to_string().contains("constr_viol_tol"), "{err}");
}

/// Many short solves from several threads, so that creating and freeing one problem overlaps
/// another thread's solve. With Ipopt 3.11 and sequential MUMPS, freeing a problem terminates its
/// MUMPS instance and touches process-wide state; once that ran outside the solver lock, and CI
/// aborted with heap corruption ("malloc_consolidate(): unaligned fastbin chunk detected").
#[test]
fn concurrent_solves_do_not_hang_or_corrupt() {
    let handles: Vec<_> = (0..4)
        .map(|_| {
            std::thread::spawn(|| {
                (0..40)
                    .map(|_| {
                        solver(Hessian::Exact)
                            .solve(&mut Hs071::default(), &mut Silent)
                            .unwrap()
                            .status
                    })
                    .collect::<Vec<_>>()
            })
        })
        .collect();
    for h in handles {
        for status in h.join().unwrap() {
            assert_eq!(status, SolveStatus::Solved);
        }
    }
}

#[test]
fn log_file_is_written() {
    let dir = std::env::temp_dir().join(format!("sinew-ipopt-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("solver.log");
    let s = IpoptSolver::new(IpoptSettings {
        log_file: Some(log.clone()),
        ..Default::default()
    });
    let sol = s.solve(&mut Hs071::default(), &mut Silent).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("EXIT: Optimal Solution Found"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

/// HS071 started at its own solution with its own multipliers (warm start) converges at once.
struct StartAt(Hs071, Vec<f64>);

impl sinew::nlp::Nlp for StartAt {
    fn num_variables(&self) -> usize {
        self.0.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.0.num_constraints()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.0.variable_bounds(l, u)
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.0.constraint_bounds(l, u)
    }
    fn initial_guess(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.1)
    }
    fn objective(&mut self, x: &[f64]) -> sinew::nlp::EvalResult<f64> {
        self.0.objective(x)
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> sinew::nlp::EvalResult {
        self.0.gradient(x, g)
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> sinew::nlp::EvalResult {
        self.0.constraints(x, g)
    }
    fn jacobian_structure(&self) -> sinew::nlp::Sparsity {
        self.0.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> sinew::nlp::EvalResult {
        self.0.jacobian_values(x, v)
    }
    fn has_hessian(&self) -> bool {
        true
    }
    fn hessian_structure(&self) -> sinew::nlp::Sparsity {
        self.0.hessian_structure()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        s: f64,
        l: &[f64],
        v: &mut [f64],
    ) -> sinew::nlp::EvalResult {
        self.0.hessian_values(x, s, l, v)
    }
}

#[test]
fn warm_start_from_a_solution_converges_quickly() {
    use sinew::backends::ipopt::WarmStart;
    let cold = solver(Hessian::Exact)
        .solve(&mut Hs071::default(), &mut Silent)
        .unwrap();
    let mut s = IpoptSettings {
        warm_start: true,
        ..Default::default()
    };
    s.options.insert(
        "warm_start_bound_push".into(),
        sinew::backends::ipopt::OptionValue::Num(1e-9),
    );
    s.options.insert(
        "warm_start_mult_bound_push".into(),
        sinew::backends::ipopt::OptionValue::Num(1e-9),
    );
    s.options.insert(
        "mu_init".into(),
        sinew::backends::ipopt::OptionValue::Num(1e-9),
    );
    let mut nlp = StartAt(Hs071::default(), cold.x.clone());
    let warm = IpoptSolver::new(s)
        .solve_with(&mut nlp, &mut Silent, Some(&WarmStart::from(&cold)))
        .unwrap();
    assert_eq!(warm.status, SolveStatus::Solved);
    assert!((warm.objective - HS071_OPT).abs() < 1e-6);
    assert!(
        warm.iterations < cold.iterations / 2,
        "warm {} vs cold {}",
        warm.iterations,
        cold.iterations
    );
}
