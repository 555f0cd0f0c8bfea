//! `[[body]]` → [`Body`]: explicit mass/COM/inertia, or de Leva (1996) segments placed in the
//! body frame (`anthropometry`), or several of them lumped by the parallel-axis theorem
//! (`composite`: `I = Σ Iᵢ + mᵢ(|dᵢ|²E − dᵢdᵢᵀ)`, `dᵢ` from the composite COM).

use super::schema::{
    BodySpec, DirectionSpec, EndSpec, PartSpec, SegmentSpec, SexSpec, SubjectSpec,
};
use super::{Ctx, ModelFileError};
use crate::model::skeleton::anthropometry::{segment_properties, Segment, Sex};
use crate::model::skeleton::Body;
use nalgebra::{Matrix3, Vector3};
use std::ops::Range;

type R<T> = Result<T, ModelFileError>;

pub(super) fn body(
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
