//! Error quality and the format's own features (anthropometry, degrees, custom joints).

use super::parse;
use crate::model::skeleton::anthropometry::{segment_properties, Segment, Sex};
use std::path::Path;

const GOOD: &str = r#"[model]
name = "leg"
subject = { body_mass = 80.0, height = 1.75, sex = "male" }

[[body]]
name = "thigh"
anthropometry = { segment = "thigh" }

[[body]]
name = "shank"
mass = 3.5
com = [0.0, -0.2, 0.0]
inertia = [0.05, 0.005, 0.05, 0.0, 0.0, 0.0]

[[joint]]
name = "hip"
type = "pin"
parent = "ground"
child = "thigh"
coordinates = [{ name = "hip_flexion", range_deg = [-30.0, 120.0], default_deg = 10.0 }]

[[joint]]
name = "knee"
type = "custom"
parent = "thigh"
child = "shank"
parent_frame = { translation = [0.0, -0.4, 0.0], orientation_deg = [0.0, 0.0, 0.0] }
coordinates = [{ name = "knee_angle" }]
rotations = [{ axis = [0.0, 0.0, 1.0], coordinate = "knee_angle" }]
translations = [{ axis = [1.0, 0.0, 0.0], coordinate = "knee_angle", function = { type = "polynomial", coefficients = [0.001, 0.0] } }]

[[muscle]]
name = "vasti"
model = "degroote-fregly"
max_isometric_force = 4530.0
optimal_fiber_length = 0.086
tendon_slack_length = 0.2
pennation_angle_deg = 3.0
curves = { tendon_strain_at_one_norm_force = 0.049 }
path = [
  { body = "thigh", location = [0.03, -0.2, 0.0] },
  { body = "thigh", location = [0.05, -0.38, 0.0], coordinate = "knee_angle", range_deg = [-120.0, -10.0] },
  { body = "shank", location = [0.04, -0.07, 0.0] },
]
"#;

fn err(text: &str) -> String {
    parse(text, Path::new("m.toml")).unwrap_err().to_string()
}

#[test]
fn good_file_builds_with_de_leva_degrees_and_custom_axes() {
    let m = parse(GOOD, Path::new("m.toml")).unwrap();
    assert!(m.warnings.is_empty());
    let thigh = segment_properties(Sex::Male, Segment::Thigh, 80.0, 1.75);
    let b = m.skeleton.body(1);
    assert_eq!(b.mass, thigh.mass);
    assert!((b.com[1] + thigh.com_from_proximal).abs() < 1e-15);
    assert_eq!(b.inertia[(2, 2)], thigh.inertia[(2, 2)]);
    let c = &m.skeleton.coordinates()[0];
    assert!(
        (c.range.1 - 120f64.to_radians()).abs() < 1e-15
            && (c.default_value - 0.1745329).abs() < 1e-6
    );
    let p = &m.muscles.muscles[0].params;
    assert!((p.pennation_angle_at_optimal - 3f64.to_radians()).abs() < 1e-15);
    // kT from the strain, as OpenSim's tendon_strain_at_one_norm_force
    assert!(
        (m.muscles.muscles[0]
            .curves()
            .tendon_strain_at_one_norm_force()
            - 0.049)
            .abs()
            < 1e-12
    );
    assert_eq!(m.motion_types.len(), 2);
}

#[test]
fn unknown_keys_have_line_column_table_and_suggestion() {
    let e = err(&GOOD.replace("optimal_fiber_length", "optimal_fibre_length"));
    assert!(e.starts_with("m.toml:36:1:"), "{e}");
    assert!(e.contains("unknown key 'optimal_fibre_length' in [[muscle]] 'vasti' (did you mean 'optimal_fiber_length'?)"), "{e}");
    let e = err(&GOOD.replace("segment = \"thigh\"", "segment = \"thigh\", colour = 1"));
    assert!(
        e.contains("unknown key 'colour'") && e.contains("[[body]] 'thigh'"),
        "{e}"
    );
}

