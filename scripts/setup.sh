#!/usr/bin/env bash
# Idempotent developer/CI setup for bioquad: installs missing Debian packages
# and the Python plotting requirements. Safe to re-run; does nothing when
# everything is already present.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

PACKAGES=(
  build-essential cmake ninja-build
  libeigen3-dev libsundials-dev libgtest-dev libcli11-dev
  libbenchmark-dev libtomlplusplus-dev
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm
  clang libclang-rt-14-dev
  python3 python3-pip
)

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

# --- python requirements ----------------------------------------------------
if python3 -c 'import numpy, matplotlib' >/dev/null 2>&1; then
  log "python: numpy + matplotlib present"
else
  req=scripts/requirements.txt
  if [ ! -f "$req" ]; then
    log "python: $req not found" >&2
    exit 1
  fi
  log "python: installing $req"
  export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore
  if ! out="$(python3 -m pip install -q -r "$req" 2>&1)"; then
    if printf '%s' "$out" | grep -qi 'externally-managed-environment'; then
      log "python: externally managed environment, retrying with --break-system-packages"
      python3 -m pip install -q --break-system-packages -r "$req"
    else
      printf '%s\n' "$out" >&2
      exit 1
    fi
  fi
  log "python: requirements installed"
fi
