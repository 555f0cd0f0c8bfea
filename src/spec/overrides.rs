//! `--set key=value` overrides: dotted paths into the TOML document, applied before the
//! document is deserialised, so an override is checked exactly like a key written in the file.
//!
//! Path syntax: bare keys separated by dots (`solver.ipopt.tol`); a key may carry a 0-based
//! array index (`goal[1].weight` is the second `[[goal]]` table). Missing tables on the way are
//! created. The value is parsed as a TOML value (`50`, `1e-6`, `[3.14, 0]`, `"text"`,
//! `{ a = 1 }`); anything that is not valid TOML is taken as a string, so
//! `--set study.kind=ilqr` works without quotes.
//!
//! [`parse_with`] returns the *resolved* document as text (overrides applied, a comment header
//! naming them): writing it to a run directory makes the run reproducible from that file alone.

use super::{ProblemFile, SpecError};
use std::path::Path;
use toml::{Table, Value};

/// One `--set key=value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The argument as given (`problem.intervals=50`), quoted in messages.
    pub text: String,
    /// The path, one entry per dotted key: `(key, optional array index)`.
    pub path: Vec<(String, Option<usize>)>,
    /// The parsed value.
    pub value: Value,
}

impl std::str::FromStr for Override {
    type Err = String;
    /// Parse `key=value` (the form clap hands over).
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, raw) = s
            .split_once('=')
            .ok_or_else(|| format!("'{s}': expected key=value, e.g. problem.intervals=50"))?;
        let key = key.trim();
        let path = key
            .split('.')
            .map(segment)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("'{s}': {e}"))?;
        Ok(Override {
            text: s.to_string(),
            path,
            value: parse_value(raw.trim()),
        })
    }
}

impl Override {
    /// The dotted path without indices (`goal.weight`), as error messages name keys.
    pub fn dotted(&self) -> String {
        let keys: Vec<&str> = self.path.iter().map(|(k, _)| k.as_str()).collect();
        keys.join(".")
    }
}

/// `key` or `key[3]`.
fn segment(s: &str) -> Result<(String, Option<usize>), String> {
    let (key, index) = match s.split_once('[') {
        Some((k, rest)) => {
            let n = rest
                .strip_suffix(']')
                .and_then(|n| n.parse::<usize>().ok())
                .ok_or_else(|| format!("bad array index in '{s}' (use key[0])"))?;
            (k, Some(n))
        }
        None => (s, None),
    };
    let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if key.is_empty() || !key.chars().all(bare) {
        return Err(format!(
            "'{s}' is not a bare key (letters, digits, '_', '-')"
        ));
    }
    Ok((key.to_string(), index))
}

/// A TOML value, or the raw text as a string when it is not one.
fn parse_value(raw: &str) -> Value {
    raw.parse::<Value>()
        .unwrap_or_else(|_| Value::String(raw.to_string()))
}

/// Apply one override to a parsed document.
pub fn apply(doc: &mut Table, o: &Override) -> Result<(), String> {
    let Some(((last, last_index), parents)) = o.path.split_last() else {
        return Err("empty key".into());
    };
    let mut table = doc;
    let mut at = String::new();
    for (key, index) in parents {
        at = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        let entry = table
            .entry(key.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        let entry = index_into(entry, *index, &at)?;
        table = match entry {
            Value::Table(t) => t,
            other => return Err(format!("'{at}' is {}, not a table", article(other))),
        };
    }
    match last_index {
        None => {
            table.insert(last.clone(), o.value.clone());
        }
        Some(_) => {
            let name = if at.is_empty() {
                last.clone()
            } else {
                format!("{at}.{last}")
            };
            let entry = table
                .get_mut(last)
                .ok_or_else(|| format!("no array '{name}' to index"))?;
            *index_into(entry, *last_index, &name)? = o.value.clone();
        }
    }
    Ok(())
}

fn index_into<'a>(
    v: &'a mut Value,
    index: Option<usize>,
    at: &str,
) -> Result<&'a mut Value, String> {
    let Some(i) = index else { return Ok(v) };
    match v {
        Value::Array(a) => {
            let n = a.len();
            a.get_mut(i)
                .ok_or_else(|| format!("'{at}' has {n} entries, index {i} is out of range"))
        }
        other => Err(format!("'{at}' is {}, not an array", article(other))),
    }
}

