//! `[[model.edit]]` tables: model edits ([`crate::model::edit`]) applied in order after the
//! model is loaded and before a study builds its dynamics. Any study kind whose `[model]`
//! table has a `file` can take them: add `#[serde(default, rename = "edit")] edits:
//! Vec<ModelEditSpec>`, call [`validate_edits`] in its `validate()` and [`apply_edits`] after
//! loading; [`EditLog::gone`] explains later "no such coordinate/muscle" errors.
//!
//! ```toml
//! [[model.edit]]
//! kind = "remove-muscles"
//! muscles = ["tib_ant_r", "*_l"]        # names or patterns (* any run, ? one character)
//! [[model.edit]]
//! kind = "weld"                         # the coordinate leaves the state, fixed at value
//! coordinate = "lumbar"
//! value = 5                             # default: the coordinate's default value
//! unit = "deg"                          # "rad" (default), "deg" (rotational), "m"
//! [[model.edit]]
//! kind = "add-reserves"                 # one ideal actuator reserve_<coordinate> each
//! coordinates = "all"                   # or a list of names/patterns; "all" skips locked ones
//! optimal_force = 1.0                   # N·m or N per unit control (default 1)
//! control_bounds = [-inf, inf]          # default unbounded
//! skip_existing = false                 # true: leave coordinates that have an actuator
//! naming = "short"                      # or "moco": reserve_jointset_<joint>_<coordinate>
//! [[model.edit]]
//! kind = "replace-muscles"              # every key optional; absent = keep the muscle's own
//! muscles = "all"
//! model = "degroote-fregly"             # or "thelen"
//! tendon = "rigid"                      # "compliant" (state f̃T), "compliant-fiber-length"
//! ignore_passive_fiber_force = true     # De Groote–Fregly only
//! fiber_damping = 0.01
//! active_force_width_scale = 1.5        # De Groote–Fregly only, ≥ 1
//! [[model.edit]]
//! kind = "scale-max-isometric-force"
//! muscles = "all"
//! factor = 1.5
//! ```

use super::walking::Unit;
use crate::model::edit::{
    ModelEdit, MuscleModelKind, MuscleReplacement, ReserveNaming, Reserves, Selection,
};
use crate::model::muscle::TendonModel;
use crate::model::{Model, MotionType};
use serde::{Deserialize, Serialize};

/// A name, a pattern, `"all"`, or a list of names and patterns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, expecting = "a name, a pattern, \"all\", or a list of names and patterns")]
pub enum Names {
    /// One name or pattern; `"all"` selects everything.
    One(String),
    /// Several.
    List(Vec<String>),
}

impl Default for Names {
    fn default() -> Self {
        Names::One("all".into())
    }
}

impl Names {
    /// As a model-layer selection.
    pub fn selection(&self) -> Selection {
        match self {
            Names::One(s) if s == "all" => Selection::All,
            Names::One(s) => Selection::Names(vec![s.clone()]),
            Names::List(v) => Selection::Names(v.clone()),
        }
    }

    fn is_empty(&self) -> bool {
        match self {
            Names::One(s) => s.is_empty(),
            Names::List(v) => v.is_empty() || v.iter().any(String::is_empty),
        }
    }
}

/// `model = "..."` of a replace-muscles edit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MuscleModelSpec {
    /// De Groote–Fregly 2016.
    DegrooteFregly,
    /// Thelen 2003.
    Thelen,
}

/// `tendon = "..."` of a replace-muscles edit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TendonSpec {
    /// Inextensible.
    Rigid,
    /// Compliant, state = normalised tendon force.
    Compliant,
    /// Compliant, state = normalised fiber length.
    CompliantFiberLength,
}

/// `naming = "..."` of an add-reserves edit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NamingSpec {
    /// `reserve_<coordinate>`.
    #[default]
    Short,
    /// `reserve_jointset_<joint>_<coordinate>` (Moco).
    Moco,
}

fn all() -> Names {
    Names::default()
}
fn one() -> f64 {
    1.0
}

