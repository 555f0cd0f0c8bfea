//! One control interval: desired accelerations, reachable forces, QP, excitations, forward
//! simulation (steps 1–5 of the module docs).

use super::predictor::{excitation_for_force, predict_force, LengthPath};
use super::run::{Cmc, CmcFailure, IntervalReport, IntervalStatus};
use super::work::Workspace;
use super::{DynamicsAt, MuscleWeights, ReserveControls};
use crate::model::MotionType;
use crate::tools::static_opt::{Frame, FrameStatus};
use std::time::Instant;

fn fail(time: f64, cause: String) -> CmcFailure {
    CmcFailure { time, cause }
}

impl Cmc<'_> {
    /// Advance `x` from `t` to `t1`; on failure `x` is left at its value at `t`.
    pub(super) fn step(
        &self,
        ws: &mut Workspace,
        t: f64,
        t1: f64,
        x: &mut [f64],
    ) -> Result<IntervalReport, CmcFailure> {
        let start = Instant::now();
        let m = self.plant.model;
        let nm = m.nm();
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(fail(t, format!("state {k} is not finite")));
        }
        self.interval_dynamics(ws, t, t1, x);
        self.muscle_scales(ws);
        self.force_ranges(ws, t, t1, x)?;
        let qp_start = Instant::now();
        let status = self.solve_qp(ws, t)?;
        let qp_seconds = qp_start.elapsed().as_secs_f64();
        self.excitations(ws, t, t1, x)?;
        let (u, c) = ws.controls.split_at(nm);
        if !ws.have_prev || self.settings.reserve_controls == ReserveControls::Constant {
            ws.c_prev.copy_from_slice(c);
        }
        let (plant, pw, cp, cn) = (&self.plant, &mut ws.plant, &ws.c_prev, &mut ws.c_now);
        // Reserve controls linear from the previous interval's value to the new one
        // (OpenSim's ControlLinear nodes at the interval ends) or held.
        let mut f = |tt: f64, y: &[f64], dy: &mut [f64]| {
            let s = ((tt - t) / (t1 - t)).clamp(0.0, 1.0);
            cn.iter_mut()
                .zip(cp.iter().zip(c))
                .for_each(|(o, (a, b))| *o = a + s * (b - a));
            plant.rhs(pw, tt, y, u, cn, dy)
        };
        let x0 = x.to_vec();
        let res = ws.ig.integrate(&mut f, t, t1, x);
        ws.c_prev.copy_from_slice(c);
        ws.have_prev = true;
        match res {
            Ok(stats) => Ok(self.report(ws, t, t1, x, status, qp_seconds, start, stats.accepted)),
            Err(e) => {
                x.copy_from_slice(&x0);
                Err(fail(t, format!("forward integration failed: {e}")))
            }
        }
    }

    /// Steps 1–2 and the QP data of step 4 (module docs): desired accelerations into
    /// `ws.qdd`, the predicted configuration into `ws.qh`, `ws.vh`, required generalised
    /// forces into `ws.tau`, lengths and speeds at both ends, moment arms and reserve
    /// columns of the configuration the QP sees.
    fn interval_dynamics(&self, ws: &mut Workspace, t: f64, t1: f64, x: &[f64]) {
        let nq = self.plant.model.nq();
        // Feedback on the error now, feed-forward of the acceleration at the interval end,
        // where the optimised forces are reached.
        self.desired.eval(t, &mut ws.qe, &mut ws.ve, &mut ws.ae);
        for j in 0..nq {
            ws.qdd[j] = self.kv[j] * (ws.ve[j] - x[nq + j]) + self.kp[j] * (ws.qe[j] - x[j]);
            // The errors now, carried to the interval end (OpenSim's "corrections").
            ws.qh[j] = x[j] - ws.qe[j];
            ws.vh[j] = x[nq + j] - ws.ve[j];
        }
        self.desired.eval(t1, &mut ws.qe, &mut ws.ve, &mut ws.ae);
        for j in 0..nq {
            ws.qdd[j] += ws.ae[j];
            ws.qh[j] += ws.qe[j];
            ws.vh[j] += ws.ve[j];
        }
        let (q, v) = (&x[..nq], &x[nq..2 * nq]);
        // The configuration the QP sees: the predicted one at t1 (OpenSim) or the state now.
        let (tq, qq, vq) = match self.settings.dynamics_at {
            DynamicsAt::IntervalEnd => (t1, &ws.qh[..], &ws.vh[..]),
            DynamicsAt::IntervalStart => (t, q, v),
        };
        self.plant
            .required_forces(&mut ws.plant, tq, qq, vq, &ws.qdd);
        ws.tau.copy_from_slice(&ws.plant.d.tau);
        // Lengths at the interval end (along the corrected desired kinematics, or the desired
        // ones for `IntervalStart`, sinew's earlier procedure), then at the state now; the
        // QP's moment arms are those of `qq`.
        let (qe1, ve1) = match self.settings.dynamics_at {
            DynamicsAt::IntervalEnd => (&ws.qh, &ws.vh),
            DynamicsAt::IntervalStart => (&ws.qe, &ws.ve),
        };
        self.plant.muscle_geometry(&mut ws.plant, qe1, ve1);
        ws.len1.copy_from_slice(&ws.plant.lengths);
        ws.spd1.copy_from_slice(&ws.plant.speeds);
        if self.settings.dynamics_at == DynamicsAt::IntervalEnd {
            ws.r.copy_from_slice(&ws.plant.r);
        }
        self.plant.muscle_geometry(&mut ws.plant, q, v);
        ws.len0.copy_from_slice(&ws.plant.lengths);
        ws.spd0.copy_from_slice(&ws.plant.speeds);
        if self.settings.dynamics_at == DynamicsAt::IntervalStart {
            ws.r.copy_from_slice(&ws.plant.r);
        }
        self.plant.reserve_columns(&mut ws.plant, qq, &mut ws.cols);
    }

    /// The force scale `F̂ᵢ` of each muscle's QP variable `Fᵢ/F̂ᵢ` (whose square is its
    /// cost): F0, or the active fiber force along the tendon at full activation with a
    /// rigid tendon at the interval end's ℓMT, vMT (OpenSim's fast target), floored at
    /// 1 % of F0 to keep the QP well scaled.
    fn muscle_scales(&self, ws: &mut Workspace) {
        let muscles = &self.plant.model.muscles.muscles;
        for (i, mus) in muscles.iter().enumerate() {
            let f0 = mus.params.max_isometric_force;
            ws.f0[i] = match self.settings.muscle_weights {
                MuscleWeights::MaxIsometricForce => f0,
                MuscleWeights::ActiveForce => {
                    let o = mus.rigid(1.0, ws.len1[i], ws.spd1[i]);
                    let f = o.active_fiber_force * o.cos_pennation;
                    if f.is_finite() {
                        f.max(0.01 * f0)
                    } else {
                        f0
                    }
                }
            };
        }
    }

    /// `[F_min, F_max]` at t1 per muscle from the excitation bounds.
    fn force_ranges(
        &self,
        ws: &mut Workspace,
        t: f64,
        t1: f64,
        x: &[f64],
    ) -> Result<(), CmcFailure> {
        let m = self.plant.model;
        let (nq, nm) = (m.nq(), m.nm());
        let mut y = [0.0; 3];
        let ft = self.settings.force_target;
        for (i, mus) in m.muscles.muscles.iter().enumerate() {
            let path = self.path(ws, i, t, t1);
            let st = (x[2 * nq + i], x[2 * nq + nm + i]);
            let (lo, hi) = self.excitation_bounds[i];
            let mut f = [0.0; 2];
            for (fk, u) in f.iter_mut().zip([lo, hi]) {
                *fk = predict_force(mus, &mut ws.ig_muscle, st, u, &path, ft, &mut y).map_err(
                    |e| fail(t, format!("muscle '{}': force prediction: {e}", mus.name())),
                )?;
            }
            let [fmin, fmax] = f;
            ws.fbounds[i] = (fmin.min(fmax), fmax.max(fmin));
            let f0 = ws.f0[i];
            ws.bounds[i] = (ws.fbounds[i].0 / f0, ws.fbounds[i].1 / f0);
        }
        Ok(())
    }

    fn path(&self, ws: &Workspace, i: usize, t: f64, t1: f64) -> LengthPath {
        LengthPath {
            t: (t, t1),
            length: (ws.len0[i], ws.len1[i]),
            speed: (ws.spd0[i], ws.spd1[i]),
        }
    }

    /// The fast-target QP; falls back to the penalty form when infeasible. Leaves
    /// `F/F0` in `ws.controls[..nm]` and reserve controls in `ws.controls[nm..]`.
    fn solve_qp(&self, ws: &mut Workspace, t: f64) -> Result<IntervalStatus, CmcFailure> {
        let nm = self.plant.model.nm();
        let frame = Frame {
            time: t,
            moment_arms: &ws.r,
            active_force: &ws.f0,
            passive_force: &ws.zeros,
            tau: &ws.tau,
            reserve_columns: Some(&ws.cols),
            muscle_bounds: Some(&ws.bounds),
        };
        let qp_err =
            |e: crate::tools::static_opt::StaticOptError| fail(t, format!("optimisation: {e}"));
        if ws.so.is_none() {
            ws.so = Some(self.so.create_data(&frame).map_err(qp_err)?);
        }
        let d = ws.so.as_mut().expect("created above");
        let status = self.so.solve_frame(d, &frame).map_err(qp_err)?;
        let names = self.so.coordinates();
        match status {
            s if s.is_solved() => {
                ws.controls[..nm].copy_from_slice(&d.activations);
                ws.controls[nm..].copy_from_slice(&d.controls);
                Ok(IntervalStatus::Solved)
            }
            FrameStatus::Infeasible {
                coordinate,
                residual,
            } => {
                let (_, ed) = &**d.elastic.as_ref().expect("the penalty form was solved");
                ws.controls[..nm].copy_from_slice(&ed.activations);
                ws.controls[nm..].copy_from_slice(&ed.controls[..self.plant.reserves.len()]);
                eprintln!(
                    "sinew cmc: t = {t:.4} s: desired accelerations infeasible; penalty form used \
                     ('{}' lacks {residual:.3})",
                    names[coordinate]
                );
                Ok(IntervalStatus::Penalty {
                    coordinate,
                    residual,
                })
            }
            other => Err(fail(
                t,
                format!("optimisation failed ({other:?}), penalty form included"),
            )),
        }
    }

    /// Replace the optimal F/F0 in `ws.controls[..nm]` by the excitations reaching them.
    fn excitations(
        &self,
        ws: &mut Workspace,
        t: f64,
        t1: f64,
        x: &[f64],
    ) -> Result<(), CmcFailure> {
        let m = self.plant.model;
        let (nq, nm) = (m.nq(), m.nm());
        for (i, mus) in m.muscles.muscles.iter().enumerate() {
            let path = self.path(ws, i, t, t1);
            let st = (x[2 * nq + i], x[2 * nq + nm + i]);
            let target = ws.controls[i] * ws.f0[i];
            let (u, _) = excitation_for_force(
                mus,
                &mut ws.ig_muscle,
                st,
                &path,
                self.settings.force_target,
                self.excitation_bounds[i],
                ws.fbounds[i],
                target,
            )
            .map_err(|e| fail(t, format!("muscle '{}': excitation solve: {e}", mus.name())))?;
            ws.controls[i] = u;
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn report(
        &self,
        ws: &mut Workspace,
        t: f64,
        t1: f64,
        x: &[f64],
        status: IntervalStatus,
        qp_seconds: f64,
        start: Instant,
        steps: usize,
    ) -> IntervalReport {
        let m = self.plant.model;
        self.desired.eval(t1, &mut ws.qe, &mut ws.ve, &mut ws.ae);
        let (mut rot, mut tra, mut worst) = (0.0f64, 0.0f64, 0);
        for (j, mt) in m.motion_types.iter().enumerate() {
            let e = (ws.qe[j] - x[j]).abs();
            match mt {
                MotionType::Rotational if e > rot => (rot, worst) = (e, j),
                MotionType::Translational => tra = tra.max(e),
                _ => {}
            }
        }
        IntervalReport {
            t0: t,
            t1,
            settling: false,
            status,
            worst_rotation_error: rot,
            worst_translation_error: tra,
            worst_coordinate: worst,
            qp_seconds,
            seconds: start.elapsed().as_secs_f64(),
            steps,
        }
    }
}
