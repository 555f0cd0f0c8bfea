//! Setup helpers of a CMC run: task gains, the per-interval QP layout and the run's
//! workspace (allocated once per run).

use super::integrator::Dopri5;
use super::plant::{Actuator, PlantWork};
use super::run::Cmc;
use super::setup::Task;
use super::{CmcError, CmcSettings};
use crate::model::Model;
use crate::tools::static_opt::reserves::ActuatorDef;
use crate::tools::static_opt::{
    Reserve, ReserveAction, SoMuscle, StaticOptSettings, StaticOptimization, StaticOptimizationData,
};

fn invalid(m: String) -> CmcError {
    CmcError::Invalid(m)
}

/// kp, kv per coordinate from the tasks; every coordinate needs exactly one task.
pub(super) fn gains(names: &[String], tasks: &[Task]) -> Result<(Vec<f64>, Vec<f64>), CmcError> {
    let (mut kp, mut kv) = (vec![f64::NAN; names.len()], vec![f64::NAN; names.len()]);
    for t in tasks {
        let j = names
            .iter()
            .position(|n| *n == t.coordinate)
            .ok_or_else(|| {
                invalid(format!(
                    "task '{}': coordinate '{}' is not in the model",
                    t.name, t.coordinate
                ))
            })?;
        if !kp[j].is_nan() {
            return Err(invalid(format!(
                "coordinate '{}' has more than one task",
                t.coordinate
            )));
        }
        (kp[j], kv[j]) = (t.kp, t.kv);
    }
    if let Some(j) = kp.iter().position(|k| k.is_nan()) {
        return Err(invalid(format!(
            "coordinate '{}' has no tracking task; sinew's CMC constrains every coordinate's \
             acceleration, so each needs a CMC_Joint task",
            names[j]
        )));
    }
    Ok((kp, kv))
}

/// The per-interval QP: variables F/F0 per muscle (bounds set per interval) and reserve
/// controls; cost Σ x² (OpenSim's fast target with unit weights).
pub(super) fn qp(
    model: &Model,
    names: &[String],
    defs: &[ActuatorDef],
    reserves: &[(Actuator, f64)],
    s: &CmcSettings,
) -> Result<StaticOptimization, CmcError> {
    let muscles = model
        .muscles
        .muscles
        .iter()
        .map(|m| SoMuscle {
            min_activation: 0.0,
            max_activation: 5.0,
            ..SoMuscle::new(m.name())
        })
        .collect();
    let reserves = defs
        .iter()
        .zip(reserves)
        .map(|(d, (a, f))| Reserve {
            name: d.name.clone(),
            optimal_force: *f,
            min_control: d.min_control,
            max_control: d.max_control,
            weight: 1.0,
            action: match a {
                Actuator::Coordinate { coordinate } => ReserveAction::Coordinate(*coordinate),
                _ => ReserveAction::PerFrame,
            },
        })
        .collect();
    let settings = StaticOptSettings {
        elastic_weight: s.penalty_weight,
        ..StaticOptSettings::default()
    };
    Ok(StaticOptimization::new(
        names.to_vec(),
        muscles,
        reserves,
        settings,
    )?)
}

/// Per-run scratch (allocated once).
pub(super) struct Workspace {
    pub(super) plant: PlantWork,
    pub(super) ig: Dopri5,
    pub(super) ig_muscle: Dopri5,
    pub(super) so: Option<StaticOptimizationData>,
    pub(super) qe: Vec<f64>,
    pub(super) ve: Vec<f64>,
    pub(super) ae: Vec<f64>,
    pub(super) qdd: Vec<f64>,
    pub(super) qh: Vec<f64>,
    pub(super) vh: Vec<f64>,
    pub(super) tau: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) len0: Vec<f64>,
    pub(super) spd0: Vec<f64>,
    pub(super) len1: Vec<f64>,
    pub(super) spd1: Vec<f64>,
    pub(super) cols: Vec<f64>,
    pub(super) f0: Vec<f64>,
    pub(super) zeros: Vec<f64>,
    pub(super) bounds: Vec<(f64, f64)>,
    pub(super) fbounds: Vec<(f64, f64)>,
    pub(super) controls: Vec<f64>,
    pub(super) c_prev: Vec<f64>,
    pub(super) c_now: Vec<f64>,
    pub(super) have_prev: bool,
    pub(super) xdot: Vec<f64>,
}

impl Cmc<'_> {
    pub(super) fn workspace(&self) -> Workspace {
        let m = self.plant.model;
        let (nv, nm, nr) = (m.nv(), m.nm(), self.plant.reserves.len());
        Workspace {
            plant: self.plant.create_work(),
            ig: Dopri5::new(self.plant.nx(), self.settings.integrator),
            ig_muscle: Dopri5::new(3, self.settings.integrator),
            so: None,
            qe: vec![0.0; nv],
            ve: vec![0.0; nv],
            ae: vec![0.0; nv],
            qdd: vec![0.0; nv],
            qh: vec![0.0; nv],
            vh: vec![0.0; nv],
            tau: vec![0.0; nv],
            r: vec![0.0; nv * nm],
            len0: vec![0.0; nm],
            spd0: vec![0.0; nm],
            len1: vec![0.0; nm],
            spd1: vec![0.0; nm],
            cols: vec![0.0; nv * nr],
            f0: m
                .muscles
                .muscles
                .iter()
                .map(|x| x.params.max_isometric_force)
                .collect(),
            zeros: vec![0.0; nm],
            bounds: vec![(0.0, 1.0); nm],
            fbounds: vec![(0.0, 0.0); nm],
            controls: vec![0.0; nm + nr],
            c_prev: vec![0.0; nr],
            c_now: vec![0.0; nr],
            have_prev: false,
            xdot: vec![0.0; self.plant.nx()],
        }
    }
}
