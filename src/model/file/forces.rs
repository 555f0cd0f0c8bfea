//! Model file → muscles (parameters and paths), coordinate actuators, contact spheres on
//! ground half-spaces, soft coordinate limits. Every error names the item and its line.

use super::build::{angle, function};
use super::schema::{
    ActivationSpec, ContactSpec, CurvesSpec, InversionSpec, LimitSpec, ModelFile, MovingSpec,
    MuscleModelSpec, MuscleSpec, PointSpec, TendonSpec,
};
use super::{Ctx, ModelFileError};
use crate::model::contact::{ContactParameters, ContactSphere, HalfSpace};
use crate::model::muscle::activation::{ActivationKind, ActivationModel};
use crate::model::muscle::curves::{CurveModel, DgfCurves, ThelenCurves};
use crate::model::muscle::path::{CoordinateDriven, MusclePath, PathPoint, PointPath};
use crate::model::muscle::set::MuscleSet;
use crate::model::muscle::{DampingInversion, Muscle, MuscleParams, TendonModel};
use crate::model::skeleton::limits::{CoordinateLimitForce, LimitParameters};
use crate::model::skeleton::Skeleton;
use crate::model::{CoordinateActuator, MotionType};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::ops::Range;
use toml::Spanned;

type R<T> = Result<T, ModelFileError>;

/// Everything but the skeleton.
pub(crate) struct Forces {
    pub muscles: MuscleSet,
    pub paths: Vec<MusclePath>,
    pub actuators: Vec<CoordinateActuator>,
    pub contacts: Vec<ContactSphere>,
    pub limits: Vec<CoordinateLimitForce>,
}

struct Env<'a> {
    ctx: &'a Ctx<'a>,
    skel: &'a Skeleton,
    motion: &'a [MotionType],
}

impl Env<'_> {
    /// Velocity index of a coordinate named at `s`.
    fn coordinate(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
        self.skel.coordinate_index(s.get_ref()).ok_or_else(|| {
            self.ctx.at(
                &s.span(),
                format!("{owner}: unknown coordinate '{}'", s.get_ref()),
            )
        })
    }

    /// `q` index of a coordinate (path points depend on `q`).
    fn q_coordinate(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
        self.coordinate(s, owner)?;
        self.skel.coordinate_q_index(s.get_ref()).ok_or_else(|| {
            self.ctx.at(
                &s.span(),
                format!(
                    "{owner}: coordinate '{}' belongs to a quaternion joint",
                    s.get_ref()
                ),
            )
        })
    }

    fn body(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
        self.skel.body_index(s.get_ref()).ok_or_else(|| {
            self.ctx.at(
                &s.span(),
                format!("{owner}: unknown body '{}'", s.get_ref()),
            )
        })
    }

    fn rotational(&self, v: usize) -> bool {
        self.motion[v] == MotionType::Rotational
    }
}

pub(crate) fn forces(
    ctx: &Ctx,
    f: &ModelFile,
    skel: &Skeleton,
    motion: &[MotionType],
) -> R<Forces> {
    let env = Env { ctx, skel, motion };
    let mut seen: HashMap<&str, ()> = HashMap::new();
    let names = f
        .muscle
        .iter()
        .map(|m| &m.name)
        .chain(f.actuator.iter().map(|a| &a.name))
        .chain(f.contact.iter().map(|c| &c.name));
    for n in names {
        if seen.insert(n.get_ref(), ()).is_some() {
            return Err(ctx.at(&n.span(), format!("duplicate force name '{}'", n.get_ref())));
        }
    }
    let (mut muscles, mut paths) = (Vec::new(), Vec::new());
    for m in &f.muscle {
        let owner = format!("muscle '{}'", m.name.get_ref());
        let p = params(ctx, m)?;
        muscles.push(Muscle::new(p).map_err(|e| ctx.at(&m.name.span(), e.to_string()))?);
        let path = MusclePath::Points(PointPath {
            points: m
                .path
                .iter()
                .enumerate()
                .map(|(k, p)| point(&env, &format!("{owner} path point {k}"), p))
                .collect::<R<_>>()?,
        });
        path.validate(m.name.get_ref(), skel.nq(), skel.n_bodies())
            .map_err(|e| ctx.at(&m.name.span(), e.to_string()))?;
        paths.push(path);
    }
    let muscles = MuscleSet::new(muscles).map_err(|e| ctx.invalid(e.to_string()))?;
    let mut actuators = Vec::new();
    for a in &f.actuator {
        let owner = format!("actuator '{}'", a.name.get_ref());
        let b = a
            .control_bounds
            .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        if !(a.optimal_force.is_finite() && b[0] <= b[1]) {
            return Err(ctx.at(
                &a.name.span(),
                format!("{owner}: need a finite optimal_force and control_bounds min <= max"),
            ));
        }
        actuators.push(CoordinateActuator {
            name: a.name.get_ref().clone(),
            coordinate: env.coordinate(&a.coordinate, &owner)?,
            optimal_force: a.optimal_force,
            control_bounds: (b[0], b[1]),
        });
    }
    let contacts = f
        .contact
        .iter()
        .map(|c| contact(&env, f, c))
        .collect::<R<_>>()?;
    let limits = f.limit.iter().map(|l| limit(&env, l)).collect::<R<_>>()?;
    Ok(Forces {
        muscles,
        paths,
        actuators,
        contacts,
        limits,
    })
}

