//! Model edits (`sinew::model::edit`) on the two 2D gait models: sinew's own
//! problems/gait2d/gait2d.model.toml and OpenSim's 2D_gait.osim (../shared, skipped when
//! absent). Each edit is checked against what the original model says with the edit done by
//! hand: a welded coordinate is the original with that coordinate held at its value (zero speed
//! and acceleration); a removed muscle takes exactly its moment-arm contribution away; a
//! reserve adds `u·F_opt` to its coordinate only; replaced muscles keep the published key
//! points of both curve families.

mod common;

use num_dual::Dual64;
use sinew::model::edit::{
    EditError, ModelEdit, MuscleModelKind, MuscleReplacement, ReserveNaming, Reserves, Selection,
};
use sinew::model::muscle::set::generalized_forces;
use sinew::model::muscle::CurveModel;
use sinew::model::muscle::TendonModel;
use sinew::model::Model;
use std::path::PathBuf;

fn native() -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    sinew::model::file::load(p).unwrap()
}

fn osim() -> Option<Model> {
    let p = common::shared::shared("opensim/example2DWalking/2D_gait.osim")?;
    Some(sinew::model::import::osim::load_osim(p).unwrap())
}

fn models() -> Vec<(&'static str, Model)> {
    let mut v = vec![("gait2d.model.toml", native())];
    if let Some(m) = osim() {
        v.push(("2D_gait.osim", m));
    }
    v
}

fn edited(m: &Model, e: ModelEdit) -> Model {
    let mut m = m.clone();
    e.apply(&mut m).unwrap();
    m
}

/// A configuration away from zero: defaults plus a different offset per coordinate.
fn state(m: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = m.skeleton.default_q();
    for (i, x) in q.iter_mut().enumerate() {
        *x += 0.15 * ((i + 1) as f64).sin();
    }
    let v = (0..m.nv()).map(|i| 0.4 * ((i + 2) as f64).cos()).collect();
    let a = (0..m.nv()).map(|i| 0.9 * ((i + 3) as f64).sin()).collect();
    (q, v, a)
}

fn moment_arms(m: &Model, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut d = m.create_data::<Dual64>();
    let (mut l, mut r) = (vec![0.0; m.nm()], vec![0.0; m.nm() * m.nq()]);
    m.moment_arms(&mut d, q, &mut l, &mut r);
    (l, r)
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol * (1.0 + a.abs()), "{what}: {a} vs {b}");
}

/// Weld `coord` at `value`; compare everything with the original at the same state plus the
/// welded coordinate at `value`, speed and acceleration 0.
fn check_weld(label: &str, m: &Model, coord: &str, value: f64) {
    let w = edited(
        m,
        ModelEdit::WeldCoordinate {
            coordinate: coord.into(),
            value: Some(value),
        },
    );
    let what = format!("{label}: weld {coord} = {value}");
    assert_eq!((w.nq(), w.nv()), (m.nq() - 1, m.nv() - 1), "{what}");
    assert!(w.coordinate_index(coord).is_none(), "{what}");
    let iw = m.coordinate_index(coord).unwrap();
    let keep: Vec<usize> = (0..m.nv()).filter(|&i| i != iw).collect();
    let (mut q, mut v, mut a) = state(m);
    (q[iw], v[iw], a[iw]) = (value, 0.0, 0.0);
    let red = |x: &[f64]| keep.iter().map(|&i| x[i]).collect::<Vec<_>>();
    let (qr, vr, ar) = (red(&q), red(&v), red(&a));
    // Inverse dynamics (gravity, inertia) and contact forces.
    let (mut d, mut dw) = (m.create_data::<f64>(), w.create_data::<f64>());
    m.contact_forces(&mut d, &q, &v);
    w.contact_forces(&mut dw, &qr, &vr);
    for (f, g) in d.contact_forces.iter().zip(&dw.contact_forces) {
        assert!((f.force - g.force).norm() < 1e-9, "{what}: contact force");
    }
    m.inverse_dynamics_with_loads(&mut d, &q, &v, &a);
    w.inverse_dynamics_with_loads(&mut dw, &qr, &vr, &ar);
    for (j, &i) in keep.iter().enumerate() {
        close(d.tau[i], dw.tau[j], 1e-10, &format!("{what}: tau[{i}]"));
    }
    // Muscle lengths, speeds and moment arms (moving and conditional points included).
    m.muscle_lengths_and_speeds(&mut d, &q, &v);
    w.muscle_lengths_and_speeds(&mut dw, &qr, &vr);
    let (_, r) = moment_arms(m, &q);
    let (_, rw) = moment_arms(&w, &qr);
    for k in 0..m.nm() {
        close(
            d.lengths[k],
            dw.lengths[k],
            1e-12,
            &format!("{what}: length {k}"),
        );
        close(
            d.speeds[k],
            dw.speeds[k],
            1e-10,
            &format!("{what}: speed {k}"),
        );
        for (j, &i) in keep.iter().enumerate() {
            let (x, y) = (r[k * m.nq() + i], rw[k * w.nq() + j]);
            close(x, y, 1e-10, &format!("{what}: moment arm {k},{i}"));
        }
    }
    // Actuators (those on the welded coordinate are gone) and soft limits.
    let u: Vec<f64> = m
        .actuators
        .iter()
        .map(|x| 0.3 + x.coordinate as f64)
        .collect();
    let uw: Vec<f64> = w
        .actuators
        .iter()
        .map(|x| 0.3 + keep[x.coordinate] as f64)
        .collect();
    let (mut t, mut tw) = (vec![0.0; m.nv()], vec![0.0; w.nv()]);
    m.add_actuator_and_limit_forces(&q, &v, &u, &mut t);
    w.add_actuator_and_limit_forces(&qr, &vr, &uw, &mut tw);
    for (j, &i) in keep.iter().enumerate() {
        close(
            t[i],
            tw[j],
            1e-12,
            &format!("{what}: actuator+limit tau[{i}]"),
        );
    }
    // The edited model survives the model-file writer.
    let text = sinew::model::file::to_toml(&w, "welded").unwrap();
    let back = sinew::model::file::parse(&text, std::path::Path::new("w.toml")).unwrap();
    let mut db = back.create_data::<f64>();
    back.muscle_lengths(&mut db, &qr);
    for k in 0..m.nm() {
        close(
            db.lengths[k],
            dw.lengths[k],
            1e-12,
            &format!("{what}: reloaded length {k}"),
        );
    }
}

