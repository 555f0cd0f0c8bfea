use super::*;
use crate::spec::{parse_walking, SpecError};
use std::path::{Path, PathBuf};

fn predict_with(edits: &str) -> String {
    let src = include_str!("../../../problems/gait2d/predict.toml");
    let anchor = "file = \"gait2d.model.toml\"\n";
    assert!(src.contains(anchor));
    src.replace(anchor, &format!("{anchor}{edits}"))
}

/// Line of the first line of `text` that equals `l`.
fn line_of(text: &str, l: &str) -> usize {
    text.lines().position(|x| x == l).unwrap() + 1
}

fn parse_error(edits: &str) -> (String, usize, usize, String) {
    let t = predict_with(edits);
    match parse_walking(&t, Path::new("p.toml")).unwrap_err() {
        SpecError::Parse {
            line, col, message, ..
        } => (t, line, col, message),
        e => panic!("not a parse error: {e}"),
    }
}

const WELD: &str = "[[model.edit]]\nkind = \"weld\"\ncoordinate = \"lumbar\"\n";

#[test]
fn parse_errors_point_at_the_edit_and_key() {
    let (t, line, col, m) = parse_error(&format!("{WELD}[[model.edit]]\nkind = \"wled\"\n"));
    assert_eq!(
        m,
        "unknown kind 'wled' in [[model.edit]] #2 (did you mean 'weld'?)"
    );
    assert_eq!((line, col), (line_of(&t, "kind = \"wled\""), 1));
    let (t, line, _, m) = parse_error(&format!(
        "{WELD}[[model.edit]]\nkind = \"weld\"\n  coordinat = \"x\"\n"
    ));
    assert_eq!(
        m,
        "unknown key 'coordinat' in [[model.edit]] #2 (did you mean 'coordinate'?)"
    );
    assert_eq!(line, line_of(&t, "  coordinat = \"x\""));
    let (t, line, _, m) = parse_error(&format!("{WELD}unit = \"degree\"\n"));
    assert!(
        m.starts_with("[[model.edit]] #1 unit: unknown variant `degree`"),
        "{m}"
    );
    assert_eq!(line, line_of(&t, "unit = \"degree\""));
    let (t, line, _, m) = parse_error("[[model.edit]]\nkind = \"remove-muscles\"\nmuscles = 3\n");
    assert!(
        m.starts_with("[[model.edit]] #1 muscles: a name, a pattern"),
        "{m}"
    );
    assert_eq!(line, line_of(&t, "muscles = 3"));
    let (_, _, _, m) = parse_error("[[model.edit]]\ncoordinate = \"lumbar\"\n");
    assert!(
        m.starts_with("[[model.edit]] #1: missing key 'kind'"),
        "{m}"
    );
    let (_, _, _, m) = parse_error("[[model.edit]]\nkind = \"scale-max-isometric-force\"\n");
    assert!(m.contains("missing field `factor`"), "{m}");
}

#[test]
fn every_kind_parses_with_its_defaults() {
    let t = predict_with(
        "[[model.edit]]\nkind = \"remove-muscles\"\nmuscles = \"tib_ant_*\"\n\
         [[model.edit]]\nkind = \"add-reserves\"\n\
         [[model.edit]]\nkind = \"weld\"\ncoordinate = \"lumbar\"\nvalue = 5\nunit = \"deg\"\n\
         [[model.edit]]\nkind = \"replace-muscles\"\ntendon = \"rigid\"\n\
         [[model.edit]]\nkind = \"scale-max-isometric-force\"\nmuscles = [\"soleus_r\", \"soleus_l\"]\nfactor = 1.5\n",
    );
    let w = parse_walking(&t, Path::new("p.toml")).unwrap();
    let e = &w.model.edits;
    assert_eq!(e.len(), 5);
    assert_eq!(
        e[1],
        ModelEditSpec::AddReserves {
            coordinates: Names::One("all".into()),
            optimal_force: 1.0,
            control_bounds: None,
            skip_existing: false,
            naming: NamingSpec::Short,
        }
    );
    let kinds: Vec<&str> = e.iter().map(|x| x.kind()).collect();
    assert_eq!(kinds, KINDS);
    // Serialising and parsing again gives the same edits (run directories' problem.toml).
    let again: Vec<ModelEditSpec> = e
        .iter()
        .map(|x| toml::from_str(&toml::to_string(x).unwrap()).unwrap())
        .collect();
    assert_eq!(&again, e);
}

