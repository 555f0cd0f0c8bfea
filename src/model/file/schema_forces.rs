//! Serde structs of the force tables: `[[muscle]]` (with curves and path points),
//! `[[actuator]]`, `[[ground]]`, `[[contact]]`, `[[limit]]`.

use super::schema::FunctionSpec;
use serde::Deserialize;
use toml::Spanned;

/// Muscle curve families.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum MuscleModelSpec {
    DegrooteFregly,
    Thelen,
}

/// Tendon models.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum TendonSpec {
    Rigid,
    Compliant,
    CompliantFiberLength,
}

/// Activation laws.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ActivationSpec {
    Smooth,
    Piecewise,
    None,
}

/// Damping inversion choice.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum InversionSpec {
    #[default]
    Opensim,
    Exact,
}

/// Curve parameters (which keys apply depends on the muscle model).
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct CurvesSpec {
    pub active_force_width_scale: Option<f64>,
    pub passive_fiber_strain_at_one_norm_force: Option<f64>,
    pub tendon_stiffness: Option<f64>,
    pub tendon_strain_at_one_norm_force: Option<f64>,
    pub ignore_passive_fiber_force: Option<bool>,
    pub gamma: Option<f64>,
    pub af: Option<f64>,
    pub flen: Option<f64>,
    pub kpe: Option<f64>,
    pub e0: Option<f64>,
    pub tendon_shape: Option<f64>,
}

/// One coordinate-driven location component.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingSpec {
    /// Driving coordinate (may be omitted for a constant function).
    pub coordinate: Option<Spanned<String>>,
    /// Location component (m) as a function of the coordinate.
    pub function: FunctionSpec,
}

/// A path point.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Body it is fixed in.
    pub body: Spanned<String>,
    /// Location (m, body frame).
    pub location: Option<[f64; 3]>,
    /// Conditional: coordinate.
    pub coordinate: Option<Spanned<String>>,
    /// Conditional: active range (coordinate units).
    pub range: Option<[f64; 2]>,
    /// Conditional: active range (deg).
    pub range_deg: Option<[f64; 2]>,
    /// Moving: x, y, z components.
    pub moving: Option<[MovingSpec; 3]>,
}

/// `[[muscle]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Unique name.
    pub name: Spanned<String>,
    /// Curve family.
    pub model: MuscleModelSpec,
    /// F0 (N).
    pub max_isometric_force: f64,
    /// ℓ0 (m).
    pub optimal_fiber_length: f64,
    /// ℓTs (m).
    pub tendon_slack_length: f64,
    /// α0 (rad).
    pub pennation_angle: Option<f64>,
    /// α0 (deg).
    pub pennation_angle_deg: Option<f64>,
    /// vmax (ℓ0/s).
    #[serde(default = "ten")]
    pub max_contraction_velocity: f64,
    /// Fiber damping β.
    #[serde(default)]
    pub fiber_damping: f64,
    /// How explicit forms invert f_V with damping.
    #[serde(default)]
    pub damping_inversion: InversionSpec,
    /// Tendon model (default compliant).
    pub tendon: Option<TendonSpec>,
    /// τ_act (s).
    pub activation_time_constant: Option<f64>,
    /// τ_deact (s).
    pub deactivation_time_constant: Option<f64>,
    /// Activation law.
    pub activation: Option<ActivationSpec>,
    /// Smoothing b of the smooth law.
    pub activation_smoothing: Option<f64>,
    /// `[min, max]` excitation.
    pub excitation_bounds: Option<[f64; 2]>,
    /// Curve parameters.
    #[serde(default)]
    pub curves: CurvesSpec,
    /// Path points, origin first.
    pub path: Vec<PointSpec>,
}

fn ten() -> f64 {
    10.0
}

/// `[[actuator]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Unique name.
    pub name: Spanned<String>,
    /// Coordinate.
    pub coordinate: Spanned<String>,
    /// Force per unit control (N·m or N).
    pub optimal_force: f64,
    /// Control bounds (default unbounded).
    pub control_bounds: Option<[f64; 2]>,
}

/// `[[ground]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// Name.
    pub name: Spanned<String>,
    /// A point on the plane (m).
    #[serde(default)]
    pub point: [f64; 3],
    /// Outward normal.
    #[serde(default = "up")]
    pub normal: [f64; 3],
}

fn up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// `[[contact]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ContactSpec {
    pub name: Spanned<String>,
    pub body: Spanned<String>,
    pub center: [f64; 3],
    pub radius: f64,
    pub ground: Option<Spanned<String>>,
    pub stiffness: Option<f64>,
    pub dissipation: Option<f64>,
    pub static_friction: Option<f64>,
    pub dynamic_friction: Option<f64>,
    pub viscous_friction: Option<f64>,
    pub transition_velocity: Option<f64>,
    pub constant_contact_force: Option<f64>,
    pub hertz_smoothing: Option<f64>,
    pub hunt_crossley_smoothing: Option<f64>,
}

/// `[[limit]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct LimitSpec {
    pub coordinate: Spanned<String>,
    pub upper_limit: Option<f64>,
    pub upper_limit_deg: Option<f64>,
    pub lower_limit: Option<f64>,
    pub lower_limit_deg: Option<f64>,
    pub upper_stiffness: f64,
    pub lower_stiffness: f64,
    #[serde(default)]
    pub damping: f64,
    pub transition: Option<f64>,
    pub transition_deg: Option<f64>,
}
