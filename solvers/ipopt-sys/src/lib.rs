//! Raw FFI declarations for Ipopt's C interface (`IpStdCInterface.h`).
//!
//! Hand-written from the documented C API; no headers are needed at build time. Everything
//! here is `unsafe` and unchecked: the safe layer is `sinew::backends::ipopt`.
//!
//! The system library is opened at run time by [`load`] (`dlopen`), not linked: see there why.
//! With feature `vendored` the statically built Ipopt is linked and `load` only fills the table.
//!
//! Version differences handled by `cfg(ipopt_3_14)` (set by `build.rs`):
//! - the C `Bool` is `int` up to 3.12 and C99 `bool` from 3.13 on;
//! - `GetIpoptCurrentIterate` / `GetIpoptCurrentViolations` exist only from 3.14.
//!
//! Ipopt up to 3.12 with Debian's MUMPS is not safe to run in two threads at once (MUMPS
//! hangs, and its interface keeps a process-wide instance count): when [`NEEDS_GLOBAL_LOCK`] is
//! true, callers must serialise the whole life of a problem, from `CreateIpoptProblem` to
//! `FreeIpoptProblem` (freeing terminates the problem's MUMPS instance), not only `IpoptSolve`.
#![allow(non_camel_case_types, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

/// Ipopt's floating-point type.
pub type Number = f64;
/// Ipopt's index type (32-bit unless Ipopt was built with 64-bit integers, which we don't support).
pub type Index = c_int;
/// Ipopt's integer option type.
pub type Int = c_int;

/// The C interface's boolean: C99 `bool` from Ipopt 3.13.
#[cfg(ipopt_3_14)]
pub type Bool = bool;
/// The C interface's boolean: `int` up to Ipopt 3.12.
#[cfg(not(ipopt_3_14))]
pub type Bool = c_int;

/// The C `TRUE`.
#[cfg(ipopt_3_14)]
pub const TRUE: Bool = true;
/// The C `FALSE`.
#[cfg(ipopt_3_14)]
pub const FALSE: Bool = false;
/// The C `TRUE`.
#[cfg(not(ipopt_3_14))]
pub const TRUE: Bool = 1;
/// The C `FALSE`.
#[cfg(not(ipopt_3_14))]
pub const FALSE: Bool = 0;

/// Convert a C `Bool` to Rust.
#[inline]
#[allow(clippy::needless_bool, clippy::nonminimal_bool)]
pub fn is_true(b: Bool) -> bool {
    b != FALSE
}

/// Whether concurrent solves must be serialised by the caller (Ipopt < 3.13 with MUMPS).
pub const NEEDS_GLOBAL_LOCK: bool = cfg!(not(ipopt_3_14));

/// The Ipopt version this crate was built against (e.g. "3.11.9").
pub const IPOPT_VERSION: &str = env!("IPOPT_SYS_VERSION");

/// Opaque problem handle.
#[repr(C)]
pub struct IpoptProblemInfo {
    _private: [u8; 0],
}
/// Pointer to the opaque problem.
pub type IpoptProblem = *mut IpoptProblemInfo;
/// User data passed back to every callback.
pub type UserDataPtr = *mut c_void;