#[test]
fn validation_names_the_edit_and_key() {
    let cases = [
        (
            "kind = \"add-reserves\"\noptimal_force = 0",
            "model.edit #1 (add-reserves): optimal_force must be a positive number",
        ),
        (
            "kind = \"add-reserves\"\ncontrol_bounds = [1, -1]",
            "model.edit #1 (add-reserves): control_bounds [1, -1]: lower > upper",
        ),
        (
            "kind = \"scale-max-isometric-force\"\nfactor = -2",
            "model.edit #1 (scale-max-isometric-force): factor must be",
        ),
        (
            "kind = \"replace-muscles\"\nactive_force_width_scale = 0.5",
            "active_force_width_scale must be ≥ 1",
        ),
        (
            "kind = \"remove-muscles\"\nmuscles = []",
            "model.edit #1 (remove-muscles): muscles: give names",
        ),
    ];
    for (body, want) in cases {
        let t = predict_with(&format!("[[model.edit]]\n{body}\n"));
        let e = parse_walking(&t, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{body}: wanted '{want}' in {e}");
    }
}

fn gait2d() -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    crate::model::file::load(p).unwrap()
}

fn edits(text: &str) -> Vec<ModelEditSpec> {
    #[derive(Deserialize)]
    struct Doc {
        edit: Vec<ModelEditSpec>,
    }
    toml::from_str::<Doc>(text).unwrap().edit
}

#[test]
fn apply_converts_units_and_logs_what_went() {
    let mut m = gait2d();
    let e = edits(
        "[[edit]]\nkind = \"weld\"\ncoordinate = \"knee_angle_l\"\nvalue = -30\nunit = \"deg\"\n\
         [[edit]]\nkind = \"weld\"\ncoordinate = \"lumbar\"\n\
         [[edit]]\nkind = \"remove-muscles\"\nmuscles = \"*_l\"\n",
    );
    let before = m.clone();
    let log = apply_edits(&mut m, &e).unwrap();
    // The left knee is held at −30°: the knee's body pose equals the original's there.
    let (qb, qa) = (before.skeleton.default_q(), m.skeleton.default_q());
    let mut q = qb.clone();
    q[before.coordinate_index("knee_angle_l").unwrap()] = -30f64.to_radians();
    let (mut d0, mut d1) = (before.create_data::<f64>(), m.create_data::<f64>());
    before.skeleton.forward_kinematics(&mut d0.skeleton, &q);
    m.skeleton.forward_kinematics(&mut d1.skeleton, &qa);
    let b = before.body_index("calcn_l").unwrap();
    let (p0, p1) = (d0.skeleton.body_pose(b).p, d1.skeleton.body_pose(b).p);
    assert!((p0 - p1).norm() < 1e-12, "{p0} vs {p1}");
    assert_eq!(m.nm(), 9);
    assert_eq!(
        log.gone("coordinate", "lumbar"),
        " (removed by model.edit #2 (weld))"
    );
    assert_eq!(
        log.gone("muscle", "soleus_l"),
        " (removed by model.edit #3 (remove-muscles))"
    );
    assert_eq!(log.gone("coordinate", "hip_flexion_r"), "");
    assert!(log
        .notes
        .iter()
        .any(|n| n.starts_with("model.edit #2 (weld): actuator 'lumbarAct'")));
    let bad = |text: &str| apply_edits(&mut gait2d(), &edits(text)).unwrap_err();
    let e =
        bad("[[edit]]\nkind = \"weld\"\ncoordinate = \"pelvis_tx\"\nvalue = 1\nunit = \"deg\"\n");
    assert!(
        e.starts_with("model.edit #1 (weld): unit \"deg\" does not fit a translational"),
        "{e}"
    );
    let e = bad("[[edit]]\nkind = \"remove-muscles\"\nmuscles = \"soleus\"\n");
    assert_eq!(
        e,
        "model.edit #1 (remove-muscles): the model has no muscle named 'soleus' (did you mean 'soleus_r'?)"
    );
}

#[cfg(feature = "ipopt")]
#[test]
fn walking_bounds_on_a_welded_coordinate_name_the_edit() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/predict.toml");
    let w = parse_walking(&predict_with(WELD), &dir).unwrap();
    let e = crate::tools::walking_study::check(&dir, &w)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "bounds #4: the model has no coordinate 'lumbar' (removed by model.edit #1 (weld))"
        ),
        "{e}"
    );
}
