//! Typed Ipopt options. A `[solver.ipopt]` TOML table maps straight onto [`IpoptSettings`];
//! anything not covered here goes through the raw `options` table verbatim.

use crate::backends::BackendError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Linear solver for the KKT systems (`linear_solver`). Only MUMPS ships with Debian's Ipopt.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinearSolver {
    /// MUMPS (default, always available).
    #[default]
    Mumps,
    /// HSL MA27.
    Ma27,
    /// HSL MA57.
    Ma57,
    /// HSL MA86.
    Ma86,
    /// HSL MA97.
    Ma97,
    /// Pardiso.
    Pardiso,
}

/// Hessian of the Lagrangian (`hessian_approximation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hessian {
    /// Exact second derivatives from the NLP (default).
    #[default]
    Exact,
    /// L-BFGS approximation.
    LimitedMemory,
}

/// Barrier-parameter update (`mu_strategy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MuStrategy {
    /// Fiacco–McCormick monotone decrease (Ipopt's default).
    #[default]
    Monotone,
    /// Adaptive (often fewer iterations on optimal-control problems).
    Adaptive,
}

/// Automatic problem scaling (`nlp_scaling_method`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NlpScalingMethod {
    /// Scale by gradients at the initial point (Ipopt's default).
    #[default]
    GradientBased,
    /// No scaling.
    None,
    /// Use the NLP's own scaling factors.
    UserScaling,
}

/// A raw option value for the passthrough table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OptionValue {
    /// Integer option.
    Int(i64),
    /// Numeric option.
    Num(f64),
    /// String option.
    Str(String),
}

impl std::fmt::Display for OptionValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Int(v) => write!(f, "{v}"),
            Self::Num(v) => write!(f, "{v}"),
            Self::Str(v) => write!(f, "'{v}'"),
        }
    }
}

/// Ipopt settings. Defaults are Ipopt's own except `print_level` (0: sinew prints its own
/// progress through an observer and the full Ipopt log goes to `log_file`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IpoptSettings {
    /// Convergence tolerance (`tol`).
    pub tol: f64,
    /// Constraint violation tolerance (`constr_viol_tol`).
    pub constr_viol_tol: f64,
    /// Dual infeasibility tolerance (`dual_inf_tol`).
    pub dual_inf_tol: f64,
    /// "Acceptable" tolerance (`acceptable_tol`).
    pub acceptable_tol: f64,
    /// Iteration limit (`max_iter`).
    pub max_iter: u32,
    /// CPU-time limit in seconds (`max_cpu_time`).
    pub max_cpu_time: Option<f64>,
    /// Wall-time limit in seconds, enforced by sinew between iterations (status `MaxTime`).
    pub max_wall_time: Option<f64>,
    /// KKT linear solver.
    pub linear_solver: LinearSolver,
    /// Exact Hessian or L-BFGS.
    pub hessian: Hessian,
    /// L-BFGS memory (`limited_memory_max_history`).
    pub limited_memory_history: u32,
    /// Console print level 0–12 (`print_level`).
    pub print_level: u8,
    /// Write Ipopt's log here.
    pub log_file: Option<PathBuf>,
    /// Print level of the log file.
    pub log_print_level: u8,
    /// Barrier update strategy.
    pub mu_strategy: MuStrategy,
    /// Automatic scaling.
    pub nlp_scaling: NlpScalingMethod,
    /// Warm start from the initial guess (`warm_start_init_point`).
    pub warm_start: bool,
    /// Seed of the random numbers in MUMPS's graph-partitioning orderings (Scotch; see
    /// `ipopt_sys::seed_ordering`). A fixed seed makes a solve repeat bit for bit; another seed
    /// gives another, equally valid elimination order, whose rounding can change the iterates
    /// of a nonconvex problem by a few iterations: a cheap check of how much a result or an
    /// iteration count owes to rounding.
    pub ordering_seed: u32,
    /// Raw options passed verbatim (e.g. `bound_relax_factor = 0.0`).
    pub options: BTreeMap<String, OptionValue>,
}

impl Default for IpoptSettings {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            constr_viol_tol: 1e-4,
            dual_inf_tol: 1.0,
            acceptable_tol: 1e-6,
            max_iter: 3000,
            max_cpu_time: None,
            max_wall_time: None,
            linear_solver: LinearSolver::Mumps,
            hessian: Hessian::Exact,
            limited_memory_history: 6,
            print_level: 0,
            log_file: None,
            log_print_level: 5,
            mu_strategy: MuStrategy::Monotone,
            nlp_scaling: NlpScalingMethod::GradientBased,
            warm_start: false,
            ordering_seed: 1,
            options: BTreeMap::new(),
        }
    }
}

