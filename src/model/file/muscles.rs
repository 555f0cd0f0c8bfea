//! `[[muscle]]` → [`MuscleParams`] (curves, tendon, activation) and path points (fixed,
//! conditional, moving).

use super::build::angle;
use super::forces::Env;
use super::joints::function;
use super::schema::{
    ActivationSpec, CurvesSpec, InversionSpec, MovingSpec, MuscleModelSpec, MuscleSpec, PointSpec,
    TendonSpec,
};
use super::{Ctx, ModelFileError};
use crate::model::muscle::activation::{ActivationKind, ActivationModel};
use crate::model::muscle::curves::{CurveModel, DgfCurves, ThelenCurves};
use crate::model::muscle::path::{CoordinateDriven, PathPoint};
use crate::model::muscle::{DampingInversion, MuscleParams, TendonModel};
use nalgebra::Vector3;
use std::ops::Range;

type R<T> = Result<T, ModelFileError>;

pub(super) fn params(ctx: &Ctx, m: &MuscleSpec) -> R<MuscleParams> {
    let span = m.name.span();
    let owner = format!("muscle '{}'", m.name.get_ref());
    let alpha = angle(
        ctx,
        &span,
        &owner,
        m.pennation_angle.map(|a| [a]),
        m.pennation_angle_deg.map(|a| [a]),
        true,
    )?
    .map_or(0.0, |a| a[0]);
    let thelen = m.model == MuscleModelSpec::Thelen;
    let kind = match m.activation {
        Some(ActivationSpec::None) => ActivationKind::None,
        Some(ActivationSpec::Piecewise) => ActivationKind::Piecewise,
        Some(ActivationSpec::Smooth) => ActivationKind::Smooth {
            smoothing: m.activation_smoothing.unwrap_or(0.1),
        },
        None if thelen => ActivationKind::Piecewise,
        None => ActivationKind::Smooth {
            smoothing: m.activation_smoothing.unwrap_or(0.1),
        },
    };
    if m.activation_smoothing.is_some() && !matches!(kind, ActivationKind::Smooth { .. }) {
        return Err(ctx.at(
            &span,
            format!("{owner}: activation_smoothing applies to activation = \"smooth\" only"),
        ));
    }
    let bounds = m.excitation_bounds.unwrap_or([0.0, 1.0]);
    let tendon = match m.tendon.unwrap_or(TendonSpec::Compliant) {
        TendonSpec::Rigid => TendonModel::Rigid,
        TendonSpec::Compliant => TendonModel::CompliantTendonForce,
        TendonSpec::CompliantFiberLength => TendonModel::CompliantFiberLength,
    };
    Ok(MuscleParams {
        name: m.name.get_ref().clone(),
        max_isometric_force: m.max_isometric_force,
        optimal_fiber_length: m.optimal_fiber_length,
        tendon_slack_length: m.tendon_slack_length,
        pennation_angle_at_optimal: alpha,
        max_contraction_velocity: m.max_contraction_velocity,
        fiber_damping: m.fiber_damping,
        damping_inversion: match m.damping_inversion {
            InversionSpec::Opensim => DampingInversion::OpenSim,
            InversionSpec::Exact => DampingInversion::Exact,
        },
        curves: curves(ctx, &span, &owner, m.model, &m.curves)?,
        activation: ActivationModel {
            activation_time_constant: m.activation_time_constant.unwrap_or(0.015),
            deactivation_time_constant: m.deactivation_time_constant.unwrap_or(0.060),
            kind,
            min_excitation: bounds[0],
            max_excitation: bounds[1],
        },
        tendon,
    })
}

fn curves(
    ctx: &Ctx,
    span: &Range<usize>,
    owner: &str,
    model: MuscleModelSpec,
    c: &CurvesSpec,
) -> R<CurveModel> {
    let bad = |keys: &str| {
        ctx.at(
            span,
            format!("{owner}: curves keys {keys} do not apply to model {model:?}"),
        )
    };
    match model {
        MuscleModelSpec::DegrooteFregly => {
            if [c.gamma, c.af, c.flen, c.kpe, c.e0, c.tendon_shape]
                .iter()
                .any(Option::is_some)
            {
                return Err(bad("gamma/af/flen/kpe/e0/tendon_shape"));
            }
            dgf(ctx, span, owner, c).map(CurveModel::DeGrooteFregly2016)
        }
        MuscleModelSpec::Thelen => {
            if c.active_force_width_scale.is_some()
                || c.passive_fiber_strain_at_one_norm_force.is_some()
                || c.tendon_stiffness.is_some()
                || c.ignore_passive_fiber_force.is_some()
            {
                return Err(bad("active_force_width_scale/passive_fiber_strain_at_one_norm_force/tendon_stiffness/ignore_passive_fiber_force"));
            }
            Ok(CurveModel::Thelen2003(thelen(c)))
        }
    }
}