/// "an integer", "a string", … for messages.
fn article(v: &Value) -> String {
    let t = v.type_str();
    let an = t.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {t}", if an { "an" } else { "a" })
}

/// Parse `text` (from `path`), apply `overrides` in order, deserialise and validate.
/// Returns the problem and the resolved document (see the module docs). With no overrides the
/// resolved document is `text` itself under the header, byte for byte.
///
/// Errors caused by an override name it: `--set problem.intervls=50: unknown key 'intervls'
/// in [problem] (did you mean 'intervals'?)`.
pub fn parse_with(
    text: &str,
    path: &Path,
    overrides: &[Override],
) -> Result<(ProblemFile, String), SpecError> {
    parse_with_by(text, path, overrides, super::parse)
}

/// [`parse_with`] for any file type, parsed and validated by `parse`.
pub fn parse_with_by<T>(
    text: &str,
    path: &Path,
    overrides: &[Override],
    parse: fn(&str, &Path) -> Result<T, SpecError>,
) -> Result<(T, String), SpecError> {
    // A byte-order mark is only allowed at the very start: the header goes in front of it.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if overrides.is_empty() {
        let p = parse(text, path)?;
        return Ok((p, header(path, overrides) + text));
    }
    let mut doc: Table = text.parse().map_err(|_| {
        parse(text, path)
            .err()
            .unwrap_or_else(|| invalid(path, "cannot parse"))
    })?;
    for o in overrides {
        apply(&mut doc, o).map_err(|message| SpecError::Override {
            set: o.text.clone(),
            message,
        })?;
    }
    let body = toml::to_string(&doc).map_err(|e| invalid(path, &e.to_string()))?;
    match parse(&body, path) {
        Ok(p) => Ok((p, header(path, overrides) + &leading_comments(text) + &body)),
        Err(e) => Err(blame(e, &body, text, path, overrides, parse)),
    }
}

/// Read `path` and [`parse_with`].
pub fn load_with(path: &Path, overrides: &[Override]) -> Result<(ProblemFile, String), SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read {
        path: path.into(),
        source,
    })?;
    parse_with(&text, path, overrides)
}

fn invalid(path: &Path, message: &str) -> SpecError {
    SpecError::Invalid {
        path: path.into(),
        message: message.to_string(),
    }
}

/// Attribute an error of the resolved document to the last override whose key it names;
/// otherwise report the original file's own error (with its own line numbers), or the
/// resolved document's error when only the combination fails.
fn blame<T>(
    e: SpecError,
    body: &str,
    text: &str,
    path: &Path,
    overrides: &[Override],
    parse: fn(&str, &Path) -> Result<T, SpecError>,
) -> SpecError {
    let (message, key) = match &e {
        SpecError::Parse { line, message, .. } => (
            message.clone(),
            super::key_at(body, *line).unwrap_or_default(),
        ),
        SpecError::Invalid { message, .. } => (message.clone(), String::new()),
        _ => return e,
    };
    let names = |o: &Override| {
        let d = o.dotted();
        (!key.is_empty()
            && (key == d || key.starts_with(&format!("{d}.")) || d.starts_with(&format!("{key}."))))
            || message.contains(&d)
            || message.contains(&format!("'{}'", o.path.last().map_or("", |s| s.0.as_str())))
    };
    if let Some(o) = overrides.iter().rev().find(|o| names(o)) {
        let own = format!("{}: ", o.dotted());
        return SpecError::Override {
            set: o.text.clone(),
            message: message.strip_prefix(&own).unwrap_or(&message).to_string(),
        };
    }
    // The file's own parser (walking, analysis, …), not the generic problem parser.
    match parse(text, path) {
        Err(original) => original,
        Ok(_) => SpecError::Invalid {
            path: path.into(),
            message: format!("{message} (after the --set overrides)"),
        },
    }
}

/// The comment block that starts the original file (its description), kept in the resolved
/// document.
fn leading_comments(text: &str) -> String {
    let mut out = String::new();
    for l in text.lines() {
        if !l.trim_start().starts_with('#') {
            break;
        }
        out.push_str(l);
        out.push('\n');
    }
    if !out.is_empty() {
        out.push('\n');
    }
    out
}

