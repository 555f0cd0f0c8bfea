//! Serde structs of the model file, one per TOML table (see the format reference in
//! [`super`]). Every table rejects unknown keys. Names and references are [`Spanned`] so
//! errors found after parsing still point at a line and column.

pub use super::schema_forces::*;
use serde::Deserialize;
use toml::Spanned;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// `[model]`.
    pub model: Header,
    /// `[[body]]`.
    #[serde(default)]
    pub body: Vec<BodySpec>,
    /// `[[joint]]`.
    #[serde(default)]
    pub joint: Vec<JointSpec>,
    /// `[[muscle]]`.
    #[serde(default)]
    pub muscle: Vec<MuscleSpec>,
    /// `[[actuator]]`.
    #[serde(default)]
    pub actuator: Vec<ActuatorSpec>,
    /// `[[ground]]`.
    #[serde(default)]
    pub ground: Vec<GroundSpec>,
    /// `[[contact]]`.
    #[serde(default)]
    pub contact: Vec<ContactSpec>,
    /// `[[limit]]`.
    #[serde(default)]
    pub limit: Vec<LimitSpec>,
}

/// `[model]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Model name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Gravity in ground (m/s²).
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Default subject for `anthropometry` bodies.
    pub subject: Option<SubjectSpec>,
}

fn default_gravity() -> [f64; 3] {
    [0.0, -9.80665, 0.0]
}

/// Subject of the de Leva regression.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct SubjectSpec {
    /// Body mass (kg).
    pub body_mass: f64,
    /// Stature (m).
    pub height: f64,
    /// Reference sample.
    pub sex: SexSpec,
}

/// de Leva reference sample.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub enum SexSpec {
    /// Males.
    Male,
    /// Females.
    Female,
}

/// de Leva segment names.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum SegmentSpec {
    Head,
    Trunk,
    UpperTrunk,
    MiddleTrunk,
    LowerTrunk,
    UpperArm,
    Forearm,
    Hand,
    Thigh,
    Shank,
    Foot,
}

/// Which endpoint of a segment sits at `at`.
#[derive(Debug, Deserialize, Clone, Copy, Default, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum EndSpec {
    /// Proximal / cranial endpoint (de Leva's reference end for the COM).
    #[default]
    Proximal,
    /// Distal / caudal endpoint.
    Distal,
}

/// Body-frame axis along which a segment extends from its `origin` end.
#[derive(Debug, Deserialize, Clone, Copy, Default, PartialEq)]
#[allow(missing_docs)]
pub enum DirectionSpec {
    #[serde(rename = "+x")]
    PlusX,
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+y")]
    PlusY,
    #[default]
    #[serde(rename = "-y")]
    MinusY,
}

/// One de Leva segment placed in a body frame.
#[derive(Debug, Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Segment.
    pub segment: SegmentSpec,
    /// Body mass (kg); default `[model.subject]`.
    pub body_mass: Option<f64>,
    /// Stature (m); default `[model.subject]`.
    pub height: Option<f64>,
    /// Sample; default `[model.subject]`.
    pub sex: Option<SexSpec>,
    /// Which end of the segment is at `at` (default proximal).
    #[serde(default)]
    pub origin: EndSpec,
    /// Direction from that end to the other one (default "-y").
    #[serde(default)]
    pub direction: DirectionSpec,
    /// Position of the `origin` end in the body frame (m).
    #[serde(default)]
    pub at: [f64; 3],
}

/// `[[body]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: Spanned<String>,
    /// Mass (kg).
    pub mass: Option<f64>,
    /// Centre of mass in the body frame (m).
    pub com: Option<[f64; 3]>,
    /// Inertia about the COM, `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` (kg·m²).
    pub inertia: Option<[f64; 6]>,
    /// One de Leva segment.
    pub anthropometry: Option<PartSpec>,
    /// Several de Leva segments lumped (parallel-axis theorem).
    pub composite: Option<Vec<PartSpec>>,
}

/// A fixed frame on a body.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Origin (m).
    #[serde(default)]
    pub translation: [f64; 3],
    /// Body-fixed X-Y-Z Euler angles (rad).
    pub orientation: Option<[f64; 3]>,
    /// Same in degrees.
    pub orientation_deg: Option<[f64; 3]>,
    /// Rotation matrix, rows (columns are the frame axes in the body).
    pub rotation: Option<[[f64; 3]; 3]>,
}

/// Joint types.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum JointType {
    Weld,
    Pin,
    Slider,
    Planar,
    Universal,
    Ball,
    Free,
    Custom,
}

/// A coordinate of a joint.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordSpec {
    /// Unique name.
    pub name: Spanned<String>,
    /// Range (rad or m).
    pub range: Option<[f64; 2]>,
    /// Range (deg, rotational only).
    pub range_deg: Option<[f64; 2]>,
    /// Default value (rad or m).
    pub default: Option<f64>,
    /// Default value (deg).
    pub default_deg: Option<f64>,
    /// Locked.
    #[serde(default)]
    pub locked: bool,
    /// Clamped to the range.
    #[serde(default)]
    pub clamped: bool,
}

/// A custom-joint transform axis.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Direction (normalised).
    pub axis: [f64; 3],
    /// Driving coordinate (one of the joint's); none = constant.
    pub coordinate: Option<Spanned<String>>,
    /// Angle/displacement as a function of the coordinate (default identity, or 0 if constant).
    pub function: Option<FunctionSpec>,
}

/// `[[joint]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name.
    pub name: Spanned<String>,
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Parent body ("ground" allowed).
    pub parent: Spanned<String>,
    /// Child body.
    pub child: Spanned<String>,
    /// Joint frame in the parent.
    pub parent_frame: Option<FrameSpec>,
    /// Joint frame in the child.
    pub child_frame: Option<FrameSpec>,
    /// Pin/slider axis (default z for pin, x for slider).
    pub axis: Option<[f64; 3]>,
    /// Universal axes (default x then y).
    pub axes: Option<[[f64; 3]; 2]>,
    /// Coordinates in joint order.
    #[serde(default)]
    pub coordinates: Vec<CoordSpec>,
    /// Custom: up to three rotation axes.
    #[serde(default)]
    pub rotations: Vec<AxisSpec>,
    /// Custom: up to three translation axes.
    #[serde(default)]
    pub translations: Vec<AxisSpec>,
}

/// A scalar function of one coordinate.
#[derive(Debug, Deserialize, Clone)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
#[allow(missing_docs)]
pub enum FunctionSpec {
    Constant {
        value: f64,
    },
    Linear {
        slope: f64,
        #[serde(default)]
        intercept: f64,
    },
    Spline {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    PiecewiseLinear {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    Polynomial {
        coefficients: Vec<f64>,
    },
    Multiplier {
        scale: f64,
        function: Box<FunctionSpec>,
    },
}