#[test]
fn unknown_names_point_at_the_reference() {
    let e = err(&GOOD.replace("parent = \"thigh\"", "parent = \"thihg\""));
    assert!(
        e.starts_with("m.toml:25:") && e.contains("joint 'knee': unknown parent body 'thihg'"),
        "{e}"
    );
    let e = err(&GOOD.replace(
        "coordinate = \"knee_angle\", range_deg",
        "coordinate = \"knee\", range_deg",
    ));
    assert!(
        e.starts_with("m.toml:42:")
            && e.contains("muscle 'vasti' path point 1: unknown coordinate 'knee'"),
        "{e}"
    );
    let e = err(&GOOD.replace(
        "{ body = \"shank\", location",
        "{ body = \"foot\", location",
    ));
    assert!(
        e.contains("muscle 'vasti' path point 2: unknown body 'foot'"),
        "{e}"
    );
}

#[test]
fn bad_values_name_the_item() {
    let e = err(&GOOD.replace("mass = 3.5", "mass = -3.5"));
    assert!(
        e.starts_with("m.toml:10:") && e.contains("body 'shank': mass must be finite and >= 0"),
        "{e}"
    );
    let e = err(&GOOD.replace("optimal_fiber_length = 0.086", "optimal_fiber_length = 0.0"));
    assert!(
        e.contains("muscle 'vasti': optimal_fiber_length must be > 0"),
        "{e}"
    );
    let e = err(&GOOD.replace(
        "range_deg = [-30.0, 120.0]",
        "range_deg = [-30.0, 120.0], range = [0.0, 1.0]",
    ));
    assert!(e.contains("coordinate 'hip_flexion': give either"), "{e}");
    let e = err(&GOOD.replace("child = \"thigh\"", "child = \"shank\""));
    assert!(e.contains("already the child of another joint"), "{e}");
}

#[test]
fn every_joint_kind_builds_and_round_trips() {
    let kinds = [
        ("weld", 0, ""),
        ("pin", 1, ", axis = [1.0, 0.0, 0.0]"),
        ("slider", 1, ""),
        ("planar", 3, ""),
        ("universal", 2, ""),
        ("ball", 3, ""),
        ("free", 6, ""),
    ];
    let mut text = String::from("[model]\nname = \"kinds\"\n");
    let mut parent = "ground".to_string();
    for (k, (kind, n, extra)) in kinds.iter().enumerate() {
        let coords: Vec<String> = (0..*n)
            .map(|i| format!("{{ name = \"{kind}{i}\" }}"))
            .collect();
        text += &format!(
            "[[body]]\nname = \"b{k}\"\nmass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n\
             [[joint]]\nname = \"j{k}\"\ntype = \"{kind}\"{}\nparent = \"{parent}\"\nchild = \"b{k}\"\n\
             child_frame = {{ translation = [0.0, 0.1, 0.0], orientation = [0.1, 0.2, 0.3] }}\n\
             coordinates = [{}]\n",
            extra.replacen(", ", "\n", 1),
            coords.join(", ")
        );
        parent = format!("b{k}");
    }
    let m = parse(&text, Path::new("k.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"));
    // ball: nq 4 nv 3, free: nq 7 nv 6
    assert_eq!((m.nv(), m.nq()), (16, 18));
    use crate::model::MotionType::{Rotational as R, Translational as T};
    let want = [R, T, R, T, T, R, R, R, R, R, R, R, R, T, T, T];
    assert_eq!(m.motion_types, want);
    let back = parse(&super::to_toml(&m, "").unwrap(), Path::new("k2.toml")).unwrap();
    assert_eq!(back.motion_types, want);
    let q: Vec<f64> = m.skeleton.default_q();
    let (mut a, mut b) = (
        m.skeleton.create_data::<f64>(),
        back.skeleton.create_data::<f64>(),
    );
    m.skeleton.forward_kinematics(&mut a, &q);
    back.skeleton.forward_kinematics(&mut b, &q);
    for i in 1..m.skeleton.n_bodies() {
        assert_eq!(a.body_pose(i).r, b.body_pose(i).r);
        assert_eq!(a.body_pose(i).p, b.body_pose(i).p);
    }
    let e = parse(
        &text.replace(
            "type = \"slider\"",
            "type = \"slider\"\naxes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]",
        ),
        Path::new("k.toml"),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("joint 'j2': axis/axes/rotations/translations do not apply"),
        "{e}"
    );
}
