//! Model edits applied to a loaded [`Model`] before a study builds its dynamics, after Moco's
//! `ModelOperator`s: remove muscles (`ModOpRemoveMuscles`), add reserve actuators
//! (`ModOpAddReserves`), weld a coordinate (`ModOpReplaceJointsWithWelds`), replace the muscle
//! model and tendon (`ModOpReplaceMusclesWithDeGrooteFregly2016`,
//! `ModOpIgnoreTendonCompliance`, `ModOpIgnorePassiveFiberForcesDGF`, `ModOpFiberDampingDGF`)
//! and scale maximal isometric forces (`ModOpScaleMaxIsometricForce`).
//!
//! Every edit keeps everything indexed by muscle (muscle set and paths) or by coordinate
//! (motion types, actuators, soft limits, moving and conditional path points, polynomial
//! paths) consistent; bodies are never removed, so contact spheres are unaffected. An edit
//! that fails leaves the model untouched and its error names the offending item.
//!
//! Name selections ([`Selection`]) take exact names or patterns with `*` (any run of
//! characters) and `?` (one character): `"*_l"`, `"tib_ant_?"`. Every pattern must match
//! something; a misspelt exact name gets a "did you mean" suggestion.
//!
//! ```
//! use sinew::model::edit::{ModelEdit, Reserves, Selection};
//! use sinew::model::file::parse;
//! let text = std::fs::read_to_string(concat!(
//!     env!("CARGO_MANIFEST_DIR"), "/problems/gait2d/gait2d.model.toml")).unwrap();
//! let mut model = parse(&text, std::path::Path::new("gait2d.model.toml")).unwrap();
//! let edits = [
//!     ModelEdit::RemoveMuscles { muscles: Selection::names(&["*_l"]) },
//!     ModelEdit::WeldCoordinate { coordinate: "lumbar".into(), value: Some(0.0) },
//!     ModelEdit::AddReserves(Reserves::new(Selection::names(&["*_l"]), 100.0)),
//! ];
//! for e in &edits {
//!     e.apply(&mut model).unwrap();
//! }
//! assert_eq!(model.nm(), 9);
//! assert!(model.actuators.iter().any(|a| a.name == "reserve_knee_angle_l"));
//! ```

mod muscles;
#[cfg(test)]
mod tests;
mod weld;

pub use muscles::{dgf_to_thelen, thelen_to_dgf, MuscleModelKind, MuscleReplacement};

use crate::model::muscle::MuscleError;
use crate::model::skeleton::SkeletonError;
use crate::model::{CoordinateActuator, Model};

/// A model edit failed; the message names the item.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    /// An exact name that the model does not have.
    #[error("the model has no {what} named '{name}'{hint}")]
    Unknown {
        /// "muscle" or "coordinate".
        what: &'static str,
        /// The name given.
        name: String,
        /// " (did you mean 'x'?)" or empty.
        hint: String,
    },
    /// A wildcard pattern that matches nothing.
    #[error("no {what} matches '{pattern}'")]
    NoMatch {
        /// "muscle" or "coordinate".
        what: &'static str,
        /// The pattern.
        pattern: String,
    },
    /// A reserve would get the name of an existing actuator.
    #[error(
        "actuator '{name}' already exists (skip_existing = true leaves such coordinates alone)"
    )]
    DuplicateActuator {
        /// The name.
        name: String,
    },
    /// A parameter of the edit is out of range.
    #[error("{message}")]
    Invalid {
        /// What is wrong, naming the parameter.
        message: String,
    },
    /// The skeleton refused (weld of a quaternion joint, value out of range, ...).
    #[error(transparent)]
    Skeleton(#[from] SkeletonError),
    /// A muscle's new parameters are invalid.
    #[error(transparent)]
    Muscle(#[from] MuscleError),
}

/// Names selected by exact name or `*`/`?` pattern, or all of them.
#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// Every item.
    All,
    /// Exact names or patterns.
    Names(Vec<String>),
}

impl Selection {
    /// A selection from names or patterns.
    pub fn names(names: &[&str]) -> Self {
        Selection::Names(names.iter().map(|s| s.to_string()).collect())
    }

    /// Indices of the selected items of `names` (in model order, no duplicates).
    pub fn resolve(&self, names: &[&str], what: &'static str) -> Result<Vec<usize>, EditError> {
        let patterns = match self {
            Selection::All => return Ok((0..names.len()).collect()),
            Selection::Names(p) => p,
        };
        let mut hit = vec![false; names.len()];
        for p in patterns {
            let mut any = false;
            for (i, n) in names.iter().enumerate() {
                if glob(p, n) {
                    hit[i] = true;
                    any = true;
                }
            }
            if !any {
                return Err(if p.contains(['*', '?']) {
                    EditError::NoMatch {
                        what,
                        pattern: p.clone(),
                    }
                } else {
                    EditError::Unknown {
                        what,
                        name: p.clone(),
                        hint: did_you_mean(p, names),
                    }
                });
            }
        }
        Ok((0..names.len()).filter(|&i| hit[i]).collect())
    }
}