fn positive(name: &str, v: f64) -> Result<(), BackendError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(BackendError::InvalidSetting {
            name: name.into(),
            reason: format!("must be a positive number, got {v}"),
        })
    }
}

impl IpoptSettings {
    /// Check ranges; the message names the setting.
    pub fn validate(&self) -> Result<(), BackendError> {
        positive("tol", self.tol)?;
        positive("constr_viol_tol", self.constr_viol_tol)?;
        positive("dual_inf_tol", self.dual_inf_tol)?;
        positive("acceptable_tol", self.acceptable_tol)?;
        if let Some(t) = self.max_cpu_time {
            positive("max_cpu_time", t)?;
        }
        if let Some(t) = self.max_wall_time {
            positive("max_wall_time", t)?;
        }
        for (name, v) in [
            ("print_level", self.print_level),
            ("log_print_level", self.log_print_level),
        ] {
            if v > 12 {
                return Err(BackendError::InvalidSetting {
                    name: name.into(),
                    reason: format!("must be in 0..=12, got {v}"),
                });
            }
        }
        Ok(())
    }

    /// The typed settings as Ipopt (name, value) pairs, followed by the raw passthrough.
    pub fn to_options(&self) -> Vec<(String, OptionValue)> {
        use OptionValue::*;
        let s = |v: &str| Str(v.to_string());
        let mut o = vec![
            ("tol".into(), Num(self.tol)),
            ("constr_viol_tol".into(), Num(self.constr_viol_tol)),
            ("dual_inf_tol".into(), Num(self.dual_inf_tol)),
            ("acceptable_tol".into(), Num(self.acceptable_tol)),
            ("max_iter".into(), Int(self.max_iter.into())),
            ("print_level".into(), Int(self.print_level.into())),
            ("sb".into(), s("yes")),
            (
                "linear_solver".into(),
                s(enum_name(&self.linear_solver).as_str()),
            ),
            (
                "mu_strategy".into(),
                s(enum_name(&self.mu_strategy).as_str()),
            ),
            (
                "nlp_scaling_method".into(),
                s(enum_name(&self.nlp_scaling).as_str()),
            ),
            (
                "hessian_approximation".into(),
                s(enum_name(&self.hessian).as_str()),
            ),
            (
                "limited_memory_max_history".into(),
                Int(self.limited_memory_history.into()),
            ),
            (
                "warm_start_init_point".into(),
                s(if self.warm_start { "yes" } else { "no" }),
            ),
        ];
        if let Some(t) = self.max_cpu_time {
            o.push(("max_cpu_time".into(), Num(t)));
        }
        if self.linear_solver == LinearSolver::Mumps {
            // MUMPS's workspace relaxation: Ipopt's default of 1000 % makes every factorisation
            // allocate (and the kernel zero) 11 times MUMPS's estimate, through fresh `mmap`s.
            // On the 2D gait tracking that was 0.7 s of system time in a 6.4 s solve; 100 %
            // gives the same iterates without it. If the estimate is short, MUMPS says so and
            // Ipopt doubles the relaxation and factorises again. A raw option overrides this.
            o.push(("mumps_mem_percent".into(), Int(100)));
        }
        o.extend(self.options.iter().map(|(k, v)| (k.clone(), v.clone())));
        o
    }
}

/// The serde (kebab-case) name of a unit enum variant, which is also Ipopt's option value.
fn enum_name<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|j| j.as_str().map(str::to_string))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_map_to_ipopt_names() {
        let s = IpoptSettings::default();
        s.validate().unwrap();
        let o = s.to_options();
        assert!(o.contains(&(
            "hessian_approximation".into(),
            OptionValue::Str("exact".into())
        )));
        assert!(o.contains(&(
            "nlp_scaling_method".into(),
            OptionValue::Str("gradient-based".into())
        )));
    }

    #[test]
    fn toml_table_maps_onto_settings() {
        let s: IpoptSettings = toml::from_str(
            "tol = 1e-4\nhessian = 'limited-memory'\nordering_seed = 3\n[options]\nbound_relax_factor = 0.0\nmax_soc = 2",
        )
        .unwrap();
        assert_eq!(s.hessian, Hessian::LimitedMemory);
        assert_eq!(
            (s.ordering_seed, IpoptSettings::default().ordering_seed),
            (3, 1)
        );
        assert_eq!(s.options["max_soc"], OptionValue::Int(2));
        let bad = toml::from_str::<IpoptSettings>("tole = 1e-4");
        assert!(bad.unwrap_err().to_string().contains("tole"));
        let neg = IpoptSettings {
            tol: -1.0,
            ..Default::default()
        };
        assert!(neg.validate().unwrap_err().to_string().contains("'tol'"));
    }
}
