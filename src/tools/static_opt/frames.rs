//! Frames of a measured trial from a model: per frame, the moment arms `R(q)` (exact, by
//! virtual work: the generalised force of a unit tension along each path,
//! [`Model::moment_arms_by_virtual_work`]; forward-mode duals of the path lengths where that
//! does not apply), the rigid-tendon force coefficients `Fᵃ`, `Fᵖ`
//! from path length and lengthening speed ([`ForceModel`]), τ from inverse dynamics, and the
//! generalised-force columns of point/torque reserves.
//!
//! A point or torque actuator's column is `Jᵀ w` for its unit wrench `w` (ground frame),
//! carried from its body to the root ([`Skeleton::add_wrench_generalized_force`]; checked in
//! the tests against `τ_ID(q, 0, 0; no load) − τ_ID(q, 0, 0; w)`, which is also `Jᵀ w`
//! because inverse dynamics is affine in the external wrenches, `τ = … − Jᵀ f_ext`).
//!
//! [`Skeleton::add_wrench_generalized_force`]: crate::model::skeleton::Skeleton::add_wrench_generalized_force

use super::forces::{force_coefficients, ForceModel};
use super::reserves::{ActuatorDef, ActuatorKind};
use super::trial::FrameData;
use super::StaticOptError;
use crate::model::skeleton::spatial::wrench_at_point;
use crate::model::{Model, ModelData};
use crate::tools::inverse_dynamics::Kinematics;
use nalgebra::{Vector3, Vector6};
use num_dual::Dual64;

/// How the frames are built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameOptions {
    /// Muscle force form.
    pub force: ForceModel,
    /// Keep the passive force Fᵖ (false: OpenSim 4.6 SO's override-actuation convention).
    pub passive: bool,
}

/// Check that every body a reserve names exists (before any frame is built).
pub fn check_actuator_bodies(model: &Model, defs: &[ActuatorDef]) -> Result<(), StaticOptError> {
    for a in defs {
        let bodies: Vec<&str> = match &a.kind {
            ActuatorKind::Coordinate { .. } => vec![],
            ActuatorKind::Point { body, .. } => vec![body],
            ActuatorKind::Torque { body_a, body_b, .. } => vec![body_a, body_b],
        };
        for b in bodies {
            if model.body_index(b).is_none() {
                return Err(StaticOptError::Invalid(format!(
                    "reserve '{}': the model has no body '{b}'",
                    a.name
                )));
            }
        }
    }
    Ok(())
}

fn body(model: &Model, b: &str) -> usize {
    model
        .body_index(b)
        .expect("checked by check_actuator_bodies")
}

/// The unit wrench of a point/torque actuator in ground, per body (forward kinematics at q
/// must be in `d`).
fn unit_wrench(model: &Model, d: &ModelData<f64>, def: &ActuatorDef, w: &mut [Vector6<f64>]) {
    let pose = |b: usize| *d.skeleton.body_pose(b);
    let dir = |v: [f64; 3], global: bool, b: usize| {
        let v = Vector3::from(v);
        if global {
            v
        } else {
            pose(b).r * v
        }
    };
    match &def.kind {
        ActuatorKind::Point {
            body: name,
            point,
            point_is_global,
            direction,
            force_is_global,
        } => {
            let b = body(model, name);
            let p = Vector3::from(*point);
            let p = if *point_is_global {
                p
            } else {
                pose(b).apply(&p)
            };
            w[b] = wrench_at_point(&dir(*direction, *force_is_global, b), &p);
        }
        ActuatorKind::Torque {
            body_a,
            body_b,
            axis,
            torque_is_global,
        } => {
            let (a, b) = (body(model, body_a), body(model, body_b));
            let m = dir(*axis, *torque_is_global, a);
            w[a] += Vector6::new(m.x, m.y, m.z, 0.0, 0.0, 0.0);
            w[b] -= Vector6::new(m.x, m.y, m.z, 0.0, 0.0, 0.0);
        }
        ActuatorKind::Coordinate { .. } => {}
    }
}

/// Append the generalised force per unit control of every actuator of `defs` to `out`
/// (zeros for coordinate actuators: their action is structural), at the configuration of
/// the last forward kinematics in `d`. `w` is scratch with one wrench per body.
pub fn reserve_columns(
    model: &Model,
    d: &ModelData<f64>,
    defs: &[ActuatorDef],
    w: &mut [Vector6<f64>],
    out: &mut Vec<f64>,
) {
    let nv = model.nv();
    for def in defs {
        let start = out.len();
        out.resize(start + nv, 0.0);
        if matches!(def.kind, ActuatorKind::Coordinate { .. }) {
            continue;
        }
        w.iter_mut().for_each(|x| *x = Vector6::zeros());
        unit_wrench(model, d, def, w);
        for (b, wb) in w.iter().enumerate() {
            if *wb != Vector6::zeros() {
                let col = &mut out[start..];
                model
                    .skeleton
                    .add_wrench_generalized_force(&d.skeleton, b, wb, col);
            }
        }
    }
}

