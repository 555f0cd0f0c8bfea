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
#[serde(
    untagged,
    expecting = "a name, a pattern, \"all\", or a list of names and patterns"
)]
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
                    Some([lo, hi]) if lo.is_nan() || hi.is_nan() || lo > hi => {
                        Err(format!("control_bounds [{lo}, {hi}]: lower > upper"))
                    }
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

pub(crate) fn key(k: usize, e: &ModelEditSpec) -> String {
    format!("model.edit #{} ({})", k + 1, e.kind())
}

mod apply;
mod files;

pub use apply::{apply_edits, EditLog};
pub(crate) use files::locate_error;
pub use files::{load_edits, KINDS};

#[cfg(test)]
mod tests;
