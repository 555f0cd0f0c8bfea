//! Safe Ipopt backend: solves any [`Nlp`] with Ipopt through `ipopt-sys`.
//!
//! ```no_run
//! use sinew::backends::ipopt::{IpoptSettings, IpoptSolver};
//! # fn demo(nlp: &mut dyn sinew::nlp::Nlp) -> Result<(), sinew::backends::BackendError> {
//! let solver = IpoptSolver::new(IpoptSettings { tol: 1e-6, ..Default::default() });
//! let sol = solver.solve(nlp, &mut sinew::observe::Silent)?;
//! println!("{} after {} iterations: f = {}", sol.status, sol.iterations, sol.objective);
//! # Ok(()) }
//! ```
//!
//! Guarantees: setup problems come back as [`BackendError`]; everything that happens during
//! the solve (non-convergence, NaNs, evaluation errors, panics in callbacks, Ctrl-C) comes back
//! as a [`SolveStatus`](crate::nlp::SolveStatus) in the [`NlpSolution`], whose `x` is the best
//! iterate when the solve did not converge. With Ipopt < 3.13 solves are serialised
//! process-wide (MUMPS is not thread-safe there).

mod best;
mod callbacks;
mod finish;
mod settings;

pub use settings::{
    Hessian, IpoptSettings, LinearSolver, MuStrategy, NlpScalingMethod, OptionValue,
};

use super::BackendError;
use crate::nlp::{Nlp, NlpSolution, Sparsity};
use crate::observe::{Observe, StopFlag};
use callbacks::Context;
use finish::finish;
use ipopt_sys as ffi;
use std::ffi::CString;
use std::sync::Mutex;
use std::time::Instant;

/// The Ipopt version sinew was built against.
pub fn ipopt_version() -> &'static str {
    ffi::IPOPT_VERSION
}

/// The BLAS library this process has mapped (Ipopt's MUMPS spends its factorisation time in
/// it, so it belongs beside every timing): the resolved path from `/proc/self/maps`, or
/// `None` before Ipopt is loaded and on systems without procfs.
pub fn loaded_blas() -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines()
        .filter_map(|l| l.split_whitespace().nth(5))
        .find(|p| {
            let file = p.rsplit('/').next().unwrap_or(p);
            file.starts_with("libblas") || file.starts_with("libopenblas")
        })
        .map(str::to_string)
}

static GLOBAL_LOCK: Mutex<()> = Mutex::new(());

/// Ipopt with typed settings and an optional stop flag.
#[derive(Clone, Debug, Default)]
pub struct IpoptSolver {
    /// Options.
    pub settings: IpoptSettings,
    /// Raised by a Ctrl-C handler or another thread to stop the solve cleanly.
    pub stop: Option<StopFlag>,
}

/// Multipliers to start from (with `IpoptSettings::warm_start`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WarmStart {
    /// Constraint multipliers (length m).
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (length n).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (length n).
    pub z_upper: Vec<f64>,
}

impl From<&NlpSolution> for WarmStart {
    fn from(s: &NlpSolution) -> Self {
        Self {
            lambda: s.lambda.clone(),
            z_lower: s.z_lower.clone(),
            z_upper: s.z_upper.clone(),
        }
    }
}

/// Owns the C problem handle; frees it on drop.
struct Handle(ffi::IpoptProblem);

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: the handle came from CreateIpoptProblem and is freed exactly once.
        unsafe { ffi::FreeIpoptProblem(self.0) }
    }
}

impl IpoptSolver {
    /// A solver with these settings.
    pub fn new(settings: IpoptSettings) -> Self {
        Self {
            settings,
            stop: None,
        }
    }

    /// Stop when `flag` is raised.
    pub fn with_stop_flag(mut self, flag: StopFlag) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Solve `nlp` from its initial guess, reporting each iteration to `observer`.
    pub fn solve(
        &self,
        nlp: &mut dyn Nlp,
        observer: &mut dyn Observe,
    ) -> Result<NlpSolution, BackendError> {
        self.solve_with(nlp, observer, None)
    }

