//! Finds the system Ipopt and decides its version; the library is opened at run time
//! (`ipopt_sys::load`), not linked. Downloads nothing.
//!
//! Search order for the library directory:
//! 1. `IPOPT_LIB_DIR` (a directory holding `libipopt.so*` / `libipopt.dylib`);
//! 2. `pkg-config --variable=libdir ipopt` (only the libdir: Debian's full `Libs:` line needs
//!    lapack/blas `.pc` files that a runtime-only install lacks);
//! 3. the usual system directories.
//!
//! Version: `IPOPT_VERSION=3.11|3.14` overrides; otherwise the shared object's file name tells
//! (`libipopt.so.1.*` is the 3.11/3.12 series, `libipopt.so.3*` is 3.13+), then pkg-config's
//! `--modversion`. Emits `cfg(ipopt_3_14)` when the C `Bool` is C99 `bool` and the
//! current-iterate functions exist.
//!
//! With feature `vendored`, `ipopt-src` builds Ipopt 3.14 and this script only sets the cfg.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    println!("cargo:rustc-check-cfg=cfg(ipopt_3_14)");
    println!("cargo:rerun-if-env-changed=IPOPT_LIB_DIR");
    println!("cargo:rerun-if-env-changed=IPOPT_VERSION");
    if env::var_os("CARGO_FEATURE_VENDORED").is_some() {
        // ipopt-src emits the link lines for the static Ipopt it built (and mumps-src those of
        // the system MUMPS); the LAPACK/BLAS that Ipopt itself calls are linked here.
        println!("cargo:rustc-link-lib=dylib=lapack");
        println!("cargo:rustc-link-lib=dylib=blas");
        println!("cargo:rustc-cfg=ipopt_3_14");
        println!("cargo:version=3.14");
        println!("cargo:rustc-env=IPOPT_SYS_VERSION=3.14.16 (vendored)");
        return;
    }
    let dir = find_lib_dir().unwrap_or_else(|| fail_not_found());
    let (file, name) = pick_library(&dir).unwrap_or_else(|| fail_not_found());
    let version = detect_version(&file);
    // Not linked: the library is opened at first use (`ipopt_sys::load`), by this path first
    // and then by `name` through the dynamic linker's search path.
    println!("cargo:rustc-env=IPOPT_SYS_LIBRARY={}", file.display());
    println!("cargo:rustc-env=IPOPT_SYS_SONAME={name}");
    println!("cargo:lib_dir={}", dir.display());
    println!("cargo:version={version}");
    println!("cargo:rustc-env=IPOPT_SYS_VERSION={version}");
    if version_at_least_3_13(&version) {
        println!("cargo:rustc-cfg=ipopt_3_14");
    }
    println!(
        "cargo:warning=ipopt-sys: using {} (Ipopt {version}), loaded at run time",
        file.display()
    );
}

fn fail_not_found() -> ! {
    eprintln!(
        "\nipopt-sys: the Ipopt shared library (libipopt.so) was not found.\n\
         Install it with `solvers/bootstrap.sh` (Debian/Ubuntu: apt-get install coinor-libipopt1v5),\n\
         or point IPOPT_LIB_DIR at the directory that holds libipopt.so*,\n\
         or build without Ipopt: cargo build --no-default-features.\n"
    );
    std::process::exit(1);
}

fn find_lib_dir() -> Option<PathBuf> {
    if let Some(d) = env::var_os("IPOPT_LIB_DIR") {
        let d = PathBuf::from(d);
        if pick_library(&d).is_some() {
            return Some(d);
        }
        eprintln!("ipopt-sys: IPOPT_LIB_DIR={} has no libipopt", d.display());
        std::process::exit(1);
    }
    if let Some(d) = pkg_config(&["--variable=libdir", "ipopt"]) {
        let d = PathBuf::from(d);
        if pick_library(&d).is_some() {
            return Some(d);
        }
    }
    let multiarch = format!(
        "/usr/lib/{}-linux-gnu",
        env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default()
    );
    let candidates = [
        multiarch.as_str(),
        "/usr/lib",
        "/usr/local/lib",
        "/usr/lib64",
        "/opt/homebrew/lib",
    ];
    candidates
        .iter()
        .map(PathBuf::from)
        .find(|d| pick_library(d).is_some())
}

/// The library file (symlinks resolved) and the name to look it up by at run time. Prefers the
/// development symlink `libipopt.so`; with only the runtime package installed, the versioned
/// soname (`libipopt.so.1`, `libipopt.so.3`).
fn pick_library(dir: &Path) -> Option<(PathBuf, String)> {
    for plain in ["libipopt.so", "libipopt.dylib"] {
        let p = dir.join(plain);
        if p.exists() {
            let real = std::fs::canonicalize(&p).unwrap_or(p);
            return Some((real, plain.to_string()));
        }
    }
    let mut versioned: Vec<String> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("libipopt.so.") && n.matches('.').count() == 2)
        .collect();
    // Prefer the newest soname (libipopt.so.3 over libipopt.so.1).
    versioned.sort();
    let soname = versioned.pop()?;
    let real = std::fs::canonicalize(dir.join(&soname)).unwrap_or(dir.join(&soname));
    Some((real, soname))
}

fn detect_version(file: &Path) -> String {
    if let Ok(v) = env::var("IPOPT_VERSION") {
        return v;
    }
    let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if let Some(rest) = name.strip_prefix("libipopt.so.") {
        // 3.11/3.12 ship libipopt.so.1.<minor>.<patch>; 3.13+ ship libipopt.so.3.<minor>.<patch>.
        let parts: Vec<&str> = rest.split('.').collect();
        match parts.as_slice() {
            ["1", "9", patch, ..] => return format!("3.11.{patch}"),
            ["1", minor, patch, ..] => {
                return format!("3.{}.{patch}", 2 + minor.parse().unwrap_or(9))
            }
            ["3", minor, patch, ..] => return format!("3.{minor}.{patch}"),
            _ => {}
        }
    }
    if let Some(v) = pkg_config(&["--modversion", "ipopt"]) {
        return v;
    }
    println!("cargo:warning=ipopt-sys: could not tell the Ipopt version of {name}; assuming 3.14 (set IPOPT_VERSION)");
    "3.14".to_string()
}

fn version_at_least_3_13(v: &str) -> bool {
    let mut it = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    let (major, minor) = (it.next().unwrap_or(0), it.next().unwrap_or(0));
    major > 3 || (major == 3 && minor >= 13)
}

fn pkg_config(args: &[&str]) -> Option<String> {
    let out = Command::new("pkg-config").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}