/// `*` matches any run of characters, `?` one character; everything else itself.
pub fn glob(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    // Iterative wildcard matching with one backtrack point (the last `*`).
    let (mut i, mut j, mut star, mut mark) = (0, 0, None, 0);
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(s) = star {
            i = s + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// " (did you mean 'x'?)" for the closest of `names`, or "".
pub(crate) fn did_you_mean(name: &str, names: &[&str]) -> String {
    names
        .iter()
        .map(|n| (strsim::jaro_winkler(name, n), *n))
        .filter(|(s, _)| *s > 0.8)
        .fold(None::<(f64, &str)>, |best, x| match best {
            Some(b) if b.0 >= x.0 => Some(b), // the first of equally close names
            _ => Some(x),
        })
        .map_or(String::new(), |(_, n)| format!(" (did you mean '{n}'?)"))
}

/// How reserve actuators are named.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReserveNaming {
    /// `reserve_<coordinate>` (control `/forceset/reserve_<coordinate>`).
    #[default]
    Short,
    /// Moco's `reserve_<coordinate path>` with `/` → `_`: `reserve_jointset_knee_r_knee_angle_r`.
    Moco,
}

/// Reserve actuators: one ideal coordinate actuator per selected coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Reserves {
    /// Coordinates; [`Selection::All`] leaves out locked coordinates (as Moco's
    /// `createReserveActuators` leaves out constrained ones).
    pub coordinates: Selection,
    /// F_opt (N·m or N per unit control), > 0.
    pub optimal_force: f64,
    /// Control bounds (default unbounded, as Moco without `bound`).
    pub control_bounds: (f64, f64),
    /// Leave coordinates that already have an actuator alone (Moco's default is `true`;
    /// here the default is `false`: every selected coordinate gets a reserve).
    pub skip_existing: bool,
    /// Naming scheme.
    pub naming: ReserveNaming,
}

impl Reserves {
    /// Unbounded reserves of `optimal_force` on `coordinates`, short names.
    pub fn new(coordinates: Selection, optimal_force: f64) -> Self {
        Self {
            coordinates,
            optimal_force,
            control_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            skip_existing: false,
            naming: ReserveNaming::Short,
        }
    }
}

/// One edit of a [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub enum ModelEdit {
    /// Remove muscles with their paths.
    RemoveMuscles {
        /// Which.
        muscles: Selection,
    },
    /// Add reserve actuators.
    AddReserves(Reserves),
    /// Remove a coordinate from the state, fixed at `value` (rad or m; `None`: its default).
    WeldCoordinate {
        /// Coordinate name.
        coordinate: String,
        /// Fixed value.
        value: Option<f64>,
    },
    /// Change the muscle model, tendon or curve options of muscles.
    ReplaceMuscles(MuscleReplacement),
    /// Multiply F0 of muscles by `factor` (> 0).
    ScaleMaxIsometricForce {
        /// Which.
        muscles: Selection,
        /// Factor.
        factor: f64,
    },
}

impl ModelEdit {
    /// Short kebab-case name (the problem files' `kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            ModelEdit::RemoveMuscles { .. } => "remove-muscles",
            ModelEdit::AddReserves(_) => "add-reserves",
            ModelEdit::WeldCoordinate { .. } => "weld",
            ModelEdit::ReplaceMuscles(_) => "replace-muscles",
            ModelEdit::ScaleMaxIsometricForce { .. } => "scale-max-isometric-force",
        }
    }

    /// Apply to `model`; returns notes on side effects (e.g. actuators dropped with a welded
    /// coordinate), also appended to `model.warnings`. On error `model` is unchanged.
    pub fn apply(&self, model: &mut Model) -> Result<Vec<String>, EditError> {
        let mut notes = Vec::new();
        let edited = match self {
            ModelEdit::RemoveMuscles { muscles } => muscles::remove(model, muscles)?,
            ModelEdit::AddReserves(r) => add_reserves(model, r)?,
            ModelEdit::WeldCoordinate { coordinate, value } => {
                weld::weld(model, coordinate, *value, &mut notes)?
            }
            ModelEdit::ReplaceMuscles(r) => muscles::replace(model, r)?,
            ModelEdit::ScaleMaxIsometricForce { muscles, factor } => {
                muscles::scale_max_isometric_force(model, muscles, *factor)?
            }
        };
        *model = edited;
        model.warnings.extend(notes.iter().cloned());
        Ok(notes)
    }
}

fn add_reserves(model: &Model, r: &Reserves) -> Result<Model, EditError> {
    let (lo, hi) = r.control_bounds;
    if !(r.optimal_force > 0.0 && r.optimal_force.is_finite()) {
        return Err(EditError::Invalid {
            message: format!("optimal_force must be > 0 (got {})", r.optimal_force),
        });
    }
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Err(EditError::Invalid {
            message: format!("control_bounds [{lo}, {hi}]: lower > upper"),
        });
    }
    let sk = &model.skeleton;
    let names: Vec<&str> = sk.coordinates().iter().map(|c| c.name.as_str()).collect();
    let mut selected = r.coordinates.resolve(&names, "coordinate")?;
    if r.coordinates == Selection::All {
        selected.retain(|&i| !sk.coordinates()[i].locked);
    }
    let mut out = model.clone();
    for i in selected {
        let has = out.actuators.iter().any(|a| a.coordinate == i);
        if has && r.skip_existing {
            continue;
        }
        let name = match r.naming {
            ReserveNaming::Short => format!("reserve_{}", names[i]),
            ReserveNaming::Moco => format!("reserve_jointset_{}_{}", joint_of(model, i), names[i]),
        };
        if out.actuators.iter().any(|a| a.name == name) {
            return Err(EditError::DuplicateActuator { name });
        }
        out.actuators.push(CoordinateActuator {
            name,
            coordinate: i,
            optimal_force: r.optimal_force,
            control_bounds: (lo, hi),
        });
    }
    Ok(out)
}

/// Name of the joint owning velocity index `v`.
pub(crate) fn joint_of(model: &Model, v: usize) -> &str {
    let sk = &model.skeleton;
    let b = (1..sk.n_bodies())
        .find(|&b| {
            let (_, _, vs, nv) = sk.joint_range(b);
            (vs..vs + nv).contains(&v)
        })
        .expect("every coordinate belongs to a joint");
    sk.joint_name(b)
}
