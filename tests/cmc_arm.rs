//! CMC on a one-DOF arm with an antagonist muscle pair tracking a sine (issue 10 item 4a).
//!
//! Arm: one link on a pin about z at the ground origin, no gravity, mass m = 2 kg with its COM
//! c = 0.2 m out and centroidal inertia 0.02 kg m², so the joint inertia is
//! I = 0.02 + m c² = 0.1 kg m². Flexor and extensor (De Groote–Fregly, compliant tendon)
//! run from ground points (0.04, ±0.25) to the link point (0.04, 0): moment arms ≈ ±0.04 m.
//! Desired motion q(t) = A sin ωt (A = 0.4 rad, ω = 3π rad/s), which needs the net joint
//! moment τ(t) = I q̈(t) = −I A ω² sin ωt (peak 3.55 N·m ≈ 0.3 F0 of a 300 N muscle).
//!
//! Analytic expectations checked: tracking RMS ≤ 0.1°; net muscle moment Σ r F within 5 % of
//! the peak of I q̈; the flexor out-pulls the extensor where q̈ > 0 and vice versa (agonist
//! and antagonist phases, excitations likewise); a 1 N·m-per-unit reserve stays below 2.5 %
//! of the peak moment: with one muscle active, min (F/F̂)² + c² s.t. rF + c = τ gives
//! c = τ / (1 + (r F̂)²), 0.7 % of τ for F̂ = F0 and 2 % for OpenSim's weight
//! F̂ = F0 f_L f_V cos α ≈ 0.6 F0 of a shortening muscle (measured peak 1.7 %). Plus: infeasible
//! accelerations are solved in penalty form and reported; an integrator failure stops the run
//! with the time and cause, keeping the rows so far.

use nalgebra::{Matrix3, Vector3};
use sinew::model::muscle::path::{MusclePath, PathPoint, PointPath};
use sinew::model::muscle::set::MuscleSet;
use sinew::model::muscle::{Muscle, MuscleParams};
use sinew::model::skeleton::{Body, Coordinate, Joint, JointKind, Skeleton};
use sinew::model::{Model, MotionType};
use sinew::tools::cmc::setup::Task;
use sinew::tools::cmc::{Cmc, CmcInputs, CmcSettings, IntervalStatus};
use sinew::tools::static_opt::reserves::{ActuatorDef, ActuatorKind};
use sinew::trajectory::Trajectory;
use std::f64::consts::PI;

const A: f64 = 0.4;
const W: f64 = 3.0 * PI;
const INERTIA: f64 = 0.1;

fn arm(f0: f64) -> Model {
    let mut b = Skeleton::builder();
    b.gravity(Vector3::zeros());
    b.add_body(
        Body::new(
            "link",
            2.0,
            Vector3::new(0.2, 0.0, 0.0),
            Matrix3::identity() * 0.02,
        ),
        Joint::new(
            "elbow_joint",
            "ground",
            JointKind::Pin { axis: Vector3::z() },
            vec![Coordinate::new("elbow")],
        ),
    );
    let skeleton = b.build().unwrap();
    let muscle = |name: &str| Muscle::new(MuscleParams::new(name, f0, 0.12, 0.12, 0.0)).unwrap();
    let path = |y: f64| {
        MusclePath::Points(PointPath {
            points: vec![
                PathPoint::Fixed {
                    body: 0,
                    location: Vector3::new(0.04, y, 0.0),
                },
                PathPoint::Fixed {
                    body: 1,
                    location: Vector3::new(0.04, 0.0, 0.0),
                },
            ],
        })
    };
    Model {
        name: "arm".into(),
        skeleton,
        motion_types: vec![MotionType::Rotational],
        muscles: MuscleSet::new(vec![muscle("flexor"), muscle("extensor")]).unwrap(),
        paths: vec![path(0.25), path(-0.25)],
        actuators: vec![],
        contacts: vec![],
        limits: vec![],
        warnings: vec![],
    }
}

fn inputs(reserve: bool) -> CmcInputs {
    let n = 1501;
    let desired = Trajectory {
        name: "sine".into(),
        in_degrees: false,
        time: (0..n).map(|k| k as f64 * 1e-3).collect(),
        labels: vec!["elbow".into()],
        values: (0..n)
            .map(|k| vec![A * (W * k as f64 * 1e-3).sin()])
            .collect(),
    };
    let actuators = if reserve {
        vec![ActuatorDef {
            name: "elbow_reserve".into(),
            optimal_force: 1.0,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            kind: ActuatorKind::Coordinate {
                coordinate: "elbow".into(),
            },
        }]
    } else {
        vec![]
    };
    CmcInputs {
        desired,
        lowpass_cutoff: None,
        tasks: vec![Task {
            name: "elbow".into(),
            coordinate: "elbow".into(),
            weight: 1.0,
            kp: 100.0,
            kv: 20.0,
        }],
        actuators,
        loads: None,
        control_bounds: vec![],
        time_range: (0.0, 1.2),
    }
}