/// Objective callback.
pub type Eval_F_CB = unsafe extern "C" fn(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    obj_value: *mut Number,
    user_data: UserDataPtr,
) -> Bool;
/// Objective-gradient callback.
pub type Eval_Grad_F_CB = unsafe extern "C" fn(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    grad_f: *mut Number,
    user_data: UserDataPtr,
) -> Bool;
/// Constraint callback.
pub type Eval_G_CB = unsafe extern "C" fn(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    m: Index,
    g: *mut Number,
    user_data: UserDataPtr,
) -> Bool;
/// Constraint-Jacobian callback (structure when `values` is null, values otherwise).
pub type Eval_Jac_G_CB = unsafe extern "C" fn(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    m: Index,
    nele_jac: Index,
    iRow: *mut Index,
    jCol: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool;
/// Lagrangian-Hessian callback (structure when `values` is null, values otherwise).
pub type Eval_H_CB = unsafe extern "C" fn(
    n: Index,
    x: *mut Number,
    new_x: Bool,
    obj_factor: Number,
    m: Index,
    lambda: *mut Number,
    new_lambda: Bool,
    nele_hess: Index,
    iRow: *mut Index,
    jCol: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool;
/// Per-iteration callback; returning FALSE stops the solve (`User_Requested_Stop`).
pub type Intermediate_CB = unsafe extern "C" fn(
    alg_mod: Index,
    iter_count: Index,
    obj_value: Number,
    inf_pr: Number,
    inf_du: Number,
    mu: Number,
    d_norm: Number,
    regularization_size: Number,
    alpha_du: Number,
    alpha_pr: Number,
    ls_trials: Index,
    user_data: UserDataPtr,
) -> Bool;

/// Declares Ipopt's C entry points once and generates, from that one list:
/// - [`Api`], a table of function pointers;
/// - its loader: `dlopen` of the library found at build time (system builds), or the statically
///   linked symbols (feature `vendored`);
/// - a thin `unsafe fn` per entry point that calls through the loaded table.
macro_rules! ipopt_functions {
    ($(
        $(#[doc = $doc:literal])*
        $(#[cfg($cfg:meta)])?
        fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty;
    )*) => {
        /// Ipopt's C entry points, resolved once per process (see [`load`]).
        #[allow(missing_docs)]
        pub struct Api {
            $( $(#[cfg($cfg)])? pub $name: unsafe extern "C" fn($($ty),*) -> $ret, )*
        }

        #[cfg(feature = "vendored")]
        mod linked {
            use super::*;
            extern "C" {
                $( $(#[cfg($cfg)])? pub fn $name($($arg: $ty),*) -> $ret; )*
            }
        }

        #[cfg(feature = "vendored")]
        fn resolve() -> Result<Api, String> {
            Ok(Api { $( $(#[cfg($cfg)])? $name: linked::$name, )* })
        }

        #[cfg(not(feature = "vendored"))]
        fn resolve() -> Result<Api, String> {
            let lib = open_library()?;
            find_ordering_seed(&lib);
            // SAFETY: each symbol is looked up by its C name and given the signature
            // IpStdCInterface.h declares for it (for the Ipopt version `build.rs` detected).
            let api = unsafe {
                Api {
                    $( $(#[cfg($cfg)])? $name: *lib
                        .get::<unsafe extern "C" fn($($ty),*) -> $ret>(
                            concat!(stringify!($name), "\0").as_bytes(),
                        )
                        .map_err(|e| format!(
                            "{LIBRARY} has no symbol {}: {e}",
                            stringify!($name)
                        ))?, )*
                }
            };
            // The pointers above live as long as the library: keep it loaded for the process.
            std::mem::forget(lib);
            Ok(api)
        }

        $(
            $(#[doc = $doc])*
            ///
            /// # Safety
            /// As for the C function. [`load`] must have succeeded first (otherwise this panics).
            $(#[cfg($cfg)])?
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub unsafe fn $name($($arg: $ty),*) -> $ret {
                (api().$name)($($arg),*)
            }
        )*
    };
}

/// The library file `build.rs` found (system builds): loaded by this path first, then by its
/// file name through the dynamic linker's search path (`LD_LIBRARY_PATH`, ld.so.cache).
#[cfg(not(feature = "vendored"))]
const LIBRARY: &str = env!("IPOPT_SYS_LIBRARY");
#[cfg(not(feature = "vendored"))]
const SONAME: &str = env!("IPOPT_SYS_SONAME");

#[cfg(not(feature = "vendored"))]
fn open_library() -> Result<libloading::Library, String> {
    open_first(&[LIBRARY, SONAME])
}

#[cfg(not(feature = "vendored"))]
fn open_first(names: &[&str]) -> Result<libloading::Library, String> {
    let mut tried = Vec::new();
    for &name in names {
        // SAFETY: loading Ipopt runs its (and its dependencies') initialisers, which have no
        // preconditions.
        match unsafe { libloading::Library::new(name) } {
            Ok(lib) => return Ok(lib),
            Err(e) => tried.push(format!("{name}: {e}")),
        }
    }
    Err(format!(
        "could not load the Ipopt library ({}). Install it with `solvers/bootstrap.sh` \
         (Debian/Ubuntu: apt-get install coinor-libipopt1v5), or put the directory holding \
         {SONAME} on LD_LIBRARY_PATH",
        tried.join("; ")
    ))
}

static API: std::sync::OnceLock<Result<Api, String>> = std::sync::OnceLock::new();

/// `SCOTCH_randomSeed(SCOTCH_Num)`, if MUMPS's ordering library is loaded.
type ScotchRandomSeed = unsafe extern "C" fn(i64);
static ORDERING_SEED: std::sync::OnceLock<Option<ScotchRandomSeed>> = std::sync::OnceLock::new();

/// Look `SCOTCH_randomSeed` up in Ipopt's dependency tree (`dlsym` on a library handle
/// searches the libraries it pulled in, breadth first): MUMPS reaches Scotch directly, or
/// through Scotch's METIS emulation, which Debian ships as its METIS.
#[cfg(not(feature = "vendored"))]
fn find_ordering_seed(lib: &libloading::Library) {
    // SAFETY: the symbol has the C signature `void SCOTCH_randomSeed(SCOTCH_Num)`; an `i64`
    // argument also serves a 32-bit `SCOTCH_Num` (passed in the low half of the same register
    // on x86-64 and AArch64).
    let f = unsafe { lib.get::<ScotchRandomSeed>(b"SCOTCH_randomSeed\0") }
        .ok()
        .map(|s| *s);
    let _ = ORDERING_SEED.set(f);
}

/// Seed the random number generator of MUMPS's graph-partitioning orderings, so that a solve
/// is reproducible.
///
/// MUMPS's SCOTCH and METIS orderings (and its automatic choice, which picks one of them for
/// matrices of a few thousand rows) go through Scotch (Debian's METIS is Scotch's emulation).
/// Scotch seeds its generator from the clock (`time()`, in seconds) unless it was built with a
/// fixed seed, and Scotch 7 orders with one thread per core, whose interleaving also changes
/// the result. The elimination order then changes from run to run, and with it the rounding
/// of every factorisation: the same problem took 34 to 60 iterations in successive runs.
/// Reproducible orderings need both a fixed seed (call this before `IpoptSolve`; sinew's
/// default is 1, the seed of Scotch's own deterministic builds) and one ordering thread
/// ([`load`] sets `SCOTCH_PTHREAD_NUMBER=1`; the ordering runs once per solve, so this costs
/// little).
/// Returns whether the generator was found (Ipopt not built with Scotch: nothing to seed).
pub fn seed_ordering(seed: i64) -> bool {
    #[cfg(feature = "vendored")]
    let f = *ORDERING_SEED.get_or_init(|| {
        // SAFETY: as in `find_ordering_seed`; the vendored MUMPS is linked into this process.
        unsafe {
            libloading::os::unix::Library::this()
                .get::<ScotchRandomSeed>(b"SCOTCH_randomSeed\0")
                .ok()
                .map(|s| *s)
        }
    });
    #[cfg(not(feature = "vendored"))]
    let f = ORDERING_SEED.get().copied().flatten();
    match f {
        // SAFETY: see `find_ordering_seed`.
        Some(f) => {
            unsafe { f(seed) };
            true
        }
        None => false,
    }
}

/// Load Ipopt (once per process; later calls return the first result). Every other function
/// of this crate needs a successful `load` first.
///
/// Ipopt is loaded at first use rather than linked at start-up: the library and the dozen it
/// pulls in (MUMPS, BLAS/LAPACK, libstdc++, libgfortran, Scotch, ...) cost about 3 ms at every
/// process start, which is most of the fixed cost of a command that never calls Ipopt (a static
/// optimisation of a whole trial takes ~35 ms). A machine without Ipopt can also run those.
///
/// Before loading, this sets `SCOTCH_PTHREAD_NUMBER=1` unless the environment already sets it:
/// see [`seed_ordering`].
pub fn load() -> Result<&'static Api, &'static str> {
    API.get_or_init(|| {
        if std::env::var_os("SCOTCH_PTHREAD_NUMBER").is_none() {
            // Once per process, before Scotch is loaded. (Rust's own environment access is
            // locked; no C code of Ipopt's stack runs yet.)
            std::env::set_var("SCOTCH_PTHREAD_NUMBER", "1");
        }
        resolve()
    })
    .as_ref()
    .map_err(String::as_str)
}

fn api() -> &'static Api {
    match load() {
        Ok(api) => api,
        Err(e) => panic!("ipopt-sys used before a successful load(): {e}"),
    }
}

/// `ApplicationReturnStatus` values (IpReturnCodes_inc.h).
pub mod status {
    #![allow(missing_docs)]
    pub const SOLVE_SUCCEEDED: i32 = 0;
    pub const SOLVED_TO_ACCEPTABLE_LEVEL: i32 = 1;
    pub const INFEASIBLE_PROBLEM_DETECTED: i32 = 2;
    pub const SEARCH_DIRECTION_BECOMES_TOO_SMALL: i32 = 3;
    pub const DIVERGING_ITERATES: i32 = 4;
    pub const USER_REQUESTED_STOP: i32 = 5;
    pub const FEASIBLE_POINT_FOUND: i32 = 6;
    pub const MAXIMUM_ITERATIONS_EXCEEDED: i32 = -1;
    pub const RESTORATION_FAILED: i32 = -2;
    pub const ERROR_IN_STEP_COMPUTATION: i32 = -3;
    pub const MAXIMUM_CPUTIME_EXCEEDED: i32 = -4;
    pub const MAXIMUM_WALLTIME_EXCEEDED: i32 = -5;
    pub const NOT_ENOUGH_DEGREES_OF_FREEDOM: i32 = -10;
    pub const INVALID_PROBLEM_DEFINITION: i32 = -11;
    pub const INVALID_OPTION: i32 = -12;
    pub const INVALID_NUMBER_DETECTED: i32 = -13;
    pub const UNRECOVERABLE_EXCEPTION: i32 = -100;
    pub const NONIPOPT_EXCEPTION_THROWN: i32 = -101;
    pub const INSUFFICIENT_MEMORY: i32 = -102;
    pub const INTERNAL_ERROR: i32 = -199;
}

ipopt_functions! {
    /// Create a problem; returns null on invalid sizes.
    fn CreateIpoptProblem(
        n: Index,
        x_L: *mut Number,
        x_U: *mut Number,
        m: Index,
        g_L: *mut Number,
        g_U: *mut Number,
        nele_jac: Index,
        nele_hess: Index,
        index_style: Index,
        eval_f: Eval_F_CB,
        eval_g: Eval_G_CB,
        eval_grad_f: Eval_Grad_F_CB,
        eval_jac_g: Eval_Jac_G_CB,
        eval_h: Eval_H_CB,
    ) -> IpoptProblem;
    /// Free a problem created by [`CreateIpoptProblem`].
    fn FreeIpoptProblem(ipopt_problem: IpoptProblem) -> ();
    /// Set a string option; FALSE if the option or value is invalid.
    fn AddIpoptStrOption(ipopt_problem: IpoptProblem, keyword: *const c_char, val: *const c_char) -> Bool;
    /// Set a numeric option.
    fn AddIpoptNumOption(ipopt_problem: IpoptProblem, keyword: *const c_char, val: Number) -> Bool;
    /// Set an integer option.
    fn AddIpoptIntOption(ipopt_problem: IpoptProblem, keyword: *const c_char, val: Int) -> Bool;
    /// Write Ipopt's own log to a file at the given print level.
    fn OpenIpoptOutputFile(ipopt_problem: IpoptProblem, file_name: *const c_char, print_level: Int) -> Bool;
    /// User scaling of objective, variables and constraints (used with `nlp_scaling_method=user-scaling`).
    fn SetIpoptProblemScaling(
        ipopt_problem: IpoptProblem,
        obj_scaling: Number,
        x_scaling: *mut Number,
        g_scaling: *mut Number,
    ) -> Bool;
    /// Register the per-iteration callback.
    fn SetIntermediateCallback(ipopt_problem: IpoptProblem, intermediate_cb: Intermediate_CB) -> Bool;
    /// Solve. `x` holds the initial guess on entry and the solution on exit.
    fn IpoptSolve(
        ipopt_problem: IpoptProblem,
        x: *mut Number,
        g: *mut Number,
        obj_val: *mut Number,
        mult_g: *mut Number,
        mult_x_L: *mut Number,
        mult_x_U: *mut Number,
        user_data: UserDataPtr,
    ) -> c_int;
    /// The current iterate, callable only from inside the intermediate callback (Ipopt ≥ 3.14).
    #[cfg(ipopt_3_14)]
    fn GetIpoptCurrentIterate(
        ipopt_problem: IpoptProblem,
        scaled: Bool,
        n: Index,
        x: *mut Number,
        z_L: *mut Number,
        z_U: *mut Number,
        m: Index,
        g: *mut Number,
        lambda: *mut Number,
    ) -> Bool;
    /// Violations of the current iterate, callable only from inside the intermediate callback.
    #[cfg(ipopt_3_14)]
    fn GetIpoptCurrentViolations(
        ipopt_problem: IpoptProblem,
        scaled: Bool,
        n: Index,
        x_L_violation: *mut Number,
        x_U_violation: *mut Number,
        compl_x_L: *mut Number,
        compl_x_U: *mut Number,
        grad_lag_x: *mut Number,
        m: Index,
        nlp_constraint_violation: *mut Number,
        compl_g: *mut Number,
    ) -> Bool;
}

// With `vendored`, the Ipopt objects live in the `ipopt-src` crate; naming it makes rustc link
// it (a dependency that is never referenced is dropped, and its link lines with it).
#[cfg(feature = "vendored")]
extern crate ipopt_src;

#[cfg(all(test, not(feature = "vendored")))]
mod tests {
    #[test]
    fn a_missing_library_is_an_error_that_names_each_try_and_the_fix() {
        let e = super::open_first(&["/nonexistent/libipopt.so.1", "libipopt-nonexistent.so.9"])
            .err()
            .unwrap();
        assert!(e.contains("/nonexistent/libipopt.so.1:"), "{e}");
        assert!(e.contains("libipopt-nonexistent.so.9:"), "{e}");
        assert!(e.contains("solvers/bootstrap.sh"), "{e}");
    }

    #[test]
    fn the_library_found_at_build_time_loads_and_has_every_symbol() {
        assert!(super::load().is_ok(), "{:?}", super::load().err());
    }
}
