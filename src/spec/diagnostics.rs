//! Shared pieces of TOML error messages (problem files and model files): positions and the
//! "unknown key … (did you mean …?)" rewrite of serde's unknown-field message.

/// 1-based `(line, column)` of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// serde's "unknown field `x`, expected one of `a`, `b`" as "unknown key 'x' in `table`
/// (did you mean 'a'?)" (or the list of expected keys when none is close); `None` for
/// other messages.
pub(crate) fn unknown_key(message: &str, table: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let key = rest.split('`').next().unwrap_or("");
    let expected: Vec<&str> = rest
        .split('`')
        .skip(2)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect();
    let best = expected
        .iter()
        .map(|e| (strsim::jaro_winkler(key, e), *e))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0));
    Some(match best {
        Some((_, e)) => format!("unknown key '{key}' in {table} (did you mean '{e}'?)"),
        None => format!(
            "unknown key '{key}' in {table} (expected one of: {})",
            expected.join(", ")
        ),
    })
}
