//! OpenSim import against OpenSim 4.6 (fixtures in tests/data/osim from tests/oracle/osim_oracle.py).
#![cfg(feature = "osim")]

#[path = "common/shared.rs"]
mod shared;

use sinew::model::import::osim::load_osim;

#[test]
fn both_models_import() {
    for rel in [
        "opensim/example2DWalking/2D_gait.osim",
        "opensim/Gait10dof18musc/subject01.osim",
    ] {
        let Some(p) = shared::shared(rel) else { return };
        let m = load_osim(&p).unwrap_or_else(|e| panic!("{e}"));
        println!(
            "{}: nq {} nm {} contacts {} act {} warnings {}",
            m.name,
            m.nq(),
            m.nm(),
            m.contacts.len(),
            m.actuators.len(),
            m.warnings.len()
        );
        for w in m.warnings.iter().take(8) {
            println!("  {w}");
        }
    }
}

/// Exact (dual) moment arms against central differences of the lengths, on the hand-written
/// 3D model with coupled custom-joint rotations and moving/conditional points.
#[test]
fn moment_arms_match_numdiff_of_lengths() {
    let p = format!(
        "{}/tests/data/osim/joint_zoo.osim.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let m = load_osim(p).unwrap();
    let (nq, nm) = (m.nq(), m.nm());
    let mut dd = m.create_data::<num_dual::Dual64>();
    let mut d = m.create_data::<f64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    for k in 0..5 {
        let q: Vec<f64> = (0..nq)
            .map(|j| ((j * 7 + k * 3) as f64 * 0.37).sin() * 0.9)
            .collect();
        m.moment_arms(&mut dd, &q, &mut len, &mut r);
        let jac = sinew::numdiff::jacobian(
            |x, y| {
                m.muscle_lengths(&mut d, x);
                y.copy_from_slice(&d.lengths);
            },
            &q,
            nm,
        );
        let neg: Vec<f64> = jac.iter().map(|x| -x).collect();
        let (e, at) = sinew::numdiff::worst_mismatch(&r, &neg);
        assert!(
            e < 1e-8,
            "state {k}: moment arm {at} differs from numdiff by {e:.3e}"
        );
    }
}

/// Lengthening speeds from point velocities equal `−rᵀ v` with the exact moment arms.
#[test]
fn lengthening_speeds_match_moment_arms() {
    let p = format!(
        "{}/tests/data/osim/joint_zoo.osim.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let m = load_osim(p).unwrap();
    let (nq, nm) = (m.nq(), m.nm());
    let mut dd = m.create_data::<num_dual::Dual64>();
    let mut d = m.create_data::<f64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    for k in 0..5 {
        let q: Vec<f64> = (0..nq)
            .map(|j| ((j * 5 + k * 11) as f64 * 0.31).cos() * 0.8)
            .collect();
        let v: Vec<f64> = (0..nq).map(|j| ((j * 3 + k) as f64 * 0.7).sin()).collect();
        m.moment_arms(&mut dd, &q, &mut len, &mut r);
        m.muscle_lengths_and_speeds(&mut d, &q, &v);
        for i in 0..nm {
            let expect: f64 = -(0..nq).map(|j| r[i * nq + j] * v[j]).sum::<f64>();
            assert!(
                (d.speeds[i] - expect).abs() < 1e-12,
                "{} vs {expect}",
                d.speeds[i]
            );
            assert!((d.lengths[i] - len[i]).abs() < 1e-14);
        }
    }
}

fn osim_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            osim_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "osim") {
            out.push(p);
        }
    }
}

/// Every shared .osim imports; unmodelled forces and probes are named in warnings.
#[test]
fn every_shared_model_imports_and_names_what_it_ignores() {
    let Some(dir) = shared::shared("opensim") else {
        return;
    };
    let mut files = Vec::new();
    osim_files(&dir, &mut files);
    assert!(files.len() >= 2);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let m = load_osim(f).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.nm(), 18, "{}", f.display());
        for ignored in [
            "<PathSpring ",
            "<PathActuator ",
            "<Umberger2010MuscleMetabolicsProbe ",
        ] {
            if let Some(i) = text.find(ignored) {
                let name = text[i..].split('"').nth(1).unwrap();
                assert!(
                    m.warnings.iter().any(|w| w.contains(&format!("'{name}'"))),
                    "{}: {ignored} '{name}' not warned",
                    f.display()
                );
            }
        }
    }
}

/// Moment arms by virtual work (unit path tension → generalised force, no dual pass) equal the
/// dual-number moment arms, on the joint zoo (coupled custom joints, moving and conditional
/// points) and the two shared OpenSim models.
#[test]
fn moment_arms_by_virtual_work_equal_dual_moment_arms() {
    let zoo = format!(
        "{}/tests/data/osim/joint_zoo.osim.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut files = vec![std::path::PathBuf::from(zoo)];
    for rel in [
        "opensim/example2DWalking/2D_gait.osim",
        "opensim/Gait10dof18musc/subject01.osim",
    ] {
        files.extend(shared::shared(rel));
    }
    for f in files {
        let m = load_osim(&f).unwrap();
        let (nq, nm) = (m.nq(), m.nm());
        let mut dd = m.create_data::<num_dual::Dual64>();
        let mut d = m.create_data::<f64>();
        let (mut len, mut r, mut rv) = (vec![0.0; nm], vec![0.0; nm * nq], vec![0.0; nm * nq]);
        for k in 0..5 {
            let q: Vec<f64> = (0..nq)
                .map(|j| ((j * 5 + k * 11) as f64 * 0.29).sin() * 0.8)
                .collect();
            m.moment_arms(&mut dd, &q, &mut len, &mut r);
            m.muscle_lengths(&mut d, &q);
            m.moment_arms_by_virtual_work(&mut d, &q, &mut rv)
                .expect("point paths, nq = nv");
            let (e, at) = sinew::numdiff::worst_mismatch(&rv, &r);
            assert!(
                e < 1e-12,
                "{}: q #{k}, entry {at}: {} vs {}",
                f.display(),
                rv[at],
                r[at]
            );
            assert!(d.f_ext.iter().all(|w| w.norm() == 0.0));
        }
    }
}
