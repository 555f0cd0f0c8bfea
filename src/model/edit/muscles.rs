//! Muscle edits: remove, scale F0, replace the muscle model / tendon / curve options.
//!
//! Replacing the curve family keeps F0, ℓ0, ℓTs, α0, vmax, damping, activation dynamics and
//! excitation bounds, and maps the two strains both families share, as opensim-core's
//! `DeGrooteFregly2016Muscle::replaceMuscles` does for a Thelen2003Muscle (its
//! `FmaxMuscleStrain` → `passive_fiber_strain_at_one_norm_force`, `FmaxTendonStrain` →
//! `tendon_strain_at_one_norm_force`; fiber damping 0 since Thelen has none):
//!
//! * Thelen → De Groote–Fregly: e0 → passive strain, ε0T → kT = ln(6)/ε0T (curves/degroote.rs);
//! * De Groote–Fregly → Thelen: passive strain → e0, ε(kT) → ε0T; γ, Af, Flen, kPE and the toe
//!   shape take the Thelen defaults. The DGF-only options (active-force width scale, ignored
//!   passive force) have no Thelen counterpart: a non-default value is an error.
//!
//! Both mappings keep the points `f_PE(1 + e0) = 1` and `f_T(1 + ε0T) = 1`; the curve shapes
//! between them differ (see each family's module docs).

use super::{EditError, Selection};
use crate::model::muscle::curves::{CurveModel, DgfCurves, ThelenCurves};
use crate::model::muscle::set::MuscleSet;
use crate::model::muscle::{Muscle, MuscleParams, TendonModel};
use crate::model::Model;

/// A curve family to convert muscles to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleModelKind {
    /// De Groote–Fregly 2016.
    DeGrooteFregly,
    /// Thelen 2003.
    Thelen,
}

/// What to change in the selected muscles; `None` keeps the muscle's own setting.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleReplacement {
    /// Which muscles.
    pub muscles: Selection,
    /// New curve family.
    pub model: Option<MuscleModelKind>,
    /// New tendon model (rigid = Moco's `ModOpIgnoreTendonCompliance`).
    pub tendon: Option<TendonModel>,
    /// Zero passive fiber force (De Groote–Fregly only; `ModOpIgnorePassiveFiberForcesDGF`).
    pub ignore_passive_fiber_force: Option<bool>,
    /// Fiber damping β ≥ 0 (`ModOpFiberDampingDGF`).
    pub fiber_damping: Option<f64>,
    /// Active force–length width scale ≥ 1 (De Groote–Fregly only;
    /// `ModOpScaleActiveFiberForceCurveWidthDGF`).
    pub active_force_width_scale: Option<f64>,
}

impl MuscleReplacement {
    /// Convert every muscle to `model`, nothing else changed.
    pub fn to(model: MuscleModelKind) -> Self {
        Self {
            muscles: Selection::All,
            model: Some(model),
            tendon: None,
            ignore_passive_fiber_force: None,
            fiber_damping: None,
            active_force_width_scale: None,
        }
    }
}

fn muscle_names(model: &Model) -> Vec<&str> {
    model.muscles.muscles.iter().map(|m| m.name()).collect()
}

/// `model` without the selected muscles and their paths.
pub(super) fn remove(model: &Model, sel: &Selection) -> Result<Model, EditError> {
    let drop = sel.resolve(&muscle_names(model), "muscle")?;
    let mut out = model.clone();
    let keep = |i: &usize| !drop.contains(i);
    let (muscles, paths) = model
        .muscles
        .muscles
        .iter()
        .zip(&model.paths)
        .enumerate()
        .filter(|(i, _)| keep(i))
        .map(|(_, (m, p))| (m.clone(), p.clone()))
        .unzip();
    out.muscles = MuscleSet::new(muscles)?;
    out.paths = paths;
    Ok(out)
}

/// Rebuild the selected muscles from `f(params)`.
fn rebuild(
    model: &Model,
    sel: &Selection,
    mut f: impl FnMut(&mut MuscleParams) -> Result<(), EditError>,
) -> Result<Model, EditError> {
    let chosen = sel.resolve(&muscle_names(model), "muscle")?;
    let mut out = model.clone();
    for i in chosen {
        let mut p = model.muscles.muscles[i].params.clone();
        f(&mut p)?;
        out.muscles.muscles[i] = Muscle::new(p)?;
    }
    Ok(out)
}

/// `model` with F0 of the selected muscles multiplied by `factor`.
pub(super) fn scale_max_isometric_force(
    model: &Model,
    sel: &Selection,
    factor: f64,
) -> Result<Model, EditError> {
    if !(factor > 0.0 && factor.is_finite()) {
        return Err(EditError::Invalid {
            message: format!("scale factor must be > 0 (got {factor})"),
        });
    }
    rebuild(model, sel, |p| {
        p.max_isometric_force *= factor;
        Ok(())
    })
}

/// `model` with the selected muscles converted as `r` says.
pub(super) fn replace(model: &Model, r: &MuscleReplacement) -> Result<Model, EditError> {
    rebuild(model, &r.muscles, |p| {
        let bad = |message: String| EditError::Invalid {
            message: format!("muscle '{}': {message}", p.name),
        };
        p.curves = match (r.model, &p.curves) {
            (Some(MuscleModelKind::Thelen), CurveModel::DeGrooteFregly2016(c)) => {
                if c.active_force_width_scale != 1.0 || c.ignore_passive_fiber_force {
                    return Err(bad("its De Groote–Fregly active_force_width_scale / \
                         ignore_passive_fiber_force have no Thelen counterpart"
                        .into()));
                }
                CurveModel::Thelen2003(dgf_to_thelen(c))
            }
            (Some(MuscleModelKind::DeGrooteFregly), CurveModel::Thelen2003(c)) => {
                CurveModel::DeGrooteFregly2016(thelen_to_dgf(c))
            }
            (_, c) => c.clone(),
        };
        if let Some(t) = r.tendon {
            p.tendon = t;
        }
        if let Some(b) = r.fiber_damping {
            p.fiber_damping = b;
        }
        let dgf_only =
            r.ignore_passive_fiber_force.is_some() || r.active_force_width_scale.is_some();
        match &mut p.curves {
            CurveModel::DeGrooteFregly2016(c) => {
                if let Some(b) = r.ignore_passive_fiber_force {
                    c.ignore_passive_fiber_force = b;
                }
                if let Some(s) = r.active_force_width_scale {
                    c.active_force_width_scale = s;
                }
            }
            CurveModel::Thelen2003(_) if dgf_only => {
                return Err(bad(
                    "ignore_passive_fiber_force and active_force_width_scale need \
                     De Groote–Fregly curves (set model = \"degroote-fregly\")"
                        .into(),
                ))
            }
            CurveModel::Thelen2003(_) => {}
        }
        Ok(())
    })
}

/// Thelen curves with the same passive and tendon strains at one normalised force.
pub fn dgf_to_thelen(c: &DgfCurves) -> ThelenCurves {
    ThelenCurves {
        e0: c.passive_fiber_strain_at_one_norm_force,
        tendon_strain_at_one_norm_force: c.tendon_strain_at_one_norm_force(),
        ..ThelenCurves::default()
    }
}

/// De Groote–Fregly curves with the same passive and tendon strains at one normalised force.
pub fn thelen_to_dgf(c: &ThelenCurves) -> DgfCurves {
    DgfCurves {
        passive_fiber_strain_at_one_norm_force: c.e0,
        ..DgfCurves::default()
    }
    .with_tendon_strain(c.tendon_strain_at_one_norm_force)
}
