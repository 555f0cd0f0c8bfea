//! Analysis files on the repository's gait2d model (no ../shared needed): a static pose,
//! whose inverse dynamics is gravity alone (closed form: the vertical pelvis force equals the
//! body weight, the horizontal one is zero), static optimisation through the CLI, and the
//! error messages of bad files (position, suggestion, exit code 2, nothing written).

mod common;

use common::cli::{root, sinew};
use std::path::{Path, PathBuf};

const COORDS: [&str; 10] = [
    "pelvis_tilt",
    "pelvis_tx",
    "pelvis_ty",
    "lumbar",
    "hip_flexion_r",
    "knee_angle_r",
    "ankle_angle_r",
    "hip_flexion_l",
    "knee_angle_l",
    "ankle_angle_l",
];

/// A directory with a static-pose coordinates file (degrees; pelvis 0.955 m up, knees bent
/// 10°) and a problem file of `kind` on the gait2d model.
fn setup(tag: &str, kind: &str, extra: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("sinew-anacli-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    let mut sto = format!(
        "pose\nversion=1\nnRows=30\nnColumns=11\ninDegrees=yes\nendheader\ntime\t{}\n",
        COORDS.join("\t")
    );
    for k in 0..30 {
        let row: Vec<String> = COORDS
            .iter()
            .map(|c| match *c {
                "pelvis_ty" => "0.955".into(),
                "knee_angle_r" | "knee_angle_l" => "-10".into(),
                _ => "0".into(),
            })
            .collect();
        sto.push_str(&format!("{}\t{}\n", k as f64 * 0.01, row.join("\t")));
    }
    std::fs::write(dir.join("pose.sto"), sto).unwrap();
    let model = root().join("problems/gait2d/gait2d.model.toml");
    let text = format!(
        "name = \"pose\"\n[study]\nkind = \"{kind}\"\n[model]\nfile = {:?}\n[motion]\n\
         coordinates = \"pose.sto\"\ntime_range = [0.05, 0.2]\n{extra}",
        model.display().to_string()
    );
    let file = dir.join("pose.toml");
    std::fs::write(&file, text).unwrap();
    (dir, file)
}

const RESERVES: &str =
    "[[reserves.actuator]]\ncoordinate = \"pelvis_tilt\"\noptimal_force = 1000\n\
    [[reserves.actuator]]\ncoordinate = \"pelvis_tx\"\noptimal_force = 1000\n\
    [[reserves.actuator]]\ncoordinate = \"pelvis_ty\"\noptimal_force = 1000\n\
    [[reserves.actuator]]\ncoordinate = \"lumbar\"\noptimal_force = 100\n";

