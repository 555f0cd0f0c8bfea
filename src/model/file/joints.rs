//! `[[joint]]` → [`Joint`]: kind, frames (translation + XYZ Euler angles or a rotation
//! matrix), coordinates (SI or `_deg`), custom-joint transform axes and their functions.

use super::build::angle;
use super::schema::{AxisSpec, CoordSpec, FrameSpec, FunctionSpec, JointSpec, JointType};
use super::{Ctx, ModelFileError};
use crate::model::function::{Function, FunctionError};
use crate::model::skeleton::{
    Coordinate, Joint, JointKind, Offset, SpatialTransform, TransformAxis,
};
use crate::model::MotionType;
use nalgebra::{Matrix3, Vector3};
use std::ops::Range;

type R<T> = Result<T, ModelFileError>;

fn frame(ctx: &Ctx, span: &Range<usize>, what: &str, f: &Option<FrameSpec>) -> R<Offset> {
    let Some(f) = f else {
        return Ok(Offset::default());
    };
    let t = Vector3::from(f.translation);
    let euler = angle(ctx, span, what, f.orientation, f.orientation_deg, true)?;
    match (euler, f.rotation) {
        (Some(_), Some(_)) => Err(ctx.at(
            span,
            format!("{what}: give orientation or rotation, not both"),
        )),
        (Some(e), None) => Ok(Offset::from_xyz_euler(t, Vector3::from(e))),
        (None, Some(r)) => Ok(Offset {
            rotation: Matrix3::from_fn(|i, j| r[i][j]),
            translation: t,
        }),
        (None, None) => Ok(Offset::at(t)),
    }
}

/// Build a function (errors as messages).
pub(crate) fn function(f: &FunctionSpec) -> Result<Function, FunctionError> {
    Ok(match f {
        FunctionSpec::Constant { value } => Function::Constant(*value),
        FunctionSpec::Linear { slope, intercept } => Function::Linear {
            slope: *slope,
            intercept: *intercept,
        },
        FunctionSpec::Spline { x, y } => Function::spline(x, y)?,
        FunctionSpec::PiecewiseLinear { x, y } => Function::piecewise_linear(x, y)?,
        FunctionSpec::Polynomial { coefficients } => Function::polynomial(coefficients)?,
        FunctionSpec::Multiplier {
            scale,
            function: inner,
        } => Function::multiplier(function(inner)?, *scale),
    })
}

/// Joint kind and the motion type of each coordinate.
fn kind(ctx: &Ctx, j: &JointSpec) -> R<(JointKind, Vec<MotionType>)> {
    use MotionType::{Rotational as Ro, Translational as Tr};
    Ok(match j.kind {
        JointType::Weld => (JointKind::Weld, vec![]),
        JointType::Pin => (
            JointKind::Pin {
                axis: Vector3::from(j.axis.unwrap_or([0.0, 0.0, 1.0])),
            },
            vec![Ro],
        ),
        JointType::Slider => (
            JointKind::Slider {
                axis: Vector3::from(j.axis.unwrap_or([1.0, 0.0, 0.0])),
            },
            vec![Tr],
        ),
        JointType::Planar => (JointKind::Planar, vec![Ro, Tr, Tr]),
        JointType::Universal => {
            let a = j.axes.unwrap_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
            (
                JointKind::Universal {
                    axis1: Vector3::from(a[0]),
                    axis2: Vector3::from(a[1]),
                },
                vec![Ro, Ro],
            )
        }
        JointType::Ball => (JointKind::Ball, vec![Ro; 3]),
        JointType::Free => (JointKind::Free, vec![Ro, Ro, Ro, Tr, Tr, Tr]),
        JointType::Custom => custom(ctx, j)?,
    })
}

