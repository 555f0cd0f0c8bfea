//! Plots: stick figures from forward kinematics on the shared 2D gait model (skipped without
//! ../shared), built-in linkages against closed-form link ends, reference overlays matched by
//! name with degrees for rotational coordinates, and a whole run directory rendered to SVG/PNG.
#![cfg(all(feature = "plot", feature = "osim"))]

#[path = "common/shared.rs"]
mod shared;

use sinew::plot::stick::{linkage_frames, model_frames, Linkage};
use sinew::plot::{plot_run_dir, time_series_figures};
use sinew::trajectory::{storage, Trajectory};
use std::path::{Path, PathBuf};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-plots-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn is_png(path: &Path) -> bool {
    let bytes = std::fs::read(path).unwrap_or_default();
    bytes.len() > 5_000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n")
}

#[test]
fn gait_stick_figure_from_forward_kinematics() {
    let (Some(model), Some(motion)) = (
        shared::shared("opensim/example2DWalking/2D_gait.osim"),
        shared::shared("opensim/example2DWalking/referenceCoordinates.sto"),
    ) else {
        return;
    };
    let m = sinew::model::import::osim::load_osim(&model).unwrap();
    let t = storage::read(&motion).unwrap();
    let frames = model_frames(&m, &t, 10).unwrap();
    assert_eq!(frames.len(), 10);
    assert_eq!(frames[0].time, t.time[0]);
    assert_eq!(frames[9].time, *t.time.last().unwrap());
    let tx = t.column("pelvis_tx").unwrap();
    let ty = t.column("pelvis_ty").unwrap();
    for f in &frames {
        let row = t.time.iter().position(|&x| x == f.time).unwrap();
        // The pelvis origin is the planar joint's translation (zero offsets in this model).
        let pelvis = f.point("pelvis").unwrap();
        assert!((pelvis[0] - tx[row]).abs() < 1e-9 && (pelvis[1] - ty[row]).abs() < 1e-9);
        for side in ["l", "r"] {
            let hip = f.point(&format!("femur_{side}")).unwrap();
            let knee = f.point(&format!("tibia_{side}")).unwrap();
            let heel = f.point(&format!("calcn_{side}")).unwrap();
            let toes = f.point(&format!("toes_{side}")).unwrap();
            // Feet below knees below hips, by at least a shank/thigh's worth at mid-stance
            // extremes (thigh and shank are ~0.4 m; 0.2 m allows 60° of flexion).
            assert!(
                hip[1] - knee[1] > 0.2,
                "t={}: {side} knee {knee:?} hip {hip:?}",
                f.time
            );
            assert!(
                knee[1] - heel[1] > 0.2,
                "t={}: {side} heel {heel:?}",
                f.time
            );
            assert!(hip[1] > toes[1] + 0.5, "t={}: {side} toes {toes:?}", f.time);
            // The thigh is rigid: hip–knee distance stays within the knee's small translation.
            let thigh = ((hip[0] - knee[0]).powi(2) + (hip[1] - knee[1]).powi(2)).sqrt();
            assert!((0.35..0.45).contains(&thigh), "thigh length {thigh}");
        }
        // Every body but the one on ground is joined to its parent (leaves also to their COM).
        assert!(f.segments.len() >= f.points.len() - 1);
    }
    // The whole run-directory path: model found through summary.json, PNG and SVG written.
    let dir = temp_dir("gait");
    std::fs::copy(&motion, dir.join("solution.sto")).unwrap();
    std::fs::write(
        dir.join("summary.json"),
        serde_json::json!({ "model_file": model }).to_string(),
    )
    .unwrap();
    let report = plot_run_dir(&dir).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    for stem in ["stick_figure", "coordinates"] {
        assert!(is_png(&dir.join(format!("plots/{stem}.png"))), "{stem}.png");
        let svg = std::fs::read_to_string(dir.join(format!("plots/{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("time (s)") || stem == "stick_figure");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn builtin_linkages_match_closed_form_link_ends() {
    let t = Trajectory {
        name: "x".into(),
        in_degrees: false,
        time: vec![0.0, 1.0],
        labels: vec!["q0".into(), "q1".into(), "qdot0".into(), "qdot1".into()],
        values: vec![
            vec![0.0, 0.0, 5.0, 5.0],
            vec![std::f64::consts::FRAC_PI_2, -0.5, 0.0, 0.0],
        ],
    };
    let hang = linkage_frames(Linkage::Hanging([1.0, 2.0]), &t, 2).unwrap();
    let end = |f: &sinew::plot::stick::StickFrame| f.point("link2").unwrap();
    // Hanging straight down, then the first link horizontal and the second 0.5 rad back up.
    assert!((end(&hang[0])[0]).abs() < 1e-12 && (end(&hang[0])[1] + 3.0).abs() < 1e-12);
    let q12 = std::f64::consts::FRAC_PI_2 - 0.5;
    assert!((end(&hang[1])[0] - (1.0 + 2.0 * q12.sin())).abs() < 1e-12);
    assert!((end(&hang[1])[1] + 2.0 * q12.cos()).abs() < 1e-12);
    let arm = linkage_frames(Linkage::Planar([1.0, 2.0]), &t, 2).unwrap();
    assert!((end(&arm[0])[0] - 3.0).abs() < 1e-12 && end(&arm[0])[1].abs() < 1e-12);
    let short = Trajectory {
        labels: vec!["torque".into()],
        values: vec![vec![1.0]],
        time: vec![0.0],
        ..t
    };
    assert!(linkage_frames(Linkage::Pendulum(0.5), &short, 10).is_err());
}

#[test]
fn reference_is_matched_by_name_and_angles_are_in_degrees() {
    let sol = Trajectory {
        name: "sol".into(),
        in_degrees: false,
        time: vec![0.0, 0.5, 1.0],
        labels: [
            "knee_angle_r",
            "pelvis_tx",
            "/forceset/soleus_r/activation",
            "/forceset/soleus_r",
            "/forceset/tau_hip",
        ]
        .map(String::from)
        .to_vec(),
        values: vec![vec![0.5, 0.0, 0.1, 0.2, 1.0]; 3],
    };
    // Reference in OpenSim path naming and in degrees.
    let reference = Trajectory {
        name: "ref".into(),
        in_degrees: true,
        time: vec![0.0, 1.0],
        labels: vec![
            "/jointset/knee_r/knee_angle_r/value".into(),
            "/jointset/gp/pelvis_tx/value".into(),
        ],
        values: vec![vec![30.0, 0.25], vec![40.0, 0.5]],
    };
    let rotational = |c: &str| c != "pelvis_tx";
    let figs = time_series_figures("t", &sol, Some(&reference), &rotational);
    let stems: Vec<&str> = figs.iter().map(|f| f.0).collect();
    assert_eq!(stems, ["coordinates", "muscles", "controls"]);
    let coords = &figs[0].1.panels;
    assert_eq!(coords[0].title, "knee_angle_r");
    assert_eq!(coords[0].y_label, "angle (deg)");
    assert!((coords[0].lines[0].points[0].1 - 0.5f64.to_degrees()).abs() < 1e-9);
    // Reference degrees are kept as degrees (converted to rad and back).
    assert!((coords[0].lines[1].points[1].1 - 40.0).abs() < 1e-9);
    // A translation stays in metres, its reference untouched by the degree conversion.
    assert_eq!(coords[1].y_label, "position (m)");
    assert!((coords[1].lines[1].points[1].1 - 0.5).abs() < 1e-12);
    let muscles = &figs[1].1.panels;
    assert_eq!(muscles.len(), 1);
    let names: Vec<&str> = muscles[0].lines.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["activation", "excitation"]);
    // Activations, excitations and controls are never converted to degrees.
    assert_eq!(muscles[0].lines[0].points[0].1, 0.1);
    assert_eq!(muscles[0].lines[1].points[0].1, 0.2);
    assert_eq!(figs[2].1.panels[0].title, "tau_hip");
    assert_eq!(figs[2].1.panels[0].lines[0].points[0].1, 1.0);
}

#[test]
fn model_path_comes_from_summary_or_the_resolved_header() {
    let dir = temp_dir("model-path");
    let problem = "# Relative paths in it are relative to: /data/problems\n\
        name = 'g'\n[model]\nfile = '../models/gait.osim'\nmass = 1.0\n";
    let doc: toml::Table = problem.parse().unwrap();
    let found = sinew::plot::find_model_path(&dir, problem, &doc).unwrap();
    assert_eq!(found, Path::new("/data/problems/../models/gait.osim"));
    // Without the header the run directory is the base; without an .osim string, nothing.
    let bare = "[model]\nfile = 'm.osim.xml'\n";
    let doc: toml::Table = bare.parse().unwrap();
    assert_eq!(
        sinew::plot::find_model_path(&dir, bare, &doc),
        Some(dir.join("m.osim.xml"))
    );
    let none: toml::Table = "[model]\ntype = 'pendulum'\n".parse().unwrap();
    assert_eq!(sinew::plot::find_model_path(&dir, "", &none), None);
    // summary.json's model_file wins when the file exists.
    let model = dir.join("real.osim");
    std::fs::write(&model, "<OpenSimDocument/>").unwrap();
    std::fs::write(
        dir.join("summary.json"),
        serde_json::json!({ "model_file": model }).to_string(),
    )
    .unwrap();
    assert_eq!(
        sinew::plot::find_model_path(&dir, problem, &doc),
        Some(model)
    );
    std::fs::remove_dir_all(dir).ok();
}
