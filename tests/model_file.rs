//! `sinew model convert`: the converted model file loads to the same numbers as the `.osim`
//! (muscle lengths, moment arms, lengthening speeds, tendon forces, contact forces, inverse
//! dynamics with contact loads, `model eval` rows) at random states, and writing is idempotent.
//! Needs ../shared (skips with a reason unless SINEW_REQUIRE_SHARED=1).
#![cfg(feature = "osim")]

#[path = "common/shared.rs"]
mod shared;

use sinew::model::file;
use sinew::model::import::osim::load_osim;
use sinew::model::muscle::set::MtKinematics;
use sinew::model::Model;
use sinew::tools::model_report::evaluate;
use sinew::trajectory::Trajectory;
use std::path::Path;

const MODELS: [&str; 2] = [
    "opensim/example2DWalking/2D_gait.osim",
    "opensim/Gait10dof18musc/subject01.osim",
];

/// Deterministic pseudo-random numbers in [lo, hi).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        if x == y {
            continue;
        }
        let tol = 1e-12 * x.abs().max(y.abs()).max(1e-300);
        assert!((x - y).abs() <= tol, "{what}[{k}]: {x} vs {y}");
    }
}

/// A random state inside the coordinate ranges (pelvis height chosen so some spheres touch).
fn state(m: &Model, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q: Vec<f64> = m
        .skeleton
        .coordinates()
        .iter()
        .map(|c| {
            let (lo, hi) = (c.range.0.max(-1.0), c.range.1.min(1.0));
            if c.name == "pelvis_ty" {
                rng.next(0.85, 1.0)
            } else {
                rng.next(lo, hi)
            }
        })
        .collect();
    let v = (0..m.nv()).map(|_| rng.next(-2.0, 2.0)).collect();
    let a = (0..m.nv()).map(|_| rng.next(-5.0, 5.0)).collect();
    (q, v, a)
}

/// Every number the two models produce at `(q, v, a)`, concatenated by quantity.
fn outputs(
    m: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    act: &[f64],
) -> Vec<(&'static str, Vec<f64>)> {
    let (nq, nm) = (m.nq(), m.nm());
    let mut dd = m.create_data::<num_dual::Dual64>();
    let mut d = m.create_data::<f64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    m.moment_arms(&mut dd, q, &mut len, &mut r);
    m.muscle_lengths_and_speeds(&mut d, q, v);
    let mut md = m.muscles.create_data::<f64>();
    let fiber: Vec<f64> = act.iter().map(|x| 0.2 + x).collect();
    let mt = MtKinematics {
        length: &d.lengths,
        speed: &d.speeds,
    };
    m.muscles.calc_explicit(&mut md, act, &fiber, mt);
    let (lengths, speeds) = (d.lengths.clone(), d.speeds.clone());
    m.contact_forces(&mut d, q, v);
    let cf: Vec<f64> = d
        .contact_forces
        .iter()
        .flat_map(|c| c.force.iter().copied().chain(c.point.iter().copied()))
        .collect();
    m.inverse_dynamics_with_loads(&mut d, q, v, a);
    let mut tau = d.tau.clone();
    let controls = vec![0.3; m.actuators.len()];
    m.add_actuator_and_limit_forces(q, v, &controls, &mut tau);
    vec![
        ("moment arms", r),
        ("lengths (dual)", len),
        ("lengths", lengths),
        ("speeds", speeds),
        ("tendon forces", md.tendon_force.clone()),
        ("fiber state rates", md.fiber.clone()),
        ("contact forces", cf),
        ("inverse dynamics", tau),
    ]
}

fn roundtrip(rel: &str) {
    let Some(p) = shared::shared(rel) else { return };
    same_numbers_after_writing(&load_osim(&p).unwrap(), rel);
}