/// One `[[model.edit]]` table, selected by `kind`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ModelEditSpec {
    /// Remove muscles and their paths.
    RemoveMuscles {
        /// Names or patterns.
        muscles: Names,
    },
    /// Ideal coordinate actuators.
    AddReserves {
        /// Coordinates (default "all").
        #[serde(default = "all")]
        coordinates: Names,
        /// F_opt (default 1).
        #[serde(default = "one")]
        optimal_force: f64,
        /// `[lo, hi]` (default unbounded).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        control_bounds: Option<[f64; 2]>,
        /// Leave coordinates that already have an actuator.
        #[serde(default)]
        skip_existing: bool,
        /// Naming scheme.
        #[serde(default)]
        naming: NamingSpec,
    },
    /// Remove a coordinate from the state, fixed at `value`.
    Weld {
        /// Coordinate name.
        coordinate: String,
        /// Value in `unit` (default: the coordinate's default value).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        value: Option<f64>,
        /// Unit of `value`.
        #[serde(default)]
        unit: Unit,
    },
    /// Change muscle model, tendon or curve options.
    ReplaceMuscles {
        /// Names or patterns (default "all").
        #[serde(default = "all")]
        muscles: Names,
        /// Curve family.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        model: Option<MuscleModelSpec>,
        /// Tendon model.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tendon: Option<TendonSpec>,
        /// Zero passive fiber force (De Groote–Fregly).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ignore_passive_fiber_force: Option<bool>,
        /// Fiber damping β ≥ 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fiber_damping: Option<f64>,
        /// Active force–length width scale ≥ 1 (De Groote–Fregly).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        active_force_width_scale: Option<f64>,
    },
    /// Multiply F0.
    ScaleMaxIsometricForce {
        /// Names or patterns (default "all").
        #[serde(default = "all")]
        muscles: Names,
        /// Factor > 0.
        factor: f64,
    },
}

impl ModelEditSpec {
    /// The `kind` as written in the file.
    pub fn kind(&self) -> &'static str {
        match self {
            ModelEditSpec::RemoveMuscles { .. } => "remove-muscles",
            ModelEditSpec::AddReserves { .. } => "add-reserves",
            ModelEditSpec::Weld { .. } => "weld",
            ModelEditSpec::ReplaceMuscles { .. } => "replace-muscles",
            ModelEditSpec::ScaleMaxIsometricForce { .. } => "scale-max-isometric-force",
        }
    }

    /// Check values that need no model; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |key: &str, x: f64| {
            if x > 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(format!("{key} must be a positive number (got {x})"))
            }
        };
        match self {
            ModelEditSpec::RemoveMuscles { muscles }
            | ModelEditSpec::ScaleMaxIsometricForce { muscles, .. }
            | ModelEditSpec::ReplaceMuscles { muscles, .. }
                if muscles.is_empty() =>
            {
                Err("muscles: give names, patterns or \"all\"".into())
            }
            ModelEditSpec::AddReserves { coordinates, .. } if coordinates.is_empty() => {
                Err("coordinates: give names, patterns or \"all\"".into())
            }
            ModelEditSpec::AddReserves {
                optimal_force,
                control_bounds,
                ..
            } => {
                positive("optimal_force", *optimal_force)?;
                match control_bounds {
                    Some([lo, hi]) if lo.is_nan() || hi.is_nan() || lo > hi => Err(format!(
                        "control_bounds [{lo}, {hi}]: lower > upper"
                    )),
                    _ => Ok(()),
                }
            }
            ModelEditSpec::Weld { value: Some(v), .. } if !v.is_finite() => {
                Err(format!("value must be finite (got {v})"))
            }
            ModelEditSpec::Weld { coordinate, .. } if coordinate.is_empty() => {
                Err("coordinate: give a coordinate name".into())
            }
            ModelEditSpec::ScaleMaxIsometricForce { factor, .. } => positive("factor", *factor),
            ModelEditSpec::ReplaceMuscles {
                fiber_damping,
                active_force_width_scale,
                ..
            } => {
                if let Some(b) = fiber_damping.filter(|b| !(*b >= 0.0 && b.is_finite())) {
                    return Err(format!("fiber_damping must be ≥ 0 (got {b})"));
                }
                match active_force_width_scale {
                    Some(s) if !(*s >= 1.0 && s.is_finite()) => {
                        Err(format!("active_force_width_scale must be ≥ 1 (got {s})"))
                    }
                    _ => Ok(()),
                }
            }
            _ => Ok(()),
        }
    }

    /// The model-layer edit (weld values converted to SI with the coordinate's motion type).
    pub fn to_edit(&self, model: &Model) -> Result<ModelEdit, String> {
        Ok(match self {
            ModelEditSpec::RemoveMuscles { muscles } => ModelEdit::RemoveMuscles {
                muscles: muscles.selection(),
            },
            ModelEditSpec::AddReserves {
                coordinates,
                optimal_force,
                control_bounds,
                skip_existing,
                naming,
            } => ModelEdit::AddReserves(Reserves {
                coordinates: coordinates.selection(),
                optimal_force: *optimal_force,
                control_bounds: control_bounds
                    .map_or((f64::NEG_INFINITY, f64::INFINITY), |[a, b]| (a, b)),
                skip_existing: *skip_existing,
                naming: match naming {
                    NamingSpec::Short => ReserveNaming::Short,
                    NamingSpec::Moco => ReserveNaming::Moco,
                },
            }),
            ModelEditSpec::Weld {
                coordinate,
                value,
                unit,
            } => ModelEdit::WeldCoordinate {
                coordinate: coordinate.clone(),
                value: match (value, model.coordinate_index(coordinate)) {
                    (Some(v), Some(i)) => Some(v * unit_scale(*unit, model.motion_types[i])?),
                    (v, _) => *v, // unknown coordinate: the edit reports it
                },
            },
            ModelEditSpec::ReplaceMuscles {
                muscles,
                model,
                tendon,
                ignore_passive_fiber_force,
                fiber_damping,
                active_force_width_scale,
            } => ModelEdit::ReplaceMuscles(MuscleReplacement {
                muscles: muscles.selection(),
                model: model.map(|m| match m {
                    MuscleModelSpec::DegrooteFregly => MuscleModelKind::DeGrooteFregly,
                    MuscleModelSpec::Thelen => MuscleModelKind::Thelen,
                }),
                tendon: tendon.map(|t| match t {
                    TendonSpec::Rigid => TendonModel::Rigid,
                    TendonSpec::Compliant => TendonModel::CompliantTendonForce,
                    TendonSpec::CompliantFiberLength => TendonModel::CompliantFiberLength,
                }),
                ignore_passive_fiber_force: *ignore_passive_fiber_force,
                fiber_damping: *fiber_damping,
                active_force_width_scale: *active_force_width_scale,
            }),
            ModelEditSpec::ScaleMaxIsometricForce { muscles, factor } => {
                ModelEdit::ScaleMaxIsometricForce {
                    muscles: muscles.selection(),
                    factor: *factor,
                }
            }
        })
    }
}