fn dgf(ctx: &Ctx, span: &Range<usize>, owner: &str, c: &CurvesSpec) -> R<DgfCurves> {
    let d = DgfCurves::default();
    let mut curves = DgfCurves {
        active_force_width_scale: c
            .active_force_width_scale
            .unwrap_or(d.active_force_width_scale),
        passive_fiber_strain_at_one_norm_force: c
            .passive_fiber_strain_at_one_norm_force
            .unwrap_or(d.passive_fiber_strain_at_one_norm_force),
        kt: c.tendon_stiffness.unwrap_or(d.kt),
        ignore_passive_fiber_force: c.ignore_passive_fiber_force.unwrap_or(false),
    };
    match (c.tendon_stiffness, c.tendon_strain_at_one_norm_force) {
        (Some(_), Some(_)) => {
            return Err(ctx.at(
                span,
                format!(
                    "{owner}: give tendon_stiffness or tendon_strain_at_one_norm_force, not both"
                ),
            ))
        }
        (None, Some(s)) => curves = curves.with_tendon_strain(s),
        _ => {}
    }
    Ok(curves)
}

fn thelen(c: &CurvesSpec) -> ThelenCurves {
    let d = ThelenCurves::default();
    ThelenCurves {
        gamma: c.gamma.unwrap_or(d.gamma),
        af: c.af.unwrap_or(d.af),
        flen: c.flen.unwrap_or(d.flen),
        kpe: c.kpe.unwrap_or(d.kpe),
        e0: c.e0.unwrap_or(d.e0),
        tendon_strain_at_one_norm_force: c
            .tendon_strain_at_one_norm_force
            .unwrap_or(d.tendon_strain_at_one_norm_force),
        tendon_shape: c.tendon_shape.unwrap_or(d.tendon_shape),
    }
}

pub(super) fn point(env: &Env, owner: &str, p: &PointSpec) -> R<PathPoint> {
    let ctx = env.ctx;
    let span = p.body.span();
    let body = env.body(&p.body, owner)?;
    match (&p.moving, p.location, &p.coordinate) {
        (Some(mv), None, None) if p.range.is_none() && p.range_deg.is_none() => {
            let mut comps = Vec::with_capacity(3);
            for (k, c) in mv.iter().enumerate() {
                comps.push(moving(env, &format!("{owner} moving[{k}]"), &span, c)?);
            }
            let location: [CoordinateDriven; 3] = comps.try_into().expect("three components");
            Ok(PathPoint::Moving { body, location: Box::new(location) })
        }
        (None, Some(loc), None) if p.range.is_none() && p.range_deg.is_none() => Ok(PathPoint::Fixed { body, location: Vector3::from(loc) }),
        (None, Some(loc), Some(c)) => {
            let v = env.coordinate(c, owner)?;
            let coordinate = env.q_coordinate(c, owner)?;
            let r = angle(ctx, &c.span(), owner, p.range, p.range_deg, env.rotational(v))?.ok_or_else(|| ctx.at(&c.span(), format!("{owner}: conditional point needs range or range_deg")))?;
            Ok(PathPoint::Conditional { body, location: Vector3::from(loc), coordinate, range: (r[0], r[1]) })
        }
        _ => Err(ctx.at(&span, format!("{owner}: give location (fixed), location + coordinate + range (conditional), or moving (three components)"))),
    }
}

fn moving(env: &Env, owner: &str, span: &Range<usize>, c: &MovingSpec) -> R<CoordinateDriven> {
    let f = function(&c.function).map_err(|e| env.ctx.at(span, format!("{owner}: {e}")))?;
    let coordinate = match &c.coordinate {
        Some(s) => env.q_coordinate(s, owner)?,
        None if f.is_constant() => 0,
        None => {
            return Err(env.ctx.at(
                span,
                format!("{owner}: a non-constant function needs a coordinate"),
            ))
        }
    };
    Ok(CoordinateDriven {
        coordinate,
        function: f,
    })
}
