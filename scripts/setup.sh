#!/usr/bin/env bash
# Idempotent developer/CI setup for bioquad: installs missing Debian packages and creates the project's
# Python virtual environment .venv (python3 -m venv) with the pinned requirements. Nothing is installed
# into the system Python. Safe to re-run; does nothing when everything is already present.
#
#   scripts/setup.sh          what the main job (scripts/run.sh) needs: compiler, libraries, .venv with
#                             scripts/requirements.txt (plots, the bioquad package's build)
#   scripts/setup.sh --test   also the test command's tools (scripts/test.sh): the ARM toolchain, QEMU,
#                             clang for the fuzz test, clang-format, and scripts/requirements-test.txt
#                             in .venv
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode=main
case "${1:-}" in
  "") ;;
  --test) mode=test ;;
  *) printf 'setup: unknown argument %s (usage: scripts/setup.sh [--test])\n' "$1" >&2; exit 2 ;;
esac

PACKAGES=(
  build-essential cmake ninja-build
  libeigen3-dev libsundials-dev libgtest-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  python3 python3-venv python3-dev
)
if [ "$mode" = test ]; then
  PACKAGES+=(
    libbenchmark-dev
    gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm
    clang libclang-rt-14-dev
    clang-format-14  # the tree's format, checked by ctest format_check (scripts/format.sh)
    parallel  # GNU parallel: the campaign recipe of docs/campaign.md, run by tests/sim/test_campaign_cli.py
    swig  # the Python bindings of the Crazyflie firmware's controllers, for its own tests (tests/crazyflie/)
  )
fi
log() { printf 'setup: %s\n' "$*"; }

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  fi
fi

# --- system packages --------------------------------------------------------
if command -v dpkg-query >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
  missing=()
  for pkg in "${PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
    if [ "$status" != "install ok installed" ]; then
      missing+=("$pkg")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    log "system packages: all ${#PACKAGES[@]} present"
  else
    if [ "$(id -u)" -ne 0 ] && [ "${#SUDO[@]}" -eq 0 ]; then
      log "missing packages (${missing[*]}) and not root, no sudo available" >&2
      exit 1
    fi
    log "installing: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    "${SUDO[@]}" apt-get -qq -o DPkg::Lock::Timeout=600 update >/dev/null
    "${SUDO[@]}" apt-get -qq -y -o DPkg::Lock::Timeout=600 \
      install --no-install-recommends "${missing[@]}" >/dev/null
    log "system packages: installed ${#missing[@]}"
  fi
else
  log "system packages: not a Debian/apt system, skipping (install ${PACKAGES[*]} manually)"
fi

# --- python: .venv with the pinned requirements -----------------------------------------------------
# Debian's python3 (python3-venv) when present, so the environment does not depend on a user's PATH.
python=python3
if [ -x /usr/bin/python3 ]; then python=/usr/bin/python3; fi
venv=.venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import sys' >/dev/null 2>&1; then
  log "python: creating $venv ($("$python" --version 2>&1))"
  rm -rf "$venv"
  "$python" -m venv "$venv"
fi
req=scripts/requirements.txt
if [ "$mode" = test ]; then req=scripts/requirements-test.txt; fi
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore
# pip checks every pin against what is installed (a wrong version is replaced) and is quick when all match.
if ! out="$("$venv/bin/python" -m pip install -q --no-compile -r "$req" -c scripts/constraints.txt 2>&1)"; then
  printf '%s\n' "$out" >&2
  log "python: installing $req into $venv failed" >&2
  exit 1
fi
log "python: $venv has $req ($("$venv/bin/python" --version 2>&1))"