#[test]
fn weld_equals_original_with_the_coordinate_held() {
    for (label, m) in models() {
        check_weld(label, &m, "knee_angle_r", 0.0);
        check_weld(label, &m, "knee_angle_r", -2.0); // inside the conditional points' range
        check_weld(label, &m, "lumbar", 0.1); // drops lumbarAct
        check_weld(label, &m, "pelvis_tilt", -0.2); // coordinate of a 3-dof joint
        check_weld(label, &m, "ankle_angle_l", 0.2);
    }
}

#[test]
fn weld_notes_and_errors_name_the_item() {
    let m = native();
    let mut w = m.clone();
    let notes = ModelEdit::WeldCoordinate {
        coordinate: "lumbar".into(),
        value: None,
    }
    .apply(&mut w)
    .unwrap();
    assert!(notes.iter().any(|n| n.contains("'lumbarAct'")), "{notes:?}");
    let e = ModelEdit::WeldCoordinate {
        coordinate: "kne_angle_r".into(),
        value: None,
    }
    .apply(&mut w.clone())
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("'kne_angle_r'") && e.contains("did you mean 'knee_angle_r'"),
        "{e}"
    );
    let e = ModelEdit::WeldCoordinate {
        coordinate: "knee_angle_r".into(),
        value: Some(30.0),
    }
    .apply(&mut w.clone())
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("knee_r") && e.contains("outside its range"),
        "{e}"
    );
}

/// Σ_j r_ij F_i over the muscles: the generalised muscle forces.
fn muscle_tau(m: &Model, q: &[f64], f: &[f64]) -> Vec<f64> {
    let (_, r) = moment_arms(m, q);
    let mut tau = vec![0.0; m.nq()];
    generalized_forces(&r, f, &mut tau);
    tau
}

#[test]
fn removing_a_muscle_removes_exactly_its_moment_arm_contribution() {
    for (label, m) in models() {
        let i = m.muscle_index("tib_ant_r").unwrap();
        let w = edited(
            &m,
            ModelEdit::RemoveMuscles {
                muscles: Selection::names(&["tib_ant_r"]),
            },
        );
        assert_eq!(w.nm(), m.nm() - 1);
        assert!(w.muscle_index("tib_ant_r").is_none());
        let (q, _, _) = state(&m);
        let f: Vec<f64> = (0..m.nm()).map(|k| 100.0 + 37.0 * k as f64).collect();
        let fw: Vec<f64> = (0..m.nm()).filter(|&k| k != i).map(|k| f[k]).collect();
        let (t, tw) = (muscle_tau(&m, &q, &f), muscle_tau(&w, &q, &fw));
        let (_, r) = moment_arms(&m, &q);
        for j in 0..m.nq() {
            let own = r[i * m.nq() + j] * f[i];
            close(t[j] - tw[j], own, 1e-9, &format!("{label}: tau[{j}]"));
        }
        let left = edited(
            &m,
            ModelEdit::RemoveMuscles {
                muscles: Selection::names(&["*_l"]),
            },
        );
        assert_eq!(left.nm(), m.nm() - 9, "{label}");
        assert!(left
            .muscles
            .muscles
            .iter()
            .all(|x| x.name().ends_with("_r")));
    }
}

