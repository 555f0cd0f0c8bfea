//! sinew's own model files (TOML): load into the same [`Model`] the `.osim` importer builds,
//! and write any [`Model`] back ([`write()`]), so `sinew model convert in.osim out.toml` gives a
//! file that loads to the same numbers.
//!
//! Units are SI everywhere: kg, m, s, N, rad. Angles may instead be given in degrees through a
//! key of the same name ending in `_deg` (`range_deg`, `default_deg`, `pennation_angle_deg`,
//! `orientation_deg`, `upper_limit_deg`, ...); giving both forms is an error, and `_deg` keys
//! are only accepted where the quantity is an angle (rotational coordinates). Stiffness and
//! damping of soft limits are always per radian. The writer uses radians only.
//!
//! ```toml
//! [model]
//! name = "example"
//! gravity = [0.0, -9.80665, 0.0]                # m/s², ground frame (x forward, y up, z right)
//! subject = { body_mass = 75.0, height = 1.8, sex = "male" }   # default for anthropometry
//!
//! [[body]]                                      # explicit inertial properties ...
//! name = "pelvis"
//! mass = 11.8                                   # kg
//! com = [0.0, 0.1, 0.0]                         # m, body frame
//! inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]      # Ixx Iyy Izz Ixy Ixz Iyz about the COM, kg·m²
//! [[body]]                                      # ... or de Leva (1996) regression
//! name = "femur_r"
//! anthropometry = { segment = "thigh" }         # origin = "proximal"|"distal", direction = "-y"|"+y"|"+x"|"-x", at = [m]
//! # composite = [{ segment = "head", ... }, ...]  # several segments lumped (parallel axes)
//!
//! [[joint]]                                     # weld | pin | slider | planar | universal | ball | free | custom
//! name = "hip_r"
//! type = "pin"
//! parent = "pelvis"                             # "ground" is the ground
//! child = "femur_r"
//! axis = [0.0, 0.0, 1.0]                        # pin (default z) / slider (default x); universal: axes = [a1, a2]
//! parent_frame = { translation = [0.0, 0.0, 0.08] }     # + orientation (XYZ body-fixed, rad) | orientation_deg | rotation (rows)
//! coordinates = [{ name = "hip_flexion_r", range_deg = [-30.0, 120.0], default = 0.0, locked = false, clamped = false }]
//! # custom: rotations = [{ axis = [0,0,1], coordinate = "knee_angle_r", function = { type = "spline", x = [...], y = [...] } }, ...]
//! #         translations = [...]   (functions: constant, linear, spline, piecewise-linear, polynomial, multiplier)
//!
//! [[muscle]]
//! name = "soleus_r"
//! model = "degroote-fregly"                     # or "thelen"
//! max_isometric_force = 3549.0                  # N
//! optimal_fiber_length = 0.05                   # m
//! tendon_slack_length = 0.25                    # m
//! pennation_angle_deg = 25.0                    # or pennation_angle (rad)
//! max_contraction_velocity = 10.0               # ℓ0/s (default 10)
//! tendon = "rigid"                              # "compliant" (default, state f̃T) | "compliant-fiber-length"
//! activation_time_constant = 0.015              # s (default 0.015); deactivation_time_constant (0.060)
//! # activation = "smooth"|"piecewise"|"none", activation_smoothing = 0.1, excitation_bounds = [0, 1]
//! # fiber_damping = 0.0, damping_inversion = "opensim"|"exact"
//! curves = { tendon_strain_at_one_norm_force = 0.049 }  # or tendon_stiffness (kT); active_force_width_scale,
//! #   passive_fiber_strain_at_one_norm_force, ignore_passive_fiber_force; Thelen: gamma af flen kpe e0 tendon_shape
//! path = [
//!   { body = "tibia_r", location = [0.0, -0.1, 0.0] },
//!   { body = "tibia_r", location = [0.0, -0.3, 0.0], coordinate = "knee_angle_r", range_deg = [-120.0, -10.0] },
//!   { body = "calcn_r", moving = [{ coordinate = "ankle_angle_r", function = { type = "linear", slope = 0.01 } },
//!                                 { function = { type = "constant", value = 0.03 } }, { function = { type = "constant", value = 0.0 } }] },
//! ]
//!
//! [[actuator]]                                  # ideal coordinate actuator: τ = optimal_force · u
//! name = "lumbarAct"
//! coordinate = "lumbar"
//! optimal_force = 150.0
//! control_bounds = [-1.0, 1.0]                  # default [-inf, inf]
//!
//! [[ground]]                                    # contact half-space (default: y = 0, normal +y)
//! name = "floor"
//! point = [0.0, 0.0, 0.0]
//! normal = [0.0, 1.0, 0.0]
//! [[contact]]                                   # SmoothSphereHalfSpaceForce
//! name = "heel_r"
//! body = "calcn_r"
//! center = [0.03, 0.01, 0.0]
//! radius = 0.035
//! stiffness = 3.0674e6                          # N/m²; defaults: ContactParameters::default()
//! # ground = "floor", dissipation, static/dynamic/viscous_friction, transition_velocity, ...
//!
//! [[limit]]                                     # soft coordinate limit (CoordinateLimitForce)
//! coordinate = "knee_angle_r"
//! upper_limit_deg = 5.0
//! lower_limit_deg = -120.0
//! upper_stiffness = 500.0                       # N·m/rad
//! lower_stiffness = 500.0
//! damping = 0.5                                 # N·m·s/rad, only beyond the limits
//! transition_deg = 5.0
//! ```
//!
//! Bodies must each be the child of exactly one joint; joints may be listed in any order.
//! Motion types: pin, planar rz, universal, ball, and custom coordinates driving a rotation
//! axis are rotational; everything else is translational. Path-point coordinates index `q`.

