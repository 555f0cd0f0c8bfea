#!/bin/sh
# sinew bootstrap: installs the system packages sinew needs on Debian/Ubuntu, once.
#
#   - a C toolchain's linker (gcc, libc6-dev), which rustc needs to link anything;
#   - the Ipopt runtime library (coinor-libipopt1v5: libipopt.so.1 with MUMPS, BLAS, LAPACK);
#   - an optimised BLAS/LAPACK (libopenblas0-serial). Ipopt's MUMPS factorisation spends its
#     time in dense BLAS kernels; Debian's reference BLAS made each Ipopt iteration of the
#     2D-gait tracking problem about twice as slow (results/gait2d/README.md). Installing it
#     makes OpenBLAS the system's libblas.so.3/liblapack.so.3 (Debian alternatives; undo with
#     `update-alternatives --config libblas.so.3-x86_64-linux-gnu`). The serial build, because
#     sinew already runs its own evaluation threads beside Ipopt.
#
# Does nothing when everything is present. As root it runs apt-get; otherwise it uses
# passwordless sudo if available, or prints the exact command to run and stops (exit 1).
# Set IPOPT_LIB_DIR to use an Ipopt of your own instead (then no Ipopt package is installed).
set -eu

need=""
command -v cc >/dev/null 2>&1 || need="$need gcc libc6-dev"

have_ipopt() {
    [ -n "${IPOPT_LIB_DIR:-}" ] && return 0
    for d in /usr/lib /usr/lib/*-linux-gnu /usr/local/lib /usr/lib64; do
        for f in "$d"/libipopt.so*; do
            [ -e "$f" ] && return 0
        done
    done
    return 1
}
have_ipopt || need="$need coinor-libipopt1v5"

have_openblas() {
    [ -n "${IPOPT_LIB_DIR:-}" ] && return 0
    for f in /usr/lib/*-linux-gnu/openblas*/libblas.so.3 /usr/lib/*-linux-gnu/libopenblas*.so*; do
        [ -e "$f" ] && return 0
    done
    return 1
}
have_openblas || need="$need libopenblas0-serial"

[ -z "$need" ] && exit 0

echo "sinew bootstrap: missing system packages:$need" >&2
if ! command -v apt-get >/dev/null 2>&1; then
    echo "sinew bootstrap: this is not a Debian/Ubuntu system (no apt-get)." >&2
    echo "  Install a C compiler and Ipopt (>= 3.11, shared library) with your package manager," >&2
    echo "  then set IPOPT_LIB_DIR to the directory holding libipopt.so* if it is not a system directory." >&2
    exit 1
fi
if [ "$(id -u)" = 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo"
else
    echo "sinew bootstrap: please run, then retry:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends$need" >&2
    exit 1
fi
echo "sinew bootstrap: installing with apt-get (one time)..." >&2
$SUDO apt-get update -qq
# shellcheck disable=SC2086
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $need >/dev/null
echo "sinew bootstrap: done." >&2
