//! Every file in `problems/` parses and solves (so no example rots), and the pendulum
//! swing-up reaches the CasADi + Ipopt optimum of the identical trapezoidal transcription
//! (shared/benchmarks/ddp/TABLE.md: J = 0.152338, 20 iterations).
#![cfg(feature = "ipopt")]

mod common;

use sinew::observe::{Silent, StopFlag};
use sinew::spec::StudyKind;
use sinew::tools::RunOutcome;
use std::path::{Path, PathBuf};

fn problem_files() -> Vec<PathBuf> {
    common::cli::toml_files(&common::cli::root().join("problems"))
}

fn solve(path: &Path, tag: &str, kind: Option<StudyKind>) -> (RunOutcome, PathBuf) {
    let mut p = sinew::spec::load(path).unwrap_or_else(|e| panic!("{e}"));
    if let Some(k) = kind {
        p.study.kind = k;
    }
    let text = std::fs::read_to_string(path).unwrap();
    let out = std::env::temp_dir().join(format!(
        "sinew-problem-{}-{tag}-{}",
        p.name,
        std::process::id()
    ));
    let r = sinew::tools::run(&p, &text, &out, &mut Silent, StopFlag::new()).unwrap();
    (r, out)
}

#[test]
fn every_problem_file_solves() {
    let files = problem_files();
    assert!(!files.is_empty());
    for f in files {
        let (sol, out) = solve(&f, "all", None);
        assert!(sol.converged, "{}: {}", f.display(), sol.status);
        for name in [
            "problem.toml",
            "solution.csv",
            "solution.sto",
            "summary.json",
            "solver.log",
        ] {
            assert!(out.join(name).is_file(), "{}: {name} missing", f.display());
        }
        std::fs::remove_dir_all(out).ok();
    }
}

#[test]
fn pendulum_matches_the_casadi_reference() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pendulum_swingup.toml");
    let (sol, out) = solve(&path, "ref", Some(StudyKind::Collocation));
    assert!(out.join("solver.log").is_file());
    // The reference is given to 6 significant digits.
    assert!(
        (sol.objective - 0.152338).abs() < 1e-6,
        "J = {}",
        sol.objective
    );
    // Torque limit active and respected (Ipopt relaxes bounds by ~1e-8 relative).
    let csv = std::fs::read_to_string(out.join("solution.csv")).unwrap();
    let torques: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let peak = torques.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(peak > 4.99 && peak < 5.0 + 1e-6, "peak torque {peak}");
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (last[1] - std::f64::consts::PI).abs() < 0.05,
        "final angle {}",
        last[1]
    );
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn pendulum_by_ilqr_from_the_same_file() {
    // Reference: Ipopt on the identical discrete (semi-implicit Euler) problem, tests/data/ilqr_reference.json.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pendulum_swingup.toml");
    let (sol, out) = solve(&path, "ilqr", Some(StudyKind::Ilqr));
    assert!(sol.converged, "{}", sol.status);
    assert!(
        ((sol.objective - 0.1523035157) / 0.1523035157).abs() < 1e-6,
        "J = {}",
        sol.objective
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"study\": \"ilqr\""), "{summary}");
    std::fs::remove_dir_all(out).ok();
}