mod bodies;
mod build;
mod forces;
mod joints;
mod muscles;
mod schema;
mod schema_forces;
#[cfg(test)]
mod tests;
mod write;

pub use schema::ModelFile;
pub use write::{to_toml, write};

use crate::model::Model;
use crate::spec::diagnostics::line_col;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Why a model file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Syntax, unknown key, wrong type, bad value or unknown name at a place in the file.
    #[error("{path}:{line}:{col}: {message}")]
    At {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong, naming the item.
        message: String,
    },
    /// A problem of the model as a whole.
    #[error("{path}: {message}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Read and build a model file.
pub fn load(path: impl AsRef<Path>) -> Result<Model, ModelFileError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| ModelFileError::Io {
        path: path.into(),
        source,
    })?;
    parse(&text, path)
}

/// Build a model from TOML text (`path` labels messages).
pub fn parse(text: &str, path: &Path) -> Result<Model, ModelFileError> {
    let ctx = Ctx { text, path };
    let file: ModelFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        ctx.at(&span, explain(e.message(), text, span.start))
    })?;
    build::build(&ctx, &file)
}

/// Text and path, to turn spans into `file:line:col` errors.
pub(crate) struct Ctx<'a> {
    pub text: &'a str,
    pub path: &'a Path,
}

impl Ctx<'_> {
    /// Error at a byte span.
    pub fn at(&self, span: &Range<usize>, message: impl Into<String>) -> ModelFileError {
        let (line, col) = line_col(self.text, span.start);
        ModelFileError::At {
            path: self.path.into(),
            line,
            col,
            message: message.into(),
        }
    }

    /// Whole-model error.
    pub fn invalid(&self, message: impl Into<String>) -> ModelFileError {
        ModelFileError::Invalid {
            path: self.path.into(),
            message: message.into(),
        }
    }
}

/// The `[table]` / `[[array]] 'name'` an offset lies in, for messages.
fn table_at(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let Some((pos, header)) = before
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .chain([0])
        .filter_map(|i| {
            let l = before[i..].lines().next()?.trim();
            l.starts_with('[').then(|| (i, l.to_string()))
        })
        .max_by_key(|(i, _)| *i)
    else {
        return "the top level".into();
    };
    let header = header.split('#').next().unwrap_or("").trim().to_string();
    let name = text[pos..]
        .lines()
        .skip(1)
        .take_while(|l| !l.trim_start().starts_with('['))
        .find_map(|l| {
            let (k, v) = l.split_once('=')?;
            (k.trim() == "name").then(|| v.trim().trim_matches(['"', '\'']).to_string())
        });
    match name {
        Some(n) if header.starts_with("[[") => format!("{header} '{n}'"),
        _ => header,
    }
}

/// Rewrite serde's "unknown field `x`, expected one of `a`, `b`" as "unknown key 'x' in
/// [table] (did you mean 'a'?)"; other messages pass through, prefixed by the table.
fn explain(message: &str, text: &str, offset: usize) -> String {
    let table = table_at(text, offset);
    crate::spec::diagnostics::unknown_key(message, &table)
        .unwrap_or_else(|| format!("in {table}: {}", message.trim()))
}