/// rad/m per unit: `deg` only for rotational, `m` only for translational coordinates.
fn unit_scale(unit: Unit, motion: MotionType) -> Result<f64, String> {
    match (unit, motion) {
        (Unit::Deg, MotionType::Rotational) => Ok(std::f64::consts::PI / 180.0),
        (Unit::Rad, _) | (Unit::M, MotionType::Translational) => Ok(1.0),
        (Unit::Deg, MotionType::Translational) => {
            Err("unit \"deg\" does not fit a translational coordinate (use \"m\")".into())
        }
        (Unit::M, MotionType::Rotational) => {
            Err("unit \"m\" does not fit a rotational coordinate (use \"rad\" or \"deg\")".into())
        }
    }
}

/// [`ModelEditSpec::validate`] of every edit; messages start with `model.edit #k (kind)`.
pub fn validate_edits(edits: &[ModelEditSpec]) -> Result<(), String> {
    for (k, e) in edits.iter().enumerate() {
        e.validate().map_err(|m| format!("{}: {m}", key(k, e)))?;
    }
    Ok(())
}

fn key(k: usize, e: &ModelEditSpec) -> String {
    format!("model.edit #{} ({})", k + 1, e.kind())
}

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
    let c = m.skeleton.coordinates().iter().map(|c| ("coordinate", c.name.clone()));
    let mu = m.muscles.muscles.iter().map(|x| ("muscle", x.name().to_string()));
    let a = m.actuators.iter().map(|a| ("actuator", a.name.clone()));
    c.chain(mu).chain(a).collect()
}

/// The `[[model.edit]]` tables of a file: a problem file, or a file holding only such tables
/// (other keys are ignored), validated. For `sinew model inspect|eval|convert --edit`.
pub fn load_edits(path: &std::path::Path) -> Result<Vec<ModelEditSpec>, super::SpecError> {
    #[derive(Deserialize)]
    struct ModelTable {
        #[serde(default)]
        edit: Vec<ModelEditSpec>,
    }
    #[derive(Deserialize)]
    struct Doc {
        model: ModelTable,
    }
    let text = std::fs::read_to_string(path).map_err(|source| super::SpecError::Read {
        path: path.into(),
        source,
    })?;
    let doc: Doc = super::parse_as(&text, path)?;
    validate_edits(&doc.model.edit).map_err(|message| super::SpecError::Invalid {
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
            .map_or((lines[0].0, 1), |(n, l)| (*n, l.len() - l.trim_start().len() + 1))
    };
    if let Some(m) = super::diagnostics::unknown_key(&err, &name) {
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
    let start = text.lines().enumerate().filter(|(_, l)| header(l)).nth(k)?.0;
    let body = text.lines().enumerate().skip(start + 1);
    let rest = body.take_while(|(_, l)| !l.trim_start().starts_with('['));
    Some(
        std::iter::once((start, text.lines().nth(start)?))
            .chain(rest)
            .map(|(n, l)| (n + 1, l))
            .collect(),
    )
}

#[cfg(test)]
#[path = "model_edit_tests.rs"]
mod tests;