#[test]
fn muscle_selection_errors() {
    let m = native();
    let remove = |names: &[&str]| {
        ModelEdit::RemoveMuscles {
            muscles: Selection::names(names),
        }
        .apply(&mut m.clone())
        .unwrap_err()
    };
    let e = remove(&["tib_ant"]).to_string();
    assert_eq!(
        e,
        "the model has no muscle named 'tib_ant' (did you mean 'tib_ant_r'?)"
    );
    assert!(matches!(
        remove(&["soleus_r", "quad*"]),
        EditError::NoMatch { .. }
    ));
}

#[test]
fn a_reserve_adds_u_times_optimal_force_to_its_coordinate() {
    for (label, m) in models() {
        let w = edited(
            &m,
            ModelEdit::AddReserves(Reserves {
                control_bounds: (-1.0, 1.0),
                ..Reserves::new(Selection::All, 250.0)
            }),
        );
        assert_eq!(w.actuators.len(), m.actuators.len() + m.nv(), "{label}");
        let (q, v, _) = state(&m);
        for c in ["knee_angle_r", "pelvis_tx", "lumbar"] {
            let name = format!("reserve_{c}");
            let k = w.actuators.iter().position(|a| a.name == name).unwrap();
            assert_eq!(w.actuators[k].control_bounds, (-1.0, 1.0));
            let mut u = vec![0.0; w.actuators.len()];
            let (mut t0, mut t1) = (vec![0.0; w.nv()], vec![0.0; w.nv()]);
            w.add_actuator_and_limit_forces(&q, &v, &u, &mut t0);
            u[k] = 0.6;
            w.add_actuator_and_limit_forces(&q, &v, &u, &mut t1);
            let ic = w.coordinate_index(c).unwrap();
            for j in 0..w.nv() {
                let want = if j == ic { 0.6 * 250.0 } else { 0.0 };
                close(
                    t1[j] - t0[j],
                    want,
                    1e-12,
                    &format!("{label}: {name} tau[{j}]"),
                );
            }
        }
        let skip = edited(
            &m,
            ModelEdit::AddReserves(Reserves {
                skip_existing: true,
                naming: ReserveNaming::Moco,
                ..Reserves::new(Selection::names(&["lumbar", "knee_*"]), 1.0)
            }),
        );
        let names: Vec<&str> = skip.actuators.iter().map(|a| a.name.as_str()).collect();
        assert!(
            names.contains(&"reserve_jointset_knee_r_knee_angle_r"),
            "{names:?}"
        );
        assert!(!names
            .iter()
            .any(|n| n.contains("lumbar") && n.starts_with("reserve")));
        let again = ModelEdit::AddReserves(Reserves::new(Selection::names(&["knee_angle_r"]), 1.0));
        let mut twice = edited(&m, again.clone());
        let e = again.apply(&mut twice).unwrap_err();
        assert!(
            e.to_string()
                .contains("'reserve_knee_angle_r' already exists"),
            "{e}"
        );
    }
}

