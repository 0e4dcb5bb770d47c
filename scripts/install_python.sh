#!/usr/bin/env bash
# Builds and installs the Python package `bioquad` into .venv (made by scripts/setup.sh) with pip and
# scikit-build-core, from pyproject.toml and the project's CMake. The build directory (build/python/) is
# kept, so a second run only rebuilds what changed. With --wheel, builds the self-contained manylinux wheel
# into build/wheels/ (auditwheel, from scripts/requirements-test.txt) and installs that wheel.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

if [ ! -x .venv/bin/python ]; then
  echo "install_python: .venv not found (run scripts/setup.sh first)" >&2
  exit 1
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_ROOT_USER_ACTION=ignore
# The build requirements (nanobind, scikit-build-core) are pinned in .venv: no isolated build environment.
pip_flags=(-q --no-build-isolation --no-deps)
if [ "${1:-}" = --wheel ]; then
  # pip's wheel (SUNDIALS and toml++ linked in: pyproject.toml) repaired by auditwheel to the manylinux tag
  # its symbols allow; auditwheel refuses a wheel that still needs a library outside that policy. That
  # wheel is what .venv gets: one build of the extension.
  rm -rf build/wheels
  .venv/bin/python -m pip wheel "${pip_flags[@]}" --wheel-dir build/wheels/linux .
  PATH="$PWD/.venv/bin:$PATH" .venv/bin/auditwheel repair --only-plat --wheel-dir build/wheels \
    build/wheels/linux/bioquad-*.whl 2>&1 | grep -v '^INFO:' || true
  wheel=$(ls build/wheels/bioquad-*manylinux*.whl 2>/dev/null || true)
  if [ -z "$wheel" ]; then
    echo "install_python: auditwheel did not produce a manylinux wheel" >&2
    exit 1
  fi
  echo "install_python: $wheel"
  .venv/bin/python -m pip install "${pip_flags[@]}" --no-compile --force-reinstall "$wheel"
else
  .venv/bin/python -m pip install "${pip_flags[@]}" --no-compile --force-reinstall .
fi
echo "install_python: bioquad $(.venv/bin/python -c 'import bioquad; print(bioquad.__version__)') installed in .venv"
