//! Unit tests of model edits; the edits on the full gait models are in tests/model_edit.rs.

use super::*;
use crate::model::function::Function;
use crate::model::muscle::path::{CoordinateDriven, MusclePath, PathPoint, PointPath};
use crate::model::muscle::polynomial::{PolynomialPath, MAX_COORDS};
use nalgebra::Vector3;
use num_dual::Dual64;

#[test]
fn glob_matches_stars_and_question_marks() {
    for (p, n, want) in [
        ("*_l", "soleus_l", true),
        ("*_l", "soleus_r", false),
        ("tib_ant_?", "tib_ant_r", true),
        ("tib_ant_?", "tib_ant_rr", false),
        ("*", "", true),
        ("a*b*c", "axxbyyc", true),
        ("a*b*c", "axxbyy", false),
        ("soleus_r", "soleus_r", true),
        ("soleus", "soleus_r", false),
        ("**x", "abx", true),
    ] {
        assert_eq!(glob(p, n), want, "{p} ~ {n}");
    }
    let names = ["a_r", "a_l", "b_r"];
    assert_eq!(
        Selection::names(&["*_r", "a_r"]).resolve(&names, "muscle"),
        Ok(vec![0, 2])
    );
    assert_eq!(Selection::All.resolve(&names, "muscle"), Ok(vec![0, 1, 2]));
}

fn gait2d() -> Model {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/problems/gait2d/gait2d.model.toml"
    );
    crate::model::file::load(p).unwrap()
}

fn lengths_and_arms(m: &Model, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut d = m.create_data::<Dual64>();
    let (mut l, mut r) = (vec![0.0; m.nm()], vec![0.0; m.nm() * m.nq()]);
    m.moment_arms(&mut d, q, &mut l, &mut r);
    (l, r)
}

/// Weld `coord` at `value` in `m`; lengths and the remaining moment arms must equal the
/// original's at `q` with the coordinate at `value`.
fn same_after_weld(m: &Model, coord: &str, value: f64) -> Model {
    let mut w = m.clone();
    ModelEdit::WeldCoordinate {
        coordinate: coord.into(),
        value: Some(value),
    }
    .apply(&mut w)
    .unwrap();
    let iw = m.coordinate_index(coord).unwrap();
    let mut q: Vec<f64> = (0..m.nq()).map(|i| 0.2 - 0.05 * i as f64).collect();
    q[iw] = value;
    let qr: Vec<f64> = (0..m.nq()).filter(|&i| i != iw).map(|i| q[i]).collect();
    let (l, r) = lengths_and_arms(m, &q);
    let (lw, rw) = lengths_and_arms(&w, &qr);
    for k in 0..m.nm() {
        assert!(
            (l[k] - lw[k]).abs() < 1e-13,
            "length {k}: {} vs {}",
            l[k],
            lw[k]
        );
        let kept = (0..m.nq()).filter(|&i| i != iw);
        for (j, i) in kept.enumerate() {
            let (a, b) = (r[k * m.nq() + i], rw[k * w.nq() + j]);
            assert!((a - b).abs() < 1e-12, "arm {k},{i}: {a} vs {b}");
        }
    }
    w
}

#[test]
fn weld_substitutes_the_value_into_polynomial_paths() {
    let mut m = gait2d();
    let (hip, knee) = (
        m.coordinate_index("hip_flexion_r").unwrap(),
        m.coordinate_index("knee_angle_r").unwrap(),
    );
    // ℓ = 0.3 + 0.02 h − 0.03 k + 0.01 h k + 0.004 k² + 0.002 h² k (knee second in the list).
    let e = |h: u8, k: u8| {
        let mut x = [0u8; MAX_COORDS];
        (x[0], x[1]) = (h, k);
        x
    };
    m.paths[0] = MusclePath::Polynomial(PolynomialPath {
        coordinates: vec![hip, knee],
        exponents: vec![e(0, 0), e(1, 0), e(0, 1), e(1, 1), e(0, 2), e(2, 1)],
        coefficients: vec![0.3, 0.02, -0.03, 0.01, 0.004, 0.002],
    });
    let w = same_after_weld(&m, "knee_angle_r", -0.6);
    let MusclePath::Polynomial(p) = &w.paths[0] else {
        panic!("still polynomial");
    };
    // Only the hip is left; monomials in h merged: 1, h, h².
    assert_eq!(p.coordinates, vec![hip]);
    assert_eq!(p.exponents.len(), 3);
    let k = -0.6;
    let want = [0.3 - 0.03 * k + 0.004 * k * k, 0.02 + 0.01 * k, 0.002 * k];
    for (c, x) in p.coefficients.iter().zip(want) {
        assert!((c - x).abs() < 1e-15);
    }
    same_after_weld(&m, "hip_flexion_r", 0.4);
}

#[test]
fn weld_turns_moving_and_conditional_points_into_fixed_ones() {
    let mut m = gait2d();
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    let tibia = m.body_index("tibia_r").unwrap();
    let lin = |a: f64, b: f64| Function::polynomial(&[b, a]).unwrap();
    let MusclePath::Points(PointPath { points }) = &mut m.paths[4] else {
        panic!("point path");
    };
    let moving = |f: [Function; 3]| PathPoint::Moving {
        body: tibia,
        location: Box::new(f.map(|function| CoordinateDriven {
            coordinate: knee,
            function,
        })),
    };
    points.insert(
        1,
        moving([lin(0.01, 0.02), lin(-0.02, -0.1), Function::Constant(0.0)]),
    );
    points.insert(
        1,
        PathPoint::Conditional {
            body: tibia,
            location: Vector3::new(0.03, -0.05, 0.0),
            coordinate: knee,
            range: (-1.0, -0.2),
        },
    );
    for (value, conditional_kept) in [(-0.5, true), (0.0, false)] {
        let w = same_after_weld(&m, "knee_angle_r", value);
        let MusclePath::Points(p) = &w.paths[4] else {
            panic!("point path");
        };
        assert!(p
            .points
            .iter()
            .all(|x| matches!(x, PathPoint::Fixed { .. })));
        let n = if conditional_kept { 2 } else { 1 };
        assert_eq!(p.points.len(), points_len(&m, 4) - 2 + n, "value {value}");
    }
}

fn points_len(m: &Model, i: usize) -> usize {
    match &m.paths[i] {
        MusclePath::Points(p) => p.points.len(),
        MusclePath::Polynomial(_) => 0,
    }
}
