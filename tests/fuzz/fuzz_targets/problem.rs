//! Fuzz the problem-file loader and `--set` overrides: never a panic.
//!
//! Input layout: UTF-8 text; the part before the first NUL byte is the TOML document, every
//! further NUL-separated part is one `--set key=value` argument (so the corpus can mix plain
//! problem files with override lists).
#![no_main]

use libfuzzer_sys::fuzz_target;
use sinew::spec::{parse, parse_with, Override};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.split('\0');
    let doc = parts.next().unwrap_or("");
    let path = Path::new("fuzz.toml");
    let plain = parse(doc, path);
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