/// Build one joint (not yet checked by the skeleton builder).
pub(super) fn joint(ctx: &Ctx, j: &JointSpec) -> R<(Joint, Vec<MotionType>)> {
    let name = j.name.get_ref();
    let span = j.name.span();
    let (kind, motion) = kind(ctx, j)?;
    let axis_ok = match j.kind {
        JointType::Pin | JointType::Slider => j.axes.is_none(),
        JointType::Universal => j.axis.is_none(),
        _ => j.axis.is_none() && j.axes.is_none(),
    };
    let transforms_ok =
        j.kind == JointType::Custom || (j.rotations.is_empty() && j.translations.is_empty());
    if !axis_ok || !transforms_ok {
        return Err(ctx.at(
            &span,
            format!(
                "joint '{name}': axis/axes/rotations/translations do not apply to a {:?} joint",
                j.kind
            ),
        ));
    }
    if j.coordinates.len() != motion.len() {
        return Err(ctx.at(
            &span,
            format!(
                "joint '{name}': a {:?} joint needs {} coordinates, got {}",
                j.kind,
                motion.len(),
                j.coordinates.len()
            ),
        ));
    }
    let mut coords = Vec::new();
    for (c, m) in j.coordinates.iter().zip(&motion) {
        coords.push(coordinate(ctx, c, *m == MotionType::Rotational)?);
    }
    let parent = frame(
        ctx,
        &span,
        &format!("joint '{name}' parent_frame"),
        &j.parent_frame,
    )?;
    let child = frame(
        ctx,
        &span,
        &format!("joint '{name}' child_frame"),
        &j.child_frame,
    )?;
    let joint = Joint::new(name, j.parent.get_ref(), kind, coords)
        .in_parent(parent)
        .in_child(child);
    Ok((joint, motion))
}

fn coordinate(ctx: &Ctx, c: &CoordSpec, rotational: bool) -> R<Coordinate> {
    let span = c.name.span();
    let what = format!("coordinate '{}'", c.name.get_ref());
    let range = angle(ctx, &span, &what, c.range, c.range_deg, rotational)?
        .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    let default = angle(
        ctx,
        &span,
        &what,
        c.default.map(|d| [d]),
        c.default_deg.map(|d| [d]),
        rotational,
    )?
    .map_or(0.0, |d| d[0]);
    if range[0].is_nan() || range[1].is_nan() || range[0] > range[1] || default.is_nan() {
        return Err(ctx.at(
            &span,
            format!(
                "{what}: need range min <= max and a finite default (got {range:?}, {default})"
            ),
        ));
    }
    Ok(Coordinate {
        name: c.name.get_ref().clone(),
        default_value: default,
        range: (range[0], range[1]),
        locked: c.locked,
        clamped: c.clamped,
    })
}

fn custom(ctx: &Ctx, j: &JointSpec) -> R<(JointKind, Vec<MotionType>)> {
    let name = j.name.get_ref();
    if j.rotations.len() > 3 || j.translations.len() > 3 {
        return Err(ctx.at(
            &j.name.span(),
            format!("joint '{name}': at most 3 rotations and 3 translations"),
        ));
    }
    let mut t = SpatialTransform::zero();
    let mut rotational = vec![false; j.coordinates.len()];
    let mut used = vec![false; j.coordinates.len()];
    for (k, a) in j.rotations.iter().chain(&j.translations).enumerate() {
        let ta = transform_axis(ctx, j, a)?;
        if let Some(c) = ta.coordinate {
            used[c] = true;
            rotational[c] |= k < j.rotations.len();
        }
        if k < j.rotations.len() {
            t.rotations[k] = ta;
        } else {
            t.translations[k - j.rotations.len()] = ta;
        }
    }
    if let Some(c) = used.iter().position(|u| !u) {
        return Err(ctx.at(
            &j.coordinates[c].name.span(),
            format!(
                "joint '{name}': coordinate '{}' drives no axis",
                j.coordinates[c].name.get_ref()
            ),
        ));
    }
    let motion = rotational
        .iter()
        .map(|&r| {
            if r {
                MotionType::Rotational
            } else {
                MotionType::Translational
            }
        })
        .collect();
    Ok((JointKind::Custom(t), motion))
}

fn transform_axis(ctx: &Ctx, j: &JointSpec, a: &AxisSpec) -> R<TransformAxis> {
    let name = j.name.get_ref();
    let coordinate = match &a.coordinate {
        None => None,
        Some(c) => Some(
            j.coordinates
                .iter()
                .position(|x| x.name.get_ref() == c.get_ref())
                .ok_or_else(|| {
                    ctx.at(
                        &c.span(),
                        format!(
                            "joint '{name}': coordinate '{}' is not one of the joint's",
                            c.get_ref()
                        ),
                    )
                })?,
        ),
    };
    let function = match &a.function {
        Some(f) => {
            function(f).map_err(|e| ctx.at(&j.name.span(), format!("joint '{name}': {e}")))?
        }
        None if coordinate.is_some() => Function::identity(),
        None => Function::Constant(0.0),
    };
    Ok(TransformAxis {
        axis: Vector3::from(a.axis),
        coordinate,
        function,
    })
}
