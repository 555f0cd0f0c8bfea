//! The walking problem files in `problems/` (subfolders) through the command line: each is
//! checked, and solved on a coarse mesh with a few iterations so the whole pipeline runs
//! (model file → phase → collocation → Ipopt → run directory with solution, GRF, summary,
//! plots). Convergence of the same problems is tested in tests/gait2d.rs (builder API).
#![cfg(feature = "ipopt")]

mod common;

use common::cli::{root, sinew};
use std::path::Path;

/// Solve `file` coarsely; `also` lists result files expected besides the usual ones.
fn run_coarse(file: &str, extra: &[&str], also: &[&str]) {
    let out = std::env::temp_dir().join(format!(
        "sinew-walking-{}-{}",
        file.replace('/', "_"),
        std::process::id()
    ));
    let out_s = out.display().to_string();
    let mut args = vec![
        "solve",
        file,
        "--out",
        &out_s,
        "--set",
        "problem.intervals=4",
        "--set",
        "solver.ipopt.max_iter=2",
    ];
    args.extend_from_slice(extra);
    let o = sinew(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    // Two iterations do not converge: exit 3 with every result file written.
    assert_eq!(o.status.code(), Some(3), "{file}: {err}");
    for f in [
        "problem.toml",
        "solution.sto",
        "grf.sto",
        "summary.json",
        "solver.log",
        "iterations.csv",
    ]
    .iter()
    .chain(also)
    {
        assert!(out.join(f).is_file(), "{file}: {f} missing\n{err}");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"effort\""), "{summary}");
    let plots = !extra.contains(&"output.plots=false");
    assert_eq!(
        out.join("plots/stick_figure.png").is_file(),
        plots,
        "{file}: plots expected: {plots}\n{err}"
    );
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn native_gait_prediction_file_runs() {
    let o = sinew(&["check", "problems/gait2d/predict.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run_coarse("problems/gait2d/predict.toml", &[], &[]);
    run_coarse(
        "problems/gait2d/predict.toml",
        &["--set", "output.plots=false"],
        &[],
    );
    // [[model.edit]]: the edited model is written next to the solution.
    run_coarse("problems/gait2d/predict_edited.toml", &[], &["model.toml"]);
}

#[test]
fn moco_example_files_run() {
    if common::shared::shared("opensim/example2DWalking").is_none() {
        return;
    }
    run_coarse("problems/moco2d/track.toml", &[], &[]);
    run_coarse(
        "problems/moco2d/track_metabolic.toml",
        &[],
        &["metabolics.sto"],
    );
    let guess = root().join("results/gait2d/sinew/tracking_solution.sto");
    assert!(guess.is_file(), "{} missing", guess.display());
    run_coarse("problems/moco2d/predict.toml", &[], &[]);
}

/// A scratch directory `sinew-walking-<tag>-<pid>` and the text of the main job's problem
/// file with its model path made absolute, so that a copy can live in that directory.
fn native_predict_source(tag: &str) -> (std::path::PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("sinew-walking-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(root().join("problems/gait2d/predict.toml")).unwrap();
    let model = root().join("problems/gait2d/gait2d.model.toml");
    let src = src.replace(
        "file = \"gait2d.model.toml\"",
        &format!("file = {:?}", model.display().to_string()),
    );
    (dir, src)
}

#[test]
fn walking_file_errors_name_the_item() {
    let (dir, src) = native_predict_source("bad");
    // The inserted `[[model.edit]]` header takes the line of `[walking]`; the error points
    // at its `kind` line, one below.
    let kind_line = src.lines().position(|l| l == "[walking]").unwrap() + 2;
    let wled = format!(
        "bad.toml:{kind_line}:1: unknown kind 'wled' in [[model.edit]] #1 (did you mean 'weld'?)"
    );
    let cases = [
        (
            "coordinate = \"pelvis_tilt\"",
            "coordinate = \"pelvis_tlit\"",
            "no coordinate 'pelvis_tlit'",
        ),
        ("exponent = 3", "exponent = 4", "exponent must be 2 or 3"),
        (
            "[[goal]]",
            "[[goal]]\nkind = \"metabolic\"\nweight = 1\nslow_twitch = { solues_r = 0.8 }\n[[goal]]",
            "slow_twitch names no muscle 'solues_r'",
        ),
        (
            "[[goal]]",
            "[[goal]]\nkind = \"metabolic\"\nweight = 1\nper = \"metre\"\n[[goal]]",
            "unknown variant `metre`",
        ),
        ("speed = 1.2 ", "sped = 1.2 ", "unknown key 'sped'"),
        (
            "right_foot = [\"heel_r\"",
            "right_foot = [\"hel_r\"",
            "no contact sphere named 'hel_r'",
        ),
        (
            "[walking]",
            "[[model.edit]]\nkind = \"wled\"\n[walking]",
            wled.as_str(),
        ),
        (
            "[walking]",
            "[[model.edit]]\nkind = \"weld\"\ncoordinate = \"lumbar\"\n[walking]",
            "bounds #4: the model has no coordinate 'lumbar' (removed by model.edit #1 (weld))",
        ),
        (
            "[walking]",
            "[[model.edit]]\nkind = \"remove-muscles\"\nmuscles = \"tib_ant_r\"\n[walking]",
            "walking symmetry: muscle 'tib_ant_l' has no mirror 'tib_ant_r' (removed by model.edit #1 (remove-muscles))",
        ),
    ];
    for (from, to, want) in cases {
        assert!(src.contains(from), "{from}");
        let f = dir.join("bad.toml");
        std::fs::write(&f, src.replacen(from, to, 1)).unwrap();
        let o = sinew(&[
            "solve",
            f.to_str().unwrap(),
            "--out",
            dir.join("run").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert!(err.contains(want), "{to}: wanted '{want}' in: {err}");
        assert!(
            !dir.join("run/solution.sto").exists(),
            "{to}: nothing is solved"
        );
    }
    std::fs::remove_dir_all(Path::new(&dir)).ok();
}

/// `kind = "acceleration"` reports `w ∫ Σ_i q̈_i² dt`: recomputed here from the acceleration
/// columns of solution.sto (nodes and midpoints, uniform mesh) by Simpson's rule, which is the
/// Hermite–Simpson quadrature of the integrand.
#[test]
fn acceleration_goal_is_the_simpson_integral_of_the_squared_accelerations() {
    let (dir, src) = native_predict_source("accel");
    let src = src + "\n[[goal]]\nkind = \"acceleration\"\nweight = 2e-4\n";
    let f = dir.join("accel.toml");
    std::fs::write(&f, src).unwrap();
    let out = dir.join("run");
    let o = sinew(&[
        "solve",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "problem.intervals=4",
        "--set",
        "solver.ipopt.max_iter=3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let reported = summary["goals"]["acceleration"]
        .as_f64()
        .expect("acceleration term");

    let sol = sinew::trajectory::storage::read(&out.join("solution.sto")).unwrap();
    let cols: Vec<usize> = (0..sol.labels.len())
        .filter(|&j| sol.labels[j].ends_with("/accel"))
        .collect();
    assert_eq!(
        cols.len(),
        10,
        "one acceleration per coordinate: {:?}",
        sol.labels
    );
    assert_eq!(sol.time.len(), 9, "4 intervals: nodes and midpoints");
    let sq = |r: &Vec<f64>| cols.iter().map(|&j| r[j] * r[j]).sum::<f64>();
    let integral: f64 = (0..4)
        .map(|k| {
            let v = &sol.values;
            let (a, m, b) = (&v[2 * k], &v[2 * k + 1], &v[2 * k + 2]);
            (sol.time[2 * k + 2] - sol.time[2 * k]) / 6.0 * (sq(a) + 4.0 * sq(m) + sq(b))
        })
        .sum();
    let expected = 2e-4 * integral;
    assert!(expected > 0.0);
    assert!(
        ((reported - expected) / expected).abs() < 1e-9,
        "reported {reported} vs Simpson {expected}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