/// Write `osim` (any model), load the text back and compare everything.
fn same_numbers_after_writing(osim: &Model, rel: &str) {
    let osim = osim.clone();
    let text = file::to_toml(&osim, "test").unwrap();
    let toml = file::parse(&text, Path::new("converted.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(toml.warnings.is_empty(), "{:?}", toml.warnings);
    assert_eq!(
        file::to_toml(&toml, "test").unwrap(),
        text,
        "{rel}: writing is not idempotent"
    );
    assert_eq!(osim.motion_types, toml.motion_types);
    assert_eq!(
        (osim.nq(), osim.nv(), osim.nm()),
        (toml.nq(), toml.nv(), toml.nm())
    );
    assert_eq!(osim.skeleton.coordinates(), toml.skeleton.coordinates());
    assert_eq!(osim.actuators, toml.actuators);
    assert_eq!(osim.contacts, toml.contacts);
    assert_eq!(osim.limits, toml.limits);
    for (a, b) in osim.muscles.muscles.iter().zip(&toml.muscles.muscles) {
        assert_eq!(a.params, b.params);
    }
    assert_eq!(osim.paths, toml.paths);
    let mut rng = Lcg(7);
    for _ in 0..5 {
        let (q, v, a) = state(&osim, &mut rng);
        let act: Vec<f64> = (0..osim.nm()).map(|_| rng.next(0.05, 1.0)).collect();
        for ((what, x), (_, y)) in outputs(&osim, &q, &v, &a, &act)
            .iter()
            .zip(outputs(&toml, &q, &v, &a, &act))
        {
            close(&format!("{rel} {what}"), x, &y);
        }
    }
    // `sinew model eval` rows (lengths, moment arms, gravity-only inverse dynamics)
    let names: Vec<String> = osim
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let mut t = Trajectory {
        name: "s".into(),
        in_degrees: false,
        time: vec![],
        labels: names.clone(),
        values: vec![],
    };
    t.labels.extend(names.iter().map(|n| format!("{n}/speed")));
    for k in 0..4 {
        let (q, v, _) = state(&osim, &mut rng);
        t.time.push(k as f64);
        t.values.push(q.into_iter().chain(v).collect());
    }
    let (ea, eb) = (
        evaluate(&osim, &t, "s").unwrap(),
        evaluate(&toml, &t, "s").unwrap(),
    );
    for (x, y) in ea.iter().zip(&eb) {
        close(&format!("{rel} eval"), x, y);
    }
}

#[test]
fn native_gait2d_rewritten_gives_the_same_numbers() {
    // anthropometry/composite bodies and _deg keys are written back as explicit SI numbers
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    same_numbers_after_writing(&file::load(&p).unwrap(), "gait2d");
}

#[test]
fn converted_2d_gait_gives_the_same_numbers() {
    roundtrip(MODELS[0]);
}

#[test]
fn converted_gait10dof_gives_the_same_numbers() {
    roundtrip(MODELS[1]);
}

#[test]
fn cli_convert_then_inspect_and_eval() {
    let Some(p) = shared::shared(MODELS[0]) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("sinew-model-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("2d.toml");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_sinew"))
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&[
        "model",
        "convert",
        p.to_str().unwrap(),
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["model", "inspect", out.to_str().unwrap()]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success()
            && s.contains("muscles (18)")
            && s.contains("lumbarAct")
            && s.contains("warnings (0)"),
        "{s}"
    );
    let states = dir.join("s.sto");
    let m = load_osim(&p).unwrap();
    let names: Vec<&str> = m
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let row: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            if *n == "pelvis_ty" {
                "0.9".into()
            } else {
                format!("{}", 0.1 * k as f64 - 0.3)
            }
        })
        .collect();
    std::fs::write(
        &states,
        format!(
            "s\nversion=1\nnRows=1\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n0\t{}\n",
            names.len() + 1,
            names.join("\t"),
            row.join("\t")
        ),
    )
    .unwrap();
    let (ca, cb) = (dir.join("a.csv"), dir.join("b.csv"));
    for (model, csv) in [(p.as_path(), &ca), (out.as_path(), &cb)] {
        let o = run(&[
            "model",
            "eval",
            model.to_str().unwrap(),
            "--states",
            states.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(
        std::fs::read_to_string(&ca).unwrap(),
        std::fs::read_to_string(&cb).unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}