#[test]
fn arm_tracks_a_sine_with_agonist_and_antagonist_phases() {
    let model = arm(300.0);
    let cmc = Cmc::new(&model, inputs(true), CmcSettings::default()).unwrap();
    let r = cmc.run(&mut |_| {}).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!((r.time[0] - 0.03).abs() < 1e-12 && (r.time.last().unwrap() - 1.2).abs() < 1e-12);
    let rms = r.tracking()[0].rms;
    assert!(rms <= 0.1, "tracking RMS {rms}° > 0.1°");
    let peak = INERTIA * A * W * W;
    let (mut worst_moment, mut checked) = (0.0f64, 0);
    let mut model_data = model.create_data::<num_dual::Dual64>();
    for (k, &t) in r.time.iter().enumerate() {
        let qdd = -A * W * W * (W * t).sin();
        let q = [r.states[k][0]];
        let (mut len, mut arms) = ([0.0; 2], [0.0; 2]);
        model.moment_arms(&mut model_data, &q, &mut len, &mut arms);
        let (ff, fe) = (r.forces[k][0], r.forces[k][1]);
        let moment = arms[0] * ff + arms[1] * fe;
        worst_moment = worst_moment.max((moment + r.forces[k][2] - INERTIA * qdd).abs());
        assert!(
            r.forces[k][2].abs() < 0.025 * peak,
            "t = {t}: reserve {}",
            r.forces[k][2]
        );
        if k > 0 && qdd.abs() > 0.5 * A * W * W {
            checked += 1;
            let (flex, ext) = (r.controls[k][0], r.controls[k][1]);
            if qdd > 0.0 {
                assert!(
                    ff > fe && flex > ext,
                    "t = {t}: flexor phase but F {ff} vs {fe}"
                );
            } else {
                assert!(
                    fe > ff && ext > flex,
                    "t = {t}: extensor phase but F {ff} vs {fe}"
                );
            }
        }
    }
    assert!(checked > 40, "{checked} rows in strong phases");
    assert!(
        worst_moment < 0.05 * peak,
        "net moment off I q̈ by {worst_moment} N·m (peak {peak})"
    );
}

#[test]
fn weak_muscles_use_the_penalty_form_and_the_run_continues() {
    let model = arm(20.0);
    let cmc = Cmc::new(&model, inputs(false), CmcSettings::default()).unwrap();
    let r = cmc.run(&mut |_| {}).unwrap();
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!((r.time.last().unwrap() - 1.2).abs() < 1e-12);
    let penalty = r
        .intervals
        .iter()
        .filter(|i| matches!(i.status, IntervalStatus::Penalty { coordinate: 0, .. }))
        .count();
    assert!(penalty > 10, "only {penalty} penalty intervals");
    assert!(r.summary().penalty_intervals.iter().all(|p| p.1 == "elbow"));
}

#[test]
fn an_integrator_failure_stops_the_run_naming_time_and_cause() {
    let model = arm(300.0);
    let mut s = CmcSettings::default();
    s.integrator.max_steps = 1;
    s.settle = 0.0;
    let cmc = Cmc::new(&model, inputs(true), s).unwrap();
    let r = cmc.run(&mut |_| {}).unwrap();
    let f = r.failure.clone().expect("the run must stop");
    assert_eq!(f.time, 0.0);
    assert!(f.cause.contains("integrator steps"), "{}", f.cause);
    assert_eq!(r.time.len(), 1, "the initial row is kept");
    let dir = std::env::temp_dir().join(format!("sinew-cmc-fail-{}", std::process::id()));
    let files = r.write(&dir, "arm").unwrap();
    assert_eq!(files.len(), 6);
    let summary = std::fs::read_to_string(dir.join("arm_cmc_summary.json")).unwrap();
    assert!(summary.contains("integrator steps"), "{summary}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn missing_tasks_and_unknown_names_are_errors_naming_them() {
    let model = arm(300.0);
    let mut inp = inputs(true);
    inp.tasks.clear();
    let e = Cmc::new(&model, inp, CmcSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'elbow'") && e.contains("no tracking task"),
        "{e}"
    );
    let mut inp = inputs(true);
    inp.actuators[0].kind = ActuatorKind::Coordinate {
        coordinate: "wrist".into(),
    };
    let e = Cmc::new(&model, inp, CmcSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'elbow_reserve'") && e.contains("'wrist'"),
        "{e}"
    );
    let mut inp = inputs(true);
    inp.time_range = (0.0, 5.0);
    let e = Cmc::new(&model, inp, CmcSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("time range"), "{e}");
}