#[test]
fn replaced_muscles_keep_the_key_points_of_both_curve_families() {
    for (label, m) in models() {
        let th = edited(
            &m,
            ModelEdit::ReplaceMuscles(MuscleReplacement::to(MuscleModelKind::Thelen)),
        );
        for (a, b) in m.muscles.muscles.iter().zip(&th.muscles.muscles) {
            let (CurveModel::DeGrooteFregly2016(dgf), CurveModel::Thelen2003(t)) =
                (&a.params.curves, &b.params.curves)
            else {
                panic!("{label}: {} not converted", a.name());
            };
            // Shared parameters unchanged.
            let (pa, pb) = (&a.params, &b.params);
            assert_eq!(pa.max_isometric_force, pb.max_isometric_force);
            assert_eq!(pa.optimal_fiber_length, pb.optimal_fiber_length);
            assert_eq!(pa.tendon_slack_length, pb.tendon_slack_length);
            assert_eq!(pa.pennation_angle_at_optimal, pb.pennation_angle_at_optimal);
            assert_eq!(pa.max_contraction_velocity, pb.max_contraction_velocity);
            // f_T = 1 at the same tendon strain, f_PE = 1 at the same fiber strain.
            let eps = dgf.tendon_strain_at_one_norm_force();
            let e0 = dgf.passive_fiber_strain_at_one_norm_force;
            for c in [&pa.curves, &pb.curves] {
                close(c.tendon_force_length(1.0 + eps), 1.0, 1e-12, "tendon");
                close(c.passive_force_length(1.0 + e0), 1.0, 1e-12, "passive");
            }
            assert!((t.tendon_strain_at_one_norm_force - eps).abs() < 1e-15);
        }
        let back = edited(
            &th,
            ModelEdit::ReplaceMuscles(MuscleReplacement::to(MuscleModelKind::DeGrooteFregly)),
        );
        for (a, b) in m.muscles.muscles.iter().zip(&back.muscles.muscles) {
            let (CurveModel::DeGrooteFregly2016(x), CurveModel::DeGrooteFregly2016(y)) =
                (&a.params.curves, &b.params.curves)
            else {
                panic!("{label}: not DGF again");
            };
            close(x.kt, y.kt, 1e-12, "kT round trip");
        }
    }
}

#[test]
fn rigid_tendon_and_ignored_passive_force_give_the_closed_form_isometric_force() {
    let m = native();
    let rigid = MuscleReplacement {
        tendon: Some(TendonModel::Rigid),
        ignore_passive_fiber_force: Some(true),
        muscles: Selection::names(&["soleus_r"]),
        ..MuscleReplacement::to(MuscleModelKind::DeGrooteFregly)
    };
    let w = edited(&m, ModelEdit::ReplaceMuscles(rigid));
    let s = &w.muscles.muscles[w.muscle_index("soleus_r").unwrap()];
    let p = &s.params;
    assert_eq!(p.tendon, TendonModel::Rigid);
    // Fiber at optimal length, isometric, full activation: F_T = F0 cos α0 exactly
    // (f_L(1) = f_V(0) = 1, no passive force).
    let a0 = p.pennation_angle_at_optimal;
    let lmt = p.tendon_slack_length + p.optimal_fiber_length * a0.cos();
    let o = s.rigid(1.0, lmt, 0.0);
    close(
        o.tendon_force,
        p.max_isometric_force * a0.cos(),
        1e-9,
        "rigid F_T",
    );
    for (a, b) in m.muscles.muscles.iter().zip(&w.muscles.muscles) {
        assert!(a.name() == "soleus_r" || a == b, "{} changed", a.name());
    }
    // F0 scaling doubles that force.
    let twice = edited(
        &w,
        ModelEdit::ScaleMaxIsometricForce {
            muscles: Selection::names(&["soleus_*"]),
            factor: 2.0,
        },
    );
    let s2 = &twice.muscles.muscles[twice.muscle_index("soleus_r").unwrap()];
    close(
        s2.rigid(1.0, lmt, 0.0).tendon_force,
        2.0 * o.tendon_force,
        1e-12,
        "scaled",
    );
    // DGF-only options on Thelen curves are refused, naming the muscle.
    let th = MuscleReplacement {
        ignore_passive_fiber_force: Some(true),
        ..MuscleReplacement::to(MuscleModelKind::Thelen)
    };
    let e = ModelEdit::ReplaceMuscles(th)
        .apply(&mut m.clone())
        .unwrap_err();
    assert!(e.to_string().starts_with("muscle 'glut_max_r'"), "{e}");
}

#[test]
fn model_inspect_applies_the_edits_of_a_problem_file() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let run = |edit: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_sinew"))
            .args(["model", "inspect", "--json", "--edit"])
            .arg(edit)
            .arg(root.join("problems/gait2d/gait2d.model.toml"))
            .output()
            .unwrap()
    };
    let o = run(&root.join("problems/gait2d/predict_edited.toml"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("actuator 'lumbarAct' removed"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["coordinates"].as_array().unwrap().len(), 9);
    let text = v["actuators"].to_string();
    assert!(
        text.contains("reserve_ankle_angle_l") && !text.contains("lumbarAct"),
        "{text}"
    );
    let bad = std::env::temp_dir().join(format!("sinew-bad-edit-{}.toml", std::process::id()));
    std::fs::write(
        &bad,
        "[model]\n[[model.edit]]\nkind = \"weld\"\ncoordinate = \"lumbr\"\n",
    )
    .unwrap();
    let o = run(&bad);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("model.edit #1 (weld): the model has no coordinate named 'lumbr' (did you mean 'lumbar'?)"), "{err}");
    std::fs::remove_file(bad).ok();
}