/// One frame per kinematics row: moment arms, force coefficients, `tau[k]` and reserve
/// columns (when any reserve is a point/torque actuator). `threads` contiguous chunks of rows
/// are built at once (each with its own workspaces); the frames come back in row order.
pub fn build_frames(
    model: &Model,
    kin: &Kinematics,
    tau: &[Vec<f64>],
    defs: &[ActuatorDef],
    opts: FrameOptions,
    threads: usize,
) -> Result<Vec<FrameData>, StaticOptError> {
    check_actuator_bodies(model, defs)?;
    let n = kin.time.len();
    if tau.len() != n {
        return Err(StaticOptError::Invalid(format!(
            "{} rows of generalised forces for {n} frames",
            tau.len()
        )));
    }
    let threads = threads.clamp(1, n.max(1));
    if threads == 1 {
        return Ok(build_rows(model, kin, tau, defs, opts, 0..n));
    }
    let chunk = n.div_ceil(threads);
    let parts: Vec<Vec<FrameData>> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..n)
            .step_by(chunk)
            .map(|a| {
                let rows = a..(a + chunk).min(n);
                sc.spawn(move || build_rows(model, kin, tau, defs, opts, rows))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("frame builder panicked"))
            .collect()
    });
    Ok(parts.into_iter().flatten().collect())
}

fn build_rows(
    model: &Model,
    kin: &Kinematics,
    tau: &[Vec<f64>],
    defs: &[ActuatorDef],
    opts: FrameOptions,
    rows: std::ops::Range<usize>,
) -> Vec<FrameData> {
    let (nq, nm) = (model.nq(), model.nm());
    let per_frame = defs
        .iter()
        .any(|a| !matches!(a.kind, ActuatorKind::Coordinate { .. }));
    let mut d = model.create_data::<f64>();
    let mut dd = model.create_data::<Dual64>();
    let mut lengths = vec![0.0; nm];
    let mut w = vec![Vector6::zeros(); d.f_ext.len()];
    let mut frames = Vec::with_capacity(rows.len());
    for k in rows {
        let mut f = FrameData {
            time: kin.time[k],
            tau: tau[k].clone(),
            moment_arms: vec![0.0; nq * nm],
            active_force: vec![0.0; nm],
            passive_force: vec![0.0; nm],
            reserve_columns: None,
        };
        // Moment arms by virtual work on the f64 kinematics (which the reserve columns use
        // too); the dual passes only where that does not apply (surrogate paths, nq ≠ nv).
        model.muscle_lengths(&mut d, &kin.q[k]);
        let by_work = model
            .moment_arms_by_virtual_work(&mut d, &kin.q[k], &mut f.moment_arms)
            .is_some();
        if by_work {
            // ℓ̇ = (∂ℓ/∂q) q̇ = −R q̇ (nq = nv here): no velocity pass.
            for (i, s) in d.speeds.iter_mut().enumerate() {
                let r = &f.moment_arms[i * nq..(i + 1) * nq];
                *s = -r.iter().zip(&kin.v[k]).map(|(a, b)| a * b).sum::<f64>();
            }
        } else {
            model.moment_arms(&mut dd, &kin.q[k], &mut lengths, &mut f.moment_arms);
            model.muscle_lengths_and_speeds(&mut d, &kin.q[k], &kin.v[k]);
        }
        force_coefficients(
            &model.muscles.muscles,
            opts.force,
            &d.lengths,
            &d.speeds,
            &mut f.active_force,
            &mut f.passive_force,
        );
        if !opts.passive {
            f.passive_force.iter_mut().for_each(|p| *p = 0.0);
        }
        if per_frame {
            let mut cols = Vec::with_capacity(defs.len() * nq);
            reserve_columns(model, &d, defs, &mut w, &mut cols);
            f.reserve_columns = Some(cols);
        }
        frames.push(f);
    }
    frames
}

