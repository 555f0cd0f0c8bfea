//! The collocation NLP evaluates values and exact derivatives without touching the heap
//! once its workspaces exist (a counting global allocator, per thread).

use sinew::dynamics::cost::{QuadraticCost, ReachCost};
use sinew::dynamics::MuscleArm;
use sinew::nlp::Nlp;
use sinew::ocp::*;
use sinew::transcription::{Collocation, CollocationSettings, Scheme};
#[path = "common/alloc_count.rs"]
mod alloc_count;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn evaluate_all(nlp: &mut dyn Nlp, x: &[f64], bufs: &mut [Vec<f64>; 4], lambda: &[f64]) {
    let [grad, g, jac, hess] = bufs;
    nlp.objective(x).unwrap();
    nlp.gradient(x, grad).unwrap();
    nlp.constraints(x, g).unwrap();
    nlp.jacobian_values(x, jac).unwrap();
    nlp.hessian_values(x, 1.0, lambda, hess).unwrap();
}

/// Heap allocations during `rounds` calls of every callback at `x`, after a first call that
/// sizes the workspaces.
fn allocations_after_first(nlp: &mut dyn Nlp, x: &[f64], rounds: usize) -> usize {
    let lambda = vec![0.5; nlp.num_constraints()];
    let mut bufs = [
        vec![0.0; nlp.num_variables()],
        vec![0.0; nlp.num_constraints()],
        vec![0.0; nlp.jacobian_structure().nnz()],
        vec![0.0; nlp.hessian_structure().nnz()],
    ];
    evaluate_all(nlp, x, &mut bufs, &lambda);
    let before = alloc_count::allocations();
    for _ in 0..rounds {
        evaluate_all(nlp, x, &mut bufs, &lambda);
    }
    alloc_count::allocations() - before
}

#[test]
fn evaluations_do_not_allocate() {
    for scheme in [Scheme::Trapezoidal, Scheme::HermiteSimpson] {
        let terms = LeastSquares {
            running: QuadraticCost::new(&[0.0; 10], &[0.0; 10], &[100.0; 6]),
            terminal: ReachCost {
                lengths: [0.30, 0.33],
                target: [0.25, 0.40],
                w: [1e4, 1e4, 10.0, 10.0],
            },
        };
        let p = Phase::new("arm", Explicit(MuscleArm::default()), terms)
            .time(Bounds::fixed(0.0), Bounds::new(0.3, 1.0))
            .goal(Goal::effort(1.0, Exponent::Three).divided_by_displacement("q0"))
            .goal(Goal::periodicity(1.0, vec![Pair::same("q1")]))
            .goal(Goal::final_time(0.1));
        // One thread: spawning evaluation threads allocates by design.
        let settings = CollocationSettings {
            threads: 1,
            ..CollocationSettings::new(scheme, 10)
        };
        let mut nlp = Collocation::new(Ocp::new(p), settings).unwrap();
        let n = nlp.num_variables();
        let x: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * (i as f64).sin()).collect();
        let allocs = allocations_after_first(&mut nlp, &x, 3);
        assert_eq!(
            allocs, 0,
            "{scheme:?}: {allocs} allocations in 15 evaluations"
        );
    }
}

/// The muscle-driven dynamics (structured residual Hessian, per-thread workspaces) on the
/// repository's own gait model: no allocation once the workspaces exist.
#[test]
fn muscle_driven_evaluations_do_not_allocate() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = sinew::model::file::load(root.join("problems/gait2d/gait2d.model.toml")).unwrap();
    let dynamics =
        sinew::dynamics::musculoskeletal::MuscleDriven::new(std::sync::Arc::new(model)).unwrap();
    let p = Phase::new("walk", dynamics, NoTerms)
        .time(Bounds::fixed(0.0), Bounds::fixed(0.5))
        .goal(Goal::effort(1.0, Exponent::Two));
    let settings = CollocationSettings {
        threads: 1,
        ..CollocationSettings::new(Scheme::HermiteSimpson, 3)
    };
    let mut nlp = Collocation::new(Ocp::new(p), settings).unwrap();
    let n = nlp.num_variables();
    let mut x = vec![0.0; n];
    nlp.initial_guess(&mut x);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.01 * (i as f64).sin();
    }
    let allocs = allocations_after_first(&mut nlp, &x, 1);
    assert_eq!(allocs, 0, "{allocs} allocations in 5 evaluations");
}
