#!/usr/bin/env bash
# Install what the `mujoco` cargo feature needs: MuJoCo 4.0.1 (PyPI `mujoco-core`, which ships libmujoco.so.4.0.1
# and include/mujoco/*.h) in a Python venv, and libclang for bindgen. Idempotent; safe to rerun.
#
# Stdout carries only `export` lines, so a caller can evaluate it; progress goes to stderr:
#
#   eval "$(bash scripts/install-mujoco.sh)"     # sets MUJOCO_DIR and MUJOCO_PYTHON for build.rs
#   cargo test --features mujoco
#
# .ci/run (CI runs as root on a fresh Debian 12, in the repository root) should do exactly that:
#
#   eval "$(bash scripts/install-mujoco.sh)"
#   cargo test --features mujoco
#
# Environment: MUJOCO_VENV (default .venv, relative to the current directory), PYTHON (default python3),
# MUJOCO_VERSION (default 4.0.1; the wrapper is written for 4.0.1).
set -euo pipefail

VENV="${MUJOCO_VENV:-.venv}"
PYTHON="${PYTHON:-python3}"
MUJOCO_VERSION="${MUJOCO_VERSION:-4.0.1}"

log() { echo "install-mujoco: $*" >&2; }

apt_updated=0
apt_install() {
    if [ "$(id -u)" -ne 0 ]; then
        log "need Debian packages: $* (run as root or: sudo apt-get install -y $*)"
        return 1
    fi
    if [ "$apt_updated" -eq 0 ]; then
        log "apt-get update"
        DEBIAN_FRONTEND=noninteractive apt-get update -qq >&2
        apt_updated=1
    fi
    log "apt-get install -y $*"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >&2
}

# libclang for bindgen (clang-sys finds /usr/lib/llvm-*/lib/libclang.so).
have_libclang() {
    compgen -G "/usr/lib/llvm-*/lib/libclang.so*" >/dev/null \
        || compgen -G "/usr/lib/x86_64-linux-gnu/libclang*.so*" >/dev/null \
        || { [ -n "${LIBCLANG_PATH:-}" ] && compgen -G "${LIBCLANG_PATH}/libclang*.so*" >/dev/null; }
}
if have_libclang; then
    log "libclang present"
else
    apt_install libclang-dev
fi

# A venv needs ensurepip (Debian's python3-venv).
if [ ! -x "$VENV/bin/python" ]; then
    if ! "$PYTHON" -c 'import ensurepip' 2>/dev/null; then
        apt_install python3-venv
    fi
    log "creating venv $VENV"
    "$PYTHON" -m venv "$VENV"
fi

installed="$("$VENV/bin/python" -m pip show mujoco-core 2>/dev/null | sed -n 's/^Version: //p' || true)"
if [ "$installed" = "$MUJOCO_VERSION" ]; then
    log "mujoco-core $installed already installed in $VENV"
else
    log "pip install mujoco-core==$MUJOCO_VERSION into $VENV"
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "mujoco-core==$MUJOCO_VERSION" >&2
fi

# Locate the package directory without importing it (as build.rs does).
MUJOCO_DIR="$("$VENV/bin/python" -c '
import importlib.util
spec = importlib.util.find_spec("mujoco")
print(list(spec.submodule_search_locations)[0])
')"
if ! compgen -G "$MUJOCO_DIR/libmujoco.so*" >/dev/null || [ ! -f "$MUJOCO_DIR/include/mujoco/mujoco.h" ]; then
    log "error: $MUJOCO_DIR lacks libmujoco.so* or include/mujoco/mujoco.h"
    exit 1
fi
MUJOCO_PYTHON="$(cd "$(dirname "$VENV/bin/python")" && pwd)/python"
log "MuJoCo $MUJOCO_VERSION at $MUJOCO_DIR"

printf 'export MUJOCO_DIR=%q\n' "$MUJOCO_DIR"
printf 'export MUJOCO_PYTHON=%q\n' "$MUJOCO_PYTHON"
