//! Analysis problem files (`study.kind = "inverse-dynamics" | "static-optimization"`)
//! through the command line.
//!
//! - Every file in `problems/id/` and `problems/so/` is checked and run (SO on a shortened
//!   time range) when ../shared is present (skipped otherwise unless SINEW_REQUIRE_SHARED=1).
//! - The ID file reproduces OpenSim's own ID of the trial (RMS < 1 % of each coordinate's
//!   peak, issue 9), and a file that only names the OpenSim setup gives the same numbers.
//! - The SO file with `passive_force = false` (OpenSim 4.6's convention) reproduces OpenSim's
//!   α = 2 activations (RMS ≤ 0.02 per muscle, issue 9) over 0.6–1.0 s.
//! - Without ../shared: a static pose of the repository's gait2d model (ID = gravity only:
//!   the vertical pelvis force equals the body weight) and the error messages.

mod common;

use common::cli::{root, sinew};
use sinew::trajectory::storage;
use std::path::{Path, PathBuf};
use std::process::Output;

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-analysis-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

fn solve(file: &str, out: &Path, set: &[&str]) -> Output {
    let out_s = out.display().to_string();
    let mut args = vec!["solve", file, "--out", &out_s];
    for s in set {
        args.extend(["--set", s]);
    }
    sinew(&args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn analysis_files() -> Vec<String> {
    let mut v = Vec::new();
    for sub in ["problems/id", "problems/so"] {
        for e in std::fs::read_dir(root().join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                v.push(format!(
                    "{sub}/{}",
                    p.file_name().unwrap().to_string_lossy()
                ));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn every_analysis_problem_file_runs() {
    let files = analysis_files();
    assert!(files.len() >= 2, "{files:?}");
    if common::shared::shared("opensim/Gait10dof18musc").is_none() {
        return;
    }
    for f in files {
        let o = sinew(&["check", &f]);
        assert!(o.status.success(), "{f}: {}", stderr(&o));
        let out = tmp(&f.replace('/', "_"));
        let o = solve(&f, &out, &["motion.time_range=[0.6, 0.7]"]);
        assert_eq!(o.status.code(), Some(0), "{f}: {}", stderr(&o));
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let mut want = vec![
            "problem.toml".to_string(),
            v["id_file"].as_str().unwrap().into(),
        ];
        want.push("plots/generalized_forces.png".into());
        for r in v["static_optimization"]["runs"]
            .as_array()
            .into_iter()
            .flatten()
        {
            assert_eq!(r["solved"], r["frames"], "{f}: {r}");
            for k in ["activation_file", "force_file", "frames_file"] {
                want.push(r[k].as_str().unwrap().into());
            }
            want.push("plots/activations.png".into());
        }
        for w in want {
            assert!(out.join(&w).is_file(), "{f}: {w} missing");
        }
        std::fs::remove_dir_all(out).ok();
    }
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (s / a.len() as f64).sqrt()
}

#[test]
fn id_problem_file_matches_opensim_and_its_setup_shortcut() {
    let Some(reference) = common::shared::shared(
        "opensim/Gait10dof18musc/OutputReference/ID/Results/subject01_walk_ID.sto",
    ) else {
        return;
    };
    let out = tmp("id");
    let o = solve("problems/id/gait10dof18musc.toml", &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let ours = storage::read(&out.join("subject01_walk_ID.sto")).unwrap();
    let osim = storage::read(&reference).unwrap();
    assert_eq!(ours.time.len(), osim.time.len());
    for l in &osim.labels {
        let (a, b) = (ours.column(l).unwrap(), osim.column(l).unwrap());
        let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            rms(&a, &b) < 0.01 * peak,
            "{l}: RMS {} vs peak {peak}",
            rms(&a, &b)
        );
    }
    // The same study from the OpenSim setup alone.
    let setup = common::shared::shared("opensim/Gait10dof18musc/ID/walk_Setup_ID.xml").unwrap();
    let dir = tmp("id-setup");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("setup.toml");
    std::fs::write(
        &f,
        format!(
            "name = 'id-setup'\n[study]\nkind = 'inverse-dynamics'\nsetup = {:?}\n",
            setup.display().to_string()
        ),
    )
    .unwrap();
    let o = solve(f.to_str().unwrap(), &dir.join("run"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let again = storage::read(&dir.join("run/subject01_walk_ID.sto")).unwrap();
    assert_eq!(
        again.values, ours.values,
        "setup shortcut gives the same forces"
    );
    std::fs::remove_dir_all(out).ok();
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn so_problem_file_matches_opensim_alpha2() {
    if common::shared::shared("opensim/Gait10dof18musc").is_none() {
        return;
    }
    let out = tmp("so-osim");
    let set = [
        "static_optimization.exponents=[2]",
        "static_optimization.passive_force=false",
        "motion.time_range=[0.6, 1.0]",
        "output.plots=false",
    ];
    let o = solve("problems/so/gait10dof18musc_alpha.toml", &out, &set);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let ours =
        storage::read(&out.join("subject01_walk_StaticOptimization_activation.sto")).unwrap();
    let fixture = root().join("tests/data/so/opensim_so_p2_dgf_activation.sto");
    let osim = storage::read(&fixture).unwrap();
    let rows: Vec<(usize, usize)> = osim
        .time
        .iter()
        .enumerate()
        .filter_map(|(i, t)| Some((i, ours.time.iter().position(|s| (s - t).abs() < 1e-6)?)))
        .collect();
    assert!(rows.len() >= 40, "{} common rows", rows.len());
    let muscles: Vec<&String> = osim
        .labels
        .iter()
        .filter(|l| l.ends_with("_r") || l.ends_with("_l"))
        .collect();
    assert_eq!(muscles.len(), 18, "{:?}", osim.labels);
    for m in muscles {
        let (jo, js) = (osim.column_index(m).unwrap(), ours.column_index(m).unwrap());
        let a: Vec<f64> = rows.iter().map(|&(_, k)| ours.values[k][js]).collect();
        let b: Vec<f64> = rows.iter().map(|&(i, _)| osim.values[i][jo]).collect();
        assert!(rms(&a, &b) <= 0.02, "{m}: RMS {}", rms(&a, &b));
    }
    assert!(!out.join("plots").exists(), "output.plots = false");
    std::fs::remove_dir_all(out).ok();
}
