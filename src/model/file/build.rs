//! Model file → skeleton: bodies (explicit or de Leva), joints of every kind, coordinates and
//! motion types; then [`super::forces`] adds muscles, actuators, contacts and limits.

use super::bodies::body;
use super::joints::joint;
use super::schema::ModelFile;
use super::{Ctx, ModelFileError};
use crate::model::skeleton::{JointKind, Skeleton, SkeletonError};
use crate::model::{Model, MotionType};
use nalgebra::Vector3;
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
    let mut spans = f
        .body
        .iter()
        .map(|b| &b.name)
        .chain(f.joint.iter().map(|j| &j.name))
        .chain(
            f.joint
                .iter()
                .flat_map(|j| j.coordinates.iter().map(|c| &c.name)),
        );
    match spans.rfind(|s| *s.get_ref() == name) {
        Some(s) => ctx.at(&s.span(), e.to_string()),
        None => ctx.invalid(e.to_string()),
    }
}

/// Every body is the child of exactly one joint; parents and children exist.
fn check_tree(ctx: &Ctx, f: &ModelFile) -> R<()> {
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
    Ok(())
}

/// (body index, joint index) pairs, parents first, keeping the file order where possible.
fn topological(ctx: &Ctx, f: &ModelFile) -> R<Vec<(usize, usize)>> {
    let body_of = |n: &str| f.body.iter().position(|b| b.name.get_ref() == n);
    check_tree(ctx, f)?;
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
