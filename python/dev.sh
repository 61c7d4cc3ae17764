#!/usr/bin/env bash
# Builds the Python package into a virtual environment and runs its tests:
#   bash python/dev.sh              # venv python/.venv (created or refreshed), build, pytest
#   bash python/dev.sh -k planner   # arguments go to pytest
#   bash python/dev.sh --venv-only  # only make or refresh the venv
# Environment: VENV (default python/.venv), PYTHON (the interpreter that makes the venv,
# default python3), TOPOGRASP_BUILD=release for an optimised build (default: the dev profile,
# whose library crates are optimised like the root workspace's; the binding itself is thin).
# The tests compare against the CLI, so the CLI is built first (cargo build -p topograsp).
# The exit status is pytest's.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
venv="${VENV:-$here/.venv}"
python="${PYTHON:-python3}"
# One target folder for the whole repository (no second copy of every crate).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

# `--venv-only`: make or refresh the venv and stop (scripts/install-test-deps.sh uses it).
# TOPOGRASP_VENV_READY=1: the venv was just refreshed (scripts/test-all.sh), skip pip.
if [ "${TOPOGRASP_VENV_READY:-0}" != 1 ]; then
  if [ ! -x "$venv/bin/python" ]; then
    echo "== creating $venv" >&2
    "$python" -m venv "$venv"
  fi
  echo "== installing the test requirements (requirements-test.txt) into $venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade \
    -r "$here/requirements-test.txt" >&2
fi
if [ "${1:-}" = "--venv-only" ]; then
  exit 0
fi

echo "== cargo build -p topograsp (the CLI the tests compare with)" >&2
(cd "$root" && cargo build --quiet -p topograsp)

echo "== building and installing topograsp into $venv" >&2
profile=()
if [ "${TOPOGRASP_BUILD:-dev}" = "release" ]; then
  profile=(--release)
fi
(cd "$here" && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
  "$venv/bin/maturin" develop --quiet "${profile[@]}" >&2)

echo "== pytest" >&2
export TOPOGRASP_CLI="${TOPOGRASP_CLI:-$CARGO_TARGET_DIR/debug/topograsp}"
cd "$here"
exec "$venv/bin/python" -m pytest -q "$@"
