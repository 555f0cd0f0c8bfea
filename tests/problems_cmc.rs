//! The CMC study files in `problems/cmc/` through the command line: each is checked, then
//! run over a short time range (`--set cmc.final_time=…`) so the whole pipeline runs (TOML →
//! OpenSim setup → CMC → run directory with OpenSim-named outputs, summary, correlation and
//! plots). Tracking accuracy of the full trial is tested in tests/cmc_trial.rs.
#![cfg(all(feature = "osim", feature = "plot"))]

mod common;

use common::cli::{root, sinew, toml_files};
use std::path::PathBuf;

fn cmc_files() -> Vec<PathBuf> {
    toml_files(&root().join("problems/cmc"))
}

#[test]
fn every_cmc_file_checks_and_runs_a_short_range() {
    if common::shared::shared("opensim/Gait10dof18musc").is_none() {
        return;
    }
    let files = cmc_files();
    assert!(!files.is_empty());
    for f in files {
        let file = f.to_str().unwrap();
        let o = sinew(&["check", file]);
        assert!(
            o.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let out = std::env::temp_dir().join(format!(
            "sinew-cmc-{}-{}",
            f.file_stem().unwrap().to_string_lossy(),
            std::process::id()
        ));
        let o = sinew(&[
            "solve",
            file,
            "--out",
            out.to_str().unwrap(),
            "--set",
            "cmc.final_time=0.72",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{file}: {err}");
        let has = |suffix: &str| {
            std::fs::read_dir(&out)
                .unwrap()
                .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(suffix))
        };
        for s in [
            "problem.toml",
            "_states.sto",
            "_controls.sto",
            "_Actuation_force.sto",
            "_pErr.sto",
            "_cmc_summary.json",
        ] {
            assert!(has(s), "{file}: *{s} missing\n{err}");
        }
        for p in ["tracking_error.png", "excitations.png", "excitations.svg"] {
            assert!(out.join("plots").join(p).is_file(), "{file}: plots/{p}");
        }
        // `sinew plot` redraws both figures from the run directory's files.
        std::fs::remove_dir_all(out.join("plots")).unwrap();
        let o = sinew(&["plot", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for p in ["tracking_error.png", "excitations.png"] {
            assert!(
                out.join("plots").join(p).is_file(),
                "{file}: sinew plot: plots/{p}"
            );
        }
        let resolved = std::fs::read_to_string(out.join("problem.toml")).unwrap();
        assert!(resolved.contains("final_time = 0.72"), "{resolved}");
        std::fs::remove_dir_all(&out).ok();
    }
}

#[test]
fn cmc_file_errors_name_the_item() {
    let dir = std::env::temp_dir().join(format!("sinew-cmc-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = "name = \"bad\"\n[study]\nkind = \"cmc\"\n[cmc]\nsetup = \"walk_Setup_CMC.xml\"\n";
    // The setup does not exist next to the file: the last case fails on it.
    let cases = [
        (
            "kpp = 100",
            ":6:1: unknown key 'kpp' in [cmc] (did you mean 'kp'?)",
        ),
        ("kv = -2", "cmc.kv must be ≥ 0, got -2"),
        (
            "time_window = 0",
            "cmc.time_window must be a positive number",
        ),
        ("dynamics_at = \"later\"", "unknown variant `later`"),
        ("kp = 100", "walk_Setup_CMC.xml"),
    ];
    let f = dir.join("bad.toml");
    let run = dir.join("run");
    for (line, want) in cases {
        std::fs::write(&f, format!("{src}{line}\n")).unwrap();
        let check = sinew(&["check", f.to_str().unwrap()]);
        let solve = sinew(&["solve", f.to_str().unwrap(), "--out", run.to_str().unwrap()]);
        for (cmd, o) in [("check", check), ("solve", solve)] {
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{cmd} {line}: {err}");
            assert!(
                err.contains(want),
                "{cmd} {line}: wanted '{want}' in: {err}"
            );
        }
        assert!(!run.exists(), "{line}: nothing is run");
        std::fs::remove_dir_all(&run).ok();
    }
    std::fs::remove_dir_all(&dir).ok();
}