fn params(ctx: &Ctx, m: &MuscleSpec) -> R<MuscleParams> {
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
                (Some(_), Some(_)) => return Err(ctx.at(span, format!("{owner}: give tendon_stiffness or tendon_strain_at_one_norm_force, not both"))),
                (None, Some(s)) => curves = curves.with_tendon_strain(s),
                _ => {}
            }
            Ok(CurveModel::DeGrooteFregly2016(curves))
        }
        MuscleModelSpec::Thelen => {
            if c.active_force_width_scale.is_some()
                || c.passive_fiber_strain_at_one_norm_force.is_some()
                || c.tendon_stiffness.is_some()
                || c.ignore_passive_fiber_force.is_some()
            {
                return Err(bad("active_force_width_scale/passive_fiber_strain_at_one_norm_force/tendon_stiffness/ignore_passive_fiber_force"));
            }
            let d = ThelenCurves::default();
            Ok(CurveModel::Thelen2003(ThelenCurves {
                gamma: c.gamma.unwrap_or(d.gamma),
                af: c.af.unwrap_or(d.af),
                flen: c.flen.unwrap_or(d.flen),
                kpe: c.kpe.unwrap_or(d.kpe),
                e0: c.e0.unwrap_or(d.e0),
                tendon_strain_at_one_norm_force: c
                    .tendon_strain_at_one_norm_force
                    .unwrap_or(d.tendon_strain_at_one_norm_force),
                tendon_shape: c.tendon_shape.unwrap_or(d.tendon_shape),
            }))
        }
    }
}

fn point(env: &Env, owner: &str, p: &PointSpec) -> R<PathPoint> {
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

fn contact(env: &Env, f: &ModelFile, c: &ContactSpec) -> R<ContactSphere> {
    let ctx = env.ctx;
    let owner = format!("contact '{}'", c.name.get_ref());
    let body = env.body(&c.body, &owner)?;
    let d = ContactParameters::default();
    let params = ContactParameters {
        stiffness: c.stiffness.unwrap_or(d.stiffness),
        dissipation: c.dissipation.unwrap_or(d.dissipation),
        static_friction: c.static_friction.unwrap_or(d.static_friction),
        dynamic_friction: c.dynamic_friction.unwrap_or(d.dynamic_friction),
        viscous_friction: c.viscous_friction.unwrap_or(d.viscous_friction),
        transition_velocity: c.transition_velocity.unwrap_or(d.transition_velocity),
        constant_contact_force: c.constant_contact_force.unwrap_or(d.constant_contact_force),
        hertz_smoothing: c.hertz_smoothing.unwrap_or(d.hertz_smoothing),
        hunt_crossley_smoothing: c
            .hunt_crossley_smoothing
            .unwrap_or(d.hunt_crossley_smoothing),
    };
    let body_name = env.skel.body(body).name.clone();
    let mut s = ContactSphere::new(
        c.name.get_ref(),
        env.skel,
        &body_name,
        Vector3::from(c.center),
        c.radius,
        params,
    )
    .map_err(|e| ctx.at(&c.name.span(), e.to_string()))?;
    let g = match &c.ground {
        Some(g) => Some(
            f.ground
                .iter()
                .find(|x| x.name.get_ref() == g.get_ref())
                .ok_or_else(|| {
                    ctx.at(
                        &g.span(),
                        format!("{owner}: unknown ground '{}'", g.get_ref()),
                    )
                })?,
        ),
        None if f.ground.len() > 1 => {
            return Err(ctx.at(
                &c.name.span(),
                format!("{owner}: several [[ground]] planes: name one with ground = \"...\""),
            ))
        }
        None => f.ground.first(),
    };
    if let Some(g) = g {
        let n = Vector3::from(g.normal);
        let norm = n.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ctx.at(
                &g.name.span(),
                format!("ground '{}': normal must be non-zero", g.name.get_ref()),
            ));
        }
        // A normal already unit to 1e-12 is kept bit for bit (so written files round-trip).
        let normal = if (norm - 1.0).abs() < 1e-12 {
            n
        } else {
            n / norm
        };
        s.plane = HalfSpace {
            point: Vector3::from(g.point),
            normal,
        };
    }
    Ok(s)
}

fn limit(env: &Env, l: &LimitSpec) -> R<CoordinateLimitForce> {
    let ctx = env.ctx;
    let span = l.coordinate.span();
    let owner = format!("limit on '{}'", l.coordinate.get_ref());
    let v = env.coordinate(&l.coordinate, &owner)?;
    let rot = env.rotational(v);
    let get = |si: Option<f64>, deg: Option<f64>, key: &str| -> R<f64> {
        angle(
            ctx,
            &span,
            &format!("{owner} {key}"),
            si.map(|x| [x]),
            deg.map(|x| [x]),
            rot,
        )?
        .map(|x| x[0])
        .ok_or_else(|| ctx.at(&span, format!("{owner}: missing {key}")))
    };
    let p = LimitParameters {
        upper_stiffness: l.upper_stiffness,
        upper_limit: get(l.upper_limit, l.upper_limit_deg, "upper_limit")?,
        lower_stiffness: l.lower_stiffness,
        lower_limit: get(l.lower_limit, l.lower_limit_deg, "lower_limit")?,
        damping: l.damping,
        transition: get(l.transition, l.transition_deg, "transition")?,
    };
    CoordinateLimitForce::new(env.skel, l.coordinate.get_ref(), p)
        .map_err(|e| ctx.at(&span, e.to_string()))
}
