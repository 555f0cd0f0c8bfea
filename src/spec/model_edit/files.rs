//! Reading `[[model.edit]]` tables from files: edits-only files for `sinew model --edit`,
//! and positions of deserialisation errors (serde loses them inside internally tagged enums).

use super::{validate_edits, ModelEditSpec};
use serde::Deserialize;

/// The `[[model.edit]]` tables of a file: a problem file, or a file holding only such tables
/// (other keys are ignored), validated. For `sinew model inspect|eval|convert --edit`.
pub fn load_edits(path: &std::path::Path) -> Result<Vec<ModelEditSpec>, crate::spec::SpecError> {
    #[derive(Deserialize)]
    struct ModelTable {
        #[serde(default)]
        edit: Vec<ModelEditSpec>,
    }
    #[derive(Deserialize)]
    struct Doc {
        model: ModelTable,
    }
    let text = std::fs::read_to_string(path).map_err(|source| crate::spec::SpecError::Read {
        path: path.into(),
        source,
    })?;
    let doc: Doc = crate::spec::parse_as(&text, path)?;
    validate_edits(&doc.model.edit).map_err(|message| crate::spec::SpecError::Invalid {
        path: path.into(),
        message,
    })?;
    Ok(doc.model.edit)
}

/// The kinds, as written in files.
pub const KINDS: [&str; 5] = [
    "remove-muscles",
    "add-reserves",
    "weld",
    "replace-muscles",
    "scale-max-isometric-force",
];

/// Position and message of the first `[[model.edit]]` table of `text` that does not
/// deserialize, or `None` (the error is elsewhere, or edits are written inline). serde loses
/// positions inside internally tagged enums, so each table is tried on its own and the
/// offending key is found in the text: unknown keys and kinds get "did you mean", wrong
/// values name their key.
pub(crate) fn locate_error(text: &str) -> Option<(usize, usize, String)> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let edits = doc.get("model")?.get("edit")?.as_array()?;
    let (k, table, err) = edits.iter().enumerate().find_map(|(k, v)| {
        let t = v.as_table()?;
        let e = v.clone().try_into::<ModelEditSpec>().err()?;
        Some((k, t, e.message().to_string()))
    })?;
    let lines = table_lines(text, k)?;
    let name = format!("[[model.edit]] #{}", k + 1);
    let at = |key: &str| {
        lines
            .iter()
            .find(|(_, l)| l.split('=').next().is_some_and(|x| x.trim() == key))
            .map_or((lines[0].0, 1), |(n, l)| {
                (*n, l.len() - l.trim_start().len() + 1)
            })
    };
    if let Some(m) = crate::spec::diagnostics::unknown_key(&err, &name) {
        let key = err.split('`').nth(1).unwrap_or("");
        let (line, col) = at(key);
        return Some((line, col, m));
    }
    let kind = table.get("kind").and_then(|v| v.as_str());
    if err.starts_with("unknown variant") && kind.is_some_and(|k| !KINDS.contains(&k)) {
        let kind = kind.unwrap_or("");
        let hint = crate::model::edit::did_you_mean(kind, &KINDS);
        let hint = if hint.is_empty() {
            format!(" (expected one of: {})", KINDS.join(", "))
        } else {
            hint
        };
        let (line, col) = at("kind");
        return Some((line, col, format!("unknown kind '{kind}' in {name}{hint}")));
    }
    if err == "missing field `kind`" {
        let m = format!("{name}: missing key 'kind' (one of: {})", KINDS.join(", "));
        return Some((lines[0].0, 1, m));
    }
    let culprit = table.keys().filter(|k| *k != "kind").find(|key| {
        let mut t = table.clone();
        t.remove(*key);
        match toml::Value::Table(t).try_into::<ModelEditSpec>() {
            Ok(_) => true,
            Err(e) => e.message() == format!("missing field `{key}`"),
        }
    });
    let (line, col) = culprit.map_or((lines[0].0, 1), |key| at(key));
    let prefix = culprit.map_or(name.clone(), |key| format!("{name} {key}"));
    Some((line, col, format!("{prefix}: {err}")))
}

/// `(1-based line, text)` of the `k`-th `[[model.edit]]` table: its header and the lines up
/// to the next header.
fn table_lines(text: &str, k: usize) -> Option<Vec<(usize, &str)>> {
    let header = |l: &str| {
        let t: String = l.chars().filter(|c| !c.is_whitespace()).collect();
        t.starts_with("[[model.edit]]")
    };
    let start = text
        .lines()
        .enumerate()
        .filter(|(_, l)| header(l))
        .nth(k)?
        .0;
    let body = text.lines().enumerate().skip(start + 1);
    let rest = body.take_while(|(_, l)| !l.trim_start().starts_with('['));
    Some(
        std::iter::once((start, text.lines().nth(start)?))
            .chain(rest)
            .map(|(n, l)| (n + 1, l))
            .collect(),
    )
}