/// The coordinates each muscle spans over the whole trial, for [`super::SoMuscle::coordinates`]
/// (a sparser KKT matrix): moment arms with |R_ji| ≤ `tol` (m) in every frame are set to
/// exactly 0 and left out. (Path lengths depend only on the joints a muscle crosses, so the
/// duals give exact or round-off zeros, ~1e-17 m, elsewhere.) A muscle with no moment arm
/// anywhere keeps `None` (all coordinates).
pub fn spanned_coordinates(
    frames: &mut [FrameData],
    nc: usize,
    tol: f64,
) -> Vec<Option<Vec<usize>>> {
    let nm = frames.first().map_or(0, |f| f.active_force.len());
    let mut used = vec![false; nc * nm];
    for f in frames.iter() {
        for (u, r) in used.iter_mut().zip(&f.moment_arms) {
            *u |= r.abs() > tol;
        }
    }
    for f in frames.iter_mut() {
        for (r, u) in f.moment_arms.iter_mut().zip(&used) {
            if !u {
                *r = 0.0;
            }
        }
    }
    (0..nm)
        .map(|i| {
            let c: Vec<usize> = (0..nc).filter(|&j| used[i * nc + j]).collect();
            (!c.is_empty()).then_some(c)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserve_columns_equal_inverse_dynamics_differences() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let model = crate::model::file::load(root.join("problems/gait2d/gait2d.model.toml"))
            .expect("native gait model");
        let (nv, nb) = (model.nv(), model.skeleton.n_bodies());
        let body = |k: usize| model.skeleton.body(k).name.clone();
        let def = |name: &str, kind| ActuatorDef {
            name: name.into(),
            optimal_force: 1.0,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            kind,
        };
        let point = |b: usize, point, direction, global| ActuatorKind::Point {
            body: body(b),
            point,
            point_is_global: global,
            direction,
            force_is_global: global,
        };
        let defs = vec![
            def("fx", point(1, [0.05, -0.1, 0.02], [1.0, 0.0, 0.0], true)),
            def(
                "f_local",
                point(nb - 1, [0.1, 0.0, 0.0], [0.3, 0.9, 0.1], false),
            ),
            def(
                "mz",
                ActuatorKind::Torque {
                    body_a: body(2),
                    body_b: body(3),
                    axis: [0.2, 0.1, 1.0],
                    torque_is_global: false,
                },
            ),
            def(
                "c0",
                ActuatorKind::Coordinate {
                    coordinate: "x".into(),
                },
            ),
        ];
        let q: Vec<f64> = (0..model.nq()).map(|k| 0.1 + 0.07 * k as f64).collect();
        let zeros = vec![0.0; nv];
        let mut d = model.create_data::<f64>();
        model.muscle_lengths_and_speeds(&mut d, &q, &zeros);
        let mut w = vec![Vector6::zeros(); nb];
        let mut cols = Vec::new();
        reserve_columns(&model, &d, &defs, &mut w, &mut cols);
        assert_eq!(cols.len(), defs.len() * nv);
        // Oracle: ID without and with the unit wrench.
        model.inverse_dynamics_with_loads(&mut d, &q, &zeros, &zeros);
        let base = d.tau.clone();
        for (a, def) in defs.iter().enumerate() {
            w.iter_mut().for_each(|x| *x = Vector6::zeros());
            unit_wrench(&model, &d, def, &mut w);
            d.f_ext.copy_from_slice(&w);
            model.inverse_dynamics_with_loads(&mut d, &q, &zeros, &zeros);
            for j in 0..nv {
                let want = base[j] - d.tau[j];
                let got = cols[a * nv + j];
                assert!(
                    (got - want).abs() < 1e-12,
                    "{} coordinate {j}: {got} vs {want}",
                    def.name
                );
            }
            d.f_ext.iter_mut().for_each(|x| *x = Vector6::zeros());
        }
        assert!(
            cols[..nv].iter().any(|c| c.abs() > 1e-3),
            "the point force moves something"
        );
    }

    #[test]
    fn round_off_moment_arms_become_structural_zeros() {
        // nc = 3, nm = 2 (column-major: muscle 0 = [0..3], muscle 1 = [3..6]).
        let frame = |r: [f64; 6]| FrameData {
            moment_arms: r.to_vec(),
            active_force: vec![1.0; 2],
            ..Default::default()
        };
        let mut frames = vec![
            frame([0.04, 1e-17, 0.0, 0.0, 0.0, 0.0]),
            frame([0.05, -2e-17, 0.0, 0.0, 0.03, 1e-18]),
        ];
        let spans = spanned_coordinates(&mut frames, 3, 1e-10);
        assert_eq!(spans, vec![Some(vec![0]), Some(vec![1])]);
        assert_eq!(frames[0].moment_arms, [0.04, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(frames[1].moment_arms, [0.05, 0.0, 0.0, 0.0, 0.03, 0.0]);
        let mut none = vec![frame([0.0; 6])];
        assert_eq!(spanned_coordinates(&mut none, 3, 1e-10), vec![None, None]);
    }
}
