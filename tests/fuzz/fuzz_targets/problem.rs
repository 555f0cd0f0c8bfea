//! Fuzz the problem-file loader and `--set` overrides: never a panic.
//!
//! Input layout: UTF-8 text; the part before the first NUL byte is the TOML document, every
//! further NUL-separated part is one `--set key=value` argument (so the corpus can mix plain
//! problem files with override lists). The document is also read as a walking problem file;
//! when that parses, its `[[model.edit]]` tables are applied to the gait2d model (edits must
//! fail with an error, never panic, and leave a model whose evaluation does not panic). It is
//! also read (parsed and validated) as an analysis file (inverse dynamics / static
//! optimisation) and as a CMC file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sinew::model::Model;
use sinew::spec::{parse, parse_walking, parse_with, Override};
use std::path::Path;
use std::sync::OnceLock;

fn gait2d() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| {
        let text = include_str!("../../../problems/gait2d/gait2d.model.toml");
        sinew::model::file::parse(text, Path::new("gait2d.model.toml")).expect("gait2d model")
    })
}

fn edits(doc: &str, path: &Path) {
    let Ok(w) = parse_walking(doc, path) else {
        return;
    };
    let mut m = gait2d().clone();
    if sinew::spec::model_edit::apply_edits(&mut m, &w.model.edits).is_ok() {
        let q = m.skeleton.default_q();
        let v = vec![0.0; m.nv()];
        let mut d = m.create_data::<f64>();
        m.muscle_lengths_and_speeds(&mut d, &q, &v);
        m.inverse_dynamics(&mut d, &q, &v, &v);
        let u = vec![0.5; m.actuators.len()];
        let mut tau = vec![0.0; m.nv()];
        m.add_actuator_and_limit_forces(&q, &v, &u, &mut tau);
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.split('\0');
    let doc = parts.next().unwrap_or("");
    let path = Path::new("fuzz.toml");
    let plain = parse(doc, path);
    edits(doc, path);
    let _ = sinew::spec::parse_analysis(doc, path);
    let _ = sinew::spec::cmc::parse(doc, path);
    let sets: Vec<Override> = parts.filter_map(|s| s.parse().ok()).collect();
    let resolved = parse_with(doc, path, &sets);
    if let Ok((p, text)) = &resolved {
        // The resolved document must load again to the same problem (reproducibility).
        let again = parse(text, path).expect("resolved document does not parse");
        assert_eq!(again.name, p.name);
        if sets.is_empty() {
            assert!(plain.is_ok());
        }
    }
});