    /// Like [`Self::solve`], starting Ipopt's multipliers from `warm` (used when
    /// `settings.warm_start` is set, e.g. from a previous solution of a similar problem).
    pub fn solve_with(
        &self,
        nlp: &mut dyn Nlp,
        observer: &mut dyn Observe,
        warm: Option<&WarmStart>,
    ) -> Result<NlpSolution, BackendError> {
        self.settings.validate()?;
        ffi::load().map_err(|e| BackendError::Unavailable(e.to_string()))?;
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        let mut ctx = self.context(nlp, observer)?;
        let mut settings = self.settings.clone();
        if settings.hessian == Hessian::Exact && !ctx.nlp.has_hessian() {
            settings.hessian = Hessian::LimitedMemory;
        }
        let nele_hess = if settings.hessian == Hessian::Exact {
            ctx.hess.nnz()
        } else {
            0
        };
        // Old Ipopt + sequential MUMPS keeps process-wide state that is touched not only by
        // the solve but also when a problem is created and freed (MUMPS is initialised and
        // terminated with the application object). The lock therefore spans the whole life of
        // the handle: `handle` is declared after `_guard`, so it is freed first.
        let _guard =
            ffi::NEEDS_GLOBAL_LOCK.then(|| GLOBAL_LOCK.lock().unwrap_or_else(|e| e.into_inner()));
        // SAFETY: bounds arrays have lengths n and m; Ipopt copies them.
        let raw = unsafe {
            ffi::CreateIpoptProblem(
                to_index(n)?,
                ctx.x_l.as_mut_ptr(),
                ctx.x_u.as_mut_ptr(),
                to_index(m)?,
                ctx.g_l.as_mut_ptr(),
                ctx.g_u.as_mut_ptr(),
                to_index(ctx.jac.nnz())?,
                to_index(nele_hess)?,
                0,
                callbacks::eval_f,
                callbacks::eval_g,
                callbacks::eval_grad_f,
                callbacks::eval_jac_g,
                callbacks::eval_h,
            )
        };
        if raw.is_null() {
            return Err(BackendError::InvalidProblem(format!(
                "Ipopt refused to create a problem with n = {n}, m = {m}"
            )));
        }
        let handle = Handle(raw);
        apply_options(&handle, &settings)?;
        apply_scaling(&handle, ctx.nlp, n, m)?;
        // SAFETY: valid handle; callback signature matches the C typedef.
        unsafe { ffi::SetIntermediateCallback(handle.0, callbacks::intermediate) };
        let mut x = vec![0.0; n];
        ctx.nlp.initial_guess(&mut x);
        let mut out = RawOutput::new(n, m);
        if let Some(w) = warm {
            if w.lambda.len() != m || w.z_lower.len() != n || w.z_upper.len() != n {
                return Err(BackendError::InvalidProblem(format!(
                    "warm start has {} constraint and {}/{} bound multipliers, expected {m} and {n}",
                    w.lambda.len(),
                    w.z_lower.len(),
                    w.z_upper.len()
                )));
            }
            out.lambda.copy_from_slice(&w.lambda);
            out.z_l.copy_from_slice(&w.z_lower);
            out.z_u.copy_from_slice(&w.z_upper);
        }
        // Same problem and seed, same iterations (see `ipopt_sys::seed_ordering`).
        ffi::seed_ordering(settings.ordering_seed.into());
        let code = {
            ctx.start = Instant::now();
            // SAFETY: all arrays sized n or m; ctx outlives the call and is only touched by callbacks.
            unsafe {
                ffi::IpoptSolve(
                    handle.0,
                    x.as_mut_ptr(),
                    out.g.as_mut_ptr(),
                    &mut out.obj,
                    out.lambda.as_mut_ptr(),
                    out.z_l.as_mut_ptr(),
                    out.z_u.as_mut_ptr(),
                    &mut ctx as *mut Context as ffi::UserDataPtr,
                )
            }
        };
        Ok(finish(ctx, code, x, out))
    }

    fn context<'a>(
        &self,
        nlp: &'a mut dyn Nlp,
        observer: &'a mut dyn Observe,
    ) -> Result<Context<'a>, BackendError> {
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        let (mut x_l, mut x_u) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
        let (mut g_l, mut g_u) = (vec![f64::NEG_INFINITY; m], vec![f64::INFINITY; m]);
        nlp.variable_bounds(&mut x_l, &mut x_u);
        nlp.constraint_bounds(&mut g_l, &mut g_u);
        check_bounds(&*nlp, &x_l, &x_u, true)?;
        check_bounds(&*nlp, &g_l, &g_u, false)?;
        let jac = nlp.jacobian_structure();
        check_structure(&*nlp, &jac, m, n, false)?;
        let hess = if nlp.has_hessian() {
            nlp.hessian_structure()
        } else {
            Sparsity::new()
        };
        check_structure(&*nlp, &hess, n, n, true)?;
        Ok(Context {
            nlp,
            observer,
            stop: self.stop.clone(),
            max_wall_time: self.settings.max_wall_time,
            jac,
            hess,
            x_l,
            x_u,
            g_l,
            g_u,
            start: Instant::now(),
            eval_seconds: 0.0,
            eval_counts: [0; 5],
            error: None,
            stop_reason: None,
            iterations: 0,
            tracker: best::BestIterate::new(n, m, self.settings.constr_viol_tol),
        })
    }
}

