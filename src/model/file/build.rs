//! Model file → skeleton: bodies (explicit or de Leva), joints of every kind, coordinates and
//! motion types; then [`super::forces`] adds muscles, actuators, contacts and limits.

use super::schema::{
    AxisSpec, BodySpec, CoordSpec, DirectionSpec, EndSpec, FrameSpec, FunctionSpec, JointSpec,
    JointType, ModelFile, PartSpec, SegmentSpec, SexSpec, SubjectSpec,
};
use super::{Ctx, ModelFileError};
use crate::model::function::{Function, FunctionError};
use crate::model::skeleton::anthropometry::{segment_properties, Segment, Sex};
use crate::model::skeleton::{
    Body, Coordinate, Joint, JointKind, Offset, Skeleton, SkeletonError, SpatialTransform,
    TransformAxis,
};
use crate::model::{Model, MotionType};
use nalgebra::{Matrix3, Vector3};
use std::ops::Range;

type R<T> = Result<T, ModelFileError>;

/// Build the whole model.
pub(crate) fn build(ctx: &Ctx, f: &ModelFile) -> R<Model> {
    let mut warnings = Vec::new();
    let (skeleton, motion_types) = skeleton(ctx, f, &mut warnings)?;
    let forces = super::forces::forces(ctx, f, &skeleton, &motion_types)?;
    Ok(Model {
        name: f.model.name.clone(),
        skeleton,
        motion_types,
        muscles: forces.muscles,
        paths: forces.paths,
        actuators: forces.actuators,
        contacts: forces.contacts,
        limits: forces.limits,
        warnings,
    })
}

/// One value given either in radians/SI (`si`) or in degrees (`deg`), never both.
pub(crate) fn angle<const N: usize>(
    ctx: &Ctx,
    span: &Range<usize>,
    what: &str,
    si: Option<[f64; N]>,
    deg: Option<[f64; N]>,
    rotational: bool,
) -> R<Option<[f64; N]>> {
    match (si, deg) {
        (Some(_), Some(_)) => Err(ctx.at(
            span,
            format!("{what}: give either the value or its _deg form, not both"),
        )),
        (_, Some(_)) if !rotational => Err(ctx.at(
            span,
            format!("{what}: _deg given for a translational coordinate"),
        )),
        (_, Some(d)) => Ok(Some(d.map(f64::to_radians))),
        (s, None) => Ok(s),
    }
}

fn skeleton(
    ctx: &Ctx,
    f: &ModelFile,
    warnings: &mut Vec<String>,
) -> R<(Skeleton, Vec<MotionType>)> {
    let mut bodies = Vec::new();
    for b in &f.body {
        bodies.push(body(ctx, b, f.model.subject, warnings)?);
    }
    let order = topological(ctx, f)?;
    let mut builder = Skeleton::builder();
    builder.gravity(Vector3::from(f.model.gravity));
    let mut motion = Vec::new();
    for (bi, ji) in order {
        let (j, m) = joint(ctx, &f.joint[ji])?;
        if bodies[bi].mass == 0.0 && j.kind != JointKind::Weld {
            warnings.push(format!(
                "body '{}' has no mass but moves on joint '{}' (singular mass matrix?)",
                bodies[bi].name, j.name
            ));
        }
        builder.add_body(bodies[bi].clone(), j);
        motion.extend(m);
    }
    let skel = builder.build().map_err(|e| skeleton_error(ctx, f, e))?;
    Ok((skel, motion))
}

/// Point a skeleton error at the item it names.
fn skeleton_error(ctx: &Ctx, f: &ModelFile, e: SkeletonError) -> ModelFileError {
    let name = match &e {
        SkeletonError::DuplicateName { name, .. } => name.clone(),
        SkeletonError::UnknownParent { joint, .. } | SkeletonError::InvalidJoint { joint, .. } => {
            joint.clone()
        }
        SkeletonError::InvalidInertia { body, .. } => body.clone(),
        SkeletonError::SingularMassMatrix { coordinate, .. } => coordinate.clone(),
    };
    let spans = f
        .body
        .iter()
        .map(|b| &b.name)
        .chain(f.joint.iter().map(|j| &j.name))
        .chain(
            f.joint
                .iter()
                .flat_map(|j| j.coordinates.iter().map(|c| &c.name)),
        );
    match spans.filter(|s| *s.get_ref() == name).last() {
        Some(s) => ctx.at(&s.span(), e.to_string()),
        None => ctx.invalid(e.to_string()),
    }
}

