//! Model file → muscles (parameters and paths), coordinate actuators, contact spheres on
//! ground half-spaces, soft coordinate limits. Every error names the item and its line.

use super::build::angle;
use super::muscles::{params, point};
use super::schema::{ActuatorSpec, ContactSpec, LimitSpec, ModelFile};
use super::{Ctx, ModelFileError};
use crate::model::contact::{ContactParameters, ContactSphere, HalfSpace};
use crate::model::muscle::path::{MusclePath, PointPath};
use crate::model::muscle::set::MuscleSet;
use crate::model::muscle::Muscle;
use crate::model::skeleton::limits::{CoordinateLimitForce, LimitParameters};
use crate::model::skeleton::Skeleton;
use crate::model::{CoordinateActuator, MotionType};
use nalgebra::Vector3;
use std::collections::HashMap;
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

pub(super) struct Env<'a> {
    pub ctx: &'a Ctx<'a>,
    skel: &'a Skeleton,
    motion: &'a [MotionType],
}

impl Env<'_> {
    /// Velocity index of a coordinate named at `s`.
    pub(super) fn coordinate(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
        self.skel.coordinate_index(s.get_ref()).ok_or_else(|| {
            self.ctx.at(
                &s.span(),
                format!("{owner}: unknown coordinate '{}'", s.get_ref()),
            )
        })
    }

    /// `q` index of a coordinate (path points depend on `q`).
    pub(super) fn q_coordinate(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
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

    pub(super) fn body(&self, s: &Spanned<String>, owner: &str) -> R<usize> {
        self.skel.body_index(s.get_ref()).ok_or_else(|| {
            self.ctx.at(
                &s.span(),
                format!("{owner}: unknown body '{}'", s.get_ref()),
            )
        })
    }

    pub(super) fn rotational(&self, v: usize) -> bool {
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
    let (muscles, paths) = muscles(&env, f)?;
    let actuators = f
        .actuator
        .iter()
        .map(|a| actuator(&env, a))
        .collect::<R<_>>()?;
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

fn muscles(env: &Env, f: &ModelFile) -> R<(MuscleSet, Vec<MusclePath>)> {
    let (ctx, skel) = (env.ctx, env.skel);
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
                .map(|(k, p)| point(env, &format!("{owner} path point {k}"), p))
                .collect::<R<_>>()?,
        });
        path.validate(m.name.get_ref(), skel.nq(), skel.n_bodies())
            .map_err(|e| ctx.at(&m.name.span(), e.to_string()))?;
        paths.push(path);
    }
    let muscles = MuscleSet::new(muscles).map_err(|e| ctx.invalid(e.to_string()))?;
    Ok((muscles, paths))
}

fn actuator(env: &Env, a: &ActuatorSpec) -> R<CoordinateActuator> {
    let owner = format!("actuator '{}'", a.name.get_ref());
    let b = a
        .control_bounds
        .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    if !(a.optimal_force.is_finite() && b[0] <= b[1]) {
        return Err(env.ctx.at(
            &a.name.span(),
            format!("{owner}: need a finite optimal_force and control_bounds min <= max"),
        ));
    }
    Ok(CoordinateActuator {
        name: a.name.get_ref().clone(),
        coordinate: env.coordinate(&a.coordinate, &owner)?,
        optimal_force: a.optimal_force,
        control_bounds: (b[0], b[1]),
    })
}

fn contact_params(c: &ContactSpec) -> ContactParameters {
    let d = ContactParameters::default();
    ContactParameters {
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
    }
}

fn contact(env: &Env, f: &ModelFile, c: &ContactSpec) -> R<ContactSphere> {
    let ctx = env.ctx;
    let owner = format!("contact '{}'", c.name.get_ref());
    let body = env.body(&c.body, &owner)?;
    let params = contact_params(c);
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