#[test]
fn static_pose_inverse_dynamics_is_the_body_weight() {
    let (dir, file) = setup("id", "inverse-dynamics", "");
    let o = sinew(&[
        "solve",
        file.to_str().unwrap(),
        "--out",
        dir.join("run").to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let tau = sinew::trajectory::storage::read(&dir.join("run/inverse_dynamics.sto")).unwrap();
    assert_eq!(tau.time.len(), 16, "rows in [0.05, 0.2]");
    let model = sinew::model::file::load(root().join("problems/gait2d/gait2d.model.toml")).unwrap();
    let weight = model.skeleton.total_mass() * 9.80665;
    let (ty, tx) = (
        tau.column("pelvis_ty_force").unwrap(),
        tau.column("pelvis_tx_force").unwrap(),
    );
    for (y, x) in ty.iter().zip(&tx) {
        assert!((y - weight).abs() < 1e-9 * weight, "{y} vs weight {weight}");
        assert!(x.abs() < 1e-9 * weight, "{x}");
    }
    assert!(dir.join("run/plots/generalized_forces.png").is_file());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn static_pose_static_optimization_runs_both_exponents() {
    let extra =
        format!("{RESERVES}[static_optimization]\nexponents = [2, 3]\n[output]\nplots = false\n");
    let (dir, file) = setup("so", "static-optimization", &extra);
    let o = sinew(&["check", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = dir.join("run");
    let o = sinew(&[
        "solve",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for p in ["2", "3"] {
        let f = run.join(format!("pose_p{p}_StaticOptimization_activation.sto"));
        let t = sinew::trajectory::storage::read(&f).unwrap();
        assert!(t.labels.iter().any(|l| l == "soleus_r"), "{:?}", t.labels);
        assert!(
            t.labels.iter().any(|l| l == "pelvis_ty_reserve"),
            "{:?}",
            t.labels
        );
        let csv = std::fs::read_to_string(run.join(format!("pose_p{p}_frames.csv"))).unwrap();
        // Every frame solved: by Clarabel (`solved`, or `almost-solved` at its reduced
        // accuracy) or by Newton from the previous frame (`warm`, the frames after the first
        // of each thread's chunk on this constant pose).
        let solved = csv
            .lines()
            .filter(|l| {
                [",solved,", ",almost-solved,", ",warm,"]
                    .iter()
                    .any(|s| l.contains(s))
            })
            .count();
        assert_eq!(solved, 16, "{csv}");
    }
    for f in [
        "comparison.md",
        "comparison.json",
        "summary.json",
        "problem.toml",
        "inverse_dynamics.sto",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
    assert!(!run.join("plots").exists(), "output.plots = false");
    std::fs::remove_dir_all(dir).ok();
}

fn expect_error(tag: &str, kind: &str, extra: &str, want: &[&str], line: Option<usize>) {
    let (dir, file) = setup(tag, kind, extra);
    let run = dir.join("run");
    for cmd in ["check", "solve"] {
        let f = file.to_str().unwrap();
        let o = if cmd == "check" {
            sinew(&["check", f])
        } else {
            sinew(&["solve", f, "--out", run.to_str().unwrap()])
        };
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{tag} {cmd}: {err}");
        for w in want {
            assert!(err.contains(w), "{tag} {cmd}: wanted '{w}' in: {err}");
        }
        if let Some(l) = line {
            let at = format!("pose.toml:{l}:");
            assert!(err.contains(&at), "{tag} {cmd}: wanted '{at}' in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!run.exists(), "{tag}: nothing is written");
    std::fs::remove_dir_all(Path::new(&dir)).ok();
}

#[test]
fn bad_analysis_files_are_named_by_line() {
    // Lines: 1 name, 2 [study], 3 kind, 4 [model], 5 file, 6 [motion], 7 coordinates,
    // 8 time_range, then `extra` from line 9.
    let so = "static-optimization";
    expect_error(
        "key",
        so,
        "[static_optimization]\nexponnet = 3\n",
        &["unknown key 'exponnet' in [static_optimization] (did you mean 'exponent'?)"],
        Some(10),
    );
    expect_error(
        "coord",
        so,
        "[[reserves.actuator]]\ncoordinate = \"hip_flexon_r\"\noptimal_force = 10\n",
        &["no coordinate 'hip_flexon_r' (did you mean 'hip_flexion_r'?)"],
        Some(10),
    );
    expect_error(
        "muscle",
        so,
        "[static_optimization]\n[[static_optimization.muscle]]\nname = \"soleus_rr\"\nweight = 2\n",
        &["no muscle 'soleus_rr' (did you mean 'soleus_r'?)"],
        Some(11),
    );
    expect_error(
        "exponent",
        so,
        "[static_optimization]\nexponent = 0.5\n",
        &["static_optimization.exponent: 0.5 must be finite and ≥ 1"],
        None,
    );
    expect_error(
        "loads",
        "inverse-dynamics",
        "[external_loads]\nfile = \"grf.xml\"\n",
        &["external_loads.file: file 'grf.xml' not found"],
        Some(10),
    );
    expect_error(
        "reserves-in-id",
        "inverse-dynamics",
        RESERVES,
        &["[reserves] needs study.kind = \"static-optimization\""],
        None,
    );
}

/// Without pelvis reserves no muscle can hold the body up: every frame is infeasible, the run
/// still writes everything, marks the frames, names the coordinate and exits with 3.
#[test]
fn infeasible_frames_are_marked_not_fatal() {
    let extra = "[static_optimization]\nexponent = 2\n[output]\nplots = false\n";
    let (dir, file) = setup("infeasible", "static-optimization", extra);
    let run = dir.join("run");
    let o = sinew(&[
        "solve",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("infeasible") && !err.contains("panicked"),
        "{err}"
    );
    let csv = std::fs::read_to_string(run.join("pose_frames.csv")).unwrap();
    assert_eq!(
        csv.lines().filter(|l| l.contains(",infeasible,")).count(),
        16,
        "{csv}"
    );
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let unsolved = v["static_optimization"]["runs"][0]["unsolved"]
        .as_array()
        .unwrap();
    assert_eq!(unsolved.len(), 16);
    assert!(
        unsolved[0]
            .as_str()
            .unwrap()
            .contains("coordinate 'pelvis_"),
        "{unsolved:?}"
    );
    assert!(run.join("pose_StaticOptimization_activation.sto").is_file());
    std::fs::remove_dir_all(dir).ok();
}