/// Comment header of a resolved document: where it came from and which overrides it has.
pub fn header(source: &Path, overrides: &[Override]) -> String {
    let abs = std::path::absolute(source).unwrap_or_else(|_| source.to_path_buf());
    let dir = abs.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut h = format!(
        "# Resolved problem file written by sinew {}.\n# source: {}\n# Relative paths in it are relative to: {}\n",
        env!("CARGO_PKG_VERSION"),
        abs.display(),
        dir.display()
    );
    if overrides.is_empty() {
        h.push_str("# overrides: none (the source file verbatim follows)\n");
    } else {
        h.push_str("# overrides applied (already included below):\n");
        for o in overrides {
            let shown: String = o
                .text
                .chars()
                .flat_map(|c| {
                    let esc: Vec<char> = if c.is_control() {
                        c.escape_default().collect()
                    } else {
                        vec![c]
                    };
                    esc
                })
                .collect();
            h.push_str(&format!("#   --set '{shown}'\n"));
        }
    }
    h.push('\n');
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(s: &str) -> Override {
        s.parse().unwrap()
    }

    #[test]
    fn values_are_toml_and_bare_words_are_strings() {
        assert_eq!(o("a.b=50").value, Value::Integer(50));
        assert_eq!(o("a=1e-6").value, Value::Float(1e-6));
        assert_eq!(o("a=ilqr").value, Value::String("ilqr".into()));
        assert_eq!(o("a='x y'").value, Value::String("x y".into()));
        let Value::Array(a) = o("a=[3.14, 0]").value else {
            panic!("not an array")
        };
        assert_eq!(a.len(), 2);
        assert_eq!(o("goal[1].weight=2").path[0], ("goal".to_string(), Some(1)));
        assert!("noequals".parse::<Override>().is_err());
        assert!("a..b=1".parse::<Override>().is_err());
        assert!("a[x]=1".parse::<Override>().is_err());
    }

    #[test]
    fn apply_creates_tables_and_indexes_arrays() {
        let mut doc: Table = "x = 1\n[[goal]]\nw = 1\n[[goal]]\nw = 2\n".parse().unwrap();
        apply(&mut doc, &o("solver.ipopt.tol=1e-6")).unwrap();
        apply(&mut doc, &o("goal[1].w=5")).unwrap();
        assert_eq!(doc["solver"]["ipopt"]["tol"].as_float(), Some(1e-6));
        assert_eq!(doc["goal"][1]["w"].as_integer(), Some(5));
        assert_eq!(doc["goal"][0]["w"].as_integer(), Some(1));
        let e = apply(&mut doc, &o("x.y=1")).unwrap_err();
        assert_eq!(e, "'x' is an integer, not a table");
        let e = apply(&mut doc, &o("goal[2].w=1")).unwrap_err();
        assert!(e.contains("has 2 entries"), "{e}");
    }

    #[test]
    fn a_bad_override_of_a_walking_file_is_blamed_by_the_walking_parser() {
        // A misspelt key of the walking schema: the error must come from the walking parser
        // (naming the key), not from the generic problem parser ("unknown variant `predict`"
        // before).
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/problems/gait2d/predict.toml"
        ))
        .unwrap();
        let e = parse_with_by(
            &text,
            Path::new("predict.toml"),
            &[o("output.plotz=false")],
            super::super::parse_walking,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'plotz'"), "{e}");
        assert!(!e.contains("unknown variant"), "{e}");
    }

    #[test]
    fn resolved_document_round_trips_with_a_header() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/problems/pendulum_swingup.toml"
        ))
        .unwrap();
        let path = Path::new("p.toml");
        let (p, resolved) = parse_with(&text, path, &[o("problem.intervals=7")]).unwrap();
        assert_eq!(p.problem.intervals, 7);
        assert!(resolved.contains("#   --set 'problem.intervals=7'"));
        assert_eq!(
            super::super::parse(&resolved, path)
                .unwrap()
                .problem
                .intervals,
            7
        );
        // Without overrides the source follows the header byte for byte.
        let (_, same) = parse_with(&text, path, &[]).unwrap();
        assert!(same.ends_with(&text));
        // A BOM is dropped rather than ending up after the header.
        let bom = format!("\u{feff}{text}");
        let (_, r) = parse_with(&bom, path, &[]).unwrap();
        assert!(super::super::parse(&r, path).is_ok());
    }
}