pub(super) struct RawOutput {
    pub(super) g: Vec<f64>,
    pub(super) obj: f64,
    pub(super) lambda: Vec<f64>,
    pub(super) z_l: Vec<f64>,
    pub(super) z_u: Vec<f64>,
}

impl RawOutput {
    fn new(n: usize, m: usize) -> Self {
        Self {
            g: vec![0.0; m],
            obj: f64::NAN,
            lambda: vec![0.0; m],
            z_l: vec![0.0; n],
            z_u: vec![0.0; n],
        }
    }
}

fn to_index(v: usize) -> Result<ffi::Index, BackendError> {
    ffi::Index::try_from(v)
        .map_err(|_| BackendError::InvalidProblem(format!("size {v} exceeds Ipopt's 32-bit index")))
}

fn check_bounds(nlp: &dyn Nlp, lo: &[f64], hi: &[f64], vars: bool) -> Result<(), BackendError> {
    for (i, (&l, &u)) in lo.iter().zip(hi).enumerate() {
        if l.is_nan() || u.is_nan() || l > u {
            let name = if vars {
                nlp.variable_name(i)
            } else {
                nlp.constraint_name(i)
            };
            return Err(BackendError::InvalidProblem(format!(
                "bounds of '{name}' are inconsistent: lower {l}, upper {u}"
            )));
        }
    }
    Ok(())
}

fn check_structure(
    nlp: &dyn Nlp,
    s: &Sparsity,
    nrows: usize,
    ncols: usize,
    lower: bool,
) -> Result<(), BackendError> {
    let what = if lower { "Hessian" } else { "Jacobian" };
    if s.rows.len() != s.cols.len() {
        return Err(BackendError::InvalidProblem(format!(
            "{what} structure: rows and cols differ in length"
        )));
    }
    for (k, (&r, &c)) in s.rows.iter().zip(&s.cols).enumerate() {
        if r >= nrows || c >= ncols || (lower && c > r) {
            let row = if lower {
                nlp.variable_name(r.min(ncols - 1))
            } else {
                nlp.constraint_name(r.min(nrows.max(1) - 1))
            };
            return Err(BackendError::InvalidProblem(format!(
                "{what} entry {k} at ({r}, {c}) is outside the {nrows}×{ncols} {}matrix (row '{row}')",
                if lower { "lower-triangular " } else { "" }
            )));
        }
    }
    Ok(())
}

fn apply_options(h: &Handle, s: &IpoptSettings) -> Result<(), BackendError> {
    for (name, value) in s.to_options() {
        let key = CString::new(name.as_str()).map_err(|_| bad_option(&name, &value))?;
        // SAFETY: valid handle and NUL-terminated strings that outlive the call.
        let ok = unsafe {
            match &value {
                OptionValue::Int(v) => {
                    let v = ffi::Int::try_from(*v).map_err(|_| bad_option(&name, &value))?;
                    ffi::AddIpoptIntOption(h.0, key.as_ptr(), v)
                }
                OptionValue::Num(v) => ffi::AddIpoptNumOption(h.0, key.as_ptr(), *v),
                OptionValue::Str(v) => {
                    let v = CString::new(v.as_str()).map_err(|_| bad_option(&name, &value))?;
                    ffi::AddIpoptStrOption(h.0, key.as_ptr(), v.as_ptr())
                }
            }
        };
        if !ffi::is_true(ok) {
            return Err(bad_option(&name, &value));
        }
    }
    if let Some(path) = &s.log_file {
        let c = CString::new(path.to_string_lossy().as_bytes())
            .map_err(|_| BackendError::LogFile(path.display().to_string()))?;
        // SAFETY: valid handle and path string.
        let ok = unsafe { ffi::OpenIpoptOutputFile(h.0, c.as_ptr(), s.log_print_level.into()) };
        if !ffi::is_true(ok) {
            return Err(BackendError::LogFile(path.display().to_string()));
        }
    }
    Ok(())
}

fn bad_option(name: &str, value: &OptionValue) -> BackendError {
    BackendError::InvalidOption {
        name: name.to_string(),
        value: value.to_string(),
    }
}

fn apply_scaling(h: &Handle, nlp: &dyn Nlp, n: usize, m: usize) -> Result<(), BackendError> {
    let Some(mut sc) = nlp.scaling() else {
        return Ok(());
    };
    if sc.variables.len() != n || sc.constraints.len() != m {
        return Err(BackendError::InvalidProblem(format!(
            "scaling has {} variable and {} constraint factors, expected {n} and {m}",
            sc.variables.len(),
            sc.constraints.len()
        )));
    }
    // SAFETY: arrays of the declared sizes; Ipopt copies them.
    unsafe {
        ffi::SetIpoptProblemScaling(
            h.0,
            sc.objective,
            sc.variables.as_mut_ptr(),
            sc.constraints.as_mut_ptr(),
        );
    }
    Ok(())
}
