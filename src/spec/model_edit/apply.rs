//! Applying `[[model.edit]]` tables to a model, with a log of what they removed.

use super::{key, ModelEditSpec};
use crate::model::Model;

/// What the edits did: notes, and which coordinates and muscles they took away (by whom).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EditLog {
    /// Side effects worth printing, prefixed by the edit's key.
    pub notes: Vec<String>,
    /// `(what, name, key)`: "coordinate"/"muscle"/"actuator", its name, the edit that removed it.
    pub removed: Vec<(&'static str, String, String)>,
}

impl EditLog {
    /// " (welded by model.edit #2 (weld))"-style hint for an item that an edit removed, or "".
    pub fn gone(&self, what: &str, name: &str) -> String {
        self.removed
            .iter()
            .find(|(w, n, _)| *w == what && n == name)
            .map_or(String::new(), |(_, _, k)| format!(" (removed by {k})"))
    }
}

/// Apply `edits` in order; errors are `model.edit #k (kind): ...`. On error `model` holds
/// the edits before the failing one.
pub fn apply_edits(model: &mut Model, edits: &[ModelEditSpec]) -> Result<EditLog, String> {
    let mut log = EditLog::default();
    for (k, spec) in edits.iter().enumerate() {
        let key = key(k, spec);
        let edit = spec.to_edit(model).map_err(|m| format!("{key}: {m}"))?;
        let before = names(model);
        let notes = edit.apply(model).map_err(|e| format!("{key}: {e}"))?;
        let after = names(model);
        for (what, old) in before {
            if !after.iter().any(|(w, n)| *w == what && *n == old) {
                log.removed.push((what, old, key.clone()));
            }
        }
        log.notes
            .extend(notes.into_iter().map(|n| format!("{key}: {n}")));
    }
    Ok(log)
}

fn names(m: &Model) -> Vec<(&'static str, String)> {
    let c = m
        .skeleton
        .coordinates()
        .iter()
        .map(|c| ("coordinate", c.name.clone()));
    let mu = m
        .muscles
        .muscles
        .iter()
        .map(|x| ("muscle", x.name().to_string()));
    let a = m.actuators.iter().map(|a| ("actuator", a.name.clone()));
    c.chain(mu).chain(a).collect()
}