/// (body index, joint index) pairs, parents first, keeping the file order where possible.
fn topological(ctx: &Ctx, f: &ModelFile) -> R<Vec<(usize, usize)>> {
    let body_of = |n: &str| f.body.iter().position(|b| b.name.get_ref() == n);
    let mut joint_of = vec![None; f.body.len()];
    for (k, j) in f.joint.iter().enumerate() {
        let c = j.child.get_ref();
        if c == "ground" {
            return Err(ctx.at(
                &j.child.span(),
                format!(
                    "joint '{}': the child cannot be the ground",
                    j.name.get_ref()
                ),
            ));
        }
        let bi = body_of(c).ok_or_else(|| {
            ctx.at(
                &j.child.span(),
                format!("joint '{}': unknown child body '{c}'", j.name.get_ref()),
            )
        })?;
        if joint_of[bi].replace(k).is_some() {
            return Err(ctx.at(&j.child.span(), format!("joint '{}': body '{c}' is already the child of another joint (closed loops are not supported)", j.name.get_ref())));
        }
        let p = j.parent.get_ref();
        if p != "ground" && body_of(p).is_none() {
            return Err(ctx.at(
                &j.parent.span(),
                format!("joint '{}': unknown parent body '{p}'", j.name.get_ref()),
            ));
        }
    }
    if let Some(bi) = joint_of.iter().position(Option::is_none) {
        let b = &f.body[bi].name;
        return Err(ctx.at(
            &b.span(),
            format!("body '{}' is not the child of any joint", b.get_ref()),
        ));
    }
    let mut placed = vec![false; f.body.len()];
    let mut order = Vec::new();
    while order.len() < f.body.len() {
        let before = order.len();
        for (k, j) in f.joint.iter().enumerate() {
            let bi = body_of(j.child.get_ref()).expect("checked");
            let parent_ok = j.parent.get_ref() == "ground"
                || placed[body_of(j.parent.get_ref()).expect("checked")];
            if !placed[bi] && parent_ok {
                placed[bi] = true;
                order.push((bi, k));
            }
        }
        if order.len() == before {
            let j = f
                .joint
                .iter()
                .find(|j| !placed[body_of(j.child.get_ref()).expect("checked")])
                .expect("unplaced");
            return Err(ctx.at(
                &j.parent.span(),
                format!(
                    "joint '{}': parent '{}' is not connected to the ground",
                    j.name.get_ref(),
                    j.parent.get_ref()
                ),
            ));
        }
    }
    Ok(order)
}

fn body(
    ctx: &Ctx,
    b: &BodySpec,
    subject: Option<SubjectSpec>,
    warnings: &mut Vec<String>,
) -> R<Body> {
    let name = b.name.get_ref();
    let span = b.name.span();
    let explicit = b.mass.is_some() || b.com.is_some() || b.inertia.is_some();
    let parts: Vec<PartSpec> = match (explicit, &b.anthropometry, &b.composite) {
        (false, None, None) => return Err(ctx.at(&span, format!("body '{name}': give mass (with com, inertia), anthropometry or composite"))),
        (true, None, None) => {
            let i = b.inertia.unwrap_or([0.0; 6]);
            let mass = b.mass.ok_or_else(|| ctx.at(&span, format!("body '{name}': com/inertia given without mass")))?;
            if !(mass >= 0.0 && mass.is_finite()) {
                return Err(ctx.at(&span, format!("body '{name}': mass must be finite and >= 0 (got {mass})")));
            }
            let inertia = Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]);
            return Ok(Body::new(name, mass, Vector3::from(b.com.unwrap_or([0.0; 3])), inertia));
        }
        (false, Some(p), None) => vec![p.clone()],
        (false, None, Some(ps)) if !ps.is_empty() => ps.clone(),
        _ => return Err(ctx.at(&span, format!("body '{name}': give exactly one of mass/com/inertia, anthropometry, composite (non-empty)"))),
    };
    let mut segs = Vec::new();
    let mut subjects = Vec::new();
    for p in &parts {
        let (m, c, i, s) = part(ctx, &span, name, p, subject)?;
        subjects.push(s);
        segs.push((m, c, i));
    }
    if subjects.windows(2).any(|w| w[0] != w[1]) {
        warnings.push(format!(
            "body '{name}': composite parts use different subjects"
        ));
    }
    let mass: f64 = segs.iter().map(|s| s.0).sum();
    let com = segs.iter().map(|s| s.1 * s.0).sum::<Vector3<f64>>() / mass;
    let inertia = segs
        .iter()
        .map(|(m, c, i)| {
            let d = c - com;
            i + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * *m
        })
        .sum();
    Ok(Body::new(name, mass, com, inertia))
}

