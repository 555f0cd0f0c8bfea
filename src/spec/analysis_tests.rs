//! Unit tests of the analysis file format.

use crate::spec::parse_analysis;
use std::path::Path;

const SO: &str = "name = 'w'\n[study]\nkind = 'static-optimization'\n[model]\nfile = 'm.osim'\n\
    [motion]\ncoordinates = 'q.sto'\n[static_optimization]\nexponents = [2, 3]\n";

fn err(text: &str) -> String {
    parse_analysis(text, Path::new("a.toml"))
        .unwrap_err()
        .to_string()
}

#[test]
fn defaults_and_exponents() {
    let a = parse_analysis(SO, Path::new("a.toml")).unwrap();
    let so = a.static_optimization.clone().unwrap();
    assert_eq!(so.exponent_list(), [2.0, 3.0]);
    assert!(so.passive_force && a.output.plots);
    assert_eq!(
        so.force,
        crate::tools::static_opt::forces::ForceModel::Physiology
    );
    assert_eq!(a.prefix(), "w");
    let one = SO.replace("exponents = [2, 3]", "exponent = 2.5");
    let so = parse_analysis(&one, Path::new("a.toml")).unwrap();
    assert_eq!(so.static_optimization.unwrap().exponent_list(), [2.5]);
}

#[test]
fn unknown_keys_point_at_the_line() {
    let e = err(&SO.replace("exponents", "exponants"));
    assert!(
        e.starts_with("a.toml:9:")
            && e.contains(
                "unknown key 'exponants' in [static_optimization] (did you mean 'exponents'?)"
            ),
        "{e}"
    );
    let e = err(&SO.replace("coordinates = ", "coordinate = "));
    assert!(e.contains("(did you mean 'coordinates'?)"), "{e}");
}

#[test]
fn inconsistent_values_are_named() {
    let both = SO.replace("exponents = [2, 3]", "exponents = [2]\nexponent = 3");
    assert!(err(&both).contains("not both"));
    assert!(err(&SO.replace("[2, 3]", "[2, 0.5]")).contains("exponents[1]: 0.5"));
    assert!(err(&SO.replace("[2, 3]", "[2, 2]")).contains("2 given twice"));
    let b = SO.to_string() + "activation_bounds = [0.5, 0.1]\n";
    assert!(err(&b).contains("activation_bounds"));
    let id = SO.replace("static-optimization", "inverse-dynamics");
    assert!(err(&id).contains("needs study.kind = \"static-optimization\""));
    let no_model = SO.replace("[model]\nfile = 'm.osim'\n", "");
    assert!(err(&no_model).contains("[model] file is needed"));
    let range = SO.replace("[motion]\n", "[motion]\ntime_range = [2, 1]\n");
    assert!(err(&range).contains("motion.time_range"));
    let prefix = SO.to_string() + "[output]\nprefix = '../x'\n";
    assert!(err(&prefix).contains("output.prefix"));
}