type PartOut = (f64, Vector3<f64>, Matrix3<f64>, (u64, u64, bool));

/// Mass, COM and inertia (about the COM) of one de Leva segment placed in the body frame.
fn part(
    ctx: &Ctx,
    span: &Range<usize>,
    body: &str,
    p: &PartSpec,
    subject: Option<SubjectSpec>,
) -> R<PartOut> {
    let miss = |k: &str| {
        ctx.at(
            span,
            format!("body '{body}': anthropometry needs {k} (or [model] subject)"),
        )
    };
    let bm = p
        .body_mass
        .or(subject.map(|s| s.body_mass))
        .ok_or_else(|| miss("body_mass"))?;
    let h = p
        .height
        .or(subject.map(|s| s.height))
        .ok_or_else(|| miss("height"))?;
    let sex = p
        .sex
        .or(subject.map(|s| s.sex))
        .ok_or_else(|| miss("sex"))?;
    if !(bm > 0.0 && bm.is_finite() && h > 0.0 && h.is_finite()) {
        return Err(ctx.at(
            span,
            format!("body '{body}': body_mass and height must be > 0 (got {bm} kg, {h} m)"),
        ));
    }
    let sex = match sex {
        SexSpec::Male => Sex::Male,
        SexSpec::Female => Sex::Female,
    };
    let sp = segment_properties(sex, segment(p.segment), bm, h);
    let dist = match p.origin {
        EndSpec::Proximal => sp.com_from_proximal,
        EndSpec::Distal => sp.length - sp.com_from_proximal,
    };
    let (u, along_x) = match p.direction {
        DirectionSpec::PlusX => (Vector3::x(), true),
        DirectionSpec::MinusX => (-Vector3::x(), true),
        DirectionSpec::PlusY => (Vector3::y(), false),
        DirectionSpec::MinusY => (-Vector3::y(), false),
    };
    let mut i = sp.inertia;
    if along_x {
        i.swap((0, 0), (1, 1));
    }
    let com = Vector3::from(p.at) + u * dist;
    Ok((
        sp.mass,
        com,
        i,
        (bm.to_bits(), h.to_bits(), sex == Sex::Male),
    ))
}

fn segment(s: SegmentSpec) -> Segment {
    use SegmentSpec as S;
    match s {
        S::Head => Segment::Head,
        S::Trunk => Segment::Trunk,
        S::UpperTrunk => Segment::UpperTrunk,
        S::MiddleTrunk => Segment::MiddleTrunk,
        S::LowerTrunk => Segment::LowerTrunk,
        S::UpperArm => Segment::UpperArm,
        S::Forearm => Segment::Forearm,
        S::Hand => Segment::Hand,
        S::Thigh => Segment::Thigh,
        S::Shank => Segment::Shank,
        S::Foot => Segment::Foot,
    }
}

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

fn joint(ctx: &Ctx, j: &JointSpec) -> R<(Joint, Vec<MotionType>)> {
    use MotionType::{Rotational as Ro, Translational as Tr};
    let name = j.name.get_ref();
    let span = j.name.span();
    let (kind, motion) = match j.kind {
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
    };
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
        coords.push(coordinate(ctx, c, *m == Ro)?);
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
